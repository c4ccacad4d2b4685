;;; mmapf-ql-mode.el --- Major mode for mmapf-ql query scripts -*- lexical-binding: t -*-

;; Version: 0.1.0
;; Package-Requires: ((emacs "27.1"))
;; Keywords: languages

;;; Commentary:

;; Editing mmapf-ql scripts (*.mmq): questions such as "why does agent 2 wait at 8 at 3" about
;; multi-agent plans, and session commands (load, plan, assume, set ...).  Highlighting and
;; comments come from this mode; explanations on hover (eldoc), diagnostics (flymake) and
;; completion come from the language server `mmapf-ql serve' through eglot.
;;
;;   (add-to-list 'load-path "/path/to/mmapf-ql/editors/emacs")
;;   (require 'mmapf-ql-mode)

;;; Code:

(defgroup mmapf-ql nil
  "Explanations for multi-agent path finding plans."
  :group 'languages
  :prefix "mmapf-ql-")

(defcustom mmapf-ql-server-command '("mmapf-ql" "serve")
  "How to start the language server: a program and its arguments."
  :type '(repeat string))

(defcustom mmapf-ql-eglot-autostart t
  "Whether opening a script connects it to the language server through eglot."
  :type 'boolean)

(defconst mmapf-ql--keywords
  '("why" "does" "doesnt" "doesn't" "did" "didnt" "didn't" "must" "not" "is" "was" "there"
    "what" "if" "would" "happen" "let")
  "The words that open a question.")

(defconst mmapf-ql--words
  '("the" "instance" "have" "follow" "a" "no" "solution" "from" "to" "at" "for" "less"
    "fewer" "smaller" "shorter" "than" "whose" "length" "plan" "time" "times" "step" "steps" "timestep" "any"
    "rather" "instead" "of" "were" "an" "obstacle" "charger" "edge" "slow" "normal" "its" "goal" "battery"
    "waypoint" "horizon")
  "The other words of questions.")

(defconst mmapf-ql--actions
  '("wait" "stay" "charge" "visit" "pass" "through" "move" "go" "travel"
    "waiting" "staying" "charging" "visiting" "passing" "moving" "going" "travelling" "traveling"
    "arrive" "arriving" "started" "had" "blocked" "free")
  "What a question asks about.")

(defconst mmapf-ql--commands
  '("load" "plan" "assume" "accept" "undo" "reset" "show" "set")
  "Session commands, the first word of their line.")

(defconst mmapf-ql-font-lock-keywords
  `((,(concat "^[ \t]*" (regexp-opt mmapf-ql--commands 'words)) . font-lock-preprocessor-face)
    ("^[ \t]*\\<set[ \t]+\\([A-Za-z][A-Za-z0-9_-]*\\)" 1 font-lock-variable-name-face)
    (,(regexp-opt mmapf-ql--keywords 'words) . font-lock-keyword-face)
    (,(regexp-opt mmapf-ql--actions 'words) . font-lock-builtin-face)
    ("\\<\\(agent\\|robot\\|cell\\|location\\|vertex\\|station\\)[ \t]+\\([A-Za-z0-9_]+\\)"
     (1 font-lock-type-face) (2 font-lock-constant-face))
    (,(regexp-opt mmapf-ql--words 'words) . font-lock-keyword-face)
    ("\\<[0-9]+\\(?:\\.[0-9]+\\)?\\>" . font-lock-constant-face))
  "Highlighting for `mmapf-ql-mode'.")

(defvar mmapf-ql-mode-syntax-table
  (let ((table (make-syntax-table)))
    (modify-syntax-entry ?# "<" table)
    (modify-syntax-entry ?\n ">" table)
    (modify-syntax-entry ?\" "\"" table)
    (modify-syntax-entry ?\\ "\\" table)
    (modify-syntax-entry ?_ "_" table)
    (modify-syntax-entry ?- "_" table)
    (modify-syntax-entry ?' "w" table)
    table)
  "Syntax table for `mmapf-ql-mode': # starts a comment, strings are double-quoted.")

;;;###autoload
(define-derived-mode mmapf-ql-mode prog-mode "mmapf-ql"
  "Major mode for mmapf-ql query scripts."
  (setq-local comment-start "# ")
  (setq-local comment-start-skip "#+[ \t]*")
  (setq-local font-lock-defaults '(mmapf-ql-font-lock-keywords nil t)))

;;;###autoload
(add-to-list 'auto-mode-alist '("\\.mmq\\'" . mmapf-ql-mode))

(defun mmapf-ql--server-contact (&optional _interactive)
  "The server command for eglot, read when a connection starts."
  mmapf-ql-server-command)

(with-eval-after-load 'eglot
  (add-to-list 'eglot-server-programs '(mmapf-ql-mode . mmapf-ql--server-contact)))

(defun mmapf-ql--maybe-eglot ()
  "Connect the buffer to the language server when eglot is installed."
  (when (and mmapf-ql-eglot-autostart (require 'eglot nil t))
    (eglot-ensure)))

(add-hook 'mmapf-ql-mode-hook #'mmapf-ql--maybe-eglot)

(declare-function eglot--current-server-or-lose "eglot")
(declare-function eglot--path-to-uri "eglot")
(declare-function jsonrpc-request "jsonrpc")

(defun mmapf-ql-show-plan (&optional current)
  "Draw the answer to the question on this line; with CURRENT (a prefix argument), the current plan.
The server's mmapf-ql.showPlan command writes an SVG and an animated HTML view; the SVG is
opened in another window (interactively).  Returns the command's result, a plist of :title,
:svg and :html (the files' paths)."
  (interactive "P")
  (let* ((result (jsonrpc-request (eglot--current-server-or-lose) :workspace/executeCommand
                                  (list :command "mmapf-ql.showPlan"
                                        :arguments (vector (list :uri (eglot--path-to-uri (buffer-file-name))
                                                                 :line (if current nil
                                                                         (1- (line-number-at-pos))))))
                                  :timeout 600))
         (svg (plist-get result :svg)))
    (when (called-interactively-p 'interactive)
      (find-file-other-window svg)
      (message "%s (animated: %s)" (plist-get result :title) (plist-get result :html)))
    result))

(provide 'mmapf-ql-mode)
;;; mmapf-ql-mode.el ends here
