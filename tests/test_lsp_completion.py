"""textDocument/completion end to end: keywords, agent ids and places, ``set`` options."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from lsp_helpers import SCENARIO, diagnostics_for, open_doc


@pytest.mark.asyncio
async def test_completion_offers_keywords_agents_and_places(client: LanguageClient):
    uri = open_doc(client, SCENARIO + "why does agent \n")
    result = await client.text_document_completion_async(
        types.CompletionParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=7, character=15)
        )
    )
    labels = {i.label for i in result.items}
    assert {"1", "2"} <= labels
    result = await client.text_document_completion_async(
        types.CompletionParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=7, character=4)
        )
    )
    assert {i.label for i in result.items} == {"does", "doesn't", "is", "must", "not"}  # "why not plan ..."


@pytest.mark.asyncio
async def test_completion_offers_the_words_of_contrastive_and_what_if_questions(client: LanguageClient):
    lines = [
        "why does agent 2 visit 7 ",
        "why does agent 2 visit 7 rather ",
        "what ",
        "what if 9 were ",
        "what if agent 2 ",
    ]
    uri = open_doc(client, SCENARIO + "\n".join(lines) + "\n", "contrast.mmq")

    async def labels(row: int) -> set[str]:
        result = await client.text_document_completion_async(
            types.CompletionParams(
                text_document=types.TextDocumentIdentifier(uri=uri),
                position=types.Position(line=7 + row, character=len(lines[row])),
            )
        )
        return {i.label for i in result.items}

    assert {"rather", "instead", "at"} <= await labels(0)
    assert await labels(1) == {"than"}
    assert await labels(2) == {"if", "would"}
    assert {"blocked", "free", "a", "an"} <= await labels(3)
    assert {"started", "had", "were", "is"} <= await labels(4)


@pytest.mark.asyncio
async def test_completion_and_diagnostics_know_the_set_options(client: LanguageClient):
    uri = open_doc(client, "set \nset at-goal \nset at-goal sit\n", "options.mmq")

    async def labels(line: int, character: int) -> set[str]:
        result = await client.text_document_completion_async(
            types.CompletionParams(
                text_document=types.TextDocumentIdentifier(uri=uri),
                position=types.Position(line=line, character=character),
            )
        )
        return {i.label for i in result.items}

    assert {"at-goal", "time-limit", "keep"} <= await labels(0, 4)
    assert await labels(1, 12) == {"leave", "stay"}
    found = await diagnostics_for(client, uri, lambda ds: any("at-goal" in d.message for d in ds))
    assert any(d.range.start.line == 2 and "set at-goal takes one of: leave, stay" in d.message for d in found)
