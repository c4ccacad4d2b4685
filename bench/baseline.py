"""The seed-style baseline: what the paper did. A fresh clingo Control per solver call over the
whole program, no reachability windows, no reuse of groundings or answers; otherwise the same
encoding, options and algorithm as mmapf-ql, so outcomes and optimal costs must agree."""

from __future__ import annotations

from mmapf_ql.engine.session import Session
from mmapf_ql.solver import GroundedProgram


class BaselineSession(Session):
    def __init__(self, *args, **kwargs):
        self._last: dict[frozenset[str], GroundedProgram] = {}
        super().__init__(*args, **kwargs)

    def program(self, relaxed: frozenset[str]) -> GroundedProgram:
        program = GroundedProgram(self.instance, self.options.key(relaxed, pruning=False), self.options.threads)
        self._last[relaxed] = program  # kept only so ground_sizes() can report it
        return program

    def ground_sizes(self) -> dict[str, dict[str, int]]:
        return {",".join(sorted(r)) or "hard": p.size() for r, p in self._last.items()}

    def explain(self, query):
        self._cache.clear()
        return super().explain(query)
