"""The server's pictures: a folder of its own (made on first use, removed when the server
exits) where each picture is written once, named by its content. They are shown in hovers to a
client that renders Markdown images from ``file:`` URIs (VS Code does) and opts in with
``initializationOptions: {"pictures": true}``, and returned by the mmapf-ql.showPlan command."""

from __future__ import annotations

import hashlib
import shutil
import tempfile
from pathlib import Path

from mmapf_ql.engine.answer import Answer
from mmapf_ql.lsp.options import InitializationOptions
from mmapf_ql.lsp.sync import Feature
from mmapf_ql.model import Instance
from mmapf_ql.picture import answer_svg


class Pictures(Feature):
    def __init__(self) -> None:
        self.in_hovers = False
        self._folder: Path | None = None

    def on_initialize(self, options: InitializationOptions) -> None:
        self.in_hovers = options.pictures

    def write(self, content: str, suffix: str) -> Path:
        if self._folder is None:
            self._folder = Path(tempfile.mkdtemp(prefix="mmapf-ql-pictures-"))
        path = self._folder / f"{hashlib.sha256(content.encode()).hexdigest()[:20]}{suffix}"
        if not path.exists():
            path.write_text(content, encoding="utf-8")
        return path

    def markdown(self, instance: Instance, answer: Answer) -> str:
        path = self.write(answer_svg(instance, answer).svg, ".svg")
        return f"![the plans of this answer]({path.as_uri()})\n\n[open the picture]({path.as_uri()})"

    def close(self) -> None:
        if self._folder is not None:
            shutil.rmtree(self._folder, ignore_errors=True)
