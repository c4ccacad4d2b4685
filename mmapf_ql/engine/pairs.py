"""Pairs of agents that cannot both keep to their shortest tours, and what that proves.

Two agents alone on the floor whose every pair of shortest tours meets (a cell at a time, an
edge both ways) lose at least a step between them. Over disjoint pairs these losses add up: the
sum of costs is at least the tours' sum plus them. A bounded program's sum constraint cannot see
this. A solver finds it only by trying every way to spend the slack, a pigeonhole proof:
random-32-32-10 with 50 agents did not decide "one step over the tours" in 120 s, and two pairs
that lose a step each settle it, and the next bound has a plan at once. The losses also cap each
agent tighter: with slack D it can be late by D less the other pairs' losses at most.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

from mmapf_ql.check import check_plan
from mmapf_ql.engine.memo import Shared
from mmapf_ql.geometry import among
from mmapf_ql.model import STAY, Agent, AgentPlan, Instance, Name, Plan
from mmapf_ql.solver import Bounds, ProgramKey, QueryPart, Search
from mmapf_ql.solver.facts import windows
from mmapf_ql.solver.pool import ground_apart
from mmapf_ql.vocabulary import Status

PAIR_CONFLICTS = 2_000
"""The effort one pair's program gets per bound (pairs are small: most decide in a few hundred)."""
DECIDE = Search(decide=True, conflicts=PAIR_CONFLICTS)
"""A pair's question: is there a plan at all within the bound, within the effort?"""
MOST_LOSS = 4
"""The largest loss asked of a pair: past it, that it loses at least this much is what counts."""


@dataclass(frozen=True)
class Losses:
    """Disjoint pairs of agents and the steps each loses at least, alone on the floor."""

    pairs: tuple[tuple[Name, Name, int], ...] = ()

    @property
    def total(self) -> int:
        return sum(loss for _, _, loss in self.pairs)

    def others(self, agent: Name) -> int:
        """What the pairs without ``agent`` lose: slack it cannot have."""
        return sum(loss for a, b, loss in self.pairs if agent not in (a, b))


def losses(
    instance: Instance,
    base: ProgramKey,
    tours: dict[Name, int],
    parts,
    shared: Shared,
    stop,
    cancelled=lambda: False,
) -> Losses:
    """The losses of the pairs whose shortest-tour windows meet, matched greedily, largest first.
    ``base``: the key the hard programs have (objective, restrictions); ``shared``: losses found
    before, by pair and what the query parts restrict for it (shared by the instance's
    sessions); ``stop``: whether to give up (the deadline, a cancel), with the losses found so far;
    ``cancelled``: whether the session was interrupted (also between one pair's programs)."""
    spans = windows(instance, replace(base, bounds=Bounds(tuple(tours.items()))))
    found: list[tuple[int, Name, Name]] = []
    for a, b in _meeting(instance, spans, tours):
        if stop():
            break
        memo = (a, b, _own(parts, (a, b)))  # what the query parts ask of them changes what they lose
        known = shared.losses
        if memo not in known:
            # most pairs whose windows meet lose nothing: each one's own shortest plan misses the other's
            alone = [
                p for x in (a, b) if (p := _shortest(instance, base, tours, parts, x, shared, cancelled)) is not None
            ]
            pair = among(instance, _agents(instance, a, b))
            apart = len(alone) == 2 and not check_plan(pair, Plan(tuple(alone)))
            loss = 0 if apart else _loss(instance, base, tours, parts, a, b, cancelled)
            if loss is None:  # stopped between its programs: not known, not remembered
                break
            known[memo] = loss
        if known[memo] > 0:
            found.append((known[memo], a, b))
    matched: list[tuple[Name, Name, int]] = []
    used: set[Name] = set()
    for loss, a, b in sorted(found, key=lambda f: (-f[0], str(f[1]), str(f[2]))):
        if a not in used and b not in used:
            matched.append((a, b, loss))
            used |= {a, b}
    return Losses(tuple(matched))


def _meeting(instance: Instance, spans: dict[Name, list[tuple[Name, int, int]]], tours: dict[Name, int]):
    """Pairs whose shortest-tour windows share a cell at a time (or one step apart: a swap, a
    slow edge), or, where arrived agents stay, one's goal after it arrives."""
    cells = {a: {v: (lo, hi) for v, lo, hi in s} for a, s in spans.items()}
    goals = {a.id: a.goal for a in instance.agents}
    stay = instance.at_goal == STAY
    for a, b in itertools.combinations(sorted(spans, key=str), 2):
        small, large = sorted((cells[a], cells[b]), key=len)
        meet = any(v in large and max(lo, large[v][0]) <= min(hi, large[v][1]) + 1 for v, (lo, hi) in small.items())
        if not meet and stay:
            meet = any(goals[y] in cells[x] and cells[x][goals[y]][1] >= tours[y] for x, y in ((a, b), (b, a)))
        if meet:
            yield a, b


def _agents(instance: Instance, *names: Name) -> tuple[Agent, ...]:
    return tuple(x for x in instance.agents if x.id in names)


def _program(
    instance: Instance, base: ProgramKey, tours: dict[Name, int], names: tuple[Name, ...], slack: int, cancelled
):
    """The program of these agents alone, their plans at most ``slack`` steps over their tours
    (grounded apart: a cancel stops the waiting for it)."""
    caps = tuple((x, min(instance.horizon, tours[x] + slack)) for x in names)
    restrictions = tuple((x, r) for x, r in base.restrictions if x in names)
    key = replace(base, restrictions=restrictions, bounds=Bounds(caps, soc=sum(tours[x] for x in names) + slack))
    return ground_apart(among(instance, _agents(instance, *names)), key, cancelled=cancelled)


def _own(parts, names: tuple[Name, ...]) -> tuple[QueryPart, ...]:
    return tuple(sorted((p for p in parts if p.args and p.args[0] in names), key=repr))


def _shortest(
    instance: Instance, base: ProgramKey, tours: dict[Name, int], parts, a: Name, shared: Shared, cancelled
) -> AgentPlan | None:
    """One shortest plan of the agent alone (with its query parts); None if none within its effort."""
    own = _own(parts, (a,))
    known = shared.alone
    if (a, own) not in known:
        result = _program(instance, base, tours, (a,), 0, cancelled).solve(own, DECIDE)
        known[a, own] = result.plan.of(a) if result.found else None
    return known[a, own]


def _loss(
    instance: Instance, base: ProgramKey, tours: dict[Name, int], parts, a: Name, b: Name, cancelled
) -> int | None:
    """How many steps over their tours the two agents need alone on the floor (with their query
    parts), up to MOST_LOSS; a bound its effort does not decide ends the count there. None where
    the session was ``cancelled`` between its programs."""
    for loss in range(MOST_LOSS):
        if cancelled():
            return None
        program = _program(instance, base, tours, (a, b), loss, cancelled)
        if program.solve(_own(parts, (a, b)), DECIDE).status != Status.UNSATISFIABLE:
            return loss
    return MOST_LOSS
