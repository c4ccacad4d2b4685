"""What an agent's hard query constraints rule out, and what they force, before any solving.

Windows, tours and plan-length bounds leave out what no plan of the program can use (``never
visits x``, ``never moves from x to y``, ``a plan shorter than l``, ``not at x at s``, a station
it must not charge at, a count of charges), and count what every plan of it must do (``visits
x``, ``is at x at s``, ``traverses (x, y)``, ``waits at x``: SEMANTICS.md section 6's foils): a
foil that forces a visit or a path changes what the agent's shortest tour is.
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
    # what it must do (the foils of SEMANTICS.md 6)
    visits: frozenset[Name] = frozenset()  # it occupies x at some time
    present: frozenset[tuple[int, Name]] = frozenset()  # (s, x): it is at x at time s
    traverses: frozenset[tuple[Name, Name]] = frozenset()  # it traverses (x, y) at some time
    waits: frozenset[tuple[int | None, Name]] = frozenset()  # (s or None, x): it waits at x (at s)

    def __and__(self, other: Restriction) -> Restriction:
        return Restriction(
            self.vertices | other.vertices,
            self.edges | other.edges,
            _least(self.longest, other.longest),
            self.absent | other.absent,
            self.uncharged | other.uncharged,
            _least(self.charges, other.charges),
            self.visits | other.visits,
            self.present | other.present,
            self.traverses | other.traverses,
            self.waits | other.waits,
        )

    def stations(self, instance: Instance) -> frozenset[Name]:
        """Where the agent may charge (the breaking search models of a count of charges only
        "never": a tour that may charge more often is no longer, so its bounds stay sound)."""
        return frozenset() if self.charges == 0 else instance.charging - self.uncharged

    @property
    def forced(self) -> bool:
        """Whether it forces anything: then tours and windows count it."""
        return bool(self.visits or self.present or self.traverses or self.waits)

    @property
    def places(self) -> frozenset[Name]:
        """Every vertex a plan of it must stand on at some time (the ends of its edges too)."""
        return (
            self.visits
            | {x for _, x in self.present}
            | {x for e in self.traverses for x in e}
            | {x for _, x in self.waits}
        )

    @property
    def least_waits(self) -> int:
        """The fewest steps its plans spend waiting: waits at different places, or at different
        times, are different steps; being at x at s and at s + 1 is a wait at s."""
        timed = {(s, x) for s, x in self.present if (s + 1, x) in self.present} | {
            (s, x) for s, x in self.waits if s is not None
        }
        places = {x for _, x in self.waits} | {x for _, x in timed}
        return max(len(places), len({s for s, _ in timed}))

    @property
    def latest(self) -> int:
        """The latest time it must be somewhere: no plan of it ends before (after its plan an
        agent occupies nothing, SEMANTICS.md 2)."""
        times = [s for s, _ in self.present] + [s + 1 for s, _ in self.waits if s is not None]
        return max(times, default=0)


def _least(a: int | None, b: int | None) -> int | None:
    return min((x for x in (a, b) if x is not None), default=None)


NONE = Restriction()
