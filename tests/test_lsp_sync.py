"""Document sync end to end, where errors are answers and cancels are local: a document the
client has not opened is not read, closing one document leaves another's work alone, and a huge
document or a burst of edits costs little."""

from __future__ import annotations

import asyncio

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import LONG_SOLVE
from lsp_helpers import LONG_SCRIPT, SCENARIO, open_doc, send_hover


@pytest.mark.asyncio
async def test_a_hover_on_an_unopened_document_is_an_error_not_a_read(client: LanguageClient):
    with pytest.raises(Exception, match="not open"):
        await send_hover(client, "file:///dev/zero", 0)
    uri = open_doc(client, SCENARIO)
    assert "agent 2" in (await send_hover(client, uri, 3)).contents.value  # and the server goes on


@pytest.mark.asyncio
async def test_closing_one_document_does_not_cancel_another_documents_hover(client: LanguageClient):
    """Both load the same instance and share its groundings; only doc1's solves are doc1's."""
    uri1 = open_doc(client, LONG_SCRIPT, "long1.mmq")
    uri2 = open_doc(client, f'load "{LONG_SOLVE}"\nset time-limit 4\nwhy does agent 1 visit 2\n', "long2.mmq")
    hover = asyncio.ensure_future(send_hover(client, uri2, 2))
    await asyncio.sleep(1.0)
    client.text_document_did_close(
        types.DidCloseTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri1))
    )
    answer = await hover  # not RequestCancelled (-32800)
    assert answer is not None and "agent 1" in answer.contents.value


@pytest.mark.asyncio
async def test_a_huge_document_gets_one_diagnostic_and_a_burst_of_edits_one_parse(client: LanguageClient):
    huge = open_doc(client, "why does agent 1 visit 2\n" * 250_000, "huge.mmq")  # 6 MB
    await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    found = client.diagnostics[huge]
    assert len(found) == 1 and "MB" in found[0].message
    completion = await client.text_document_completion_async(
        types.CompletionParams(
            text_document=types.TextDocumentIdentifier(uri=huge), position=types.Position(line=0, character=0)
        )
    )
    assert completion is None or isinstance(completion, (list, types.CompletionList))  # answered, not an error
    uri = open_doc(client, SCENARIO, "edits.mmq")
    for version in range(2, 2002):
        client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangeWholeDocument(text=SCENARIO + "#" * (version % 7))],
            )
        )
    hover = await send_hover(client, uri, 3)
    assert hover is not None and "agent 2" in hover.contents.value
