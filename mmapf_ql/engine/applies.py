"""Does a question apply to the current plan? "Why does agent 2 wait at 8" about a plan in
which agent 2 never waits at 8 is answered trivially; editors show it as a hint."""

from __future__ import annotations

from typing import Any

from mmapf_ql.check import check_plan
from mmapf_ql.engine.request import parts
from mmapf_ql.model import INTRANSIT, Instance, Name, Plan, Violation
from mmapf_ql.query.ast import Query, given
from mmapf_ql.solver import QueryPart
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
    return _beyond_the_paper(query, plan)


def _beyond_the_paper(query: Query, plan: Plan) -> str | None:
    """SEMANTICS.md 6's questions about what did not happen, or happened rather than a foil."""
    a, x, s, y = query.agent, query.place, query.time, query.foil
    own = plan.of(given(a))
    path, moves = own.path, _moves(own.path)
    waits = {(t, path[t]) for t in range(len(path) - 1) if path[t] == path[t + 1] != INTRANSIT}
    charged = {path[t] for t in own.charges if 0 <= t < len(path)}
    match query.type:
        case QueryId.QN1 if x in path:
            return f"agent {a} visits {x} in the current plan"
        case QueryId.QN2 if own.at(given(s)) == x:
            return f"agent {a} is at {x} at step {s} in the current plan"
        case QueryId.QN3 if any(w == x for _, w in waits):
            return f"agent {a} waits at {x} in the current plan"
        case QueryId.QN4 if (s, x) in waits:
            return f"agent {a} waits at {x} at step {s} in the current plan"
        case QueryId.QN5 if x in charged:
            return f"agent {a} charges at {x} in the current plan"
        case QueryId.QN6 if any((u, v) == (x, query.to) for _, u, v in moves):
            return f"agent {a} moves from {x} to {query.to} in the current plan"
        case QueryId.QF2 if all(own.at(i) == v for i, v in enumerate(query.path or ())):
            return f"agent {a} follows {' '.join(map(str, query.path or ()))} in the current plan"
        case QueryId.QR1 if x not in path:
            return f"agent {a} never visits {x} in the current plan"
        case QueryId.QR1 if y in path:
            return f"agent {a} visits {y} too in the current plan"
        case QueryId.QR2 if not any((u, v) == (x, query.to) for _, u, v in moves):
            return f"agent {a} never moves from {x} to {query.to} in the current plan"
        case QueryId.QR3 if (s, x) not in waits:
            return f"agent {a} does not wait at {x} at step {s} in the current plan"
        case QueryId.QR4 if x not in charged:
            return f"agent {a} never charges at {x} in the current plan"
        case QueryId.QR4 if y in charged:
            return f"agent {a} charges at {y} too in the current plan"
        case QueryId.QR5 if own.length != query.count:
            return f"agent {a} arrives at step {own.length}, not {query.count}, in the current plan"
    return None


def _moves(path) -> set[tuple[int, Name, Name]]:
    """(T, x, y) for every edge traversal started at T (normal or slow), as Plan.moves."""
    found, t = set(), 0
    while t < len(path) - 1:
        if path[t + 1] == INTRANSIT and t + 2 < len(path):
            found.add((t, path[t], path[t + 2]))
            t += 2
        else:
            if path[t + 1] != path[t]:
                found.add((t, path[t], path[t + 1]))
            t += 1
    return found


def part_holds(part: QueryPart, plan: Plan, horizon: int) -> bool:
    """Whether ``plan`` keeps one query part's constraint (encodings/queries.lp, exactly): the
    independent check of a plan against kept constraints (QF1) and of the current plan against a
    question (is it already Π_h's plan?). Parts of agents the plan lacks, and the bounds the
    bounded programs switch on (limit, limit_soc), are not checked here."""
    args = part.args
    if part.part in ("limit", "limit_soc") or not args or args[0] not in {p.agent for p in plan}:
        return True
    own = plan.of(args[0])
    path, at = own.path, own.at
    waits = {(t, x) for t in range(len(path) - 1) if path[t] == path[t + 1] != INTRANSIT for x in (path[t],)}
    moves = _moves(path)
    charged = {(t, path[t]) for t in own.charges if 0 <= t < len(path)}
    rest: tuple[Any, ...] = args[1:]  # vertices, times and counts, as each template has them
    match part.part, rest:
        case "qw1", (x,):
            return not any(w == x for _, w in waits)
        case "qw2", (x, s):
            return (s, x) not in waits
        case "qw3", (x, s, n):
            return not all(at(t) == x for t in range(s, min(s + n, horizon) + 1))
        case "qw4", (x, s, n):
            return sum((t, x) in waits for t in range(s, s + n)) < n
        case "qc1", (x,):
            return not any(y == x for _, y in charged)
        case "qc2", (s,):
            return s not in own.charges
        case "qc3", (x, s):
            return (s, x) not in charged
        case "qc4", (m,):
            return len(own.charges) < m
        case "qp1", (n,):
            return own.length < n
        case "qp2", (x,):
            return x not in path
        case "qp3", (x, s):
            return at(s) != x
        case "qp4", (x, y):
            return not any((u, v) == (x, y) for _, u, v in moves)
        case "qp5", (x, y, s):
            return (s, x, y) not in moves
        case "visit", (x,):
            return x in path
        case "at", (x, s):
            return at(s) == x
        case "traverse", (x, y):
            return any((u, v) == (x, y) for _, u, v in moves)
        case "follow", steps:
            return all(at(i) == x for i, x in enumerate(steps))
        case "wait", (x,):
            return any(w == x for _, w in waits)
        case "charge_at", (x,):
            return any(y == x for _, y in charged)
        case "move_at", (x, y, s):
            return (s, x, y) in moves
    raise ValueError(f"unknown query part {part.part}{tuple(args)}")


def keeps(query: Query, plan: Plan, instance: Instance) -> bool:
    """Whether the plan keeps the question's hard constraint (every part of it)."""
    return all(part_holds(p, plan, instance.horizon) for p in parts(query, instance))


def breaks(instance: Instance, plan: Plan, kept: tuple[Query, ...]) -> list[Violation]:
    """What the plan breaks on the instance: every violation the independent checker finds
    (mmapf_ql/check.py), and each kept constraint it does not keep (``assumption``, with its agent)."""
    found = check_plan(instance, plan)
    if not any(v.constraint in ("missing_agent", "unknown_agent") for v in found):
        found += [Violation("assumption", (given(q.agent),)) for q in kept if not keeps(q, plan, instance)]
    return found
