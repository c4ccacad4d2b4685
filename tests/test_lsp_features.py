"""The editor features beyond diagnostics and hovers, end to end against the real server over
stdio (pytest-lsp): formatting, code actions, inlay hints, go to definition and document links,
the outline, instance files checked on their own URIs, and the showPlan command."""

from __future__ import annotations

import asyncio
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES, LONG_SOLVE
from lsp_helpers import SERVER, apply_edits, change_doc, diagnostics_for, eventually, open_doc, plain, request

SCENARIO = f'''# the paper's Scenario 1
load "{EXAMPLES / "scenario1.toml"}"
plan "{EXAMPLES / "scenario1-plan1.json"}"
why does robot 2 wait at cell 8?
why does robot 1 wait at cell 11?
'''

NAMED = """% a floor with named places
#const t=6. #const b=10.
vertex(dock_a). vertex(dock_b). vertex(hall).
edge(dock_a,hall). edge(hall,dock_a). edge(hall,dock_b). edge(dock_b,hall).
agent(r1). init(r1,dock_a). goal(r1,dock_b).
"""


def ident(uri: str) -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(uri=uri)


@pytest_lsp.fixture(config=SERVER)
async def client(lsp_client: LanguageClient):
    """A client that supports what these features use: inlay-hint and code-lens refreshes, and
    file watchers registered by the server. It records the refreshes and registrations asked for."""
    lsp_client.refreshes = []
    lsp_client.registrations = []

    @lsp_client.feature(types.WORKSPACE_INLAY_HINT_REFRESH)
    def inlay_refresh(params: None) -> None:
        lsp_client.refreshes.append("inlay")

    @lsp_client.feature(types.WORKSPACE_CODE_LENS_REFRESH)
    def lens_refresh(params: None) -> None:
        lsp_client.refreshes.append("lens")

    @lsp_client.feature(types.CLIENT_REGISTER_CAPABILITY)
    def register_capability(params: types.RegistrationParams) -> None:
        lsp_client.registrations += params.registrations

    result = await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=types.ClientCapabilities(
                window=types.WindowClientCapabilities(work_done_progress=True),
                workspace=types.WorkspaceClientCapabilities(
                    inlay_hint=types.InlayHintWorkspaceClientCapabilities(refresh_support=True),
                    code_lens=types.CodeLensWorkspaceClientCapabilities(refresh_support=True),
                    did_change_watched_files=types.DidChangeWatchedFilesClientCapabilities(dynamic_registration=True),
                ),
            )
        )
    )
    lsp_client.server_capabilities = result.capabilities
    yield
    await lsp_client.shutdown_session()


async def hover(client: LanguageClient, uri: str, line: int) -> str:
    result = await client.text_document_hover_async(
        types.HoverParams(text_document=ident(uri), position=types.Position(line=line, character=5))
    )
    return result.contents.value


# ---- formatting -----------------------------------------------------------------------------

MESSY = f'''# questions, as people type them
LOAD "{EXAMPLES / "scenario1.toml"}"   # the paper's floor

Why does Robot 2 wait at cell 8?
   why doesn't robot 1 wait at location 9 at time step 3 for less than 2 steps  # kept
why does agent wait at 8
'''


@pytest.mark.asyncio
async def test_formatting_writes_every_statement_canonically_and_twice_changes_nothing(client: LanguageClient):
    uri = open_doc(client, MESSY, "messy.mmq")
    edits = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=ident(uri), options=types.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    formatted = apply_edits(MESSY, edits)
    assert formatted.splitlines() == [
        "# questions, as people type them",
        f'load "{EXAMPLES / "scenario1.toml"}"  # the paper\'s floor',
        "",
        "why does agent 2 wait at 8",
        "   why does not agent 1 wait at 9 at 3 for less than 2 steps  # kept",
        "why does agent wait at 8",  # a line that does not parse is left alone
    ]
    change_doc(client, uri, formatted, 2)
    again = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=ident(uri), options=types.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    assert list(again) == []


@pytest.mark.asyncio
async def test_range_formatting_touches_only_the_lines_in_the_range(client: LanguageClient):
    uri = open_doc(client, MESSY, "messy-range.mmq")
    edits = await client.text_document_range_formatting_async(
        types.DocumentRangeFormattingParams(
            text_document=ident(uri),
            range=types.Range(types.Position(3, 0), types.Position(4, 0)),
            options=types.FormattingOptions(tab_size=4, insert_spaces=True),
        )
    )
    assert [(e.range.start.line, e.new_text) for e in edits] == [(3, "why does agent 2 wait at 8")]


# ---- code actions ---------------------------------------------------------------------------


@pytest.mark.asyncio
async def test_quick_fixes_for_slips_spelled_numbers_capitals_and_near_names(client: LanguageClient, tmp_path):
    facts = tmp_path / "named.lp"
    facts.write_text(NAMED)
    text = (
        f'load "{facts}"\nwhy does agent r1 wait in hall\nwhy does agent r1 wait at hall at 3 for two steps\n'
        "why does agent r1 visit hall please\nwhy does agent r1 visit Hall\nwhy does agent r1 visit dock_c\n"
    )
    uri = open_doc(client, text, "fixes.mmq", tmp_path)
    found = await diagnostics_for(client, uri, lambda ds: len(ds) == 5)
    fixed = text
    titles = {}
    for diagnostic in found:
        actions = await client.text_document_code_action_async(
            types.CodeActionParams(
                text_document=ident(uri),
                range=diagnostic.range,
                context=types.CodeActionContext(diagnostics=[diagnostic], only=[types.CodeActionKind.QuickFix]),
            )
        )
        titles[diagnostic.range.start.line] = [a.title for a in actions]
        assert all(
            a.kind == types.CodeActionKind.QuickFix and [d.message for d in a.diagnostics] == [diagnostic.message]
            for a in actions
        )
        fixed = apply_edits(fixed, actions[0].edit.changes[uri])
    assert titles == {
        1: ["Replace 'in' with 'at'"],
        2: ["Replace 'two' with '2'"],
        3: ["Remove 'please'"],
        4: ["Replace 'Hall' with 'hall'"],
        5: ["Replace 'dock_c' with 'dock_b'", "Replace 'dock_c' with 'dock_a'"],
    }
    assert fixed.splitlines()[1:] == [
        "why does agent r1 wait at hall",
        "why does agent r1 wait at hall at 3 for 2 steps",
        "why does agent r1 visit hall",
        "why does agent r1 visit hall",
        "why does agent r1 visit dock_b",
    ]
    change_doc(client, uri, fixed, 2)
    await diagnostics_for(client, uri, lambda ds: not [d for d in ds if d.severity == types.DiagnosticSeverity.Error])


@pytest.mark.asyncio
async def test_assume_this_and_accept_the_alternative_insert_their_lines(client: LanguageClient):
    text = SCENARIO.replace("plan ", "set keep off\nplan ")
    uri = open_doc(client, text, "refactor.mmq")

    async def refactorings(line: int) -> list[types.CodeAction]:
        return await client.text_document_code_action_async(
            types.CodeActionParams(
                text_document=ident(uri),
                range=types.Range(types.Position(line, 0), types.Position(line, 0)),
                context=types.CodeActionContext(diagnostics=[], only=[types.CodeActionKind.Refactor]),
            )
        )

    before = await refactorings(4)  # not answered yet: whether an alternative exists is not known
    assert [a.title for a in before] == ["Assume this: keep 'not wait at 8'"]
    assert apply_edits(text, before[0].edit.changes[uri]).splitlines()[5] == "assume why does agent 2 wait at 8"
    assert (await hover(client, uri, 4)).startswith("**alternative (same)**")
    after = await eventually(lambda: refactorings(4), lambda actions: len(actions) == 2)
    assert [a.title for a in after] == [
        "Assume this: keep 'not wait at 8'",
        "Accept the alternative: make it the current plan",
    ]
    accepted = apply_edits(text, after[1].edit.changes[uri])
    assert accepted.splitlines()[4:7] == [
        "why does robot 2 wait at cell 8?",
        "accept",
        "why does robot 1 wait at cell 11?",
    ]
    state = await request(client, "mmapf/state", {"uri": uri, "line": 4})
    assert state["assumptions"] == []  # keep off: nothing was kept by asking
    change_doc(client, uri, accepted, 2)
    state = await request(client, "mmapf/state", {"uri": uri, "line": 5})
    assert state["assumptions"] == ["why does agent 2 wait at 8"]


# ---- inlay hints ----------------------------------------------------------------------------


def _refreshes(client: LanguageClient):
    async def asked() -> list[str]:
        return client.refreshes

    return asked


@pytest.mark.asyncio
async def test_views_refresh_after_the_background_preparation(client: LanguageClient):
    """Lenses and hints asked for while the server prepares are answered as busy: once it is done,
    the client is asked to refresh them (nothing else here answers a question or refreshes)."""
    uri = open_doc(client, SCENARIO, "prepared.mmq")

    await eventually(_refreshes(client), lambda r: "lens" in r and "inlay" in r, what="refreshes")
    messages = [m.message for m in client.log_messages]
    assert any(m.startswith("prepared, Π optimal") and m.endswith(uri) for m in messages)


@pytest.mark.asyncio
async def test_inlay_hints_show_known_outcomes_and_never_solve(client: LanguageClient):
    uri = open_doc(client, SCENARIO, "hints.mmq")
    whole = types.Range(types.Position(0, 0), types.Position(10, 0))

    async def hints() -> list[tuple[int, str]]:
        found = await client.text_document_inlay_hint_async(
            types.InlayHintParams(text_document=ident(uri), range=whole)
        )
        return [(h.position.line, h.label) for h in found]

    assert await hints() == []  # nothing answered, nothing solved
    reports = sum(len(r) for r in client.progress_reports.values())
    assert reports == 0
    await eventually(_refreshes(client), lambda r: "lens" in r, what="the preparation's refresh")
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


# ---- go to definition and document links -----------------------------------------------------


async def definition(client: LanguageClient, uri: str, line: int, character: int) -> types.Location:
    return await client.text_document_definition_async(
        types.DefinitionParams(text_document=ident(uri), position=types.Position(line, character))
    )


def at(location: types.Location) -> tuple[str, int, int]:
    return Path(location.uri.removeprefix("file://")).name, location.range.start.line, location.range.start.character


@pytest.mark.asyncio
async def test_names_lead_to_their_definitions_in_toml_facts_and_benchmark_files(client: LanguageClient, tmp_path):
    uri = open_doc(client, SCENARIO, "defs.mmq")
    toml = (EXAMPLES / "scenario1.toml").read_text().splitlines()
    agent2 = await definition(client, uri, 3, 15)
    assert at(agent2)[0] == "scenario1.toml" and toml[agent2.range.start.line].strip() == "id = 2"
    cell8 = await definition(client, uri, 3, 30)  # row 2, column 4 of the map
    assert at(cell8) == ("scenario1.toml", toml.index('map = """') + 2, 3)
    assert at(await definition(client, uri, 1, 8)) == ("scenario1.toml", 0, 0)
    spaced = open_doc(client, f'load "{EXAMPLES / "m1.toml"}"\nwhy does agent 1 charge at 14\n', "defs-m1.mmq")
    station = await definition(client, spaced, 1, 28)  # cell 14: row 2, column 4 of a map written ". . . C"
    assert at(station) == ("m1.toml", 11, 6) and (EXAMPLES / "m1.toml").read_text().splitlines()[11][6] == "C"
    facts = tmp_path / "named.lp"
    facts.write_text(NAMED)
    named = open_doc(client, f'load "{facts}"\nwhy does agent r1 visit hall\n', "defs-named.mmq", tmp_path)
    assert at(await definition(client, named, 1, 16)) == ("named.lp", 4, 0)
    assert at(await definition(client, named, 1, 25)) == ("named.lp", 2, 32)
    real = open_doc(client, f'load "{EXAMPLES / "random10.toml"}"\nwhy does agent 3 visit 40\n', "defs-real.mmq")
    scen = await definition(client, real, 1, 15)
    assert at(scen) == ("random-32-32-10-random-1.scen", 3, 0)  # its third agent, after the version line
    cell = await definition(client, real, 1, 24)  # cell 40: row 2, column 8 of the 32-wide map
    assert at(cell)[0] == "random-32-32-10.map" and cell.range.start.character == 7
    map_lines = (EXAMPLES.parent / "bench/real/random-32-32-10.map").read_text().splitlines()
    assert map_lines[cell.range.start.line - 2] == "map"
    links = await client.text_document_document_link_async(types.DocumentLinkParams(text_document=ident(uri)))
    assert [(link.range.start.line, Path(link.target.removeprefix("file://")).name) for link in links] == [
        (1, "scenario1.toml"),
        (2, "scenario1-plan1.json"),
    ]
    assert links[0].range.start.character == len("load ")


# ---- the outline ----------------------------------------------------------------------------


@pytest.mark.asyncio
async def test_the_outline_lists_each_load_with_its_questions(client: LanguageClient):
    text = SCENARIO + (
        f'assume why does agent 1 visit 6\nload "{EXAMPLES / "m1.toml"}"\nwhy does agent 1 charge at time 3\n'
    )
    uri = open_doc(client, text, "outline.mmq")
    symbols = await client.text_document_document_symbol_async(types.DocumentSymbolParams(text_document=ident(uri)))
    outline = [(s.name.rsplit("/", 1)[-1], [c.name for c in s.children]) for s in symbols]
    assert outline == [
        (
            'scenario1.toml"',
            [
                "QW1 why does agent 2 wait at 8",
                "QW1 why does agent 1 wait at 11",
                "QP2 assume why does agent 1 visit 6",
            ],
        ),
        ('m1.toml"', ["QC2 why does agent 1 charge at time 3"]),
    ]
    assert symbols[0].range.end.line == 5 and symbols[1].range.start.line == 6


# ---- instance and plan files ----------------------------------------------------------------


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


@pytest.mark.asyncio
async def test_diagnostics_carry_the_document_version(client: LanguageClient):
    uri = open_doc(client, SCENARIO + "why does agent 9 wait at 8\n", "versions.mmq")
    published = await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert published.uri == uri and published.version == 1
    change_doc(client, uri, SCENARIO + "why does agent 8 wait at 8\n", 7)
    published = await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert published.version == 7 and "unknown agent 8" in published.diagnostics[0].message


# ---- showPlan ---------------------------------------------------------------------------------


async def show_plan(client: LanguageClient, uri: str, line: int | None) -> dict:
    result = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(command="mmapf-ql.showPlan", arguments=[{"uri": uri, "line": line}])
    )
    return plain(result)


@pytest.mark.asyncio
async def test_show_plan_writes_the_answers_picture_and_animation(client: LanguageClient):
    uri = open_doc(client, SCENARIO, "show.mmq")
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


@pytest.mark.asyncio
async def test_custom_request_params_are_typed(client: LanguageClient):
    uri = open_doc(client, SCENARIO, "typed.mmq")
    with pytest.raises(Exception, match="invalid params for mmapf/explain"):
        await request(client, "mmapf/explain", {"uri": uri, "line": "three"})
    with pytest.raises(Exception, match="give the uri of an open document"):
        await request(client, "mmapf/state", [uri, 3])  # params by position name nothing
    record = await request(client, "mmapf/explain", {"uri": uri, "position": {"line": 3, "character": 0}})
    assert record["outcome"] == "alternative"
