"""The answers' pictures end to end: in hovers for a client that asks, and the mmapf-ql.showPlan
command's SVG and animation."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import SERVER
from lsp_helpers import SCENARIO, SCENARIO1, hover, open_doc, plain


@pytest_lsp.fixture(config=SERVER)
async def picture_client(lsp_client: LanguageClient):
    """A client that renders Markdown images from file: URIs, as VS Code does, and says so."""
    await lsp_client.initialize_session(
        types.InitializeParams(capabilities=types.ClientCapabilities(), initialization_options={"pictures": True})
    )
    yield
    await lsp_client.shutdown_session()


@pytest.mark.asyncio
async def test_hover_embeds_the_answers_picture_for_clients_that_ask(picture_client: LanguageClient):
    import re
    import xml.etree.ElementTree as ET
    from urllib.parse import unquote, urlparse

    uri = open_doc(picture_client, SCENARIO)
    await picture_client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=3, character=5)
        )
    )
    hover = await picture_client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=4, character=5)
        )
    )
    text = hover.contents.value
    assert text.startswith("**necessary**")
    (image,) = re.findall(r"!\[[^\]]*\]\((file://[^)]+\.svg)\)", text)
    path = unquote(urlparse(image).path)
    marks = [e for e in ET.parse(path).iter() if e.get("class") == "violation"]
    assert [(m.get("data-location"), m.get("data-time")) for m in marks][:2] == [("7", "1"), ("6", "2")]


async def show_plan(client: LanguageClient, uri: str, line: int | None) -> dict:
    result = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(command="mmapf-ql.showPlan", arguments=[{"uri": uri, "line": line}])
    )
    return plain(result)


@pytest.mark.capable_client
@pytest.mark.asyncio
async def test_show_plan_writes_the_answers_picture_and_animation(client: LanguageClient):
    uri = open_doc(client, SCENARIO1, "show.mmq")
    shown = await show_plan(client, uri, 4)
    assert shown["title"] == "QW1: why does agent 1 wait at 11 → necessary"
    marks = [e for e in ET.parse(shown["svg"]).iter() if e.get("class") == "violation"]
    assert [(m.get("data-location"), m.get("data-time")) for m in marks][:2] == [("7", "1"), ("6", "2")]
    page = Path(shown["html"]).read_text()
    assert page.startswith("<!DOCTYPE html>") and 'id="agent-2"' in page
    reports = [r for rs in client.progress_reports.values() for r in rs]
    assert any(isinstance(r, types.WorkDoneProgressBegin) and "Explaining" in r.title for r in reports)
    current = await show_plan(client, uri, None)
    assert current["title"] == "scenario1: the current plan" and Path(current["svg"]).is_file()
    with pytest.raises(Exception, match="holds no question"):
        await show_plan(client, uri, 1)
    assert "mmapf-ql.showPlan" in client.server_capabilities.execute_command_provider.commands


@pytest.mark.initialization_options({"pictures": "yes"})
@pytest.mark.asyncio
async def test_a_pictures_option_that_is_not_true_asks_for_none(client: LanguageClient):
    """An option of the wrong type is taken as not given, as it always was: no picture, no error."""
    uri = open_doc(client, SCENARIO1, "not-true.mmq")
    text = await hover(client, uri, 3)
    assert text.startswith("**alternative (same)**") and "![" not in text
