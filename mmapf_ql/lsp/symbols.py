"""textDocument/documentSymbol: the script's outline, each ``load`` with the questions and
assumptions asked about its instance, each named by its type and canonical text."""

from __future__ import annotations

from lsprotocol import types

from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.ranges import span_range
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.query import Assume, Load, Query, print_statement


def outline(doc: Document) -> list[types.DocumentSymbol]:
    top: list[types.DocumentSymbol] = []
    # each load, its questions, and the end of its last line; the questions before any load stand alone
    loads: list[tuple[types.DocumentSymbol, list[types.DocumentSymbol], types.Position]] = []
    for entry in doc.lines:
        st = entry.statement
        if st is None:
            continue
        rng = span_range(st.span, entry.line)
        end = types.Position(entry.line - 1, len(entry.text))
        if isinstance(st, Load):
            loads.append(
                (
                    types.DocumentSymbol(
                        name=print_statement(st), kind=types.SymbolKind.File, range=rng, selection_range=rng
                    ),
                    [],
                    end,
                )
            )
            continue
        query = st if isinstance(st, Query) else st.query if isinstance(st, Assume) else None
        if query is None:
            continue
        kind = types.SymbolKind.Event if isinstance(st, Query) else types.SymbolKind.Constant
        symbol = types.DocumentSymbol(
            name=f"{query.type} {print_statement(st)}",
            detail=query.kind.family,
            kind=kind,
            range=rng,
            selection_range=rng,
        )
        if loads:
            load, children, _ = loads[-1]
            children.append(symbol)
            loads[-1] = (load, children, end)
        else:
            top.append(symbol)
    for load, children, end in loads:
        top.append(
            types.DocumentSymbol(
                name=load.name,
                kind=load.kind,
                range=types.Range(load.range.start, end),
                selection_range=load.selection_range,
                children=children,
            )
        )
    return top


def register(server: MmqServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def document_symbols(ls: MmqServer, params: types.DocumentSymbolParams) -> list[types.DocumentSymbol]:
        return outline(ls.document(params.text_document.uri))
