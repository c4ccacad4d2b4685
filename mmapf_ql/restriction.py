"""What an agent's hard query constraints rule out before any solving.

Windows, tours and plan-length bounds leave these out, so that a program never grounds what
no plan of it can use (``never visits x``, ``never moves from x to y``, ``a plan shorter than
l``, ``not at x at s``, a station it must not charge at, a count of charges).
"""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.model import Instance, Name


@dataclass(frozen=True)
class Restriction:
    vertices: frozenset[Name] = frozenset()
    edges: frozenset[tuple[Name, Name]] = frozenset()
    longest: int | None = None
    absent: frozenset[tuple[int, Name]] = frozenset()  # (s, x): not at x at time s
    uncharged: frozenset[Name] = frozenset()  # stations it must not charge at
    charges: int | None = None  # the most times it may charge

    def __and__(self, other: Restriction) -> Restriction:
        return Restriction(
            self.vertices | other.vertices,
            self.edges | other.edges,
            _least(self.longest, other.longest),
            self.absent | other.absent,
            self.uncharged | other.uncharged,
            _least(self.charges, other.charges),
        )

    def stations(self, instance: Instance) -> frozenset[Name]:
        """Where the agent may charge (the breaking search models of a count of charges only
        "never": a tour that may charge more often is no longer, so its bounds stay sound)."""
        return frozenset() if self.charges == 0 else instance.charging - self.uncharged


def _least(a: int | None, b: int | None) -> int | None:
    return min((x for x in (a, b) if x is not None), default=None)


NONE = Restriction()
