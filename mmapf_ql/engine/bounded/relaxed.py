"""Exact optima of relaxed programs (Π_w) on large floors: the fewest violations, then the cost.

A bounded program whose optimum meets the penalty's lower bound (budgets.py) is exact if it
also holds every plan with that penalty and no higher cost; otherwise the bounds widen, up to
the horizon program. A plan with that lower bound's penalty known already (the horizon
program's before its effort ran out, the revised current plan) skips the widening: the bounds
it needs, and no higher sum of costs, come at once. Where that lower bound is one cheapest own
violation per agent in ``must``, a plan that meets it breaks nothing else, so the program that
relaxes only those agents' own constraints (``_breakers``: no collisions, everyone else strict,
and past a first effort the groups whose one violation leaves no such agent a tour held) is
searched first.
"""

from __future__ import annotations

from dataclasses import replace

from mmapf_ql.constraints import broken_by
from mmapf_ql.engine.bounded import hard
from mmapf_ql.engine.bounded.budgets import Budget
from mmapf_ql.engine.bounded.programs import HORIZON_TRIPLES, Spent, key, limits, passed, restrictions, run, widen
from mmapf_ql.engine.context import Context
from mmapf_ql.restriction import NONE
from mmapf_ql.solver import Bounds, QueryPart, SolveResult
from mmapf_ql.solver.estimate import TooLarge
from mmapf_ql.solver.facts import grounding_size
from mmapf_ql.vocabulary import Group, Status

BREAKERS_CONFLICTS = 5_000
"""The effort the breakers program gets with every own group free. Past it, the groups that one
violation cannot break are held (``Budget.breakable``; docs/decisions.md, "The breakers
program")."""


def _table(ctx: Context) -> dict[str, tuple[int, int]]:
    return {c: (w, p) for c, w, p in ctx.options.weights}


def _one_level(relaxed: frozenset[Group], table: dict[str, tuple[int, int]]) -> bool:
    """Whether every violation pays at one priority (else no single penalty budget)."""
    return len({table[c.name][1] for c in broken_by(relaxed)}) <= 1


def breakers_first(ctx: Context, relaxed: frozenset[Group], parts) -> bool:
    """Whether a relaxed program is known, before any search, to be settled by the agents that
    must break their own constraints (``_breakers``): then an effort in the horizon program that
    relaxes everything is wasted."""
    return (
        hard.proof(ctx, parts) is not None
        and _one_level(relaxed, _table(ctx))
        and budget_of(ctx, relaxed, parts).breakers_only()
    )


def budget_of(ctx: Context, relaxed: frozenset[Group], parts) -> Budget:
    """The bounds of a relaxed program whose hard program is solved (``hard.proof``)."""
    proof = hard.proof(ctx, parts)
    if proof is None:
        raise ValueError("the hard program of these query parts is not solved yet")
    return Budget(ctx, relaxed, parts, proof, _table(ctx))


def solve(
    ctx: Context, relaxed: frozenset[Group], parts, ties: int, stop: float | None, seen: SolveResult | None = None
) -> SolveResult:
    """The fewest violations first, then the cost. A plan ``seen`` with as few violations as
    there can be settles the first: the bounds it needs (and no higher cost) come at once,
    without widening. ``stop``: the deadline."""
    table = _table(ctx)
    if not _one_level(relaxed, table):
        return run(ctx, key(ctx, relaxed, parts), parts, stop, ties)
    if hard.proof(ctx, parts) is None:
        hard.solve(ctx, parts, stop)
        if hard.proof(ctx, parts) is None:  # the time limit or the memory budget stopped it
            return SolveResult(Status.UNKNOWN)
    budget = budget_of(ctx, relaxed, parts)
    found = restrictions(parts)
    instance = ctx.instance
    if budget.lower is None or any(
        hard.impossible(instance, a, found.get(a.id, NONE), relaxed) for a in instance.agents
    ):
        return SolveResult(Status.UNSATISFIABLE)  # relaxing these constraints does not help
    spent = Spent()
    d = 0
    bounds = budget.first()
    within = None  # the bounds a plan seen with the fewest violations needs
    if seen is not None and seen.found:
        spent.keep(seen, budget.penalty(seen), budget.objective)
        if budget.penalty(seen) == budget.lower:
            within = budget.within(bounds, seen)
    # a plan seen far above the optimum may leave every agent the horizon: then the widening
    # search finds a cheaper one first, whose bounds are tight
    if within is not None and not all(within.cap(a) >= instance.horizon for a in budget.lb):
        bounds = within
    if budget.breakers_only():
        try:
            result = _breakers(ctx, relaxed, parts, ties, stop, budget, spent, within)
        except TooLarge as exc:  # the time was up before it was grounded (a question's last program)
            best = spent.best or SolveResult(Status.UNKNOWN)
            return spent.final(replace(best, stopped=exc.stop, bound=budget.lower))
        if result is not None:
            return result
    while True:
        try:
            program = key(ctx, relaxed, parts, None if budget.full(bounds) else bounds)
            result = spent.add(run(ctx, program, parts, stop, ties))
        except TooLarge as exc:
            best = spent.best or SolveResult(Status.UNKNOWN)
            return spent.final(replace(best, stopped=exc.stop, bound=budget.lower))
        if program.bounds is None:  # the horizon program: its answer is final
            return spent.final(result)
        if result.status == Status.UNSATISFIABLE or (result.optimal and budget.penalty(result) > budget.lower):
            spent.keep(result, budget.penalty(result), budget.objective)  # not yet the fewest violations
            d = widen(d)
            bounds = budget.widened(bounds, d)
            continue
        if not result.optimal:  # out of time
            best = result if result.found or spent.best is None else spent.best
            return spent.final(replace(best, bound=budget.lower))
        needed = budget.required(result)
        if budget.holds(bounds, needed):
            return spent.final(result)
        bounds = budget.within(bounds, result)


def _breakers(
    ctx: Context,
    relaxed: frozenset[Group],
    parts,
    ties: int,
    stop: float | None,
    budget: Budget,
    spent: Spent,
    within: Bounds | None,
) -> SolveResult | None:
    """Where the fewest violations there can be is one cheapest own violation per agent in
    ``must``, a plan with that penalty breaks nothing else: no collision, every other agent
    keeps its own constraints. The program with only that freedom holds every such plan, and it
    is far easier than the one that relaxes everything. Its optimum is the answer when it has
    that penalty; None when it does not (or is too large): then every plan breaks more, which
    the widening search finds. Past ``BREAKERS_CONFLICTS``, the groups that one violation cannot
    break are held (the ``hold`` part), in the same program.

    Its windows are the horizon's, and the query parts' restrictions stay out of its key, so that
    every question whose ``must`` agents are the same asks one warm program: what it learnt
    proving one answer proves the next in a fraction of the time. The restrictions only pruned
    windows; the query parts themselves hold. The bounds a plan seen with that penalty gives
    (``within``) are switched on per solve (``limits``)."""
    instance = ctx.instance
    horizon = instance.horizon
    caps = tuple((a, 0 if a in budget.must else horizon) for a in budget.lb)
    loose = tuple((a, horizon) for a in sorted(budget.must, key=str))
    crossings = budget.crossings if within is None else within.crossings
    own = frozenset(budget.own_costs)
    program = replace(ctx.options.key(own), bounds=Bounds(caps, loose, crossings))
    if grounding_size(instance, program) > HORIZON_TRIPLES:
        return None
    parts = [*parts, *limits(within, horizon)]
    result = spent.add(run(ctx, program, parts, stop, ties, conflicts=BREAKERS_CONFLICTS))
    if not result.proven and not passed(stop):  # hard: hold what one violation cannot break
        spent.keep(result, budget.penalty(result), budget.objective)
        breakable = budget.breakable()
        if not breakable:
            return None
        held = [QueryPart("hold", (group,)) for group in sorted(own - breakable)]
        result = spent.add(run(ctx, program, [*parts, *held], stop, ties))
    if result.found and not result.optimal:  # out of time
        spent.keep(result, budget.penalty(result), budget.objective)
        return spent.final(replace(spent.best or result, bound=budget.lower))
    if result.optimal and budget.penalty(result) == budget.lower:
        return spent.final(result)
    return None
