"""textDocument/didOpen, didChange, didClose → textDocument/publishDiagnostics.

Syntax errors and names the loaded instance lacks are published at once; hints that a question
does not describe the current plan follow when the plan is known (computed off the loop).
"""

from __future__ import annotations

import logging

from lsprotocol import types

from mmapf_ql.engine.applies import does_not_apply
from mmapf_ql.errors import InputError
from mmapf_ql.lsp.documents import MAX_DOCUMENT_CHARS, Document
from mmapf_ql.query import Assume, Load, Query
from mmapf_ql.query.semantic import problems
from mmapf_ql.vocabulary import QueryId

log = logging.getLogger("mmapf_ql.lsp")
DEBOUNCE_SECONDS = 0.3
SOURCE = "mmapf-ql"


def line_range(line: int, column: int = 1, end_column: int | None = None, text: str = "") -> types.Range:
    """A 1-based line and columns as an LSP range (0-based); the rest of the line by default."""
    end = end_column if end_column is not None else max(column + 1, len(text) + 1)
    return types.Range(types.Position(line - 1, column - 1), types.Position(line - 1, end - 1))


def _diagnostic(rng, message, severity=types.DiagnosticSeverity.Error) -> types.Diagnostic:
    return types.Diagnostic(range=rng, message=message, severity=severity, source=SOURCE)


def static_diagnostics(doc: Document) -> list[types.Diagnostic]:
    """Everything that needs no solving: syntax, files, names."""
    out = []
    if doc.too_large:
        return [_diagnostic(line_range(1), f"the script is {len(doc.text) >> 20} MB; the server reads scripts "
                            f"of up to {MAX_DOCUMENT_CHARS >> 20} MB (split it, or run it with mmapf-ql run)")]
    instance = None
    for entry in doc.lines:
        if entry.error is not None:
            err = entry.error
            width = max(1, len(entry.text[err.column - 1:].split()[0])) if entry.text[err.column - 1:].split() else 1
            out.append(_diagnostic(line_range(entry.line, err.column, err.column + width), err.message))
            continue
        st = entry.statement
        span = st.span
        if isinstance(st, Load):
            try:
                instance = doc.instance_of(doc.base / st.path)
            except InputError as exc:
                instance = None
                out.append(_diagnostic(line_range(entry.line, span.column, span.end_column), exc.brief()))
            continue
        query = st if isinstance(st, Query) else st.query if isinstance(st, Assume) else None
        if query is not None:
            if instance is None:
                out.append(_diagnostic(line_range(entry.line, span.column, span.end_column),
                                       "no instance loaded: add a line load \"warehouse.toml\" above",
                                       types.DiagnosticSeverity.Warning))
                continue
            for problem in problems(query, instance):
                out.append(_diagnostic(line_range(entry.line, span.column, span.end_column), problem))
    return out


def plan_hints(doc: Document) -> list[types.Diagnostic]:
    """Hints for questions that do not describe the plan they are asked about. Runs on the
    solver thread: the current plan may need one solve; no question is answered here."""
    hints = []
    for step in doc.replay(solve=False):
        st = step.entry.statement
        if not isinstance(st, Query) or st.type == QueryId.QU or step.session is None:
            continue
        try:
            plan = step.output.answer.current if step.output and step.output.answer else step.session.current_plan()
        except InputError:
            continue
        if plan is not None and (note := does_not_apply(st, plan)):
            hints.append(_diagnostic(line_range(step.entry.line, st.span.column, st.span.end_column), note,
                                     types.DiagnosticSeverity.Hint))
    return hints


async def publish(server, uri: str) -> None:
    doc = server.documents.get(uri)
    if doc is None:
        return
    text = doc.text
    found = static_diagnostics(doc)
    server.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=found))
    if any(d.severity == types.DiagnosticSeverity.Error for d in found):
        return
    try:
        hints = await server.in_solver(doc, lambda: plan_hints(doc))
    except Exception:  # hints are a nicety; a failure is logged, the diagnostics stand
        log.exception("computing plan hints failed")
        return
    if hints and server.documents.get(uri) is doc and doc.text == text:  # not edited meanwhile
        server.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=found + hints))


def register(server) -> None:
    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    async def did_open(ls, params: types.DidOpenTextDocumentParams):
        ls.documents.pop(params.text_document.uri, None)
        ls.document(params.text_document.uri)
        await publish(ls, params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls, params: types.DidChangeTextDocumentParams):
        uri = params.text_document.uri
        # no lock: a replay on the solver thread keeps the lines it started with
        ls.document(uri).update(ls.workspace.get_text_document(uri).source)
        ls.schedule(uri, DEBOUNCE_SECONDS, lambda: publish(ls, uri))

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls, params: types.DidCloseTextDocumentParams):
        doc = ls.documents.pop(params.text_document.uri, None)
        if doc is not None:
            doc.interrupt()
        ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=params.text_document.uri,
                                                                            diagnostics=[]))
