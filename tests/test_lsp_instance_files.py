"""Instance and plan files end to end: their errors published on their own URIs, checked again
when the watcher or a save says they changed."""

from __future__ import annotations

import json

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES
from lsp_helpers import diagnostics_for, eventually, ident, open_doc

pytestmark = pytest.mark.capable_client


@pytest.mark.asyncio
async def test_errors_in_instance_and_plan_files_are_published_on_those_files(client: LanguageClient, tmp_path):
    async def registered():
        return client.registrations

    await eventually(registered, bool, tries=40, what="registration")
    assert [r.method for r in client.registrations] == [types.WORKSPACE_DID_CHANGE_WATCHED_FILES]
    assert client.registrations[0].register_options["watchers"][0]["globPattern"] == "**/*.{toml,lp,map,scen,json,txt}"
    good = (EXAMPLES / "scenario1.toml").read_text()
    floor = tmp_path / "floor.toml"
    floor.write_text(good.replace("horizon = 4", "horizon = = 4"))
    plan = tmp_path / "plan.json"
    plan.write_text('{"plan": {"1": [11, 7, 6, 5], "2": [8, 8, 7 6, 2]}}')
    uri = open_doc(client, 'load "floor.toml"\nplan "plan.json"\nwhy does agent 2 wait at 8\n', "files.mmq", tmp_path)
    (error,) = await diagnostics_for(client, floor.as_uri())
    assert error.range.start == types.Position(line=6, character=10) and "invalid TOML" in error.message
    script = await diagnostics_for(client, uri)
    assert script[0].range.start.line == 0 and "floor.toml:7:11" in script[0].message

    floor.write_text(good)  # fixed on disk: the watcher says so
    client.workspace_did_change_watched_files(
        types.DidChangeWatchedFilesParams(
            changes=[types.FileEvent(uri=floor.as_uri(), type=types.FileChangeType.Changed)]
        )
    )
    await diagnostics_for(client, floor.as_uri(), lambda ds: not ds)
    (bad_plan,) = await diagnostics_for(client, plan.as_uri())
    assert bad_plan.range.start.line == 0 and "invalid JSON" in bad_plan.message

    plan.write_text(json.dumps({"plan": {"1": [11, 7, 6, 5], "2": [8, 8, 7, 6, 2]}}))  # saved in the editor
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(
                uri=plan.as_uri(), language_id="json", version=1, text=plan.read_text()
            )
        )
    )
    client.text_document_did_save(types.DidSaveTextDocumentParams(text_document=ident(plan.as_uri())))
    await diagnostics_for(client, plan.as_uri(), lambda ds: not ds)
    await diagnostics_for(client, uri, lambda ds: not [d for d in ds if d.severity == types.DiagnosticSeverity.Error])
