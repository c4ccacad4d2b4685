"""The session state a solve reads, as one value handed downhill: the strategy, the bounded
searches and the programs see what the session holds, and never call back into it."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from mmapf_ql.engine.memo import Shared
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.interrupt import Cancelled
from mmapf_ql.model import Instance
from mmapf_ql.solver import GroundedProgram, ProgramKey, ProgramPool, Progress, QueryPart
from mmapf_ql.vocabulary import Strategy

__all__ = ["Cancelled", "Context"]  # Cancelled lives in mmapf_ql/interrupt.py, which the geometry can use


@dataclass(frozen=True)
class Context:
    instance: Instance
    options: SessionOptions
    pool: ProgramPool
    shared: Shared
    strategy: Strategy
    """In effect: the option's, or under auto the one chosen for the floor's size."""
    kept: tuple[QueryPart, ...]
    """The constraints kept from earlier questions: Π's own."""
    plan_given: bool
    """A plan was given: Π's optimum is of use only as a proven lower bound."""
    progress: Progress | None
    owner: object
    """Who may interrupt the solves (the session): programs are shared."""
    cancelled: Callable[[], bool]
    deadline: float | None = None
    """When this solve must end (``time.perf_counter()``): its share of the question's budget."""

    def time_left(self) -> float | None:
        """Seconds until the deadline (None: no limit), never less than a hundredth: a search
        asked for at the deadline still reports what it has."""
        return None if self.deadline is None else max(0.01, self.deadline - time.perf_counter())

    def check(self) -> None:
        """Stop here if the session was interrupted: between solves, not only inside one."""
        if self.cancelled():
            raise Cancelled()

    def program(self, key: ProgramKey, instance: Instance | None = None) -> GroundedProgram:
        """The pool's warm program for ``key``; an interruption while it is being grounded stops
        the waiting at once (Cancelled), and the grounding ends into the pool on its own."""
        return self.pool.get(instance or self.instance, key, self.options.threads, self.cancelled)
