"""The paper's Algorithm 1 (SEMANTICS.md section 4) for one query over a session.

QW1-QP5: Π_h = Π + the query's constraint. An answer set is an alternative plan; none makes the
observation necessary, explained by counterfactuals from Π_w (the relevant constraints relaxed)
and, for waits and charges, Π_c (the current plan revised, fixed in Π_w). QU: solvable, or
explained by Π_w1 (obstacles hard) and Π_w2 (only obstacles relaxed).

The programs share the question's budget (``set time-limit``): each gets a share of the time
left, so that a hard program that does not prove leaves its counterfactuals their turn. What
each unproven search proved goes into the answer (``Gap``, the comparison's proof).
"""

from __future__ import annotations

import time
from typing import Protocol

from mmapf_ql.constraints import CONSTRAINT, CONSTRAINTS
from mmapf_ql.engine.answer import Alternative, Answer, Counterfactual, Gap, Stats
from mmapf_ql.engine.applies import does_not_apply, keeps
from mmapf_ql.engine.narrate import narrate
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.request import SolveRequest, parts
from mmapf_ql.engine.revise import revise
from mmapf_ql.model import Cost, Instance, Plan, Violation
from mmapf_ql.query.ast import Query
from mmapf_ql.query.printer import print_query
from mmapf_ql.query.semantic import check_query
from mmapf_ql.query.types import ALL_RELEVANT
from mmapf_ql.solver import QueryPart, SolveResult
from mmapf_ql.vocabulary import Comparison, Family, Group, Objective, Outcome, ProgramKind, QueryId, Status


class Asked(Protocol):
    """What the algorithm needs of the state it is asked in (engine/session.py's Session)."""

    instance: Instance
    options: SessionOptions

    def require_plan(self) -> Plan: ...

    def current_optimal(self) -> bool: ...

    def kept_parts(self) -> list[QueryPart]: ...

    def solve(self, request: SolveRequest) -> SolveResult: ...


class Solves(Protocol):
    """What the relaxed programs need: the options and a solve (a what-if's changed session too)."""

    options: SessionOptions

    def solve(self, request: SolveRequest) -> SolveResult: ...


HARD_SHARE = 0.6
"""The share of a question's budget Π_h may take: the rest is its counterfactuals' if it has none."""
FIXED_SHARE = 0.25
"""The share of what is left that Π_c (the revised current plan, pinned) may take: it is small."""
QU_SHARES = (0.4, 0.5, 1.0)
"""QU's Π, Π_w1 and Π_w2, each a share of the time left."""


def compare(new: Cost, old: Cost, objective: Objective) -> Comparison:
    a, b = new.key(objective), old.key(objective)
    return Comparison.BETTER if a < b else Comparison.WORSE if a > b else Comparison.SAME


def _level(objective: Objective) -> str:
    return "sum_of_costs" if objective == Objective.SOC else "makespan"


def explain(session: Asked, query: Query) -> tuple[Answer, Plan | None]:
    """The answer and, for an alternative, its plan; ``stats.seconds`` is the whole question's time."""
    started = time.perf_counter()
    answer, alternative = _explain(session, query)
    answer.stats.seconds = time.perf_counter() - started
    return answer, alternative


def _explain(session: Asked, query: Query) -> tuple[Answer, Plan | None]:
    check_query(query, session.instance)
    answer = Answer(print_query(query), query.type, Outcome.UNKNOWN, at_goal=session.instance.at_goal)
    stats = answer.stats
    if query.type == QueryId.QU:
        _explain_unsat(session, answer, stats)
        answer.explanation = narrate(answer, query, session.options)
        return answer, None
    current = session.require_plan()
    answer.current = current
    kept = does_not_apply(query, current) is not None if query.kind.paper else keeps(query, current, session.instance)
    if kept and session.current_optimal():
        # the current plan keeps the question's constraint, and nothing beats it: it is Π_h's optimum
        answer.outcome = Outcome.ALTERNATIVE
        answer.alternative = Alternative(Comparison.SAME, current.cost, current)
        answer.explanation = narrate(answer, query, session.options)
        return answer, current
    active = (*session.kept_parts(), *parts(query, session.instance))
    objective = session.options.objective
    hard = session.solve(SolveRequest(parts=active, near=current, share=HARD_SHARE))
    stats.add(hard)
    alternative = None
    if not hard.proven and hard.bound is not None:
        upper = hard.plan.cost.key(objective)[0] if hard.plan is not None else None
        answer.gap = Gap(_level(objective), hard.bound, upper)
    if hard.plan is not None:
        answer.outcome = Outcome.ALTERNATIVE
        comparison = compare(hard.plan.cost, current.cost, objective)
        answer.alternative = Alternative(comparison, hard.plan.cost, hard.plan)
        answer.comparison_proven = hard.optimal or _comparison_proven(comparison, hard.bound, current, objective)
        alternative = hard.plan
    elif hard.status == Status.UNSATISFIABLE:
        answer.outcome = Outcome.NECESSARY
        relevant = query.kind.relevant
        seen = None  # the revised current plan is a plan of the relaxed program too
        if query.kind.paper and query.kind.family in (Family.WAIT, Family.CHARGE):
            revised = revise(current, query)
            if revised is not None:
                fixed = session.solve(SolveRequest(relevant, active, fixed=revised, share=FIXED_SHARE))
                stats.add(fixed)
                answer.counterfactuals.append(
                    Counterfactual(ProgramKind.CURRENT_PLAN, fixed.violations, fixed.plan, fixed.proven)
                )
                seen = fixed if fixed.found else None
        answer.counterfactuals += _minimal_sets(session, answer, relevant, active, ProgramKind.ANY_PLAN, query, seen)
    answer.explanation = narrate(answer, query, session.options)
    return answer, alternative


def _comparison_proven(comparison: Comparison, lower: int | None, current: Plan, objective: Objective) -> bool:
    """A cheaper plan proves "better" by itself; "same" and "worse" need the lower bound: no plan
    cheaper than the current one (than the one found, for "worse")."""
    if comparison == Comparison.BETTER:
        return True
    if lower is None:
        return False
    now = current.cost.key(objective)[0]
    return lower >= now if comparison == Comparison.SAME else lower > now


def _explain_unsat(session: Asked, answer: Answer, stats: Stats) -> None:
    active = tuple(session.kept_parts())
    objective = session.options.objective
    hard = session.solve(SolveRequest(parts=active, share=QU_SHARES[0]))
    stats.add(hard)
    if not hard.proven and hard.bound is not None:
        upper = hard.plan.cost.key(objective)[0] if hard.plan is not None else None
        answer.gap = Gap(_level(objective), hard.bound, upper)
    if hard.found:
        answer.outcome, answer.solution = Outcome.SOLVABLE, hard.plan
    elif hard.status == Status.UNSATISFIABLE:
        answer.outcome = Outcome.NO_SOLUTION
        explain_no_solution(session, answer, active)


def explain_no_solution(session: Solves, answer: Answer, active: tuple[QueryPart, ...]) -> None:
    """QU's counterfactuals of a program without a plan: Π_w1 (obstacles hard: what must break)
    and Π_w2 (only obstacles relaxed: which to remove), each a share of the time left. A what-if
    that leaves no solution (engine/whatif.py) says the same."""
    for relaxed, program, share in (
        (ALL_RELEVANT - {Group.OBSTACLE}, ProgramKind.OBSTACLES_HARD, QU_SHARES[1]),
        (frozenset({Group.OBSTACLE}), ProgramKind.OBSTACLES_ONLY, QU_SHARES[2]),
    ):
        answer.counterfactuals += _minimal_sets(session, answer, relaxed, active, program, None, share=share)


def _minimal_sets(
    session: Solves,
    answer: Answer,
    relaxed: frozenset[Group],
    active: tuple[QueryPart, ...],
    program: ProgramKind,
    query: Query | None,
    seen: SolveResult | None = None,
    share: float = 1.0,
) -> list[Counterfactual]:
    """Up to ``ties`` distinct violation sets of the optimal answers (equal penalty and plan
    cost), most informative first; one solver call. ``seen``: a plan of the program known already.
    An unproven search's bounds on the penalty go into the answer, if none came before."""
    result = session.solve(SolveRequest(relaxed, active, ties=session.options.ties, seen=seen, share=share))
    answer.stats.add(result)
    if not result.proven and answer.gap is None:
        options = session.options
        lower = result.bound if result.bound is not None else min(w for _, w, _ in options.weights)
        upper = options.penalty(result.violations)[0] if result.found else None
        answer.gap = Gap("violations", lower, upper)
    if not result.found:
        return [Counterfactual(program, (), None, result.proven)]
    found = [(result.plan, result.violations), *result.ties]
    found.sort(key=lambda pv: _informative(pv[1], query))
    return [Counterfactual(program, violations, plan, result.proven) for plan, violations in found]


def _informative(violations: tuple[Violation, ...], query: Query | None) -> tuple:
    about_agent = query is not None and any(query.agent in v.agents for v in violations)
    kinds = min((CONSTRAINT[v.constraint].rank for v in violations), default=len(CONSTRAINTS))
    first_time = min((v.time for v in violations if v.time is not None), default=1 << 30)
    return (not about_agent, kinds, len(violations), first_time)
