"""Which program answers a solve: the horizon program (one warm grounding per relaxation, on the
paper's floors), on large floors the native search core for hard programs (engine/native.py)
and the cost-bounded programs for the rest (engine/bounded/), or a proof without any search (an
agent that cannot keep its constraints even alone).

Under ``set strategy auto`` the floor's size decides (``choose``), and on a small floor a relaxed
program gets a fixed effort in the horizon program before the bounded search takes it over. A
hard Π_h costs at least Π's optimum, so once that is known (``optimum``, once per kept
constraints) a plan reaching it is optimal without a proof.
"""

from __future__ import annotations

from dataclasses import replace

from mmapf_ql import cbs
from mmapf_ql.engine import native
from mmapf_ql.engine.bounded import hard, relaxed
from mmapf_ql.engine.bounded.programs import HORIZON_TRIPLES, key, run
from mmapf_ql.engine.context import Cancelled, Context
from mmapf_ql.engine.request import SolveRequest
from mmapf_ql.errors import InputError
from mmapf_ql.geometry import geometry
from mmapf_ql.model import Instance
from mmapf_ql.solver import GroundedProgram, Search, SolveResult
from mmapf_ql.solver.estimate import TooLarge, check_fits
from mmapf_ql.vocabulary import Group, Objective, Status, Stop, Strategy

HORIZON_CONFLICTS = 20_000
"""The effort a small floor's relaxed horizon program gets before the bounded search takes over
(docs/decisions.md, "A fixed effort on small floors, then the bounded search")."""


def choose(instance: Instance) -> Strategy:
    """The horizon program or, on a large floor (by the size of the horizon program's windows),
    the native core where it is installed, else the bounded programs. The windows are summed
    agent by agent, and the sum stops where it passes the bound: a real floor's first agent
    decides, without a search for every other one."""
    g, total = geometry(instance), 0
    for agent in instance.agents:
        total += sum(hi - lo + 1 for lo, hi in g.windows.of(agent, instance.horizon).values())
        if total > HORIZON_TRIPLES:
            return Strategy.NATIVE if cbs.available() else Strategy.BOUNDED
    return Strategy.HORIZON


NATIVE_SHARE = 0.8
"""The share of a hard solve's time the native core searches for a proof; the rest goes to its
prioritised planning for a plan, where the proof did not come."""


def solve(ctx: Context, request: SolveRequest) -> SolveResult:
    ctx.check()
    if ctx.strategy == Strategy.NATIVE and native.applies(ctx, request):
        return _native(ctx, request)
    if ctx.strategy == Strategy.NATIVE and native.applies_relaxed(ctx, request):
        return _native_relaxed(ctx, request)
    auto = ctx.options.strategy == Strategy.AUTO
    # auto, small floor: a relaxed program gets a fixed effort in the horizon program; one that
    # does not prove within it goes to the bounded search, which proves it in seconds (at once
    # where the agents that must break their own constraints are known to settle it)
    capped = auto and bool(request.relaxed) and request.fixed is None
    if ctx.strategy.large or (capped and relaxed.breakers_first(ctx, request.relaxed, request.parts)):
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
    if request.hard and not result.proven:
        result = replace(result, bound=_proven_lower_bound(ctx, request, result.bound))
    return result


def _native(ctx: Context, request: SolveRequest) -> SolveResult:
    """A hard program on a large floor, by the native core: proofs without search first (they
    also tell the relaxed programs who must break its own constraints), then, for a question, Π's
    optimum as the lower bound it starts from."""
    stuck = hard.stuck(ctx, request.parts, everyone=False)  # the core finds an agent stuck on its own
    if stuck is not None:
        return stuck
    bound = 0
    if request.parts != ctx.kept:
        base = optimum(ctx)
        if base.status == Status.UNSATISFIABLE:
            return SolveResult(Status.UNSATISFIABLE)
        bound = base.cost[0] if base.optimal else base.bound or 0
    result = native.solve(ctx, request, bound, NATIVE_SHARE)
    if result.status == Status.UNSATISFIABLE:
        hard.unsatisfiable(ctx, request.parts)  # what its relaxed programs start from (once)
    if not result.proven:  # the core's bound holds each agent's own shortest plan already
        result = replace(result, bound=max(result.bound or 0, bound))
    return result


def _native_relaxed(ctx: Context, request: SolveRequest) -> SolveResult:
    """A relaxed program on a large floor, by the native core. Asked once its hard program has
    no plan (Algorithm 1): then the least weight bounds its penalty from below, and the search
    starts there instead of proving that no plan keeps everything. The hard program's proof
    stays recorded as before (``hard.unsatisfiable``), for the clingo programs that answer
    what the core does not."""
    lower = 0
    proof = hard.proof(ctx, request.parts)
    if proof is not None and proof.status == Status.UNSATISFIABLE:
        lower = native.least_penalty(ctx, request)
    result = native.solve_relaxed(ctx, request, lower)
    if ctx.cancelled() or result.status == Status.INTERRUPTED:
        raise Cancelled()
    return result


def _proven_lower_bound(ctx: Context, request: SolveRequest, found: int | None) -> int:
    """What an unproven hard search still proves about the first objective level: no plan beats
    the agents' own shortest tours (their sum, or the longest for makespan), nor Π's proven
    optimum where the request is Π_h (it has Π's constraints and more), nor what the search found."""
    tours = hard.tours(ctx, request.parts).values()
    known = [found or 0, max(tours) if ctx.options.objective == Objective.MAKESPAN else sum(tours)]
    if request.parts != ctx.kept:
        base = ctx.shared.optima.get((ctx.kept, ctx.options))
        if base is not None and base.optimal:
            known.append(base.cost[0])
    return max(known)


def optimum(ctx: Context) -> SolveResult:
    """Π's optimum, solved once per kept constraints and options (and shared through the pool).
    With a plan given, that plan is the anytime answer, and Π's optimum is of use only as a
    proven lower bound: the whole time left goes to the proof."""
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
        time_limit=ctx.time_left(),
    )
    return horizon_program(ctx, request.relaxed).solve(request.parts, search, ctx.progress, ctx.owner, along)


def _guided(ctx: Context, request: SolveRequest, lower_bound: tuple[int, ...]) -> SolveResult | None:
    """A Π_h plan at Π's optimum, searched for along the current plan, where there is one."""
    if request.near is None or ctx.cancelled():
        return None
    return guide_program(ctx).at_lower_bound(
        request.parts, lower_bound, request.near, ctx.time_left(), ctx.progress, ctx.owner
    )


def _bounded(ctx: Context, request: SolveRequest) -> SolveResult:
    """A question's Π_h costs at least what Π costs: that optimum (once per session) is where
    the bounded search of every Π_h starts. ``request.seen``: a plan of the relaxed program found
    already (the horizon program's before its effort ran out, or the caller's)."""
    stop = ctx.deadline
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
