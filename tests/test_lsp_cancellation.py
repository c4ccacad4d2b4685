"""Solving off the event loop end to end: work-done progress, and a cancel that stops clingo (or
answers at once while grounding) and frees the solver thread."""

from __future__ import annotations

import asyncio

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES
from lsp_helpers import LONG_SCRIPT, SCENARIO, open_doc, request, send_hover


@pytest.mark.asyncio
async def test_cancel_a_long_solve_and_progress(client: LanguageClient):
    uri = open_doc(client, LONG_SCRIPT, "long.mmq")
    task = asyncio.ensure_future(
        client.protocol.send_request_async(
            types.TEXT_DOCUMENT_HOVER,
            types.HoverParams(
                text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=1, character=3)
            ),
            msg_id="long-hover",
        )
    )
    await asyncio.sleep(3.0)
    assert not task.done()  # the proof takes far longer than this
    client.protocol.notify(types.CANCEL_REQUEST, types.CancelParams(id="long-hover"))
    with pytest.raises(Exception, match="cancel"):
        await task
    started = asyncio.get_running_loop().time()
    solved = await request(client, "mmapf/solve", {"instance": str(EXAMPLES / "scenario1.toml")})
    assert solved["optimal"]
    assert asyncio.get_running_loop().time() - started < 10  # the one solver thread was freed
    reports = [r for rs in client.progress_reports.values() for r in rs]
    assert any(isinstance(r, types.WorkDoneProgressBegin) and "Explaining" in r.title for r in reports)
    assert any(isinstance(r, types.WorkDoneProgressEnd) for r in reports)


@pytest.mark.asyncio
async def test_a_cancel_during_grounding_is_answered_at_once(client: LanguageClient, tmp_path):
    """Grounding cannot be interrupted; the request is answered anyway, and another document's
    hover does not wait for the abandoned grounding."""
    m3 = (EXAMPLES / "m3.toml").read_text()
    wide = tmp_path / "m3-400.toml"
    wide.write_text(m3.replace("horizon = ", "horizon = 400 #", 1))
    uri = open_doc(client, f'load "{wide}"\nset strategy horizon\nwhy does agent 1 visit 2\n', "wide.mmq")
    task = asyncio.ensure_future(send_hover(client, uri, 2, msg_id="grounding-hover"))
    await asyncio.sleep(0.5)
    loop = asyncio.get_running_loop()
    cancelled_at = loop.time()
    client.protocol.notify(types.CANCEL_REQUEST, types.CancelParams(id="grounding-hover"))
    with pytest.raises(Exception, match="cancel"):
        await task
    answered = loop.time() - cancelled_at
    other = open_doc(client, SCENARIO)
    started = loop.time()
    assert await send_hover(client, other, 3) is not None
    other_took = loop.time() - started
    assert answered < 1.5, f"the cancel took {answered:.2f} s"  # the grounding alone takes seconds
    assert other_took < 10
