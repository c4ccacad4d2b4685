"""Which program answers a solve: the horizon program (one warm grounding per relaxation, on the
paper's floors), the cost-bounded programs (large floors, engine/bounded/), or a proof without
any search (an agent that cannot keep its constraints even alone).

Under ``set strategy auto`` the floor's size decides (``choose``), and on a small floor a relaxed
program gets a fixed effort in the horizon program before the bounded search takes it over. A
hard Π_h costs at least Π's optimum, so once that is known (``optimum``, once per kept
constraints) a plan reaching it is optimal without a proof.
"""

from __future__ import annotations

from dataclasses import replace

from mmapf_ql.engine.bounded import hard, relaxed
from mmapf_ql.engine.bounded.programs import HORIZON_TRIPLES, deadline, key, run
from mmapf_ql.engine.context import Cancelled, Context
from mmapf_ql.engine.request import SolveRequest
from mmapf_ql.errors import InputError
from mmapf_ql.model import Instance
from mmapf_ql.solver import GroundedProgram, ProgramKey, Search, SolveResult
from mmapf_ql.solver.facts import window_size, windows
from mmapf_ql.solver.memory import TooLarge, check_fits
from mmapf_ql.vocabulary import Group, Status, Stop, Strategy

HORIZON_CONFLICTS = 20_000
"""The effort a small floor's relaxed horizon program gets before the bounded search takes over.
On M1-M3 every relaxed program proves within it; on generated M2-sized floors the ones that do
not took 60 s and more, and the bounded search proves them in 1-6 s."""


def choose(instance: Instance) -> Strategy:
    """The horizon program or bounded ones, from the size of the horizon program's windows."""
    small = window_size(windows(instance, ProgramKey())) <= HORIZON_TRIPLES
    return Strategy.HORIZON if small else Strategy.BOUNDED


def solve(ctx: Context, request: SolveRequest) -> SolveResult:
    ctx.check()
    auto = ctx.options.strategy == Strategy.AUTO
    # auto, small floor: a relaxed program gets a fixed effort in the horizon program; one that
    # does not prove within it goes to the bounded search, which proves it in seconds (at once
    # where the agents that must break their own constraints are known to settle it)
    capped = auto and bool(request.relaxed) and request.fixed is None
    if ctx.strategy == Strategy.BOUNDED or (capped and relaxed.breakers_first(ctx, request.relaxed, request.parts)):
        result = _bounded(ctx, request)
    else:
        question = request.hard and request.parts != ctx.kept
        # a hard Π_h costs at least Π's optimum: once that is known, a plan reaching it is optimal.
        # With a plan given, auto proves Π once here, instead of every Π_h proving it again
        stuck = hard.stuck(ctx, request.parts) if request.hard else None
        bound = lower_bound(ctx, prove=auto) if question and not stuck else None
        along = None
        if auto and request.ties == 1 and bound is not None:
            along = lambda: _guided(ctx, request, bound)  # noqa: E731
        conflicts = HORIZON_CONFLICTS if capped else None
        result = stuck or _horizon(ctx, request, conflicts, bound, along)
        if auto and request.hard and result.status == Status.UNSATISFIABLE:
            hard.unsatisfiable(ctx, request.parts)  # what its relaxed programs start from (once)
        if capped and not result.proven and not ctx.cancelled() and result.status != Status.INTERRUPTED:
            result = _bounded(ctx, replace(request, seen=_better(result, request.seen)))
    if ctx.cancelled() or result.status == Status.INTERRUPTED:
        raise Cancelled()
    return result


def optimum(ctx: Context) -> SolveResult:
    """Π's optimum, solved once per kept constraints and options (and shared through the pool).
    With a plan given, that plan is the anytime answer, and Π's optimum is of use only as a
    proven lower bound: the whole time limit goes to the proof."""
    memo = ctx.shared.optima
    found = (ctx.kept, ctx.options)
    if found not in memo:
        memo[found] = solve(ctx, SolveRequest(parts=ctx.kept, prove=ctx.plan_given))
    return memo[found]


def lower_bound(ctx: Context, prove: bool = False) -> tuple[int, ...] | None:
    """Π's proven optimal cost vector, a lower bound for every Π_h: where it is known already,
    or (``prove``) solved once."""
    if prove:
        optimum(ctx)
    base = ctx.shared.optima.get((ctx.kept, ctx.options))
    return base.cost if base is not None and base.optimal else None


def horizon_program(ctx: Context, relaxed: frozenset[Group] = frozenset()) -> GroundedProgram:
    """The horizon program, if it fits the memory limit: a clear refusal beats an OOM kill."""
    program = ctx.options.key(relaxed)
    try:
        check_fits(ctx.instance, program, ctx.options.memory_mb)
    except TooLarge as exc:
        raise InputError(
            f"{exc}: raise it (--memory-limit, set memory-limit), shorten the horizon, "
            "or let the bounded programs answer (set strategy auto)"
        ) from None
    return ctx.program(program)


def guide_program(ctx: Context) -> GroundedProgram:
    """A copy of the hard horizon program for the searches along a plan: their heuristic would
    perturb the shared program that every later question asks (docs/decisions.md, "A plan at the
    lower bound, along the current one")."""
    return ctx.program(replace(ctx.options.key(), guide=True))


def _horizon(ctx: Context, request: SolveRequest, conflicts, lower_bound, along) -> SolveResult:
    search = Search(
        request.fixed,
        request.ties,
        request.near,
        prove=request.prove,
        conflicts=conflicts,
        lower_bound=lower_bound,
        time_limit=ctx.options.time_limit,
    )
    return horizon_program(ctx, request.relaxed).solve(request.parts, search, ctx.progress, ctx.owner, along)


def _guided(ctx: Context, request: SolveRequest, lower_bound: tuple[int, ...]) -> SolveResult | None:
    """A Π_h plan at Π's optimum, searched for along the current plan, where there is one."""
    if request.near is None or ctx.cancelled():
        return None
    return guide_program(ctx).at_lower_bound(
        request.parts, lower_bound, request.near, ctx.options.time_limit, ctx.progress, ctx.owner
    )


def _bounded(ctx: Context, request: SolveRequest) -> SolveResult:
    """A question's Π_h costs at least what Π costs: that optimum (once per session) is where
    the bounded search of every Π_h starts. ``request.seen``: a plan of the relaxed program found
    already (the horizon program's before its effort ran out, or the caller's)."""
    stop = deadline(ctx.options.time_limit)
    if request.fixed is not None:  # the plan is given: its windows are the plan itself
        program = key(ctx, request.relaxed, request.parts, fixed=request.fixed)
        return run(ctx, program, request.parts, stop, request.ties)
    if request.relaxed:
        return relaxed.solve(ctx, request.relaxed, request.parts, request.ties, stop, request.seen)
    lower_bound, exact = 0, True
    if request.parts != ctx.kept:
        base = optimum(ctx)
        if base.status == Status.UNSATISFIABLE:
            return SolveResult(Status.UNSATISFIABLE)
        lower_bound = base.bound or 0
        # Π_h has Π's plans and fewer: where Π's optimum did not come within the time limit,
        # Π_h's would not either, and the time is better spent on a repair
        exact = base.proven or base.stopped != Stop.TIME
    return hard.solve(ctx, request.parts, stop, request.near, lower_bound, exact)


def _better(a: SolveResult | None, b: SolveResult | None) -> SolveResult | None:
    """Of two relaxed programs' plans (either may be missing), the one with the lower cost vector."""
    found = [r for r in (a, b) if r is not None and r.found]
    return min(found, key=lambda r: list(r.cost)) if found else None
