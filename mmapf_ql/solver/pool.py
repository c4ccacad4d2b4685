"""The grounded programs of a process (the daemons' warm state) and what the sessions of one
instance share, the least recently used program dropped beyond a count or a memory budget."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout
from typing import Any, TypeVar

from mmapf_ql.interrupt import Cancelled
from mmapf_ql.model import Instance
from mmapf_ql.solver.facts import grounding_size
from mmapf_ql.solver.key import ProgramKey
from mmapf_ql.solver.memory import POOL_TRIPLES
from mmapf_ql.solver.program import GroundedProgram

T = TypeVar("T")
log = logging.getLogger("mmapf_ql.pool")
WAIT_SECONDS = 0.05
"""How often a caller waiting for a grounding asks whether it was cancelled."""


def _wait(pending: Future, cancelled: Callable[[], bool] | None) -> GroundedProgram:
    while True:
        try:
            return pending.result(timeout=WAIT_SECONDS)
        except FutureTimeout:
            if cancelled is not None and cancelled():
                log.info("a grounding was abandoned by its caller: it ends on its own")
                raise Cancelled() from None


def ground_apart(
    instance: Instance, key: ProgramKey, threads: int = 1, cancelled: Callable[[], bool] | None = None
) -> GroundedProgram:
    """A program of the caller's own (not kept in the pool: the pairs of agents' small ones),
    grounded on a thread of its own, so that ``cancelled`` stops the waiting for it (Cancelled)
    as ``ProgramPool.get`` does."""
    pending: Future = Future()

    def ground() -> None:
        try:
            pending.set_result(GroundedProgram(instance, key, threads))
        except BaseException as exc:
            pending.set_exception(exc)

    threading.Thread(target=ground, name="grounding", daemon=True).start()
    return _wait(pending, cancelled)


class ProgramPool:
    """Grounded programs shared by every session of a process (the daemons' warm state), the
    least recently used dropped beyond ``capacity`` programs or ``budget`` window triples
    (what clingo's memory grows with: memory.TRIPLE_BYTES)."""

    def __init__(self, capacity: int = 24, budget: int = POOL_TRIPLES):
        self.capacity, self.budget = capacity, budget
        self._programs: dict[tuple, GroundedProgram] = {}
        self._memos: dict[tuple, Any] = {}
        self._grounding: dict[tuple, Future] = {}
        self._lock = threading.Lock()

    def shared(self, instance: Instance, kind: Callable[[], T]) -> T:
        """What every session of ``instance`` shares (answers, optima, proofs: the engine's
        ``Shared``), made by ``kind`` on first use: a second client of a daemon gets the answers
        the first one got."""
        with self._lock:
            found = self._memos.get((instance, kind))
            if found is None:
                found = self._memos[instance, kind] = kind()
            return found

    def get(
        self, instance: Instance, key: ProgramKey, threads: int = 1, cancelled: Callable[[], bool] | None = None
    ) -> GroundedProgram:
        """The warm program for ``key``, grounded once even when several sessions ask at the same
        time. Grounding happens outside the pool's lock, so that interrupts and other programs'
        lookups never wait for it, and on a thread of its own: clingo cannot stop a grounding,
        so a caller that is ``cancelled`` stops waiting for it within WAIT_SECONDS (Cancelled)
        and the grounding ends on its own, into the pool, where the next question finds it."""
        pool_key = (instance, key, threads)
        with self._lock:
            program = self._programs.pop(pool_key, None)
            if program is not None:
                self._programs[pool_key] = program
                return program
            pending, mine = self._grounding.get(pool_key), False
            if pending is None:
                pending, mine = self._grounding.setdefault(pool_key, Future()), True
                size = grounding_size(instance, key)
                while self._programs and (
                    len(self._programs) >= self.capacity
                    or sum(p.triples for p in self._programs.values()) + size > self.budget
                ):
                    self._programs.pop(next(iter(self._programs)))
        if mine:
            grounder = threading.Thread(target=self._ground, args=(pool_key, pending), name="grounding", daemon=True)
            grounder.start()
        return _wait(pending, cancelled)  # raises what the grounding raised

    def _ground(self, pool_key: tuple, pending: Future) -> None:
        instance, key, threads = pool_key
        log.info("grounding a program of %d triples", grounding_size(instance, key))
        try:
            program = GroundedProgram(instance, key, threads)
        except BaseException as exc:
            log.info("grounded nothing: %s", exc.__class__.__name__)
            with self._lock:
                del self._grounding[pool_key]
            pending.set_exception(exc)
            return
        log.info("grounded %d triples in %.2f s", program.triples, program.ground_seconds)
        with self._lock:
            self._programs[pool_key] = program
            del self._grounding[pool_key]
        pending.set_result(program)

    def grounding(self) -> int:
        """How many groundings are under way (a cancelled one ends on its own)."""
        with self._lock:
            return len(self._grounding)

    def warm(self, instance: Instance, key: ProgramKey, threads: int = 1) -> bool:
        """Whether the program for ``key`` is grounded already (no grounding to wait for)."""
        with self._lock:
            return (instance, key, threads) in self._programs

    def programs(self, instance: Instance) -> list[GroundedProgram]:
        with self._lock:
            return [p for (i, _, _), p in self._programs.items() if i == instance]
