"""textDocument/definition and documentLink end to end: names lead to where the instance defines
them (TOML, ASP facts, benchmark .scen and .map files), paths to their files."""

from __future__ import annotations

from pathlib import Path

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES
from lsp_helpers import NAMED, SCENARIO1, ident, open_doc

pytestmark = pytest.mark.capable_client


async def definition(client: LanguageClient, uri: str, line: int, character: int) -> types.Location:
    return await client.text_document_definition_async(
        types.DefinitionParams(text_document=ident(uri), position=types.Position(line, character))
    )


def at(location: types.Location) -> tuple[str, int, int]:
    return Path(location.uri.removeprefix("file://")).name, location.range.start.line, location.range.start.character


@pytest.mark.asyncio
async def test_names_lead_to_their_definitions_in_toml_facts_and_benchmark_files(client: LanguageClient, tmp_path):
    uri = open_doc(client, SCENARIO1, "defs.mmq")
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


@pytest.mark.asyncio
async def test_names_lead_into_an_asprilo_instance(client: LanguageClient):
    """A robot to its init(object(robot,R),...) fact, a cell to its node fact (formats/asprilo.py)."""
    md = EXAMPLES.parent / "tests" / "data" / "asprilo-md-7x5.lp"
    uri = open_doc(client, f'load "{md}"\nwhy does agent 2 visit 1\n', "defs-asprilo.mmq")
    lines = md.read_text().splitlines()
    robot = await definition(client, uri, 1, 15)
    assert at(robot)[0] == "asprilo-md-7x5.lp" and lines[robot.range.start.line].startswith("init(object(robot,2)")
    node = await definition(client, uri, 1, 23)  # cell 1: (1,1), the first node
    assert lines[node.range.start.line] == "init(object(node,1),value(at,(1,1)))."
