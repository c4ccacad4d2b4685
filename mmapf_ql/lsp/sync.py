"""What the client tells the server about the session and its documents, taken in one place and
fanned out to the features that react to it (as esbonio does).

This module keeps ``MmqServer.documents`` in step with the editor's open scripts; a feature
(diagnostics, instance-file checks, pictures) implements the ``Feature`` methods it needs, in
the order the features are given. A feature module registers only its own requests.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from lsprotocol import types

from mmapf_ql.lsp.options import InitializationOptions
from mmapf_ql.lsp.server import MmqServer


class Feature(Protocol):
    """The events a feature may react to; each does nothing unless the feature says otherwise (the
    bodies are ``return None`` rather than ``...``, which mypy would take as abstract). Change and
    close are plain calls, so the document is up to date before the next message is handled."""

    def on_initialize(self, options: InitializationOptions) -> None:
        return None

    def on_initialized(self) -> None:
        return None

    async def on_open(self, uri: str) -> None:
        return None

    def on_change(self, uri: str) -> None:
        return None

    async def on_save(self, uri: str) -> None:
        return None

    async def on_files_changed(self) -> None:
        """An instance or plan file may have changed: on disk, or saved through the editor."""
        return None

    def on_close(self, uri: str) -> None:
        return None


def register(server: MmqServer, features: Sequence[Feature]) -> None:
    @server.feature(types.INITIALIZE)
    def initialize(ls: MmqServer, params: types.InitializeParams) -> None:
        options = InitializationOptions.structure(params.initialization_options)
        for feature in features:
            feature.on_initialize(options)

    @server.feature(types.INITIALIZED)
    def initialized(ls: MmqServer, params: types.InitializedParams) -> None:
        for feature in features:
            feature.on_initialized()

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    async def did_open(ls: MmqServer, params: types.DidOpenTextDocumentParams) -> None:
        uri = params.text_document.uri
        if not ls.is_script(uri):
            return
        ls.documents.pop(uri, None)
        ls.document(uri)
        for feature in features:
            await feature.on_open(uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: MmqServer, params: types.DidChangeTextDocumentParams) -> None:
        uri = params.text_document.uri
        if not ls.is_script(uri):
            return
        # no lock: a replay on the solver thread keeps the lines it started with
        opened = ls.workspace.get_text_document(uri)
        ls.document(uri).update(opened.source, opened.version)
        for feature in features:
            feature.on_change(uri)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    async def did_save(ls: MmqServer, params: types.DidSaveTextDocumentParams) -> None:
        """A saved script is saved; a saved instance or plan file is a file the scripts read."""
        uri = params.text_document.uri
        script = ls.is_script(uri)
        for feature in features:
            await (feature.on_save(uri) if script else feature.on_files_changed())

    @server.feature(types.WORKSPACE_DID_CHANGE_WATCHED_FILES)
    async def did_change_watched_files(ls: MmqServer, params: types.DidChangeWatchedFilesParams) -> None:
        for feature in features:
            await feature.on_files_changed()

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: MmqServer, params: types.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        doc = ls.documents.pop(uri, None)
        if doc is None:
            return
        doc.interrupt()
        for feature in features:
            feature.on_close(uri)
