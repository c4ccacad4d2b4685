"""textDocument/definition and textDocument/documentLink: the paths of ``load`` and ``plan``
lines are links to their files, and an agent id or a place in a question leads to where the
loaded instance defines it (its TOML line, its ASP fact, its .scen line, its map row)."""

from __future__ import annotations

from pathlib import Path

from lsprotocol import types

from mmapf_ql.files import is_file
from mmapf_ql.formats.definitions import Location
from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.ranges import line_range
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.query import Load, UsePlan
from mmapf_ql.query.names import name_at
from mmapf_ql.query.parser import ScriptLine


def _link(doc: Document, entry: ScriptLine) -> types.DocumentLink | None:
    st = entry.statement
    if not isinstance(st, (Load, UsePlan)) or st.span is None:
        return None
    target = doc.base / st.path
    start = entry.text.find('"', st.span.column - 1)
    if start < 0 or not is_file(target):
        return None
    target = target.resolve()
    return types.DocumentLink(range=line_range(entry.line, start + 1, st.span.end_column), target=target.as_uri())


def links(doc: Document) -> list[types.DocumentLink]:
    return [link for entry in doc.lines if (link := _link(doc, entry)) is not None]


def _location(where: Location) -> types.Location:
    end = where.end_column if where.end_column is not None else where.column
    return types.Location(uri=Path(where.file).resolve().as_uri(), range=line_range(where.line, where.column, end))


def definition(doc: Document, line: int, column: int) -> types.Location | None:
    """Where the name under the cursor (1-based line and column) is defined, or the file a
    ``load``/``plan`` line names."""
    entry = doc.entry_at(line)
    if entry is None or entry.statement is None:
        return None
    link = _link(doc, entry)
    if link is not None:
        return types.Location(uri=link.target or "", range=line_range(1, 1, 1))
    ref = name_at(entry.text, column)
    source = doc.source_at(line) if ref is not None else None
    if ref is None or source is None:
        return None
    defs = source.definitions
    where = defs.agent(ref.value) if ref.field == "agent" else defs.place(source.instance, ref.value)
    return _location(where) if where is not None else None


def register(server: MmqServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    def goto_definition(ls: MmqServer, params: types.DefinitionParams) -> types.Location | None:
        return definition(
            ls.document(params.text_document.uri), params.position.line + 1, params.position.character + 1
        )

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_LINK)
    def document_links(ls: MmqServer, params: types.DocumentLinkParams) -> list[types.DocumentLink]:
        return links(ls.document(params.text_document.uri))
