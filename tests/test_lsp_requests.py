"""mmapf-ql's own requests end to end (mmapf/explain, mmapf/solve, mmapf/state): typed params,
errors that are answers."""

from __future__ import annotations

import pytest
from pytest_lsp import LanguageClient

from conftest import EXAMPLES
from lsp_helpers import SCENARIO, SCENARIO1, open_doc, request


@pytest.mark.asyncio
async def test_custom_requests(client: LanguageClient):
    uri = open_doc(client, SCENARIO)
    record = await request(client, "mmapf/explain", {"uri": uri, "position": {"line": 3, "character": 0}})
    assert record["outcome"] == "alternative"
    record = await request(client, "mmapf/explain", {"uri": uri, "query": "why does agent 1 visit 6"})
    assert record["type"] == "QP2"
    state = await request(client, "mmapf/state", {"uri": uri, "line": 3})
    assert state["assumptions"] == ["why does agent 2 wait at 8"]
    solved = await request(client, "mmapf/solve", {"instance": str(EXAMPLES / "scenario1.toml")})
    assert solved["cost"]["sum_of_costs"] == 7 and solved["optimal"]


@pytest.mark.asyncio
async def test_a_failing_request_then_a_good_one(client: LanguageClient):
    uri = open_doc(client, SCENARIO)
    with pytest.raises(Exception, match="holds no question"):
        await request(client, "mmapf/explain", {"uri": uri, "line": 0})
    with pytest.raises(Exception, match="expected an agent id"):
        await request(client, "mmapf/explain", {"uri": uri, "query": "why does agent wait"})
    record = await request(client, "mmapf/explain", {"uri": uri, "line": 3})
    assert record["outcome"] == "alternative"


@pytest.mark.capable_client
@pytest.mark.asyncio
async def test_custom_request_params_are_typed(client: LanguageClient):
    uri = open_doc(client, SCENARIO1, "typed.mmq")
    with pytest.raises(Exception, match="invalid params for mmapf/explain"):
        await request(client, "mmapf/explain", {"uri": uri, "line": "three"})
    with pytest.raises(Exception, match="give the uri of an open document"):
        await request(client, "mmapf/state", [uri, 3])  # params by position name nothing
    record = await request(client, "mmapf/explain", {"uri": uri, "position": {"line": 3, "character": 0}})
    assert record["outcome"] == "alternative"
