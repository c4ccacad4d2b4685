"""Small floors of bench/generate.py's family, drawn by hypothesis: the property tests of the
bounded programs, the foils, the what-ifs and the minimal changes draw their floors here."""

from __future__ import annotations

import sys

from hypothesis import strategies as st

from conftest import ROOT

sys.path.insert(0, str(ROOT / "bench"))
from generate import FamilySpec


def family_floors(**ranges: tuple[int, int]) -> st.SearchStrategy[FamilySpec]:
    """Specs of 3-4 × 3-5 floors with 2-3 agents; ``ranges`` overrides a field's (low, high)."""
    bounds = {
        "rows": (3, 4),
        "cols": (3, 5),
        "agents": (2, 3),
        "obstacles": (0, 2),
        "stations": (0, 1),
        "slow_edges": (0, 2),
        "waypoints": (0, 1),
        "battery": (5, 12),
        "slack": (1, 3),
    } | ranges
    return st.builds(FamilySpec, **{field: st.integers(*span) for field, span in bounds.items()})
