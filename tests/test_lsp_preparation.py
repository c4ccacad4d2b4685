"""The idle preparation end to end: Π's optimum solved after a clean diagnostics pass, stopped by
a request, and the views refreshed after it."""

from __future__ import annotations

import pytest
from pytest_lsp import LanguageClient

from conftest import LONG_SOLVE
from lsp_helpers import LONG_SCRIPT, SCENARIO, SCENARIO1, eventually, open_doc, refresh_requests, request


def _logged(client: LanguageClient):
    async def messages() -> list[str]:
        return [m.message for m in client.log_messages]

    return messages


@pytest.mark.asyncio
async def test_an_idle_server_prepares_the_optimum_the_questions_start_from(client: LanguageClient):
    uri = open_doc(client, SCENARIO.replace("why does agent wait at 8\n", ""))
    messages = await eventually(
        _logged(client), lambda ms: any(m.startswith("prepared") for m in ms), what="preparation"
    )
    # the plan given costs 7 too, but the message is about Π's proven optimum, which no line asked for
    assert f"prepared, Π optimal (cost 7, 0): {uri}" in messages
    record = await request(client, "mmapf/explain", {"uri": uri, "line": 3})
    assert (record["outcome"], record["alternative"]["comparison"]) == ("alternative", "same")


@pytest.mark.asyncio
async def test_a_request_stops_the_background_preparation(client: LanguageClient, tmp_path):
    from mmapf_ql.engine import Session, SessionOptions
    from mmapf_ql.formats import load_instance
    from mmapf_ql.formats.plans import write_plan

    plan = Session(load_instance(LONG_SOLVE), options=SessionOptions(time_limit=3.0)).current_plan()
    assert plan is not None
    write_plan(plan, tmp_path / "plan.json")
    uri = open_doc(
        client, f'load "{LONG_SOLVE}"\nplan "{tmp_path / "plan.json"}"\n{LONG_SCRIPT.splitlines()[1]}\n', "long.mmq"
    )
    await eventually(_logged(client), lambda ms: f"preparing: {uri}" in ms, what="preparation")
    state = await request(client, "mmapf/state", {"uri": uri, "line": 1})  # the document, not Π
    assert state["instance"] == "bottleneck" and state["plan"] is not None  # the plan given
    messages = await _logged(client)()
    # Π's proof takes a minute: the request was answered because the preparation stopped for it
    assert f"preparing gave way to a request: {uri}" in messages
    assert not any(m.startswith("prepared") for m in messages)


@pytest.mark.capable_client
@pytest.mark.asyncio
async def test_views_refresh_after_the_background_preparation(client: LanguageClient):
    """Lenses and hints asked for while the server prepares are answered as busy: once it is done,
    the client is asked to refresh them (nothing else here answers a question or refreshes)."""
    uri = open_doc(client, SCENARIO1, "prepared.mmq")

    await eventually(refresh_requests(client), lambda r: "lens" in r and "inlay" in r, what="refreshes")
    messages = [m.message for m in client.log_messages]
    assert any(m.startswith("prepared, Π optimal") and m.endswith(uri) for m in messages)
