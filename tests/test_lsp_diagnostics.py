"""textDocument/publishDiagnostics end to end (the real server over stdio, pytest-lsp): errors,
names the instance lacks and plan hints, with the document's version."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from lsp_helpers import SCENARIO, SCENARIO1, change_doc, diagnostics_for, open_doc


@pytest.mark.asyncio
async def test_diagnostics_for_a_bad_line_and_a_hint(client: LanguageClient):
    uri = open_doc(client, SCENARIO)
    found = await diagnostics_for(client, uri)
    errors = [d for d in found if d.severity == types.DiagnosticSeverity.Error]
    assert len(errors) == 1
    assert errors[0].range.start == types.Position(line=6, character=15)
    assert "expected an agent id" in errors[0].message
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=2),
            content_changes=[
                types.TextDocumentContentChangeWholeDocument(
                    text=SCENARIO.replace("why does agent wait at 8\n", "why does agent 7 visit 99\n")
                )
            ],
        )
    )
    found = await diagnostics_for(client, uri, lambda ds: any("unknown agent 7" in d.message for d in ds))
    assert any("unknown place 99" in d.message for d in found)
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=3),
            content_changes=[
                types.TextDocumentContentChangeWholeDocument(
                    text=SCENARIO.replace("why does agent wait at 8\n", "").replace(
                        "robot 2 wait at cell 8", "robot 2 wait at cell 7"
                    )
                )
            ],
        )
    )
    found = await diagnostics_for(client, uri, lambda ds: any(d.severity == types.DiagnosticSeverity.Hint for d in ds))
    hint = next(d for d in found if d.severity == types.DiagnosticSeverity.Hint)
    assert hint.message == "agent 2 never waits at 7 in the current plan" and hint.range.start.line == 3


@pytest.mark.capable_client
@pytest.mark.asyncio
async def test_diagnostics_carry_the_document_version(client: LanguageClient):
    uri = open_doc(client, SCENARIO1 + "why does agent 9 wait at 8\n", "versions.mmq")
    published = await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert published.uri == uri and published.version == 1
    change_doc(client, uri, SCENARIO1 + "why does agent 8 wait at 8\n", 7)
    published = await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert published.version == 7 and "unknown agent 8" in published.diagnostics[0].message


@pytest.mark.asyncio
@pytest.mark.parametrize("name, words", [("x" * 300 + ".toml", "too long"), ("a\u0000b.toml", "NUL byte")])
async def test_a_load_the_system_cannot_take_is_a_diagnostic(client: LanguageClient, name, words):
    """A NUL byte or a 300-character name published nothing (an unretrieved ValueError or
    OSError), and hover then gave -32603."""
    uri = open_doc(client, f'load "{name}"\nwhy does agent 1 wait at 8\n', "badload.mmq")
    found = await diagnostics_for(client, uri, lambda ds: any(words in d.message for d in ds))
    assert next(d for d in found if words in d.message).range.start.line == 0
    hover = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=1, character=4)
        )
    )
    assert hover is None or "Traceback" not in str(hover.contents)
