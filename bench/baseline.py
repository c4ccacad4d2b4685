"""The seed-style baseline: what the paper did. A fresh clingo Control per solver call over the
whole program, no reachability windows, no reuse of groundings or answers; otherwise the same
encoding, options and algorithm as mmapf-ql, so outcomes and optimal costs must agree."""

from __future__ import annotations

from mmapf_ql.engine.session import Session
from mmapf_ql.solver import GroundedProgram


class BaselineSession(Session):
    def program(self, relaxed: frozenset[str]) -> GroundedProgram:
        return GroundedProgram(self.instance, self.options.key(relaxed, pruning=False), self.options.threads)

    def explain(self, query):
        self._cache.clear()
        return super().explain(query)
