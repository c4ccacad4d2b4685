"""textDocument/hover end to end: a question's answer (cached), a loaded instance's summary."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from lsp_helpers import SCENARIO, open_doc


@pytest.mark.asyncio
async def test_hover_explains_scenario1_and_caches(client: LanguageClient):
    uri = open_doc(client, SCENARIO)
    hover = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=3, character=5)
        )
    )
    text = hover.contents.value
    assert text.startswith("**alternative (same)**")
    assert "Actually, agent 2 does not have to wait at 8." in text and "```" in text
    assert "![" not in text  # this client did not ask for pictures
    second = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=4, character=5)
        )
    )
    assert second.contents.value.startswith("**necessary**")
    assert "collide at 7 at step 1 and at 6 at step 2" in second.contents.value
    again = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=4, character=5)
        )
    )
    assert again.contents.value == second.contents.value
    load = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=1, character=2)
        )
    )
    assert "**scenario1**" in load.contents.value and "horizon 4" in load.contents.value
