"""How much memory a grounding takes, and how much a process may give it."""

from __future__ import annotations

from mmapf_ql.memory_limit import DEFAULT_MEMORY_MB

TRIPLE_BYTES = 11_000
"""clingo's memory per window triple (agent, time, vertex), grounded and solved: measured on the
warehouse floor with 50 agents (93,000 triples, 1.0 GB)."""
# What a process may take by default (``--memory-limit``, ``set memory-limit``), and the machine's
# memory: mmapf_ql/memory_limit.py, which the readers and the geometry share.


def triples_within(memory_mb: float) -> int:
    """The largest program (window triples) that fits ``memory_mb`` megabytes: 150,000 by default."""
    return int(memory_mb * 1_000_000) // TRIPLE_BYTES


POOL_TRIPLES = triples_within(DEFAULT_MEMORY_MB)
"""The warm groundings a process keeps, together: no more than one large program's memory."""
