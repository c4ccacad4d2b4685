"""textDocument/codeLens and the mmapf-ql.explain command: an "Explain" lens on every question,
titled with the outcome once the question has been answered."""

from __future__ import annotations

from typing import Any

from lsprotocol import types

from mmapf_ql.engine.answer import Answer
from mmapf_ql.lsp.ranges import span_range
from mmapf_ql.lsp.server import EXPLAIN_COMMAND, MmqServer
from mmapf_ql.query import Query


def lens_title(answer: Answer | None) -> str:
    if answer is None:
        return "Explain"
    extra = f" ({answer.alternative.comparison})" if answer.alternative else ""
    return f"{answer.outcome}{extra} · explain again"


def register(server: MmqServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_CODE_LENS)
    async def code_lens(ls: MmqServer, params: types.CodeLensParams) -> list[types.CodeLens]:
        uri = params.text_document.uri
        doc = ls.document(uri)
        known: dict[int, Answer] = await ls.if_idle(doc, doc.known_answers, {})
        return [
            types.CodeLens(
                range=span_range(entry.statement.span, entry.line),
                command=types.Command(
                    title=lens_title(known.get(entry.line)), command=EXPLAIN_COMMAND, arguments=[uri, entry.line - 1]
                ),
            )
            for entry in doc.lines
            if isinstance(entry.statement, Query)
        ]

    @server.command(EXPLAIN_COMMAND)
    async def explain_command(ls: MmqServer, uri: str, line: int) -> dict[str, Any]:
        """Arguments ``[uri, line]`` (0-based): the answer record of the question on that line."""
        from mmapf_ql.lsp.requests import explain_at

        return await explain_at(ls, ls.document(uri), line + 1, None)
