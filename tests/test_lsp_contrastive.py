"""SEMANTICS.md 6's questions in the editor: hovers, code lenses and inlay hints for foils,
what-if changes (the document's session keeps them, line by line) and minimal changes;
diagnostics and quick fixes for foils that name what the floor lacks."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES
from lsp_helpers import diagnostics_for, eventually, hover, ident, open_doc

pytestmark = pytest.mark.capable_client

SCRIPT = f'''load "{EXAMPLES / "corridor.toml"}"
why does not agent 1 visit 12
what if 12 were free
why does not agent 1 visit 12
what would let agent 1 have a plan shorter than 7
undo
'''


@pytest.mark.asyncio
async def test_hovers_lenses_and_hints_follow_the_changed_floor(client: LanguageClient):
    uri = open_doc(client, SCRIPT, "contrast.mmq")
    first = await hover(client, uri, 1)
    assert first.startswith("**necessary** · `QN1`")  # 12 is an obstacle
    change = await hover(client, uri, 2)
    assert change.startswith("**replanned (better)** · `WI2`") and "it is now the current plan" in change
    after = await hover(client, uri, 3)
    assert after.startswith("**alternative (") and "`QN1`" in after  # asked on the changed floor
    minimal = await hover(client, uri, 4)
    assert minimal.startswith("**changes (better)** · `QM-QP1`") and "Changes: `what if " in minimal
    whole = types.Range(types.Position(0, 0), types.Position(10, 0))

    async def hints():
        found = await client.text_document_inlay_hint_async(
            types.InlayHintParams(text_document=ident(uri), range=whole)
        )
        return {h.position.line: h.label for h in found}

    shown = await eventually(hints, lambda h: len(h) == 4)
    assert shown[2] == "→ replanned, better"
    assert shown[4].startswith("→ changes, better: ") and " free" in shown[4]

    async def lenses():
        return await client.text_document_code_lens_async(types.CodeLensParams(text_document=ident(uri)))

    found = await eventually(lenses, lambda ls: ls[1].command.title.startswith("replanned"))
    assert [lens.range.start.line for lens in found] == [1, 2, 3, 4]


@pytest.mark.asyncio
async def test_foils_naming_what_the_floor_lacks_are_diagnosed_with_fixes(client: LanguageClient):
    text = f'load "{EXAMPLES / "scenario1.toml"}"\nwhy does agent 1 visit 7 rather than 13\nwhy does agent 1 arrive at 3 rather than at 4\nwhat if 9 blocked\n'
    uri = open_doc(client, text, "foils.mmq")
    found = await diagnostics_for(client, uri, lambda ds: len(ds) >= 3)
    by_line = {d.range.start.line: d for d in found}
    assert "unknown place 13" in by_line[1].message
    assert (by_line[1].range.start.character, by_line[1].range.end.character) == (37, 39)  # on the foil
    assert "must arrive earlier than 3, not at 4" in by_line[2].message
    assert "say 'were blocked'" in by_line[3].message
    actions = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=ident(uri),
            range=by_line[3].range,
            context=types.CodeActionContext(diagnostics=[by_line[3]]),
        )
    )
    assert any(a.title == "Insert 'were'" for a in actions)
