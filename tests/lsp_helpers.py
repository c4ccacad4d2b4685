"""What the language-server tests share: starting the real server, opening documents, waiting for
diagnostics, applying the edits the server sends."""

from __future__ import annotations

import asyncio
import sys
from pathlib import Path

from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

from conftest import EXAMPLES

SERVER = ClientServerConfig(server_command=[sys.executable, "-m", "mmapf_ql", "serve"])


def plain(value):
    """The client hands custom results back as namedtuples; compare them as JSON values."""
    if hasattr(value, "_asdict"):
        return {k: plain(v) for k, v in value._asdict().items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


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
