"""What a grounding depends on besides the instance: one clingo Control per distinct key."""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.constraints import CONSTRAINTS
from mmapf_ql.model import Instance, Name, Plan
from mmapf_ql.restriction import NONE, Restriction
from mmapf_ql.vocabulary import Group, Objective

DEFAULT_PRIORITY = 7
OBJECTIVES = tuple(Objective)


@dataclass(frozen=True)
class Bounds:
    """A cost-bounded program. ``caps``: per agent, the longest plan it may have while it keeps
    its own constraints (its hard window). ``loose``: per exempt agent, the longest plan it may
    have while it breaks them as the relaxation allows, standing on at most ``crossings`` obstacle
    cells (None: any number); agents without an entry break none of theirs. ``soc``: a bound on
    the sum of plan lengths."""

    caps: tuple[tuple[Name, int], ...]
    loose: tuple[tuple[Name, int], ...] = ()
    crossings: int | None = None
    soc: int | None = None

    def cap(self, agent: Name) -> int:
        return max(dict(self.caps)[agent], dict(self.loose).get(agent, -1))


@dataclass(frozen=True)
class Changes:
    """A minimal-change program (encodings/changes.lp): what the floor was before every change
    was made in the instance it is grounded on. ``removable``: its obstacles; ``slow``: its slow
    edges; ``built``: its stations."""

    removable: frozenset[Name] = frozenset()
    slow: tuple[tuple[Name, Name], ...] = ()
    built: frozenset[Name] = frozenset()


@dataclass(frozen=True)
class ProgramKey:
    """What a grounding depends on besides the instance: one Control per distinct key."""

    relaxed: frozenset[Group] = frozenset()
    objective: Objective = Objective.SOC
    weights: tuple[tuple[str, int, int], ...] = ()  # (constraint, weight, priority)
    pruning: bool = True  # reachability windows on (off for the seed-style baseline)
    bounds: Bounds | None = None  # None: the horizon program, where every agent is exempt
    restrictions: tuple[tuple[Name, Restriction], ...] = ()  # known from the program's query parts
    fixed: Plan | None = None  # these agents' windows are exactly their plans (the paper's Π_c)
    guide: bool = False  # a copy searched along a plan (GroundedProgram.at_lower_bound), apart from the shared one
    changes: Changes | None = None  # a minimal-change program: what the floor was (encodings/changes.lp)

    def restriction(self, agent: Name) -> Restriction:
        return dict(self.restrictions).get(agent, NONE)

    def free(self, instance: Instance) -> list:
        """The agents the program plans (the others follow ``fixed``)."""
        pinned = {p.agent for p in self.fixed} if self.fixed is not None else set()
        return [a for a in instance.agents if a.id not in pinned]


def default_weights() -> tuple[tuple[str, int, int], ...]:
    return tuple((c.name, 1, DEFAULT_PRIORITY) for c in CONSTRAINTS)
