"""The seed-style baseline: what the paper did. A fresh clingo Control per solver call over the
whole program, no reachability windows, no reuse of groundings or answers; otherwise the same
encoding, options and algorithm as mmapf-ql, so outcomes and optimal costs must agree."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from mmapf_ql.engine.session import Session
from mmapf_ql.solver import GroundedProgram, ProgramKey, ProgramPool


class FreshPool(ProgramPool):
    """Every horizon program grounded anew, without windows, for each solve."""

    def __init__(self):
        super().__init__()
        self.last: dict[frozenset[str], GroundedProgram] = {}  # kept only so ground_sizes() can report them

    def get(
        self, instance, key: ProgramKey, threads: int = 1, cancelled: Callable[[], bool] | None = None
    ) -> GroundedProgram:
        if key.bounds is not None or key.fixed is not None or key.restrictions or key.guide:
            return super().get(instance, key, threads, cancelled)
        program = GroundedProgram(instance, replace(key, pruning=False), threads)
        self.last[key.relaxed] = program
        return program


class BaselineSession(Session):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, pool=FreshPool(), **kwargs)

    def ground_sizes(self) -> dict[str, dict[str, int]]:
        assert isinstance(self.pool, FreshPool)
        return {",".join(sorted(r)) or "hard": p.size() for r, p in self.pool.last.items()}

    def explain(self, query):
        self.shared.answers.clear()
        return super().explain(query)
