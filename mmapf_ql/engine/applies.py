"""Does a question apply to the current plan? "Why does agent 2 wait at 8" about a plan in
which agent 2 never waits at 8 is answered trivially; editors show it as a hint."""

from __future__ import annotations

from mmapf_ql.model import Plan
from mmapf_ql.query.ast import Query, given
from mmapf_ql.vocabulary import QueryId


def does_not_apply(query: Query, plan: Plan) -> str | None:
    """Why the question does not describe the plan, or None when it does."""
    if query.agent is None or query.agent not in {p.agent for p in plan}:
        return None
    a, x, s = query.agent, query.place, query.time
    own = plan.of(a)
    waits = list(plan.waits(a))
    moves = list(plan.moves(a))
    match query.type:
        case QueryId.QW1 if not any(w == x for _, w in waits):
            return f"agent {a} never waits at {x} in the current plan"
        case QueryId.QW2 | QueryId.QW3 | QueryId.QW4 if (s, x) not in waits:
            return f"agent {a} does not wait at {x} at step {s} in the current plan"
        case QueryId.QW3 if any((t, x) not in waits for t in range(given(s), given(s) + given(query.count))):
            return f"agent {a} does not wait at {x} for {query.count} steps from step {s} in the current plan"
        case QueryId.QC1 if not any(own.path[t] == x for t in own.charges):
            return f"agent {a} never charges at {x} in the current plan"
        case QueryId.QC2 if s not in own.charges:
            return f"agent {a} does not charge at step {s} in the current plan"
        case QueryId.QC3 if s not in own.charges or own.at(s) != x:
            return f"agent {a} does not charge at {x} at step {s} in the current plan"
        case QueryId.QC4 if len(own.charges) < given(query.count):
            return f"agent {a} charges only {len(own.charges)} times in the current plan"
        case QueryId.QP1 if own.length < given(query.count):
            return f"agent {a}'s plan is already shorter than {query.count} (length {own.length})"
        case QueryId.QP2 if x not in own.path:
            return f"agent {a} never visits {x} in the current plan"
        case QueryId.QP3 if own.at(given(s)) != x:
            return f"agent {a} is not at {x} at step {s} in the current plan"
        case QueryId.QP4 if not any((u, v) == (x, query.to) for _, u, v in moves):
            return f"agent {a} never moves from {x} to {query.to} in the current plan"
        case QueryId.QP5 if (s, x, query.to) not in moves:
            return f"agent {a} does not move from {x} to {query.to} at step {s} in the current plan"
    return None
