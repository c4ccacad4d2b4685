"""Script positions (1-based lines and columns, as the parser and InputError give them) as LSP
ranges (0-based)."""

from __future__ import annotations

from lsprotocol import types

from mmapf_ql.query import Span


def line_range(line: int, column: int = 1, end_column: int | None = None, text: str = "") -> types.Range:
    """A 1-based line and columns as an LSP range (0-based); the rest of the line by default."""
    end = end_column if end_column is not None else max(column + 1, len(text) + 1)
    return types.Range(types.Position(line - 1, column - 1), types.Position(line - 1, end - 1))


def span_range(span: Span | None, line: int) -> types.Range:
    """A statement's range (the whole line when it has no span)."""
    if span is None:
        return line_range(line)
    return line_range(line, span.column, span.end_column)
