"""textDocument/codeLens and the mmapf-ql.explain command: an "Explain" lens on every question,
titled with the outcome once the question has been answered."""

from __future__ import annotations

from lsprotocol import types

from mmapf_ql.lsp.diagnostics import line_range
from mmapf_ql.lsp.server import EXPLAIN_COMMAND
from mmapf_ql.query import Query


def lens_title(answer) -> str:
    if answer is None:
        return "Explain"
    extra = f" ({answer.alternative.comparison})" if answer.alternative else ""
    return f"{answer.outcome}{extra} · explain again"


def register(server) -> None:
    @server.feature(types.TEXT_DOCUMENT_CODE_LENS)
    async def code_lens(ls, params: types.CodeLensParams):
        uri = params.text_document.uri
        doc = ls.document(uri)
        steps = await ls.in_solver(doc, lambda: list(doc.replay(solve=False)))
        known = {s.entry.line: s.output.answer for s in steps if s.output is not None and s.output.answer}
        lenses = []
        for entry in doc.lines:
            if isinstance(entry.statement, Query):
                span = entry.statement.span
                lenses.append(types.CodeLens(
                    range=line_range(entry.line, span.column, span.end_column),
                    command=types.Command(title=lens_title(known.get(entry.line)), command=EXPLAIN_COMMAND,
                                          arguments=[uri, entry.line - 1])))
        return lenses

    @server.command(EXPLAIN_COMMAND)
    async def explain_command(ls, *args):
        from mmapf_ql.lsp.requests import explain_at
        uri, line = args[0], int(args[1])
        record = await explain_at(ls, ls.document(uri), line + 1, None)
        caps = ls.client_capabilities.workspace
        if caps and caps.code_lens and caps.code_lens.refresh_support:
            ls.workspace_code_lens_refresh(None)
        return record
