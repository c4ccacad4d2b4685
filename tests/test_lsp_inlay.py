"""textDocument/inlayHint end to end: known outcomes only, never a solve, never a wait for one
(code lenses neither)."""

from __future__ import annotations

import asyncio

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import LONG_SOLVE
from lsp_helpers import SCENARIO1, eventually, hover, ident, open_doc, refresh_requests

pytestmark = pytest.mark.capable_client


@pytest.mark.asyncio
async def test_inlay_hints_show_known_outcomes_and_never_solve(client: LanguageClient):
    uri = open_doc(client, SCENARIO1, "hints.mmq")
    whole = types.Range(types.Position(0, 0), types.Position(10, 0))

    async def hints() -> list[tuple[int, str]]:
        found = await client.text_document_inlay_hint_async(
            types.InlayHintParams(text_document=ident(uri), range=whole)
        )
        return [(h.position.line, h.label) for h in found]

    assert await hints() == []  # nothing answered, nothing solved
    reports = sum(len(r) for r in client.progress_reports.values())
    assert reports == 0
    await eventually(refresh_requests(client), lambda r: "lens" in r, what="the preparation's refresh")
    client.refreshes.clear()  # so the next ones are the hover's
    await hover(client, uri, 3)
    assert "inlay" in client.refreshes and "lens" in client.refreshes
    assert await eventually(hints, lambda h: h == [(3, "→ alternative, same")])
    await hover(client, uri, 4)
    expected = [(3, "→ alternative, same"), (4, "→ necessary: collision at 7 at step 1")]
    assert await eventually(hints, lambda h: h == expected)
    (hint, _) = await client.text_document_inlay_hint_async(
        types.InlayHintParams(text_document=ident(uri), range=whole)
    )
    assert hint.position.character == len("why does robot 2 wait at cell 8?")


@pytest.mark.asyncio
async def test_hints_and_lenses_do_not_wait_for_a_running_solve(client: LanguageClient):
    uri = open_doc(client, f'load "{LONG_SOLVE}"\nwhy does agent 1 visit 2\n', "busy.mmq")
    solving = asyncio.ensure_future(
        client.protocol.send_request_async(
            types.TEXT_DOCUMENT_HOVER,
            types.HoverParams(text_document=ident(uri), position=types.Position(line=1, character=3)),
            msg_id="busy-hover",
        )
    )
    await asyncio.sleep(2.0)
    loop = asyncio.get_running_loop()
    started = loop.time()
    hints = await client.text_document_inlay_hint_async(
        types.InlayHintParams(text_document=ident(uri), range=types.Range(types.Position(0, 0), types.Position(5, 0)))
    )
    lenses = await client.text_document_code_lens_async(types.CodeLensParams(text_document=ident(uri)))
    assert loop.time() - started < 2 and not solving.done()  # the proof takes a minute
    assert list(hints) == [] and [lens.command.title for lens in lenses] == ["Explain"]
    client.protocol.notify(types.CANCEL_REQUEST, types.CancelParams(id="busy-hover"))
    with pytest.raises(Exception, match="cancel"):
        await solving
