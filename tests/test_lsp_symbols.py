"""textDocument/documentSymbol end to end: the outline."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES
from lsp_helpers import SCENARIO1, ident, open_doc

pytestmark = pytest.mark.capable_client


@pytest.mark.asyncio
async def test_the_outline_lists_each_load_with_its_questions(client: LanguageClient):
    text = SCENARIO1 + (
        f'assume why does agent 1 visit 6\nload "{EXAMPLES / "m1.toml"}"\nwhy does agent 1 charge at time 3\n'
    )
    uri = open_doc(client, text, "outline.mmq")
    symbols = await client.text_document_document_symbol_async(types.DocumentSymbolParams(text_document=ident(uri)))
    outline = [(s.name.rsplit("/", 1)[-1], [c.name for c in s.children]) for s in symbols]
    assert outline == [
        (
            'scenario1.toml"',
            [
                "QW1 why does agent 2 wait at 8",
                "QW1 why does agent 1 wait at 11",
                "QP2 assume why does agent 1 visit 6",
            ],
        ),
        ('m1.toml"', ["QC2 why does agent 1 charge at time 3"]),
    ]
    assert symbols[0].range.end.line == 5 and symbols[1].range.start.line == 6
