"""Errors in the instance and plan files a script reads, published on those files' URIs with
their line and column, and cleared once the file is fixed. Files are checked again when they
change: workspace/didChangeWatchedFiles (watchers are registered where the client allows it)
or a save through the editor (textDocument/didSave), which lsp/sync.py hands to diagnostics."""

from __future__ import annotations

from pathlib import Path

from lsprotocol import types

from mmapf_ql.errors import InputError
from mmapf_ql.lsp.ranges import line_range
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.lsp.sync import Feature

WATCHED = "**/*.{toml,lp,map,scen,json,txt}"
"""Instance files (TOML, facts, Moving AI maps and scenarios) and plans (JSON, facts, tables and
LaCAM results, which are usually .txt)."""


def file_diagnostic(error: InputError) -> types.Diagnostic:
    rng = line_range(error.line, error.column or 1) if error.line else line_range(1)
    return types.Diagnostic(
        range=rng, message=error.message, severity=types.DiagnosticSeverity.Error, source="mmapf-ql"
    )


class InstanceFiles(Feature):
    def __init__(self, server: MmqServer):
        self.server = server
        self.reported: dict[str, set[str]] = {}  # file URI → the scripts that found an error in it

    def publish(self, script: str, files: dict[Path, InputError | None]) -> None:
        """What one script found in the files it reads; a file no script finds fault with is cleared."""
        found = {path.as_uri(): error for path, error in files.items()}
        for uri, scripts in list(self.reported.items()):
            if script in scripts and found.get(uri) is None:
                scripts.discard(script)
                if not scripts:
                    del self.reported[uri]
                    self._send(uri, [])
        for uri, error in found.items():
            if error is not None:
                self.reported.setdefault(uri, set()).add(script)
                self._send(uri, [file_diagnostic(error)])

    def on_initialized(self) -> None:
        """Watch the instance and plan files, where the client lets the server register watchers."""
        caps = self.server.client_capabilities.workspace
        watched = caps.did_change_watched_files if caps else None
        if watched and watched.dynamic_registration:
            self.server.client_register_capability(
                types.RegistrationParams(
                    registrations=[
                        types.Registration(
                            id="mmapf-ql-instance-files",
                            method=types.WORKSPACE_DID_CHANGE_WATCHED_FILES,
                            register_options=types.DidChangeWatchedFilesRegistrationOptions(
                                watchers=[types.FileSystemWatcher(glob_pattern=WATCHED)]
                            ),
                        )
                    ]
                )
            )

    def on_close(self, uri: str) -> None:
        """A closed script finds fault with no file."""
        self.publish(uri, {})

    def _send(self, uri: str, diagnostics: list[types.Diagnostic]) -> None:
        self.server.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=diagnostics))
