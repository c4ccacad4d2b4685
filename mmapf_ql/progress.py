"""Progress for long solves on stderr: quiet for the first second of a solve, then one line."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import TextIO


class StderrProgress:
    def __init__(self, label: str, quiet_for: float = 1.0, stream: TextIO | None = None):
        self.label, self.quiet_for = label, quiet_for
        self.stream = stream or sys.stderr
        self.shown = False

    def __call__(self, models: int, cost: Sequence[int], elapsed: float) -> None:
        if elapsed < self.quiet_for:
            return
        self.shown = True
        self.stream.write(f"\r{self.label}: {models} models, cost {list(cost)}, {elapsed:.1f}s   ")
        self.stream.flush()

    def done(self) -> None:
        """End the progress line before an answer is printed."""
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False
