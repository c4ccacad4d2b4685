"""textDocument/formatting and textDocument/rangeFormatting: each statement line rewritten in
canonical form (query/formatting.py, which ``mmapf-ql fmt`` also uses), one edit per changed
line so the editor keeps the cursor and the rest of the text."""

from __future__ import annotations

from lsprotocol import types

from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.query.formatting import line_changes


def edits(text: str, lines: range | None = None) -> list[types.TextEdit]:
    """Lines that do not parse are left as they are (the diagnostics say why)."""
    changes, _ = line_changes(text, lines=lines)
    return [
        types.TextEdit(types.Range(types.Position(c.line - 1, 0), types.Position(c.line - 1, len(c.old))), c.new)
        for c in changes
    ]


def register(server: MmqServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: MmqServer, params: types.DocumentFormattingParams) -> list[types.TextEdit]:
        doc = ls.document(params.text_document.uri)
        return [] if doc.too_large else edits(doc.text)

    @server.feature(types.TEXT_DOCUMENT_RANGE_FORMATTING)
    def range_formatting(ls: MmqServer, params: types.DocumentRangeFormattingParams) -> list[types.TextEdit]:
        rng = params.range
        last = rng.end.line if rng.end.character > 0 or rng.end.line == rng.start.line else rng.end.line - 1
        doc = ls.document(params.text_document.uri)
        return [] if doc.too_large else edits(doc.text, range(rng.start.line + 1, last + 2))
