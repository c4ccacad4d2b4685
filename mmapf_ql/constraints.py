"""The mMAPF constraint groups and the violations their relaxed programs derive: one table.

Each group (``relax(G)`` in encodings/mmapf.lp) lists its violations, one ``violate_<name>``
atom each. Everything else derives from these rows: the program facts (weights), the decoding of
answer sets, the explanations' wording and order, the pictures, which queries relax which groups,
and the names ``set weight`` accepts. A new constraint group is one row here plus its ASP;
tests/test_constraints.py checks that the rows and the encodings agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Literal

from mmapf_ql.model import Name, Violation
from mmapf_ql.vocabulary import Family, Group

Argument = Literal["agent", "time", "location", "to"]
"""A violate_* atom's arguments are Violation fields; each "agent" adds one to ``agents``."""


class Drawing(StrEnum):
    """How a picture marks a violation (picture/draw.py)."""

    CELL = "cell"  # a ring round the cell, with the step
    EDGE = "edge"  # a ring round the edge, with the step
    REMOVE = "remove"  # the obstacle crossed out: remove it
    BATTERY = "battery"  # an empty battery where it runs out
    MISSED = "missed"  # a dashed ring round the place not reached


@dataclass(frozen=True)
class Constraint:
    """One kind of violation. Wording is over agents ``{a}`` ``{b}``, time ``{t}``, places ``{x}``
    ``{y}``: as it is (``present``, the checker) and as it would be (``would``, counterfactuals)."""

    name: str  # the record's "constraint"; also weight/3's key and what `set weight` names
    arguments: tuple[Argument, ...]
    present: str
    would: str
    drawing: Drawing
    rank: int  # which tells an engineer most when several violation sets are equally minimal: 0 first
    shares_subject: bool = False  # wording ends "at {x} at step {t}": one subject's repeats join

    @property
    def atom(self) -> str:
        return f"violate_{self.name}"

    @property
    def arity(self) -> int:
        return len(self.arguments)

    def decode(self, values: Sequence[Name]) -> Violation:
        """The violation an answer set's ``violate_<name>(values)`` atom stands for."""
        named = dict(zip(self.arguments, values, strict=False))
        agents = tuple(v for arg, v in zip(self.arguments, values, strict=False) if arg == "agent")
        time = int(named["time"]) if "time" in named else None
        return Violation(self.name, agents, time, named.get("location"), named.get("to"))


@dataclass(frozen=True)
class ConstraintGroup:
    """What a program relaxes together (``relax(G)``): its violations, and who relaxes it."""

    group: Group
    words: str  # the group in an explanation: "even when collisions and waypoints may be violated"
    own: bool  # an agent keeps or breaks it on its own (own/1 in the encoding); a collision takes two
    relevant: frozenset[Family]  # the query families whose Π_w relaxes it (SEMANTICS.md section 4)
    constraints: tuple[Constraint, ...]


_MEET = (
    "agents {a} and {b} meet on the slow edge between {x} and {y} at step {t}",
    "agents {a} and {b} would meet on the slow edge between {x} and {y} at step {t}",
)
_PAIR_AT: tuple[Argument, ...] = ("agent", "agent", "time", "location")
_PAIR_ON_EDGE: tuple[Argument, ...] = ("agent", "agent", "time", "location", "to")
_ALONE_AT: tuple[Argument, ...] = ("agent", "time", "location")
_ALONE: tuple[Argument, ...] = ("agent", "location")
_NOT_WAITS = frozenset({Family.CHARGE, Family.PATH, Family.UNSAT, Family.CHANGE})
_NOT_CHARGES = frozenset({Family.WAIT, Family.PATH, Family.UNSAT, Family.CHANGE})

GROUPS: tuple[ConstraintGroup, ...] = (
    ConstraintGroup(
        Group.COLLISION,
        "collisions",
        own=False,
        relevant=_NOT_CHARGES,
        constraints=(
            Constraint(
                "collision",
                _PAIR_AT,
                "agents {a} and {b} collide at {x} at step {t}",
                "agents {a} and {b} would collide at {x} at step {t}",
                Drawing.CELL,
                0,
                shares_subject=True,
            ),
            Constraint(
                "swap",
                _PAIR_ON_EDGE,
                "agents {a} and {b} swap places between {x} and {y} at step {t}",
                "agents {a} and {b} would swap places between {x} and {y} at step {t}",
                Drawing.EDGE,
                1,
            ),
            Constraint("slow_collision1", _PAIR_ON_EDGE, *_MEET, Drawing.EDGE, 2),
            Constraint("slow_collision2", _PAIR_ON_EDGE, *_MEET, Drawing.EDGE, 3),
        ),
    ),
    ConstraintGroup(
        Group.GOAL,
        "goals",
        own=True,
        relevant=_NOT_WAITS,
        constraints=(
            Constraint(
                "goal",
                _ALONE,
                "agent {a} does not reach its goal {x}",
                "agent {a} would not reach its goal {x}",
                Drawing.MISSED,
                7,
            ),
        ),
    ),
    ConstraintGroup(
        Group.WAYPOINT,
        "waypoints",
        own=True,
        relevant=frozenset(Family),
        constraints=(
            Constraint(
                "waypoint",
                _ALONE,
                "agent {a} does not visit its waypoint {x}",
                "agent {a} would not visit its waypoint {x}",
                Drawing.MISSED,
                6,
            ),
        ),
    ),
    ConstraintGroup(
        Group.OBSTACLE,
        "obstacles",
        own=True,
        relevant=frozenset(Family),
        constraints=(
            Constraint(
                "obstacle",
                _ALONE_AT,
                "agent {a} runs into the obstacle at {x} at step {t}",
                "agent {a} would run into the obstacle at {x} at step {t}",
                Drawing.REMOVE,
                5,
                shares_subject=True,
            ),
        ),
    ),
    ConstraintGroup(
        Group.BATTERY,
        "the battery limit",
        own=True,
        relevant=_NOT_WAITS,
        constraints=(
            Constraint(
                "min_battery",
                _ALONE_AT,
                "the battery of agent {a} runs out at step {t} (at {x})",
                "the battery of agent {a} would run out at step {t} (at {x})",
                Drawing.BATTERY,
                4,
            ),
        ),
    ),
)

GROUP: dict[Group, ConstraintGroup] = {g.group: g for g in GROUPS}
CONSTRAINTS: tuple[Constraint, ...] = tuple(c for g in GROUPS for c in g.constraints)
"""Every violation the encodings derive, in the order of the default weights (options, snapshots)."""
CONSTRAINT: dict[str, Constraint] = {c.name: c for c in CONSTRAINTS}
BY_ATOM: dict[str, Constraint] = {c.atom: c for c in CONSTRAINTS}
GROUP_OF: dict[str, Group] = {c.name: g.group for g in GROUPS for c in g.constraints}
"""A violation's name in the record -> the group it breaks."""


def relevant(family: Family) -> frozenset[Group]:
    """The groups a query family's Π_w relaxes."""
    return frozenset(g.group for g in GROUPS if family in g.relevant)


def broken_by(relaxed: frozenset[Group]) -> list[Constraint]:
    """The violations a program with these groups relaxed can derive."""
    return [c for g in GROUPS if g.group in relaxed for c in g.constraints]


def broken_alone(relaxed: frozenset[Group]) -> list[Constraint]:
    """Of those, the ones an agent commits on its own (no other agent involved)."""
    return [c for g in GROUPS if g.group in relaxed and g.own for c in g.constraints]
