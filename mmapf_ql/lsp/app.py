"""The server with its features: the one module that knows them all (server.py knows none)."""

from __future__ import annotations

from mmapf_ql.lsp import (
    actions,
    completion,
    diagnostics,
    formatting,
    hover,
    inlay,
    instance_files,
    lenses,
    navigation,
    pictures,
    requests,
    show_plan,
    symbols,
)
from mmapf_ql.lsp.server import MmqServer


def build_server() -> MmqServer:
    server = MmqServer()
    shown = pictures.register(server)
    checked = instance_files.register(server)
    diagnostics.register(server, checked)
    hover.register(server, shown)
    show_plan.register(server, shown)
    for feature in (completion, lenses, requests, formatting, actions, inlay, navigation, symbols):
        feature.register(server)
    return server
