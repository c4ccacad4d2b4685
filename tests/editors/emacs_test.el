;;; emacs_test.el --- Batch test of editors/emacs against the real server -*- lexical-binding: t -*-
;; tests/test_editors.py runs: emacs --batch -q -l emacs_test.el SCRIPT
;; It loads the mode, opens SCRIPT, lets the mode hook connect eglot to the real server, waits
;; for diagnostics, hovers a question, then uses what eglot has for the other features (xref for
;; go to definition, the quick fix of a diagnostic, formatting, imenu, `mmapf-ql-show-plan'), and
;; writes what it saw as JSON to $MMAPF_QL_RESULT.

(require 'json)
(require 'cl-lib)
(require 'subr-x)
(package-initialize)  ; what a user's init does: Debian's elpa-eglot is a package
(add-to-list 'load-path (getenv "MMAPF_QL_EMACS"))
(require 'mmapf-ql-mode)
(setq mmapf-ql-server-command (json-read-from-string (getenv "MMAPF_QL_CMD")))
(setq mmapf-ql-server-command (append mmapf-ql-server-command nil))

(defun mmapf-ql-test--wait (predicate seconds)
  "Process events until PREDICATE holds or SECONDS pass; return whether it held."
  (let ((deadline (+ (float-time) seconds)))
    (while (and (not (funcall predicate)) (< (float-time) deadline))
      (accept-process-output nil 0.1))
    (funcall predicate)))

(unless (require 'eglot nil t)
  (with-temp-file (getenv "MMAPF_QL_RESULT")
    (insert (json-encode '((skip . "eglot is not installed (Debian: elpa-eglot)")))))
  (kill-emacs 0))

(defun mmapf-ql-test--leaves (index)
  "The names of the entries of an imenu INDEX, in order, without the groups."
  (cl-loop for (name . rest) in index
           append (if (listp rest) (mmapf-ql-test--leaves rest) (list name))))

(let* ((file (car command-line-args-left))
       (result (list)))
  (setq command-line-args-left nil)
  (find-file file)
  (push (cons 'mode (symbol-name major-mode)) result)
  (font-lock-ensure)
  (push (cons 'faces `((comment . ,(symbol-name (get-text-property 1 'face)))
                       (question . ,(symbol-name (save-excursion (goto-char (point-min)) (forward-line 3)
                                                                 (get-text-property (point) 'face))))))
        result)
  ;; eglot-ensure connects from `post-command-hook', which batch mode never runs by itself
  (run-hooks 'post-command-hook)
  (let ((server (and (mmapf-ql-test--wait #'eglot-current-server 30) (eglot-current-server))))
    (push (cons 'connected (if server t :json-false)) result)
    (when server
      (mmapf-ql-test--wait (lambda () (flymake-diagnostics)) 60)
      (push (cons 'diagnostics
                  (vconcat (mapcar (lambda (d)
                                     `((line . ,(1- (line-number-at-pos (flymake-diagnostic-beg d))))
                                       (message . ,(flymake-diagnostic-text d))))
                                   (flymake-diagnostics))))
            result)
      (goto-char (point-min))
      (forward-line 3)
      (forward-char 5)
      (let ((hover (jsonrpc-request server :textDocument/hover (eglot--TextDocumentPositionParams)
                                    :timeout 60)))
        (push (cons 'hover (plist-get (plist-get hover :contents) :value)) result))
      (let ((script (current-buffer)))
        ;; go to definition: agent 2 of line 3, through xref
        (goto-char (point-min))
        (forward-line 3)
        (forward-char 15)
        (xref-find-definitions (xref-backend-identifier-at-point (xref-find-backend)))
        (push (cons 'definition `((file . ,(file-name-nondirectory (buffer-file-name)))
                                  (line . ,(1- (line-number-at-pos)))
                                  (text . ,(string-trim (thing-at-point 'line t)))))
              result)
        (switch-to-buffer script)
        ;; the quick fix of the diagnostic on line 5, as eglot sends it back
        (goto-char (point-min))
        (forward-line 5)
        (let ((beg (line-beginning-position)) (end (line-end-position)))
          (push (cons 'actions (vconcat (mapcar (lambda (a) (plist-get a :title))
                                                (eglot-code-actions beg end "quickfix"))))
                result)
          (eglot-code-actions beg end "quickfix" t))
        (eglot-format-buffer)
        (push (cons 'formatted (vconcat (split-string (buffer-string) "\n" t))) result)
        (push (cons 'symbols (vconcat (mmapf-ql-test--leaves (funcall imenu-create-index-function)))) result)
        (goto-char (point-min))
        (forward-line 3)
        (let ((picture (mmapf-ql-show-plan)))
          (push (cons 'picture `((title . ,(plist-get picture :title)) (svg . ,(plist-get picture :svg))))
                result)
          (push (cons 'picture_readable (if (file-readable-p (plist-get picture :svg)) t :json-false))
                result)))))
  (with-temp-file (getenv "MMAPF_QL_RESULT")
    (insert (json-encode result)))
  (kill-emacs 0))
