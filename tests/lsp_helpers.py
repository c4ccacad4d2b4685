"""What the language-server tests share: the scripts they open, opening and editing documents,
asking for hovers, waiting for diagnostics and views, applying the edits the server sends. The
``client`` fixture (a real server and client) is in conftest.py."""

from __future__ import annotations

import asyncio
from pathlib import Path

from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES, LONG_SOLVE

SCENARIO = f'''# the paper's Scenarios 1 and 2
load "{EXAMPLES / "scenario1.toml"}"
plan "{EXAMPLES / "scenario1-plan1.json"}"
why does robot 2 wait at cell 8?
why does robot 1 wait at cell 11?
why does agent 1 visit 9
why does agent wait at 8
'''
"""Scenario 1's questions and Scenario 2's, then a line that does not parse."""

SCENARIO1 = f'''# the paper's Scenario 1
load "{EXAMPLES / "scenario1.toml"}"
plan "{EXAMPLES / "scenario1-plan1.json"}"
why does robot 2 wait at cell 8?
why does robot 1 wait at cell 11?
'''
"""Scenario 1's two questions, every line good."""

NAMED = """% a floor with named places
#const t=6. #const b=10.
vertex(dock_a). vertex(dock_b). vertex(hall).
edge(dock_a,hall). edge(hall,dock_a). edge(hall,dock_b). edge(dock_b,hall).
agent(r1). init(r1,dock_a). goal(r1,dock_b).
"""

# Eight robots through one door: proving their plan optimal takes a minute.
LONG_SCRIPT = f'load "{LONG_SOLVE}"\nwhy does agent 1 visit 2\n'


def plain(value):
    """The client hands custom results back as namedtuples; compare them as JSON values."""
    if hasattr(value, "_asdict"):
        return {k: plain(v) for k, v in value._asdict().items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def ident(uri: str) -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(uri=uri)


async def request(client: LanguageClient, method: str, params: dict):
    return plain(await client.protocol.send_request_async(method, params))


def open_doc(
    client: LanguageClient, text: str, name: str = "s.mmq", folder: Path = EXAMPLES, language: str = "mmapf-ql"
) -> str:
    uri = (folder / name).as_uri()
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=uri, language_id=language, version=1, text=text)
        )
    )
    return uri


def change_doc(client: LanguageClient, uri: str, text: str, version: int) -> None:
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )


async def hover(client: LanguageClient, uri: str, line: int) -> str:
    result = await client.text_document_hover_async(
        types.HoverParams(text_document=ident(uri), position=types.Position(line=line, character=5))
    )
    return result.contents.value


def send_hover(client: LanguageClient, uri: str, line: int, msg_id: str | None = None):
    params = types.HoverParams(
        text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=line, character=3)
    )
    if msg_id is None:
        return client.text_document_hover_async(params)
    return client.protocol.send_request_async(types.TEXT_DOCUMENT_HOVER, params, msg_id=msg_id)


def refresh_requests(client: LanguageClient):
    async def asked() -> list[str]:
        return client.refreshes

    return asked


async def diagnostics_for(client: LanguageClient, uri: str, want=lambda ds: True, tries: int = 40):
    async def published():
        return client.diagnostics.get(uri)

    return await eventually(
        published, lambda ds: ds is not None and want(ds), tries, pause=0.25, what=f"diagnostics for {uri}"
    )


async def eventually(ask, want, tries: int = 100, pause: float = 0.1, what: str = "the view"):
    """What ``ask()`` returns once ``want`` holds of it. Diagnostics arrive when the server has
    checked; lenses, inlay hints and refactorings show what is known without waiting for a solve,
    so while a diagnostics pass solves they show less for a moment (and the server asks the
    client to refresh them after it)."""
    for _ in range(tries):
        seen = await ask()
        if want(seen):
            return seen
        await asyncio.sleep(pause)
    raise AssertionError(f"no matching {what}: still {seen!r}")


def apply_edits(text: str, edits) -> str:
    """The text after the edits (LSP ranges, applied from the last to the first)."""
    lines = text.split("\n")
    offsets = [0]
    for line in lines:
        offsets.append(offsets[-1] + len(line) + 1)

    def at(position: types.Position) -> int:
        return offsets[position.line] + position.character if position.line < len(lines) else len(text)

    for edit in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character), reverse=True):
        text = text[: at(edit.range.start)] + edit.new_text + text[at(edit.range.end) :]
    return text
