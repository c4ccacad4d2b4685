"""The language server end to end, driven by a real LSP client (pytest-lsp) over stdio."""

from __future__ import annotations

import asyncio

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES, LONG_SOLVE
from lsp_helpers import SERVER, diagnostics_for, eventually, open_doc, plain, request

SCENARIO = f'''# the paper's Scenarios 1 and 2
load "{EXAMPLES / "scenario1.toml"}"
plan "{EXAMPLES / "scenario1-plan1.json"}"
why does robot 2 wait at cell 8?
why does robot 1 wait at cell 11?
why does agent 1 visit 9
why does agent wait at 8
'''


@pytest_lsp.fixture(config=SERVER)
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=types.ClientCapabilities(window=types.WindowClientCapabilities(work_done_progress=True))
        )
    )
    yield
    await lsp_client.shutdown_session()


@pytest_lsp.fixture(config=SERVER)
async def picture_client(lsp_client: LanguageClient):
    """A client that renders Markdown images from file: URIs, as VS Code does, and says so."""
    await lsp_client.initialize_session(
        types.InitializeParams(capabilities=types.ClientCapabilities(), initialization_options={"pictures": True})
    )
    yield
    await lsp_client.shutdown_session()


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


@pytest.mark.asyncio
async def test_hover_explains_scenario1_and_caches(client: LanguageClient):
    uri = open_doc(client, SCENARIO)
    hover = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=3, character=5)
        )
    )
    text = hover.contents.value
    assert text.startswith("**alternative (same)**")
    assert "Actually, agent 2 does not have to wait at 8." in text and "```" in text
    assert "![" not in text  # this client did not ask for pictures
    second = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=4, character=5)
        )
    )
    assert second.contents.value.startswith("**necessary**")
    assert "collide at 7 at step 1 and at 6 at step 2" in second.contents.value
    again = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=4, character=5)
        )
    )
    assert again.contents.value == second.contents.value
    load = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=1, character=2)
        )
    )
    assert "**scenario1**" in load.contents.value and "horizon 4" in load.contents.value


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
    assert {i.label for i in result.items} == {"does", "doesn't", "is", "must"}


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


@pytest.mark.asyncio
async def test_code_lens_and_explain_command(client: LanguageClient):
    uri = open_doc(client, SCENARIO)
    lenses = await client.text_document_code_lens_async(
        types.CodeLensParams(text_document=types.TextDocumentIdentifier(uri=uri))
    )
    assert [lens.range.start.line for lens in lenses] == [3, 4, 5]
    assert lenses[0].command.command == "mmapf-ql.explain"
    record = plain(
        await client.workspace_execute_command_async(
            types.ExecuteCommandParams(command="mmapf-ql.explain", arguments=[uri, 3])
        )
    )
    assert record["outcome"] == "alternative" and record["type"] == "QW1"
    await eventually(
        lambda: client.text_document_code_lens_async(
            types.CodeLensParams(text_document=types.TextDocumentIdentifier(uri=uri))
        ),
        lambda lenses: lenses[0].command.title.startswith("alternative (same)"),
    )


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


# Eight robots through one door: proving their plan optimal takes a minute.
LONG_SCRIPT = f'load "{LONG_SOLVE}"\nwhy does agent 1 visit 2\n'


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


# ---- reliability: errors are answers, cancels are local ------------------------------------


def _hover(client: LanguageClient, uri: str, line: int, msg_id: str | None = None):
    params = types.HoverParams(
        text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=line, character=3)
    )
    if msg_id is None:
        return client.text_document_hover_async(params)
    return client.protocol.send_request_async(types.TEXT_DOCUMENT_HOVER, params, msg_id=msg_id)


@pytest.mark.asyncio
async def test_a_hover_on_an_unopened_document_is_an_error_not_a_read(client: LanguageClient):
    with pytest.raises(Exception, match="not open"):
        await _hover(client, "file:///dev/zero", 0)
    uri = open_doc(client, SCENARIO)
    assert "agent 2" in (await _hover(client, uri, 3)).contents.value  # and the server goes on


@pytest.mark.asyncio
async def test_closing_one_document_does_not_cancel_another_documents_hover(client: LanguageClient):
    """Both load the same instance and share its groundings; only doc1's solves are doc1's."""
    uri1 = open_doc(client, LONG_SCRIPT, "long1.mmq")
    uri2 = open_doc(client, f'load "{LONG_SOLVE}"\nset time-limit 4\nwhy does agent 1 visit 2\n', "long2.mmq")
    hover = asyncio.ensure_future(_hover(client, uri2, 2))
    await asyncio.sleep(1.0)
    client.text_document_did_close(
        types.DidCloseTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri1))
    )
    answer = await hover  # not RequestCancelled (-32800)
    assert answer is not None and "agent 1" in answer.contents.value


@pytest.mark.asyncio
async def test_a_cancel_during_grounding_is_answered_at_once(client: LanguageClient, tmp_path):
    """Grounding cannot be interrupted; the request is answered anyway, and another document's
    hover does not wait for the abandoned grounding."""
    m3 = (EXAMPLES / "m3.toml").read_text()
    wide = tmp_path / "m3-400.toml"
    wide.write_text(m3.replace("horizon = ", "horizon = 400 #", 1))
    uri = open_doc(client, f'load "{wide}"\nset strategy horizon\nwhy does agent 1 visit 2\n', "wide.mmq")
    task = asyncio.ensure_future(_hover(client, uri, 2, msg_id="grounding-hover"))
    await asyncio.sleep(0.5)
    loop = asyncio.get_running_loop()
    cancelled_at = loop.time()
    client.protocol.notify(types.CANCEL_REQUEST, types.CancelParams(id="grounding-hover"))
    with pytest.raises(Exception, match="cancel"):
        await task
    answered = loop.time() - cancelled_at
    other = open_doc(client, SCENARIO)
    started = loop.time()
    assert await _hover(client, other, 3) is not None
    other_took = loop.time() - started
    assert answered < 1.5, f"the cancel took {answered:.2f} s"  # the grounding alone takes seconds
    assert other_took < 10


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
    hover = await _hover(client, uri, 3)
    assert hover is not None and "agent 2" in hover.contents.value
