"""Pictures in hovers. A client that renders Markdown images from ``file:`` URIs (VS Code does)
opts in with ``initializationOptions: {"pictures": true}``; each answer's SVG is then written
once, named by its content, to a folder of this server's, and shown under the explanation."""

from __future__ import annotations

import hashlib
import shutil
import tempfile
from pathlib import Path

from lsprotocol import types

from mmapf_ql.engine.answer import Answer
from mmapf_ql.model import Instance
from mmapf_ql.picture import answer_svg


class PictureStore:
    def __init__(self) -> None:
        self.folder = Path(tempfile.mkdtemp(prefix="mmapf-ql-pictures-"))

    def markdown(self, instance: Instance, answer: Answer) -> str:
        svg = answer_svg(instance, answer).svg
        path = self.folder / f"{hashlib.sha256(svg.encode()).hexdigest()[:20]}.svg"
        if not path.exists():
            path.write_text(svg, encoding="utf-8")
        return f"![the plans of this answer]({path.as_uri()})\n\n[open the picture]({path.as_uri()})"

    def close(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def wants_pictures(params: types.InitializeParams) -> bool:
    options = params.initialization_options
    return isinstance(options, dict) and options.get("pictures") is True


def register(server) -> None:
    @server.feature(types.INITIALIZE)
    def initialize(ls, params: types.InitializeParams) -> None:
        if wants_pictures(params) and ls.pictures is None:
            ls.pictures = PictureStore()
