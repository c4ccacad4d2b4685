"""What a grounding will cost, estimated before it is made: its memory against the budget, its
time against the time left. clingo cannot interrupt a grounding, so a clear refusal beats an
out-of-memory kill, and beats an answer that arrives long after its budget."""

from __future__ import annotations

import threading

from mmapf_ql.model import Instance
from mmapf_ql.solver.facts import grounding_size
from mmapf_ql.solver.key import ProgramKey
from mmapf_ql.solver.memory import TRIPLE_BYTES, triples_within
from mmapf_ql.vocabulary import Stop

SECONDS_PER_TRIPLE = 1e-4
"""What a window triple takes to ground (facts written, clingo's grounding), until this process
has measured its own: 855,626 triples took 87 s on the warehouse floor with 50 agents."""
MEASURED_FROM = 10_000
"""Programs this large or larger teach the estimate (smaller ones are mostly fixed costs)."""

_rate = SECONDS_PER_TRIPLE
_lock = threading.Lock()


class TooLarge(Exception):
    """A program whose grounding would take more than the memory budget."""

    stop = Stop.MEMORY

    def __init__(self, message: str):
        super().__init__(message)


class TooSlow(TooLarge):
    """A program whose grounding would take longer than the time left."""

    stop = Stop.TIME


def note_grounding(triples: int, seconds: float) -> None:
    """A grounding's measured time: the estimate follows this machine (a moving average)."""
    global _rate
    if triples >= MEASURED_FROM:
        with _lock:
            _rate = 0.5 * _rate + 0.5 * seconds / triples


def grounding_seconds(triples: int) -> float:
    return triples * _rate


def check_fits(instance: Instance, key: ProgramKey, memory_mb: float, seconds_left: float | None = None) -> int:
    """The program's size in window triples, where it fits ``memory_mb`` megabytes and, given
    ``seconds_left``, would be grounded within them; else TooLarge (or TooSlow)."""
    size = grounding_size(instance, key)
    if size > triples_within(memory_mb):
        need = size * TRIPLE_BYTES / 1e6
        raise TooLarge(
            f"this program would take about {need:,.0f} MB to ground, over the memory limit of {memory_mb:,g} MB"
        )
    if seconds_left is not None and grounding_seconds(size) > seconds_left:
        raise TooSlow(
            f"this program would take about {grounding_seconds(size):,.1f} s to ground, "
            f"more than the {seconds_left:,.1f} s left"
        )
    return size
