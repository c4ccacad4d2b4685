"""The plumbing of the bounded searches: a program's key from its bounds and query parts, one
run of it in the pool, and which warm program can stand in for a new one."""

from __future__ import annotations

import logging
import time
from dataclasses import replace

from mmapf_ql.engine.context import Context
from mmapf_ql.model import Instance, Name, Plan
from mmapf_ql.query.types import template_restriction
from mmapf_ql.restriction import NONE, Restriction
from mmapf_ql.solver import Bounds, ProgramKey, QueryPart, Search, SolveResult
from mmapf_ql.solver.estimate import TooSlow, check_fits
from mmapf_ql.solver.facts import grounding_size
from mmapf_ql.solver.memory import triples_within
from mmapf_ql.vocabulary import Group, Objective, Status

log = logging.getLogger("mmapf_ql.bounded")

HORIZON_TRIPLES = 40_000
"""Horizon programs up to this many (agent, time, vertex) triples are solved as they are, warm."""


def restrictions(parts) -> dict[Name, Restriction]:
    """What the query parts rule out for their agents, and force them to do, before any solving."""
    out: dict[Name, Restriction] = {}
    for p in parts:
        r = template_restriction(p.part, p.args)
        if r is not None:
            out[p.args[0]] = out.get(p.args[0], NONE) & r
    return out


def key(
    ctx: Context, relaxed: frozenset[Group], parts, bounds: Bounds | None = None, fixed: Plan | None = None
) -> ProgramKey:
    found = sorted(restrictions(parts).items(), key=lambda kv: str(kv[0]))
    return replace(ctx.options.key(relaxed), bounds=bounds, fixed=fixed, restrictions=tuple(found))


def run(
    ctx: Context,
    program: ProgramKey,
    parts,
    deadline: float | None,
    ties: int = 1,
    near: Plan | None = None,
    decide: bool = False,
    instance: Instance | None = None,
    conflicts: int | None = None,
    lower_bound: tuple[int, ...] | None = None,
) -> SolveResult:
    """One search of the program ``program`` names (grounded in the pool where it is new):
    TooLarge where it does not fit the memory budget, TooSlow where its grounding would not fit
    the time left."""
    ctx.check()
    if passed(deadline):  # estimating the program's size is a search of the floor already
        raise TooSlow("the time is up before the program is grounded")
    instance = instance or ctx.instance
    shared = program.bounds is not None and program.fixed is None and instance is ctx.instance
    if shared and ctx.strategy.large:
        program, parts = _holding(ctx, program, parts)
    threads = ctx.options.threads
    left = None if deadline is None else max(0.0, deadline - time.perf_counter())
    warm = ctx.pool.warm(instance, program, threads)
    size = check_fits(instance, program, ctx.options.memory_mb, None if warm else left)
    log.debug("program: relaxed %s, %d triples, bounds %s", sorted(program.relaxed), size, program.bounds)
    grounded = ctx.program(program, instance)
    left = None if deadline is None else max(0.01, deadline - time.perf_counter())
    search = Search(program.fixed, ties, near, decide, True, conflicts, lower_bound, left)
    return grounded.solve(parts, search, ctx.progress, ctx.owner)


def _ran(ctx: Context, program: ProgramKey) -> None:
    """Remember an unrestricted bounded program, the most recent last, as many as the pool holds
    programs: a daemon's thousandth question does not scan every set of bounds before it."""
    memo = ctx.shared.unrestricted
    memo.pop(program, None)
    memo[program] = None
    while len(memo) > ctx.pool.capacity:
        memo.pop(next(iter(memo), program), None)


def _holding(ctx: Context, wanted_key: ProgramKey, parts) -> tuple[ProgramKey, list[QueryPart]]:
    """The bounded program to run for ``wanted_key``, and its parts: one that no query's
    restrictions pruned (they prune only what the query parts rule out), so that the next
    question can run it too, whose bounds are the wanted ones or, for a hard program, hold them
    (``limits`` then cut it down): most questions' bounds are Π's, since a question that
    lengthens its agent's tour leaves the others less room, not more. Warm first, then the
    smallest, never far larger than the wanted one's own; an evicted one is grounded again. A
    relaxed program's bounds also say who may break what, so they must be the same; where none
    is grounded its restrictions stay, since they prune large windows. Only where bounded
    programs are the strategy in effect, not for the small floors' stubborn relaxed programs
    under auto: there a grounding costs little, and the restrictions' pruning is worth more to
    the search (docs/decisions.md, "Shared bounded programs")."""
    wanted = wanted_key.bounds
    assert wanted is not None
    instance = ctx.instance
    plain = replace(wanted_key, restrictions=())
    room = triples_within(ctx.options.memory_mb)

    def holds(other: ProgramKey) -> bool:
        bounds = other.bounds
        if bounds is None or replace(other, bounds=None) != replace(plain, bounds=None):
            return False
        if bounds == wanted:
            return True
        if wanted_key.relaxed or wanted.loose or bounds.loose:
            return False
        wider = all(bounds.cap(a) >= c for a, c in wanted.caps) and (
            bounds.soc is None or (wanted.soc is not None and bounds.soc >= wanted.soc)
        )
        return wider and grounding_size(instance, other) <= min(room, 2 * grounding_size(instance, plain))

    warm = {p.key for p in ctx.pool.programs(instance)}
    found = [k for k in list(ctx.shared.unrestricted) if holds(k)]  # a copy: other sessions add to it
    if found:
        chosen = min(found, key=lambda k: (k not in warm, grounding_size(instance, k)))
    elif wanted_key.relaxed and wanted_key != plain:
        return wanted_key, parts
    else:
        chosen = plain
    _ran(ctx, chosen)
    return chosen, [*parts, *limits(wanted, instance.horizon, chosen.bounds)]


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


def proof_key(ctx: Context, parts) -> tuple:
    return tuple(sorted(parts, key=repr)), ctx.options.objective


class Spent:
    """The models and seconds of every program a search ran, and the best plan it saw."""

    def __init__(self):
        self.models, self.seconds = 0, 0.0
        self.best: SolveResult | None = None
        self._best_key: tuple | None = None

    def add(self, result: SolveResult) -> SolveResult:
        self.models += result.models
        self.seconds += result.seconds
        return result

    def keep(self, result: SolveResult, penalty: int, objective: Objective) -> None:
        """A plan found on the way, not proven best: the answer if nothing better comes (the
        fewest violations, then the lowest cost)."""
        if result.plan is None:
            return
        ranked = (penalty, result.plan.cost.key(objective))
        if self._best_key is None or ranked < self._best_key:
            self.best, self._best_key = replace(result, status=Status.FEASIBLE), ranked

    def final(self, result: SolveResult) -> SolveResult:
        return replace(result, models=self.models, seconds=self.seconds)


def passed(deadline: float | None) -> bool:
    return deadline is not None and time.perf_counter() >= deadline


def widen(d: int) -> int:
    """The next bound: one step at a time while programs are small, then half again."""
    return d + 1 if d < 4 else d + max(1, d // 2)
