"""The server with its features: the one module that knows them all (server.py knows none)."""

from __future__ import annotations

from mmapf_ql.lsp import (
    actions,
    completion,
    formatting,
    hover,
    inlay,
    lenses,
    navigation,
    requests,
    show_plan,
    symbols,
    sync,
)
from mmapf_ql.lsp.diagnostics import Diagnostics
from mmapf_ql.lsp.instance_files import InstanceFiles
from mmapf_ql.lsp.pictures import Pictures
from mmapf_ql.lsp.preparation import Preparation
from mmapf_ql.lsp.server import MmqServer


def build_server() -> MmqServer:
    server = MmqServer()
    pictures = Pictures()
    server.on_close.append(pictures.close)
    files = InstanceFiles(server)
    # in this order: a closed script's own diagnostics are cleared before its files' are
    sync.register(server, [pictures, Diagnostics(server, files, Preparation(server)), files])
    hover.register(server, pictures)
    show_plan.register(server, pictures)
    for feature in (completion, lenses, requests, formatting, actions, inlay, navigation, symbols):
        feature.register(server)
    return server
