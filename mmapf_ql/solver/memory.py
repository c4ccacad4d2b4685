"""How much memory a grounding takes, estimated before it is made: a clear refusal beats an
out-of-memory kill."""

from __future__ import annotations

from mmapf_ql.budget import DEFAULT_MEMORY_MB, RAM_MB
from mmapf_ql.model import Instance
from mmapf_ql.solver.facts import grounding_size
from mmapf_ql.solver.key import ProgramKey

TRIPLE_BYTES = 11_000
"""clingo's memory per window triple (agent, time, vertex), grounded and solved: measured on the
warehouse floor with 50 agents (93,000 triples, 1.0 GB)."""
# What a process may take by default (``--memory-limit``, ``set memory-limit``), and the machine's
# memory: mmapf_ql/budget.py, which the readers and the geometry share.


def triples_within(memory_mb: float) -> int:
    """The largest program (window triples) that fits ``memory_mb`` megabytes: 150,000 by default."""
    return int(memory_mb * 1_000_000) // TRIPLE_BYTES


POOL_TRIPLES = triples_within(DEFAULT_MEMORY_MB)
"""The warm groundings a process keeps, together: no more than one large program's memory."""


class TooLarge(Exception):
    """A program whose grounding would take more than the memory budget."""

    def __init__(self, megabytes: float, limit: float):
        self.megabytes, self.limit = megabytes, limit
        super().__init__(
            f"this program would take about {megabytes:,.0f} MB to ground, over the memory limit of {limit:,g} MB"
        )


__all__ = ["DEFAULT_MEMORY_MB", "POOL_TRIPLES", "RAM_MB", "TRIPLE_BYTES", "TooLarge", "check_fits", "triples_within"]


def check_fits(instance: Instance, key: ProgramKey, memory_mb: float) -> int:
    """The program's size in window triples, where it fits ``memory_mb``; else TooLarge. (The
    grounding stage's estimate: its TRIPLE_BYTES were measured as the whole process's memory.)"""
    size = grounding_size(instance, key)
    if size > triples_within(memory_mb):
        raise TooLarge(size * TRIPLE_BYTES / 1e6, memory_mb)
    return size
