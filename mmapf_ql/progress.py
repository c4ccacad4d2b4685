"""Progress for long solves on stderr: quiet for the first second, then one line per update."""

from __future__ import annotations

import sys
import time
from typing import Sequence, TextIO


class StderrProgress:
    def __init__(self, label: str, quiet_for: float = 1.0, stream: TextIO | None = None):
        self.label, self.quiet_for = label, quiet_for
        self.stream = stream or sys.stderr
        self.started = time.perf_counter()
        self.shown = False

    def __call__(self, models: int, cost: Sequence[int], elapsed: float) -> None:
        if time.perf_counter() - self.started < self.quiet_for:
            return
        self.shown = True
        self.stream.write(f"\r{self.label}: {models} models, cost {list(cost)}, "
                          f"{time.perf_counter() - self.started:.1f}s ")
        self.stream.flush()

    def done(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
