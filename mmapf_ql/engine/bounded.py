"""Exact optima on large floors: cost-bounded programs, and the certificates that make them exact.

On the paper's floors the horizon program (every agent wherever it can get within the horizon)
is small, and one warm grounding answers every question. On a real floor (thousands of cells,
tens of agents, a loose horizon) it is gigabytes. A bounded program caps each agent's plan length
and keeps it in the window that cap allows. It is a restriction of the horizon program, so its
optimum is the horizon program's whenever every plan that could beat it lies inside: that is what
each search below proves before it answers "optimal". Where it cannot within the time limit or
the memory budget, it answers with the best plan it found, not proven optimal.

Hard programs (Π, Π_h), sum of costs. LB, the sum of the agents' shortest tours (charging on the
way where a battery does not last, less what the query parts rule out), bounds every plan's cost
from below. The program with the sum bound LB + D
(each agent capped at its tour + D) holds every plan that costs at most LB + D, so if it has a
plan, its optimum is the optimum, ties and the lower levels (charges, closeness) included. D
grows until there is one. It starts at the optimum of the program without the question's
constraint, a lower bound known once per session. A plan that costs the proven lower bound is
optimal without a proof inside the program. On a real floor, a bound the solver does not decide
within a first effort (or one past the memory budget) asks what disjoint pairs of agents lose
alone (pairs.py): the lower bound rises by their sum, and each agent's cap falls by what the other
pairs lose. Makespan: the same with one cap for all.

Relaxed programs (Π_w). The violations come first, then the cost. The penalty is at least the
smallest weight once Π_h is proven to have no plan, and at least what each agent that cannot keep
its own constraints even alone on the floor (``must``) pays alone: the smallest budget of own
violations whose breaking tour fits the horizon. A bounded program whose
optimum meets that lower bound is exact if it also holds every plan with that penalty and no
higher cost. How long such a plan can let each agent be follows from the cost found, the others'
tours, and what the penalty left over lets them save by breaking their own constraints
(``_Budget.required``; an agent that breaks its own constraints is no shorter than its
breaking tour for the penalty it can pay, and leaves the others that much less to break).
Otherwise the bounds widen, up to the horizon program. A plan with that lower bound's penalty known already (the horizon program's before its
effort ran out, the revised current plan) skips the widening: the bounds it needs, and no higher
sum of costs, come at once. Where that lower bound is one cheapest own violation per agent in
``must``, a plan that meets it breaks nothing else, so the program that relaxes only those
agents' own constraints (``_breakers``: no collisions, everyone else strict, and past a first
effort the groups whose one violation leaves no such agent a tour held) is searched first.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import Protocol

from mmapf_ql.constraints import GROUP, GROUPS, broken_alone, broken_by
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.pairs import Losses, losses
from mmapf_ql.geometry import UNREACHABLE, among, geometry
from mmapf_ql.model import Agent, Instance, Name, Plan
from mmapf_ql.program import Bounds, ProgramKey, grounding_size, triples_within, window_size, windows
from mmapf_ql.query.types import BY_TEMPLATE
from mmapf_ql.restriction import NONE, Restriction
from mmapf_ql.solver import ProgramPool, Progress, QueryPart, SolveResult
from mmapf_ql.vocabulary import Group, Objective, Status, Stop, Strategy

log = logging.getLogger("mmapf_ql.bounded")

HORIZON_TRIPLES = 40_000
"""Horizon programs up to this many (agent, time, vertex) triples are solved as they are, warm."""
HORIZON_CONFLICTS = 20_000
"""The effort a small floor's relaxed horizon program gets before the bounded search takes over.
On M1-M3 every relaxed program proves within it (nothing changes there); on generated M2-sized
floors the ones that do not took 60 s and more, and the bounded search proves them in 1-6 s."""
REPAIR_NEIGHBOURS = 6
"""How many agents whose paths cross the asking agent's a repair may move as well."""
BREAKERS_CONFLICTS = 5_000
"""The effort the breakers program gets with every own group free. Past it, the groups that one
violation cannot break are held (``_Budget.breakable``): finding which costs 0.2 s (M2) to 0.9 s
(M3) of Python in a run of questions whose breakers programs all but one prove within this effort
(at 2,000 M3's do not), and holding them turns a generated floor's 60 s unproven into 1.3 s."""
LEAST_TRIES = 8
"""How many budgets, from the cheapest violation up, ``_Budget._least`` tries for an agent."""
PAIRS_AFTER = 20_000
"""The effort a real floor's bound gets before the pairs of agents are asked what they lose
(``pairs.losses``): random-32-32-10 with 50 agents did not decide its second bound in 120 s."""
ALONE_TRIPLES = 60_000
"""The largest one-agent program asked whether an agent alone can keep its query parts."""


@dataclass(frozen=True)
class HardProof:
    """What solving a hard program proved, for the relaxed programs of the same question."""

    status: Status
    must: frozenset[Name] = frozenset()  # agents that cannot keep their own constraints even alone


def restrictions(parts: list[QueryPart]) -> dict[Name, Restriction]:
    """What the query parts rule out for their agents before any solving."""
    out: dict[Name, Restriction] = {}
    for p in parts:
        r = BY_TEMPLATE[p.part].restriction(p.args)
        if r is not None:
            out[p.args[0]] = out.get(p.args[0], NONE) & r
    return out


def impossible(instance: Instance, agent: Agent, r: Restriction, relaxed: frozenset[Group] = frozenset()) -> bool:
    """The agent cannot keep its query parts at all, even alone, as the relaxation allows: no
    tour within the horizon (charging where it may), or it cannot be anywhere but x at a time s
    it must not be at x (nor in the middle of a slow edge then). Every plan starts on the start:
    "never visits its start" and "not at its start at 0" are never kept, whatever is relaxed (on a
    real floor the program that relaxes everything did not fit the memory budget, and that
    answer was not proven)."""
    if agent.start in r.vertices or (0, agent.start) in r.absent:
        return True
    g = geometry(instance)
    crossings = None if Group.OBSTACLE in relaxed else 0
    free_goal = Group.GOAL in relaxed
    if free_goal:
        tour = 0
    elif relaxed & {Group.OBSTACLE, Group.WAYPOINT, Group.BATTERY}:
        tour = g.tours.shortest(agent, crossings, Group.WAYPOINT not in relaxed, r)
    else:  # it keeps its battery too: no station it must not charge at can help it
        tour = g.tours.charged(agent, r)
    if tour > instance.horizon:
        return True
    for s, x in r.absent:
        if free_goal or tour < s:  # it can stop, or end its plan, before s
            continue
        window = g.windows.of(agent, instance.horizon, crossings, True, r)
        after = _standing(window, s + 1)
        in_transit = any(y in after for v in _standing(window, s - 1) for y, steps in g.graph.forward[v] if steps == 2)
        if _standing(window, s) <= {x} and not in_transit:
            return True
    return False


def _standing(window: dict[Name, tuple[int, int]], t: int) -> set[Name]:
    """The cells of a window an agent may stand on at time t."""
    return {v for v, (lo, hi) in window.items() if lo <= t <= hi}


def choose(instance: Instance) -> Strategy:
    """The horizon program or bounded ones, from the size of the horizon program's windows."""
    small = window_size(windows(instance, ProgramKey())) <= HORIZON_TRIPLES
    return Strategy.HORIZON if small else Strategy.BOUNDED


class TooLarge(Exception):
    """A program whose windows exceed the memory budget."""


class Searched(Protocol):
    """What the searches need of their session (engine/session.py's Session)."""

    instance: Instance
    options: SessionOptions
    pool: ProgramPool
    progress: Progress | None

    @property
    def strategy(self) -> Strategy:
        """In effect: the option's, or under auto what ``choose`` chose."""
        ...


class BoundedSearch:
    """The searches of one session; ``Session.solve`` hands them its programs."""

    def __init__(self, session: Searched):
        self.session = session

    @property
    def instance(self) -> Instance:
        return self.session.instance

    @property
    def proofs(self) -> dict[tuple, HardProof]:
        return self.session.pool.memo(self.instance, "proofs")

    def solve(
        self,
        relaxed: frozenset[Group],
        parts: list[QueryPart],
        fixed: Plan | None = None,
        ties: int = 1,
        near: Plan | None = None,
        floor: int = 0,
        exact: bool = True,
        seen: SolveResult | None = None,
    ) -> SolveResult:
        """``floor``: a proven lower bound on a hard program's objective; ``exact``: whether to try
        for the optimum at all (else only repair ``near``); ``seen``: a relaxed program's plan
        found already (not proven best)."""
        deadline = _deadline(self.session.options.time_limit)
        if fixed is not None:  # the plan is given: its windows are the plan itself
            return self._run(self._key(relaxed, parts, fixed=fixed), parts, deadline, ties)
        if not relaxed:
            return self.hard(parts, deadline, near, floor, exact)
        return self.relaxed(relaxed, parts, ties, deadline, seen)

    # ---- plumbing ------------------------------------------------------------------------
    def _key(
        self, relaxed: frozenset[Group], parts, bounds: Bounds | None = None, fixed: Plan | None = None
    ) -> ProgramKey:
        found = sorted(restrictions(parts).items(), key=lambda kv: str(kv[0]))
        return replace(self.session.options.key(relaxed), bounds=bounds, fixed=fixed, restrictions=tuple(found))

    def _run(
        self,
        key: ProgramKey,
        parts,
        deadline: float | None,
        ties: int = 1,
        near: Plan | None = None,
        decide: bool = False,
        instance: Instance | None = None,
        conflicts: int | None = None,
        floor: tuple[int, ...] | None = None,
    ) -> SolveResult:
        instance = instance or self.instance
        shared = key.bounds is not None and key.fixed is None and instance is self.instance
        if shared and self.session.strategy == Strategy.BOUNDED:
            key, parts = self._holding(key, parts)
        size = grounding_size(instance, key)
        if size > triples_within(self.session.options.memory_mb):
            raise TooLarge()
        log.debug("program: relaxed %s, %d triples, bounds %s", sorted(key.relaxed), size, key.bounds)
        program = self.session.pool.get(instance, key, self.session.options.threads)
        left = None if deadline is None else max(0.01, deadline - time.perf_counter())
        return program.solve(
            parts,
            fixed=key.fixed,
            ties=ties,
            time_limit=left,
            progress=self.session.progress,
            near=near,
            decide=decide,
            prove=True,
            owner=self.session,
            conflicts=conflicts,
            floor=floor,
        )

    def tours(self, parts) -> dict[Name, int]:
        """Per agent, its shortest tour that keeps its own constraints (its battery included)
        and the query parts."""
        g, found = geometry(self.instance), restrictions(parts)
        return {a.id: g.tours.charged(a, found.get(a.id, NONE)) for a in self.instance.agents}

    def proof(self, parts) -> HardProof | None:
        """What solving the hard program of these query parts proved, if it was solved."""
        return self.proofs.get(self._proof_key(parts))

    def _proof_key(self, parts) -> tuple:
        return tuple(sorted(parts, key=repr)), self.session.options.objective

    # ---- hard programs ---------------------------------------------------------------------
    def hard(
        self, parts, deadline: float | None, near: Plan | None = None, floor: int = 0, exact: bool = True
    ) -> SolveResult:
        """The optimum of a hard program. When the exact search stops (time limit, memory
        budget), the answer is the better of its best plan and a repair of ``near`` (the current
        plan) that moves only the agents the query parts name: a plan, not proven optimal.
        With a time limit the exact search leaves the repair a quarter of it. The repair comes
        second, only where it is needed: first, it took half of a wait question's time on the
        warehouse with 20 agents, whose exact searches prove in a fraction of a second."""
        spent = _Spent()
        limit = self.session.options.time_limit
        if exact or near is None:
            own = deadline
            if near is not None and deadline is not None and limit is not None:
                own = deadline - limit / 4  # the repair's quarter
            result = self._exact(parts, own, near, floor, spent)
        else:
            result = self._stopped(parts, spent, floor)
        if result.proven or near is None:
            return result
        repaired = self._repair(parts, near, deadline, spent)
        found = [r for r in (result, repaired) if r is not None and r.found]
        if not found:
            return result
        best = min(found, key=lambda r: r.found_plan.cost.key(self.session.options.objective))
        return spent.final(replace(best, status=Status.FEASIBLE, stopped=result.stopped))

    def stuck(self, parts) -> SolveResult | None:
        """Proven without a search: some agent cannot keep its query parts even alone, so the
        hard program has no plan (and the relaxed ones learn who must break its own)."""
        found = restrictions(parts)
        stuck = frozenset(a.id for a in self.instance.agents if impossible(self.instance, a, found.get(a.id, NONE)))
        return self._proved(parts, SolveResult(Status.UNSATISFIABLE), stuck) if stuck else None

    def unsatisfiable(self, parts) -> None:
        """A hard program the horizon program proved to have no plan: what its relaxed programs
        need to know (who cannot keep its query parts even alone), so that they do not prove it
        again through widening bounds (6 s on a generated M2-sized floor), and so that the agents
        who must break their own constraints settle them at once (``breakers_first``)."""
        if self.proof(parts) is None:
            deadline = _deadline(self.session.options.time_limit)
            self._proved(parts, SolveResult(Status.UNSATISFIABLE), self._alone(parts, deadline, _Spent()))

    def _stopped(self, parts, spent: _Spent, floor: int) -> SolveResult:
        """What is proven without a search: impossible query parts, or only the floor."""
        stuck = self.stuck(parts)
        if stuck:
            return spent.final(stuck)
        return self._proved(parts, spent.final(SolveResult(Status.UNKNOWN, bound=floor)), frozenset())

    def _exact(self, parts, deadline: float | None, near: Plan | None, floor: int, spent: _Spent) -> SolveResult:
        """Sum bounds (or a makespan bound) from the shortest tours upwards, until there is a
        plan or the caps reach the horizon."""
        horizon = self.instance.horizon
        lb = self.tours(parts)
        stuck = self.stuck(parts)
        if stuck:  # some agent cannot keep its constraints at all
            return spent.final(stuck)
        total, longest = sum(lb.values()), max(lb.values())
        makespan = self.session.options.objective == Objective.MAKESPAN
        base = longest if makespan else total
        d = max(0, floor - base)
        known = base + d  # nothing costs less: a proven lower bound
        tries = 0
        # on a real floor, once a bound is stubborn: what pairs of agents lose (pairs.py), asked once;
        # at once where they were asked on this floor before (most pairs' losses are known then)
        lost, ask = Losses(), not makespan and len(lb) > 2 and self.session.strategy == Strategy.BOUNDED
        stubborn = ask and bool(self.session.pool.memo(self.instance, "losses"))
        while True:
            if stubborn:
                ask, stubborn, lost = False, False, self._losses(parts, lb, deadline)
                d, known = max(d, lost.total), max(known, base + lost.total)
            if _passed(deadline):
                return spent.final(SolveResult(Status.UNKNOWN, bound=known))
            caps = {a: min(horizon, (longest if makespan else lb[a]) + d - lost.others(a)) for a in lb}
            full = all(c == horizon for c in caps.values())
            soc = None if makespan or full else total + d
            key = self._key(frozenset(), parts, Bounds(tuple(caps.items()), soc=soc))
            effort = PAIRS_AFTER if ask and not full else None
            try:
                # a plan that costs the proven lower bound is optimal: no proof inside the program
                found = spent.add(self._run(key, parts, deadline, near=near, conflicts=effort, floor=(known,)))
            except TooLarge:
                found = None
            if ask and (found is None or not found.proven) and not _passed(deadline):  # stubborn, or too large
                stubborn = True
                continue  # with no losses, the same program again, without the cap
            if found is None:
                return spent.final(SolveResult(Status.UNKNOWN, stopped=Stop.MEMORY, bound=known))
            result = found
            if result.optimal:
                result = replace(result, bound=result.found_plan.cost.key(self.session.options.objective)[0])
            if result.status != Status.UNSATISFIABLE or full:
                return self._proved(parts, spent.final(result), frozenset())
            known = base + d + 1
            tries += 1
            if tries == 2:  # two bounds without a plan: is it the asking agent alone?
                alone = self._alone(parts, deadline, spent)
                if alone:
                    return self._proved(parts, spent.final(SolveResult(Status.UNSATISFIABLE)), alone)
            d = _widen(d)

    def _losses(self, parts, tours: dict[Name, int], deadline: float | None) -> Losses:
        """What disjoint pairs of agents lose, alone on the floor (remembered per instance)."""
        known = self.session.pool.memo(self.instance, "losses")
        return losses(self.instance, self._key(frozenset(), parts), tours, parts, known, lambda: _passed(deadline))

    @property
    def _unrestricted(self) -> dict[ProgramKey, None]:
        """The bounded programs without restrictions this instance's sessions ran, the most
        recent last: as many as the pool holds programs, so that a daemon's thousandth question
        does not scan every set of bounds its predecessors asked for."""
        return self.session.pool.memo(self.instance, "unrestricted")

    def _ran(self, key: ProgramKey) -> None:
        memo = self._unrestricted
        memo.pop(key, None)
        memo[key] = None
        while len(memo) > self.session.pool.capacity:
            memo.pop(next(iter(memo), key), None)

    def _holding(self, key: ProgramKey, parts) -> tuple[ProgramKey, list[QueryPart]]:
        """The bounded program to run for ``key``, and its parts: one that no query's
        restrictions pruned (they prune only what the query parts rule out), so that the next
        question can run it too, whose bounds are ``key``'s or, for a hard program, hold them
        (``limits`` then cut it down): most questions' bounds are Π's, since a question that
        lengthens its agent's tour leaves the others less room, not more. Warm first, then the
        smallest, never far larger than ``key``'s own; an evicted one is grounded again. On the
        warehouse with 20 agents a question's own program took 0.9 s to ground and 0.4 s to
        solve. A relaxed program's bounds also say who may break what, so they must be the same;
        where none is grounded its restrictions stay, since they prune large windows (100,000
        triples on random-32-32-10 with 20 agents). Only where bounded programs are the strategy
        in effect (``choose``'s on large floors, or ``set strategy bounded``), not for the small
        floors' stubborn relaxed programs under auto: there a grounding costs little, and the
        restrictions' pruning is worth more to the search (on the M2-sized family shared
        programs made the p90 go from 5.8 s to 6.6 s, "why does not agent 4 have a plan shorter
        than 18" 1.5 s to 9.9 s)."""
        wanted = key.bounds
        assert wanted is not None
        plain = replace(key, restrictions=())
        room = triples_within(self.session.options.memory_mb)

        def holds(other: ProgramKey) -> bool:
            bounds = other.bounds
            if bounds is None or replace(other, bounds=None) != replace(plain, bounds=None):
                return False
            if bounds == wanted:
                return True
            if key.relaxed or wanted.loose or bounds.loose:
                return False
            wider = all(bounds.cap(a) >= c for a, c in wanted.caps) and (
                bounds.soc is None or (wanted.soc is not None and bounds.soc >= wanted.soc)
            )
            return wider and grounding_size(self.instance, other) <= min(room, 2 * grounding_size(self.instance, plain))

        warm = {p.key for p in self.session.pool.programs(self.instance)}
        found = [k for k in list(self._unrestricted) if holds(k)]  # a copy: other sessions add to it
        if found:
            chosen = min(found, key=lambda k: (k not in warm, grounding_size(self.instance, k)))
        elif key.relaxed and key != plain:
            return key, parts
        else:
            chosen = plain
        self._ran(chosen)
        return chosen, [*parts, *limits(wanted, self.instance.horizon, chosen.bounds)]

    def _repair(self, parts, plan: Plan, deadline: float | None, spent: _Spent) -> SolveResult | None:
        """A good plan that changes only a few agents of ``plan``: first those the query parts
        name, then also the agents whose paths cross theirs (a large neighbourhood search's
        step). Small programs: the moving agents' windows and the others' paths."""
        movers = self._movers(parts)
        if not movers:
            return None
        cells = {x for p in plan if p.agent in movers for x in p.path}
        crossing = sorted(
            (-len(cells.intersection(p.path)), str(p.agent), p.agent)
            for p in plan
            if p.agent not in movers and cells.intersection(p.path)
        )
        neighbours = {a for _, _, a in crossing[:REPAIR_NEIGHBOURS]}
        for free in (movers, movers | neighbours):
            result = self._replan(parts, plan, free, deadline, spent)
            if result is not None:
                return result
        return None

    def _replan(self, parts, plan: Plan, free: set[Name], deadline: float | None, spent: _Spent) -> SolveResult | None:
        """The best plan within caps a little above the free agents' current lengths (growing
        by half while there is none), the other agents as in ``plan``."""
        horizon = self.instance.horizon
        lb = {a: d for a, d in self.tours(parts).items() if a in free}
        if any(d > horizon for d in lb.values()):
            return None
        others = Plan(tuple(p for p in plan if p.agent not in free))
        length = {p.agent: p.length for p in plan}
        slack = 2
        while not _passed(deadline):
            caps = {a: min(horizon, max(lb[a], length[a]) + slack) for a in lb}
            key = replace(self._key(frozenset(), parts, Bounds(tuple(caps.items()))), fixed=others)
            try:
                result = spent.add(self._run(key, parts, deadline))
            except TooLarge:
                return None
            if result.found:
                return result
            if result.status != Status.UNSATISFIABLE or all(c == horizon for c in caps.values()):
                return None
            slack += max(2, slack // 2)
        return None

    @staticmethod
    def _movers(parts) -> set[Name]:
        return {p.args[0] for p in parts if p.args}

    def _alone(self, parts, deadline: float | None, spent: _Spent) -> frozenset[Name]:
        """The agents of the query parts that cannot keep their constraints even alone on the
        floor (a one-agent horizon program each, where it fits): then no plan exists at all."""
        out = set()
        for agent in dict.fromkeys(p.args[0] for p in parts if p.args):
            own = [p for p in parts if p.args and p.args[0] == agent]
            solo = among(self.instance, (self.instance.agent(agent),))
            if window_size(windows(solo, self._key(frozenset(), own))) > ALONE_TRIPLES:
                continue
            try:
                result = spent.add(self._run(self._key(frozenset(), own), own, deadline, decide=True, instance=solo))
            except TooLarge:
                continue
            if result.status == Status.UNSATISFIABLE:
                out.add(agent)
        return frozenset(out)

    def _proved(self, parts, result: SolveResult, must: frozenset[Name]) -> SolveResult:
        self.proofs[self._proof_key(parts)] = HardProof(result.status, must)
        return result

    # ---- relaxed programs ------------------------------------------------------------------
    def _table(self) -> dict[str, tuple[int, int]]:
        return {c: (w, p) for c, w, p in self.session.options.weights}

    @staticmethod
    def _one_level(relaxed: frozenset[Group], table: dict[str, tuple[int, int]]) -> bool:
        """Whether every violation pays at one priority (else no single penalty budget)."""
        return len({table[c.name][1] for c in broken_by(relaxed)}) <= 1

    def breakers_first(self, relaxed: frozenset[Group], parts) -> bool:
        """Whether a relaxed program is known, before any search, to be settled by the agents
        that must break their own constraints (``_breakers``): then an effort in the horizon
        program that relaxes everything is wasted."""
        proof = self.proof(parts)
        return (
            proof is not None
            and self._one_level(relaxed, self._table())
            and self.budget(relaxed, parts).breakers_only()
        )

    def budget(self, relaxed: frozenset[Group], parts) -> _Budget:
        """The bounds of a relaxed program whose hard program is solved (``proof``)."""
        proof = self.proof(parts)
        if proof is None:
            raise ValueError("the hard program of these query parts is not solved yet")
        return _Budget(self, relaxed, parts, proof, self._table())

    def relaxed(
        self, relaxed: frozenset[Group], parts, ties: int, deadline: float | None, seen: SolveResult | None = None
    ) -> SolveResult:
        """The fewest violations first, then the cost. A plan ``seen`` with as few violations as
        there can be settles the first: the bounds it needs (and no higher cost) come at once,
        without widening."""
        table = self._table()
        if not self._one_level(relaxed, table):
            return self._run(self._key(relaxed, parts), parts, deadline, ties)
        if self.proof(parts) is None:
            self.hard(parts, deadline)
            if self.proof(parts) is None:  # the time limit or the memory budget stopped it
                return SolveResult(Status.UNKNOWN)
        budget = self.budget(relaxed, parts)
        found = restrictions(parts)
        if budget.lower is None or any(
            impossible(self.instance, a, found.get(a.id, NONE), relaxed) for a in self.instance.agents
        ):
            return SolveResult(Status.UNSATISFIABLE)  # relaxing these constraints does not help
        spent = _Spent()
        d = 0
        bounds = budget.first()
        within = None  # the bounds a plan seen with the fewest violations needs
        if seen is not None and seen.found:
            spent.keep(seen, budget)
            if budget.penalty(seen) == budget.lower:
                within = budget.within(bounds, seen)
        # a plan seen far above the optimum may leave every agent the horizon: then the widening
        # search finds a cheaper one first, whose bounds are tight
        if within is not None and not all(within.cap(a) >= self.instance.horizon for a in budget.lb):
            bounds = within
        if budget.breakers_only():
            result = self._breakers(relaxed, parts, ties, deadline, budget, spent, within)
            if result is not None:
                return result
        while True:
            try:
                key = self._key(relaxed, parts, None if budget.full(bounds) else bounds)
                result = spent.add(self._run(key, parts, deadline, ties))
            except TooLarge:
                return spent.final(replace(spent.best or SolveResult(Status.UNKNOWN), stopped=Stop.MEMORY))
            if key.bounds is None:  # the horizon program: its answer is final
                return spent.final(result)
            if result.status == Status.UNSATISFIABLE or (result.optimal and budget.penalty(result) > budget.lower):
                spent.keep(result, budget)  # not yet as few violations as there can be
                d = _widen(d)
                bounds = budget.widened(bounds, d)
                continue
            if not result.optimal:  # out of time
                return spent.final(result if result.found or spent.best is None else spent.best)
            needed = budget.required(result)
            if budget.holds(bounds, needed):
                return spent.final(result)
            bounds = budget.within(bounds, result)

    def _breakers(
        self,
        relaxed: frozenset[Group],
        parts,
        ties: int,
        deadline: float | None,
        budget: _Budget,
        spent: _Spent,
        within: Bounds | None,
    ) -> SolveResult | None:
        """Where the fewest violations there can be is one cheapest own violation per agent in
        ``must``, a plan with that penalty breaks nothing else: no collision, every other agent
        keeps its own constraints. The program with only that freedom holds every such plan, and
        it is far easier than the one that relaxes everything (an M2-sized floor's "why does
        agent 4 visit 29": 68 s without a proof and 4 violations, 6-9 s proven with 1). Its optimum
        is the answer when it has that penalty; None when it does not (or is too large): then
        every plan breaks more, which the widening search finds. Past ``BREAKERS_CONFLICTS``, the
        groups that one violation cannot break are held (the ``hold`` part), in the same program.

        Its windows are the horizon's, and the query parts' restrictions stay out of its key, so
        that every question whose ``must`` agents are the same asks one warm program: what it
        learnt proving one answer proves the next in a fraction of the time (a generated floor's
        three questions about agent 4: 7.9 + 7.9 + 8.2 s as three programs, 7.3 + 1.8 + 2.8 s as
        one). The restrictions only pruned windows; the query parts themselves hold. The bounds a
        plan seen with that penalty gives (``within``) are switched on per solve (``limits``)."""
        horizon = self.instance.horizon
        caps = tuple((a, 0 if a in budget.must else horizon) for a in budget.lb)
        loose = tuple((a, horizon) for a in sorted(budget.must, key=str))
        crossings = budget.crossings if within is None else within.crossings
        own = frozenset(budget.own_costs)
        key = replace(self.session.options.key(own), bounds=Bounds(caps, loose, crossings))
        if grounding_size(self.instance, key) > HORIZON_TRIPLES:
            return None
        parts = [*parts, *limits(within, horizon)]
        result = spent.add(self._run(key, parts, deadline, ties, conflicts=BREAKERS_CONFLICTS))
        if not result.proven and not _passed(deadline):  # hard: hold what one violation cannot break
            spent.keep(result, budget)
            breakable = budget.breakable()
            if not breakable:
                return None
            held = [QueryPart("hold", (g,)) for g in sorted(own - breakable)]
            result = spent.add(self._run(key, [*parts, *held], deadline, ties))
        if result.found and not result.optimal:  # out of time
            spent.keep(result, budget)
            return spent.final(spent.best or result)
        if result.optimal and budget.penalty(result) == budget.lower:
            return spent.final(result)
        return None


def limits(bounds: Bounds | None, horizon: int, window: Bounds | None = None) -> list[QueryPart]:
    """Bounds as solve-time constraints of a program with the horizon's windows, or with the
    wider ``window`` (the encoding's ``limit`` parts): the same plans, and one warm grounding for
    every question. Only what the windows do not bound already."""
    if bounds is None:
        return []
    room = {a: min(horizon, window.cap(a)) if window is not None else horizon for a, _ in bounds.caps}
    out = [QueryPart("limit", (a, bounds.cap(a))) for a, _ in bounds.caps if bounds.cap(a) < room[a]]
    wider = window.soc if window is not None else None
    if bounds.soc is not None and (wider is None or bounds.soc < wider):
        out.append(QueryPart("limit_soc", (bounds.soc,)))
    return out


class _Budget:
    """One relaxed program's bounds, and what a penalty lets agents save by breaking their own
    constraints (a goal given up, a waypoint skipped, a short cut across obstacle cells)."""

    def __init__(
        self,
        search: BoundedSearch,
        relaxed: frozenset[Group],
        parts,
        proof: HardProof,
        table: dict[str, tuple[int, int]],
    ):
        self.instance, self.relaxed, self.must = search.instance, relaxed, proof.must
        self.objective = search.session.options.objective
        self.table = table
        self.g = geometry(self.instance)
        self.found = restrictions(parts)
        self.lb = search.tours(parts)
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
        widening to the horizon program to prove that nothing breaks less (a generated floor's
        "why does agent 3 visit 19", two violations)."""
        restriction = self.found.get(agent, NONE)
        fits = min(self.instance.horizon, restriction.longest if restriction.longest is not None else 1 << 30)
        own = self.own_min or 0
        for _ in range(LEAST_TRIES):
            if self.g.tours.breaking(self.instance.agent(agent), self.own_costs, own, restriction) <= fits:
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
        Holding the others makes the breakers program far easier: a generated floor's "why does
        agent 2 charge at 29", where only the battery can give, 1.3 s proven against 60 s unproven."""
        horizon = self.instance.horizon
        return frozenset(
            g
            for g, weight in self.own_costs.items()
            if any(
                self.g.tours.breaking(self.instance.agent(a), {g: weight}, self.own_min or 0, self.found.get(a, NONE))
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

    def floor(self, agent: Name, crossings: int) -> int:
        """The shortest plan an agent can have while it breaks its own relaxed constraints."""
        if Group.GOAL in self.relaxed:
            return 0
        return self.g.tours.shortest(
            self.instance.agent(agent), crossings, Group.WAYPOINT not in self.relaxed, self.found.get(agent, NONE)
        )

    def breaking(self, agent: Name, penalty: int) -> int:
        """The shortest plan an agent can have when its own violations cost at most what
        ``penalty`` leaves it (every other agent in ``must`` pays at least its ``least``): its
        breaking tour, far tighter than ``floor`` where a missed goal alone would allow nothing
        at all but the agent still has waypoints to visit (a generated floor's "why does not
        agent 2 charge less than 5 times": every window the horizon, against tour + 4). An agent
        outside ``must`` with no waypoints, whose battery lasts its tour, gets ``floor``: no
        looser at the default weights, and it needs no search over time (the warehouse's with
        a battery of 120: 1 s per agent)."""
        own = penalty - sum(least for a, least in self.least.items() if a != agent)
        a = self.instance.agent(agent)
        if agent in self.must or a.waypoints or self.lb[agent] > a.battery:
            found = self.g.tours.breaking(a, self.own_costs, own, self.found.get(agent, NONE))
        else:
            found = self.floor(agent, self._crossings(own))
        return min(found, self.instance.horizon)

    def _capped(self, caps: dict[Name, int]) -> tuple[tuple[Name, int], ...]:
        return tuple((a, min(self.instance.horizon, c)) for a, c in caps.items())

    def first(self) -> Bounds:
        """Every agent on its tour, the ones that must break their own constraints as short as that lets them."""
        caps = {a: d if d < UNREACHABLE else 0 for a, d in self.lb.items()}
        loose = {a: self.floor(a, self.crossings) for a in self.must}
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
        floor = {a: self.breaking(a, penalty) if a in self.must else self.lb[a] for a in self.lb}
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
            rest = cost.sum_of_costs - (sum(floor.values()) - floor[a])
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


class _Spent:
    """The models and seconds of every program a search ran, and the best plan it saw."""

    def __init__(self):
        self.models, self.seconds = 0, 0.0
        self.best: SolveResult | None = None
        self._best_key: tuple | None = None

    def add(self, result: SolveResult) -> SolveResult:
        self.models += result.models
        self.seconds += result.seconds
        return result

    def keep(self, result: SolveResult, budget: _Budget) -> None:
        """A plan found on the way, not proven best: the answer if nothing better comes."""
        if result.plan is None:
            return
        key = (budget.penalty(result), result.plan.cost.key(budget.objective))
        if self._best_key is None or key < self._best_key:
            self.best, self._best_key = replace(result, status=Status.FEASIBLE), key

    def final(self, result: SolveResult) -> SolveResult:
        return replace(result, models=self.models, seconds=self.seconds)


def _deadline(limit: float | None) -> float | None:
    return None if limit is None else time.perf_counter() + limit


def _passed(deadline: float | None) -> bool:
    return deadline is not None and time.perf_counter() >= deadline


def _widen(d: int) -> int:
    """The next bound: one step at a time while programs are small, then half again."""
    return d + 1 if d < 4 else d + max(1, d // 2)
