"""The current plan revised to drop the waiting or the charging a query asks about (the paper's Π_c).

Other agents keep their plans. Dropping waits shifts the agent's later steps earlier; dropping
charges leaves its path alone, so its battery just goes on decreasing.
"""

from __future__ import annotations

from mmapf_ql.model import AgentPlan, Plan
from mmapf_ql.query.ast import Query, given
from mmapf_ql.vocabulary import Family, QueryId


def _waits_to_drop(plan: Plan, q: Query) -> list[int]:
    """Times T whose wait (T → T+1 at x) the query says the agent should not make."""
    waits = [t for t, x in plan.waits(given(q.agent)) if x == q.place]
    match q.type:
        case QueryId.QW1:
            return waits
        case QueryId.QW2:
            return [t for t in waits if t == q.time]
        case QueryId.QW3:  # not at x at all of s..s+n: leave x one wait earlier, dropping those in the window
            s, n = given(q.time), given(q.count)
            return [t for t in waits if s <= t < s + n]
        case QueryId.QW4:  # fewer than n waits in s..s+n-1: drop the last ones until n-1 remain
            s, n = given(q.time), given(q.count)
            window = [t for t in waits if s <= t < s + n]
            return window[max(0, n - 1) :]
    return []


def _charges_to_drop(plan: AgentPlan, q: Query) -> list[int]:
    times = list(plan.charges)
    match q.type:
        case QueryId.QC1:
            return [t for t in times if plan.path[t] == q.place]
        case QueryId.QC2:
            return [t for t in times if t == q.time]
        case QueryId.QC3:
            return [t for t in times if t == q.time and plan.path[t] == q.place]
        case QueryId.QC4:  # fewer than m charges: drop the earliest until m-1 remain
            return times[: max(0, len(times) - given(q.count) + 1)]
    return []


def revise(plan: Plan, q: Query) -> Plan | None:
    """The revised plan, or None when the current plan has nothing to drop for this query."""
    own = plan.of(given(q.agent))
    if q.kind.family == Family.WAIT:
        drop = set(_waits_to_drop(plan, q))
        if not drop:
            return None
        kept = [t for t in range(len(own.path)) if t - 1 not in drop]
        new_index = {old: new for new, old in enumerate(kept)}
        charges = tuple(new_index[t] for t in own.charges if t in new_index and new_index[t] < len(kept) - 1)
        return plan.replace(AgentPlan(own.agent, tuple(own.path[t] for t in kept), charges))
    if q.kind.family == Family.CHARGE:
        drop = set(_charges_to_drop(own, q))
        if not drop:
            return None
        return plan.replace(AgentPlan(own.agent, own.path, tuple(t for t in own.charges if t not in drop)))
    return None
