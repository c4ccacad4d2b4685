"""textDocument/codeAction: quick fixes for the diagnostics that carry one (lsp/fixes.py), and
two refactorings on a question line, which insert the script line that does it: "assume this"
(``assume <question>``: keep its constraint without asking) and, once the question's answer is
known to be an alternative that was not kept (``set keep off``), "accept the alternative"."""

from __future__ import annotations

from collections.abc import Mapping

from lsprotocol import types

from mmapf_ql.lsp.documents import Document, Step
from mmapf_ql.lsp.fixes import from_data
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.query import Query, print_query
from mmapf_ql.query.parser import ScriptLine

REFACTOR = types.CodeActionKind.RefactorRewrite


def quick_fixes(uri: str, diagnostics: list[types.Diagnostic]) -> list[types.CodeAction]:
    actions = []
    for diagnostic in diagnostics:
        fixes = from_data(diagnostic.data)
        for fix in fixes:
            actions.append(
                types.CodeAction(
                    title=fix.title,
                    kind=types.CodeActionKind.QuickFix,
                    diagnostics=[diagnostic],
                    is_preferred=len(fixes) == 1,
                    edit=types.WorkspaceEdit(changes={uri: [fix.edit]}),
                )
            )
    return actions


def insert_after(doc: Document, entry: ScriptLine, text: str) -> types.TextEdit:
    """A new line after ``entry``, indented as it is."""
    indent = entry.text[: len(entry.text) - len(entry.text.lstrip())]
    if entry.line >= len(doc.text.splitlines()) and not doc.text.endswith("\n"):
        at = types.Position(entry.line - 1, len(entry.text))
        return types.TextEdit(types.Range(at, at), f"\n{indent}{text}")
    at = types.Position(entry.line, 0)
    return types.TextEdit(types.Range(at, at), f"{indent}{text}\n")


def replayed(doc: Document) -> dict[int, Step]:
    """The script's steps by line, as far as their answers are known (it never solves)."""
    return {step.entry.line: step for step in doc.replay(solve=False)}


def refactorings(doc: Document, first: int, last: int, steps: Mapping[int, Step]) -> list[types.CodeAction]:
    """On the questions of lines ``first``..``last`` (1-based). A question without a step (not
    answered yet, or the document is solving) is offered what an unknown answer allows."""
    actions = []
    for entry in doc.lines:
        query = entry.statement
        if not isinstance(query, Query) or not first <= entry.line <= last:
            continue
        step = steps.get(entry.line)
        answer = step.output.answer if step is not None and step.output is not None else None
        kept = step is not None and step.session is not None and step.session.options.keep
        if answer is None or answer.alternative is None or not kept:  # else it is kept already
            edit = insert_after(doc, entry, f"assume {print_query(query)}")
            actions.append(
                types.CodeAction(
                    title=f"Assume this: keep '{query.kind.denial.format(**query.words())}'",
                    kind=REFACTOR,
                    edit=types.WorkspaceEdit(changes={doc.uri: [edit]}),
                )
            )
        if answer is not None and answer.alternative is not None and not kept:
            edit = insert_after(doc, entry, "accept")
            actions.append(
                types.CodeAction(
                    title="Accept the alternative: make it the current plan",
                    kind=REFACTOR,
                    edit=types.WorkspaceEdit(changes={doc.uri: [edit]}),
                )
            )
    return actions


def _wanted(kind: str, only: list[str] | None) -> bool:
    return not only or any(kind == o or kind.startswith(f"{o}.") for o in only)


def register(server: MmqServer) -> None:
    @server.feature(
        types.TEXT_DOCUMENT_CODE_ACTION,
        types.CodeActionOptions(code_action_kinds=[types.CodeActionKind.QuickFix, REFACTOR]),
    )
    async def code_actions(ls: MmqServer, params: types.CodeActionParams) -> list[types.CodeAction]:
        doc = ls.document(params.text_document.uri)
        only = [getattr(k, "value", k) for k in params.context.only] if params.context.only else None
        actions = quick_fixes(doc.uri, list(params.context.diagnostics)) if _wanted("quickfix", only) else []
        if _wanted(REFACTOR.value, only):
            first, last = params.range.start.line + 1, params.range.end.line + 1
            known: dict[int, Step] = await ls.if_idle(doc, lambda: replayed(doc), {})
            actions += refactorings(doc, first, last, known)
        return actions
