"""textDocument/documentSymbol: the script's outline, each ``load`` with the questions and
assumptions asked about its instance, each named by its type and canonical text."""

from __future__ import annotations

from lsprotocol import types

from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.ranges import line_range, span_range
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.query import Assume, Load, Query, print_statement


def outline(doc: Document) -> list[types.DocumentSymbol]:
    top: list[types.DocumentSymbol] = []
    current: types.DocumentSymbol | None = None
    for entry in doc.lines:
        st = entry.statement
        if st is None:
            continue
        rng = span_range(st.span, entry.line)
        if isinstance(st, Load):
            current = types.DocumentSymbol(name=print_statement(st), kind=types.SymbolKind.File, range=rng,
                                           selection_range=rng, children=[])
            top.append(current)
            continue
        query = st if isinstance(st, Query) else st.query if isinstance(st, Assume) else None
        if query is None:
            continue
        symbol = types.DocumentSymbol(name=f"{query.type} {print_statement(st)}", detail=query.kind.family,
                                      kind=types.SymbolKind.Event if isinstance(st, Query) else types.SymbolKind.Constant,
                                      range=rng, selection_range=rng)
        if current is None:
            top.append(symbol)
        else:
            assert current.children is not None
            current.children.append(symbol)
            current.range = types.Range(current.range.start, line_range(entry.line, 1, len(entry.text) + 1).end)
    return top


def register(server: MmqServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def document_symbols(ls: MmqServer, params: types.DocumentSymbolParams) -> list[types.DocumentSymbol]:
        return outline(ls.document(params.text_document.uri))
