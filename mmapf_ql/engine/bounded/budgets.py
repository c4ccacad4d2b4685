"""One relaxed program's bounds (Π_w), and what a penalty lets agents save by breaking their own
constraints.

The violations come first, then the cost. The penalty is at least the smallest weight once Π_h
is proven to have no plan, and at least what each agent that cannot keep its own constraints
even alone on the floor (``must``) pays alone: the smallest budget of own violations whose
breaking tour fits the horizon. A bounded program whose optimum meets that lower bound is exact
if it also holds every plan with that penalty and no higher cost. How long such a plan can let
each agent be follows from the cost found, the others' tours, and what the penalty left over
lets them save by breaking their own constraints (``Budget.required``; an agent that breaks its
own constraints is no shorter than its breaking tour for the penalty it can pay, and leaves the
others that much less to break). Otherwise the bounds widen, up to the horizon program.
"""

from __future__ import annotations

from dataclasses import replace

from mmapf_ql.constraints import GROUP, GROUPS, broken_alone, broken_by
from mmapf_ql.engine.bounded.hard import tours
from mmapf_ql.engine.bounded.programs import restrictions
from mmapf_ql.engine.context import Context
from mmapf_ql.engine.memo import HardProof
from mmapf_ql.geometry import UNREACHABLE, geometry
from mmapf_ql.model import Name
from mmapf_ql.restriction import NONE
from mmapf_ql.solver import Bounds, SolveResult
from mmapf_ql.vocabulary import Group, Objective, Status

LEAST_TRIES = 8
"""How many budgets, from the cheapest violation up, ``Budget._least`` tries for an agent."""


class Budget:
    """One relaxed program's bounds, and what a penalty lets agents save by breaking their own
    constraints (a goal given up, a waypoint skipped, a short cut across obstacle cells)."""

    def __init__(
        self, ctx: Context, relaxed: frozenset[Group], parts, proof: HardProof, table: dict[str, tuple[int, int]]
    ):
        self.instance, self.relaxed, self.must = ctx.instance, relaxed, proof.must
        self.objective = ctx.options.objective
        self.table = table
        self.geometry = geometry(self.instance)
        self.found = restrictions(parts)
        self.lb = tours(ctx, parts)
        self.own_min = min((table[c.name][0] for c in broken_alone(relaxed)), default=None)
        # per relaxed group an agent breaks on its own, the cheapest of its violations
        self.own_costs = {
            g.group: min(table[c.name][0] for c in g.constraints) for g in GROUPS if g.own and g.group in relaxed
        }
        broken = [table[c.name][0] for c in broken_by(relaxed)]
        self.least: dict[Name, int] = {}
        if self.must and self.own_min is None:
            self.lower = None
        else:
            self.least = {a: self._least(a) for a in self.must}
            self.lower = max(min(broken) if proof.status == Status.UNSATISFIABLE else 0, sum(self.least.values()))
        self.crossings = self._crossings(self.lower or 0)

    def _least(self, agent: Name) -> int:
        """The least an agent in ``must`` pays for its own violations: the smallest budget whose
        breaking tour fits the horizon (and a length the query parts allow). Where one cheapest
        violation cannot do, the relaxed search knows its answer when it sees it, instead of
        widening to the horizon program to prove that nothing breaks less."""
        restriction = self.found.get(agent, NONE)
        fits = min(self.instance.horizon, restriction.longest if restriction.longest is not None else 1 << 30)
        own = self.own_min or 0
        for _ in range(LEAST_TRIES):
            if self.geometry.tours.breaking(self.instance.agent(agent), self.own_costs, own, restriction) <= fits:
                break
            own += 1
        return own

    def breakers_only(self) -> bool:
        """Whether the fewest violations there can be are the agents in ``must`` breaking one
        cheapest own constraint each (and so nothing else is broken)."""
        return bool(self.must) and self.lower == (self.own_min or 0) * len(self.must)

    def breakable(self) -> frozenset[Group]:
        """The own groups a plan with the fewest violations can break (``breakers_only``): each
        agent in ``must`` breaks one cheapest violation, so a group whose one violation leaves no
        agent in ``must`` a tour within the horizon, alone, is broken by none of those plans.
        Holding the others makes the breakers program far easier (docs/decisions.md, "The
        breakers program")."""
        horizon = self.instance.horizon
        return frozenset(
            group
            for group, weight in self.own_costs.items()
            if any(
                self.geometry.tours.breaking(
                    self.instance.agent(a), {group: weight}, self.own_min or 0, self.found.get(a, NONE)
                )
                <= horizon
                for a in self.must
            )
        )

    def penalty(self, result: SolveResult) -> int:
        return sum(self.table[v.constraint][0] for v in result.violations)

    def _crossings(self, penalty: int) -> int:
        """How many obstacle cells a plan with this penalty can stand on."""
        if Group.OBSTACLE not in self.relaxed:
            return 0
        return penalty // min(self.table[c.name][0] for c in GROUP[Group.OBSTACLE].constraints)

    def shortest(self, agent: Name, crossings: int) -> int:
        """The shortest plan an agent can have while it breaks its own relaxed constraints."""
        if Group.GOAL in self.relaxed:
            return 0
        return self.geometry.tours.shortest(
            self.instance.agent(agent), crossings, Group.WAYPOINT not in self.relaxed, self.found.get(agent, NONE)
        )

    def breaking(self, agent: Name, penalty: int) -> int:
        """The shortest plan an agent can have when its own violations cost at most what
        ``penalty`` leaves it (every other agent in ``must`` pays at least its ``least``): its
        breaking tour, far tighter than ``shortest`` where a missed goal alone would allow nothing
        at all but the agent still has waypoints to visit. An agent outside ``must`` with no
        waypoints, whose battery lasts its tour, gets ``shortest``: no looser at the default
        weights, and it needs no search over time."""
        own = penalty - sum(least for a, least in self.least.items() if a != agent)
        a = self.instance.agent(agent)
        if agent in self.must or a.waypoints or self.lb[agent] > a.battery:
            found = self.geometry.tours.breaking(a, self.own_costs, own, self.found.get(agent, NONE))
        else:
            found = self.shortest(agent, self._crossings(own))
        return min(found, self.instance.horizon)

    def _capped(self, caps: dict[Name, int]) -> tuple[tuple[Name, int], ...]:
        return tuple((a, min(self.instance.horizon, c)) for a, c in caps.items())

    def first(self) -> Bounds:
        """Every agent on its tour, the ones that must break their own constraints as short as that lets them."""
        caps = {a: d if d < UNREACHABLE else 0 for a, d in self.lb.items()}
        loose = {a: self.shortest(a, self.crossings) for a in self.must}
        return Bounds(self._capped(caps), self._capped(loose), self.crossings)

    def widened(self, bounds: Bounds, d: int) -> Bounds:
        """More room for everyone, and every agent may break its own constraints (that some other
        agent does may be what an answer with fewer violations needs)."""
        caps = {a: max(c, self.lb[a] + d if self.lb[a] < UNREACHABLE else 0) for a, c in bounds.caps}
        loose = dict(bounds.loose)
        if self.own_min is not None:
            loose = {a: max(loose.get(a, -1), self.breaking(a, self.lower or 0) + d) for a in self.lb}
        return Bounds(self._capped(caps), self._capped(loose), bounds.crossings)

    def required(self, result: SolveResult) -> Bounds:
        """Bounds that hold every plan with this result's penalty and no higher cost."""
        penalty = self.penalty(result)
        crossings = self._crossings(penalty)
        # each agent in ``must`` pays at least its ``least``; what is left may let ``extra`` others break theirs
        extra = (penalty - sum(self.least.values())) // self.own_min if self.own_min else 0
        shortest = {a: self.breaking(a, penalty) if a in self.must else self.lb[a] for a in self.lb}
        saving = {a: 0 if a in self.must or not extra else self.lb[a] - self.breaking(a, penalty) for a in self.lb}
        cost = result.found_plan.cost
        # per agent, the longest plan it can have while it keeps its own constraints (``keeps``)
        # and while it breaks them (``breaks``: then one fewer of the others can, if it is not in ``must``)
        keeps, breaks = {}, {}
        for a in self.lb:
            if self.objective == Objective.MAKESPAN:
                keeps[a] = breaks[a] = cost.makespan
                continue
            others = sorted((saving[b] for b in self.lb if b != a), reverse=True)
            rest = cost.sum_of_costs - (sum(shortest.values()) - shortest[a])
            keeps[a] = rest + sum(others[:extra])
            breaks[a] = rest + sum(others[: extra if a in self.must else extra - 1])
        caps = {a: keeps[a] if a not in self.must else 0 for a in self.lb}
        loose = {a: breaks[a] for a in self.lb if a in self.must or extra > 0}
        return Bounds(self._capped(caps), self._capped(loose), crossings)

    @staticmethod
    def holds(bounds: Bounds, needed: Bounds) -> bool:
        caps, loose = dict(bounds.caps), dict(bounds.loose)
        return (
            all(caps[a] >= c for a, c in needed.caps)
            and all(loose.get(a, -1) >= c for a, c in needed.loose)
            and (bounds.crossings or 0) >= (needed.crossings or 0)
        )

    def within(self, bounds: Bounds, result: SolveResult) -> Bounds:
        """Bounds that hold every plan as good as ``result``, which has as few violations as
        there can be: the answer costs no more than it, so (sum of costs) neither does any plan
        the program need hold."""
        wider = self.union(bounds, self.required(result))
        if self.objective != Objective.SOC:
            return wider
        return replace(wider, soc=result.found_plan.cost.sum_of_costs)

    @staticmethod
    def union(bounds: Bounds, needed: Bounds) -> Bounds:
        caps, loose = dict(bounds.caps), dict(bounds.loose)
        for a, c in needed.caps:
            caps[a] = max(caps[a], c)
        for a, c in needed.loose:
            loose[a] = max(loose.get(a, -1), c)
        return Bounds(tuple(caps.items()), tuple(loose.items()), max(bounds.crossings or 0, needed.crossings or 0))

    def full(self, bounds: Bounds) -> bool:
        """Whether the bounds allow all the horizon program does (then ground that one)."""
        loose = dict(bounds.loose)
        return all(loose.get(a, -1) >= self.instance.horizon for a in self.lb)
