"""textDocument/codeAction end to end: quick fixes carried by diagnostics, and the "assume this"
and "accept the alternative" refactorings."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from lsp_helpers import (
    NAMED,
    SCENARIO1,
    apply_edits,
    change_doc,
    diagnostics_for,
    eventually,
    hover,
    ident,
    open_doc,
    request,
)

pytestmark = pytest.mark.capable_client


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
    text = SCENARIO1.replace("plan ", "set keep off\nplan ")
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
