"""The native search core (conflict-based search, mmapf_ql/cbs) as one of the strategy's
answerers: a hard program (Π, Π_h) on a large floor, whole, within the solve's time, and a
relaxed one (Π_w) whose violations all pay at one priority.

Its answer is exact where it says so: a proven optimum (the sum of plan lengths, then the
charges; for Π_w first the penalty, with up to ``ties`` answers that violate other things), a
proof that no plan exists, or, when stopped, the proven lower bound on the sum (on the
penalty). A plan it finds is a plan of the program, so the clingo engine's certificates are not
needed.
"""

from __future__ import annotations

import threading
from typing import Any

from mmapf_ql import cbs
from mmapf_ql.constraints import broken_by
from mmapf_ql.engine.context import Context
from mmapf_ql.engine.request import SolveRequest
from mmapf_ql.solver import SolveResult
from mmapf_ql.vocabulary import Objective, Status, Stop

_running: dict[int, tuple[object, Any]] = {}
"""The native solves under way, by the token's id: (who may interrupt it, its cancel token)."""
_lock = threading.Lock()


def applies(ctx: Context, request: SolveRequest) -> bool:
    """Whether the core answers this request: a hard program under the soc objective with
    constraints the core knows, where it is installed."""
    parts = [(p.part, p.args) for p in request.parts]
    return request.hard and ctx.options.objective == Objective.SOC and cbs.supports(ctx.instance, parts)


def applies_relaxed(ctx: Context, request: SolveRequest) -> bool:
    """Whether the core answers this relaxed program: not a pinned plan (Π_c is small: clingo's),
    the soc objective, and every violation it can derive at one priority (``cbs.supports``)."""
    if not request.relaxed or request.fixed is not None or ctx.options.objective != Objective.SOC:
        return False
    parts = [(p.part, p.args) for p in request.parts]
    return cbs.supports(ctx.instance, parts, Objective.SOC, request.relaxed, ctx.options.weights)


def least_penalty(ctx: Context, request: SolveRequest) -> int:
    """The least weight of a violation the relaxed program can derive: a proven lower bound on its
    penalty once its hard program is proven to have no plan."""
    table = {c: w for c, w, _ in ctx.options.weights}
    return min(table[c.name] for c in broken_by(request.relaxed))


def _core(ctx: Context, request: SolveRequest, **search):
    """One search of the core for the request's parts, which the session's interrupt cancels
    (``interrupt``) and its progress follows."""
    token = cbs.cancel_token()
    with _lock:
        _running[id(token)] = (ctx.owner, token)
    try:
        ctx.check()
        found = cbs.solve(
            ctx.instance,
            [(p.part, p.args) for p in request.parts],
            cancel=token,
            progress=_progress(ctx),
            memory_mb=int(ctx.options.memory_mb),
            **search,
        )
    finally:
        with _lock:
            _running.pop(id(token), None)
    ctx.check()
    return found


def solve_relaxed(ctx: Context, request: SolveRequest, lower_bound: int = 0) -> SolveResult:
    """The relaxed program's fewest violations (by weight), then the sum of plan lengths and
    charges, with up to ``request.ties`` answers that violate other things; stopped: the proven
    lower bound on the penalty, and the best plan known (the core's, or ``request.seen``)."""
    found = _core(
        ctx,
        request,
        time_limit=ctx.time_left(),
        relaxed=request.relaxed,
        weights=ctx.options.weights,
        ties=request.ties,
        penalty_lower_bound=lower_bound,
    )
    stopped = Stop.MEMORY if found.stop == "memory" else Stop.TIME
    if found.plan is None:
        if found.status == Status.UNKNOWN and request.seen is not None and request.seen.found:
            return SolveResult(
                Status.FEASIBLE,
                request.seen.plan,
                request.seen.violations,
                request.seen.cost,
                1,
                found.seconds,
                (),
                stopped,
                found.lower_bound,
            )
        return SolveResult(found.status, seconds=found.seconds, stopped=stopped, bound=found.lower_bound)
    cost = (found.penalty or 0, found.cost.sum_of_costs, found.cost.charges, 0) if found.cost is not None else ()
    bound = None if found.status == Status.OPTIMAL else found.lower_bound
    return SolveResult(found.status, found.plan, found.violations, cost, 1, found.seconds, found.ties, stopped, bound)


def solve(ctx: Context, request: SolveRequest, lower_bound: int = 0, proof_share: float = 1.0) -> SolveResult:
    """The request's optimum from the core, or what it proved before the deadline.
    ``lower_bound``: a proven lower bound on the sum of costs (Π's optimum, for a Π_h);
    ``proof_share``: the share of the time left the search for a proof takes, the rest its
    prioritised planning for a plan, if the proof did not come."""
    left = ctx.time_left()
    found = _core(
        ctx,
        request,
        time_limit=None if left is None else left * proof_share,
        anytime=0.0 if left is None else left * (1 - proof_share),
        lower_bound=lower_bound,
    )
    cost = (found.cost.sum_of_costs, found.cost.charges, 0) if found.cost is not None else ()
    stopped = Stop.MEMORY if found.stop == "memory" else Stop.TIME
    status = found.status
    if status == Status.OPTIMAL and found.plan is None:  # never: an optimum has its plan
        status = Status.UNKNOWN
    return SolveResult(
        status, found.plan, (), cost, int(found.plan is not None), found.seconds, (), stopped, found.lower_bound
    )


def interrupt(owner: object) -> None:
    """Stop the native solves ``owner`` started (from another thread)."""
    with _lock:
        tokens = [token for who, token in _running.values() if who is owner]
    for token in tokens:
        token.cancel()


def _progress(ctx: Context):
    if ctx.progress is None:
        return None
    report = ctx.progress

    def progress(lower_bound: int, nodes: int, seconds: float) -> None:
        report(nodes, (lower_bound,), seconds)

    return progress
