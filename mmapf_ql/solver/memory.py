"""How much memory a grounding takes, and how much a process may give it."""

from __future__ import annotations

import os

TRIPLE_BYTES = 11_000
"""clingo's memory per window triple (agent, time, vertex), grounded and solved: measured on the
warehouse floor with 50 agents (93,000 triples, 1.0 GB)."""
RAM_MB = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 1_000_000
DEFAULT_MEMORY_MB = min(1650, RAM_MB // 2)
"""What one program may take by default (``--memory-limit``, ``set memory-limit``): with Python's
share, under the 2 GB a real floor's answers are promised in, and never over half the machine."""


def triples_within(memory_mb: float) -> int:
    """The largest program (window triples) that fits ``memory_mb`` megabytes: 150,000 by default."""
    return int(memory_mb * 1_000_000) // TRIPLE_BYTES


POOL_TRIPLES = triples_within(DEFAULT_MEMORY_MB)
"""The warm groundings a process keeps, together: no more than one large program's memory."""
