"""Exact optima of hard programs (Π, Π_h) on large floors, and what they prove.

LB, the sum of the agents' shortest tours (charging on the way where a battery does not last,
less what the query parts rule out), bounds every plan's cost from below. The program with the
sum bound LB + D (each agent capped at its tour + D) holds every plan that costs at most LB + D,
so if it has a plan, its optimum is the optimum, ties and the lower levels (charges, closeness)
included. D grows until there is one. It starts at the optimum of the program without the
question's constraint, a lower bound known once per session. A plan that costs the proven lower
bound is optimal without a proof inside the program. On a real floor, a bound the solver does
not decide within a first effort (or one past the memory budget) asks what disjoint pairs of
agents lose alone (pairs.py): the lower bound rises by their sum, and each agent's cap falls by
what the other pairs lose. Makespan: the same with one cap for all.
"""

from __future__ import annotations

import time
from dataclasses import replace

from mmapf_ql.engine.bounded.programs import Spent, key, passed, proof_key, restrictions, run, widen
from mmapf_ql.engine.context import Context
from mmapf_ql.engine.memo import HardProof
from mmapf_ql.engine.pairs import Losses, losses
from mmapf_ql.geometry import among, geometry
from mmapf_ql.model import Agent, Instance, Name, Plan
from mmapf_ql.restriction import NONE, Restriction
from mmapf_ql.solver import Bounds, SolveResult
from mmapf_ql.solver.estimate import TooLarge
from mmapf_ql.solver.facts import window_size, windows
from mmapf_ql.vocabulary import Group, Objective, Status, Stop

REPAIR_NEIGHBOURS = 6
"""How many agents whose paths cross the asking agent's a repair may move as well."""
PAIRS_AFTER = 20_000
"""The effort a real floor's bound gets before the pairs of agents are asked what they lose
(``pairs.losses``; docs/decisions.md, "What pairs of agents lose")."""
ALONE_TRIPLES = 60_000
"""The largest one-agent program asked whether an agent alone can keep its query parts."""


def impossible(instance: Instance, agent: Agent, r: Restriction, relaxed: frozenset[Group] = frozenset()) -> bool:
    """The agent cannot keep its query parts at all, even alone, as the relaxation allows: no
    tour within the horizon (charging where it may), or it cannot be anywhere but x at a time s
    it must not be at x (nor in the middle of a slow edge then). Every plan starts on the start:
    "never visits its start" and "not at its start at 0" are never kept, whatever is relaxed."""
    if agent.start in r.vertices or (0, agent.start) in r.absent:
        return True
    if Group.OBSTACLE not in relaxed:  # it starts on an obstacle, or must reach one (a what-if's block)
        must = {agent.start} | ({agent.goal} if Group.GOAL not in relaxed else set())
        must |= set(agent.waypoints) if Group.WAYPOINT not in relaxed else set()
        if must & instance.obstacles:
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


def tours(ctx: Context, parts) -> dict[Name, int]:
    """Per agent, its shortest tour that keeps its own constraints (its battery included)
    and the query parts."""
    g, found = geometry(ctx.instance), restrictions(parts)
    return {a.id: g.tours.charged(a, found.get(a.id, NONE)) for a in ctx.instance.agents}


def proof(ctx: Context, parts) -> HardProof | None:
    """What solving the hard program of these query parts proved, if it was solved."""
    return ctx.shared.proofs.get(proof_key(ctx, parts))


def _proved(ctx: Context, parts, result: SolveResult, must: frozenset[Name]) -> SolveResult:
    ctx.shared.proofs[proof_key(ctx, parts)] = HardProof(result.status, must)
    return result


def stuck(ctx: Context, parts, everyone: bool = True) -> SolveResult | None:
    """Proven without a search: some agent cannot keep its query parts even alone, so the
    hard program has no plan (and the relaxed ones learn who must break its own). Without
    ``everyone``, only the agents the query parts restrict (a tour per agent is a search of the
    floor each: 200 of them on a warehouse take seconds)."""
    found = restrictions(parts)
    agents = [a for a in ctx.instance.agents if everyone or a.id in found]
    blocked = frozenset(a.id for a in agents if impossible(ctx.instance, a, found.get(a.id, NONE)))
    return _proved(ctx, parts, SolveResult(Status.UNSATISFIABLE), blocked) if blocked else None


def unsatisfiable(ctx: Context, parts) -> None:
    """A hard program the horizon program proved to have no plan: what its relaxed programs
    need to know (who cannot keep its query parts even alone), so that they do not prove it
    again through widening bounds, and so that the agents who must break their own constraints
    settle them at once (relaxed.breakers_first)."""
    if proof(ctx, parts) is None:
        _proved(ctx, parts, SolveResult(Status.UNSATISFIABLE), _alone(ctx, parts, ctx.deadline, Spent()))


def solve(
    ctx: Context, parts, stop: float | None, near: Plan | None = None, lower_bound: int = 0, exact: bool = True
) -> SolveResult:
    """The optimum of a hard program. When the exact search stops (time limit, memory budget),
    the answer is the better of its best plan and a repair of ``near`` (the current plan) that
    moves only the agents the query parts name: a plan, not proven optimal. With a time limit
    the exact search leaves the repair a quarter of it. The repair comes second, only where it
    is needed (docs/decisions.md, "Repairs"). ``exact``: whether to try for the optimum at all
    (else only repair); ``stop``: the deadline."""
    spent = Spent()
    if exact or near is None:
        own = stop
        if near is not None and stop is not None:
            own = stop - (stop - time.perf_counter()) / 4  # the repair's quarter
        result = _exact(ctx, parts, own, near, lower_bound, spent)
    else:
        result = _stopped(ctx, parts, spent, lower_bound)
    if result.proven or near is None:
        return result
    repaired = _repair(ctx, parts, near, stop, spent)
    found = [r for r in (result, repaired) if r is not None and r.found]
    if not found:
        return result
    best = min(found, key=lambda r: r.found_plan.cost.key(ctx.options.objective))
    return spent.final(replace(best, status=Status.FEASIBLE, stopped=result.stopped))


def _stopped(ctx: Context, parts, spent: Spent, lower_bound: int) -> SolveResult:
    """What is proven without a search: impossible query parts, or only the lower bound."""
    blocked = stuck(ctx, parts)
    if blocked:
        return spent.final(blocked)
    return _proved(ctx, parts, spent.final(SolveResult(Status.UNKNOWN, bound=lower_bound)), frozenset())


def _exact(ctx: Context, parts, stop: float | None, near: Plan | None, lower_bound: int, spent: Spent) -> SolveResult:
    """Sum bounds (or a makespan bound) from the shortest tours upwards, until there is a
    plan or the caps reach the horizon."""
    horizon = ctx.instance.horizon
    lb = tours(ctx, parts)
    blocked = stuck(ctx, parts)
    if blocked:  # some agent cannot keep its constraints at all
        return spent.final(blocked)
    total, longest = sum(lb.values()), max(lb.values())
    makespan = ctx.options.objective == Objective.MAKESPAN
    base = longest if makespan else total
    d = max(0, lower_bound - base)
    known = base + d  # nothing costs less: a proven lower bound
    tries = 0
    # on a real floor, once a bound is stubborn: what pairs of agents lose (pairs.py), asked once;
    # at once where they were asked on this floor before (most pairs' losses are known then)
    lost, ask = Losses(), not makespan and len(lb) > 2 and ctx.strategy.large
    stubborn = ask and bool(ctx.shared.losses)
    while True:
        if stubborn:
            ask, stubborn, lost = False, False, _losses(ctx, parts, lb, stop)
            d, known = max(d, lost.total), max(known, base + lost.total)
        if passed(stop):
            return spent.final(SolveResult(Status.UNKNOWN, bound=known))
        caps = {a: min(horizon, (longest if makespan else lb[a]) + d - lost.others(a)) for a in lb}
        full = all(c == horizon for c in caps.values())
        soc = None if makespan or full else total + d
        program = key(ctx, frozenset(), parts, Bounds(tuple(caps.items()), soc=soc))
        effort = PAIRS_AFTER if ask and not full else None
        refused = Stop.MEMORY
        try:
            # a plan that costs the proven lower bound is optimal: no proof inside the program
            found = spent.add(run(ctx, program, parts, stop, near=near, conflicts=effort, lower_bound=(known,)))
        except TooLarge as exc:
            found, refused = None, exc.stop
        if ask and (found is None or not found.proven) and not passed(stop):  # stubborn, or too large
            stubborn = True
            continue  # with no losses, the same program again, without the cap
        if found is None:
            return spent.final(SolveResult(Status.UNKNOWN, stopped=refused, bound=known))
        result = found
        if result.optimal:
            result = replace(result, bound=result.found_plan.cost.key(ctx.options.objective)[0])
        if result.status != Status.UNSATISFIABLE or full:
            return _proved(ctx, parts, spent.final(result), frozenset())
        known = base + d + 1
        tries += 1
        if tries == 2:  # two bounds without a plan: is it the asking agent alone?
            alone = _alone(ctx, parts, stop, spent)
            if alone:
                return _proved(ctx, parts, spent.final(SolveResult(Status.UNSATISFIABLE)), alone)
        d = widen(d)


def _losses(ctx: Context, parts, agent_tours: dict[Name, int], stop: float | None) -> Losses:
    """What disjoint pairs of agents lose, alone on the floor (remembered per instance)."""
    stopped = lambda: passed(stop) or ctx.cancelled()  # noqa: E731  # a cancel ends the pairs' loop too
    return losses(ctx.instance, key(ctx, frozenset(), parts), agent_tours, parts, ctx.shared, stopped, ctx.cancelled)


def _repair(ctx: Context, parts, plan: Plan, stop: float | None, spent: Spent) -> SolveResult | None:
    """A good plan that changes only a few agents of ``plan``: first those the query parts
    name, then also the agents whose paths cross theirs (a large neighbourhood search's
    step). Small programs: the moving agents' windows and the others' paths."""
    movers = {p.args[0] for p in parts if p.args}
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
        result = _replan(ctx, parts, plan, free, stop, spent)
        if result is not None:
            return result
    return None


def _replan(ctx: Context, parts, plan: Plan, free: set[Name], stop: float | None, spent: Spent) -> SolveResult | None:
    """The best plan within caps a little above the free agents' current lengths (growing
    by half while there is none), the other agents as in ``plan``."""
    horizon = ctx.instance.horizon
    lb = {a: d for a, d in tours(ctx, parts).items() if a in free}
    if any(d > horizon for d in lb.values()):
        return None
    others = Plan(tuple(p for p in plan if p.agent not in free))
    length = {p.agent: p.length for p in plan}
    slack = 2
    while not passed(stop):
        caps = {a: min(horizon, max(lb[a], length[a]) + slack) for a in lb}
        program = replace(key(ctx, frozenset(), parts, Bounds(tuple(caps.items()))), fixed=others)
        try:
            result = spent.add(run(ctx, program, parts, stop))
        except TooLarge:
            return None
        if result.found:
            return result
        if result.status != Status.UNSATISFIABLE or all(c == horizon for c in caps.values()):
            return None
        slack += max(2, slack // 2)
    return None


def _alone(ctx: Context, parts, stop: float | None, spent: Spent) -> frozenset[Name]:
    """The agents of the query parts that cannot keep their constraints even alone on the
    floor (a one-agent horizon program each, where it fits): then no plan exists at all."""
    out = set()
    for agent in dict.fromkeys(p.args[0] for p in parts if p.args):
        own = [p for p in parts if p.args and p.args[0] == agent]
        solo = among(ctx.instance, (ctx.instance.agent(agent),))
        program = key(ctx, frozenset(), own)
        if window_size(windows(solo, program)) > ALONE_TRIPLES:
            continue
        try:
            result = spent.add(run(ctx, program, own, stop, decide=True, instance=solo))
        except TooLarge:
            continue
        if result.status == Status.UNSATISFIABLE:
            out.add(agent)
    return frozenset(out)
