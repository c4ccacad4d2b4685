"""The paper's Algorithm 1 (SEMANTICS.md section 4) for one query over a session.

QW1-QP5: Π_h = Π + the query's constraint. An answer set is an alternative plan; none makes the
observation necessary, explained by counterfactuals from Π_w (the relevant constraints relaxed)
and, for waits and charges, Π_c (the current plan revised, fixed in Π_w). QU: solvable, or
explained by Π_w1 (obstacles hard) and Π_w2 (only obstacles relaxed).
"""

from __future__ import annotations

from typing import Protocol

from mmapf_ql.constraints import CONSTRAINT, CONSTRAINTS
from mmapf_ql.engine.answer import Alternative, Answer, Counterfactual, Stats
from mmapf_ql.engine.narrate import narrate
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.request import SolveRequest, part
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

    def kept_parts(self) -> list[QueryPart]: ...

    def solve(self, request: SolveRequest) -> SolveResult: ...


def compare(new: Cost, old: Cost, objective: Objective) -> Comparison:
    a, b = new.key(objective), old.key(objective)
    return Comparison.BETTER if a < b else Comparison.WORSE if a > b else Comparison.SAME


def explain(session: Asked, query: Query) -> tuple[Answer, Plan | None]:
    check_query(query, session.instance)
    answer = Answer(print_query(query), query.type, Outcome.UNKNOWN, at_goal=session.instance.at_goal)
    stats = answer.stats
    if query.type == QueryId.QU:
        _explain_unsat(session, answer, stats)
        answer.explanation = narrate(answer, query, session.options)
        return answer, None
    current = session.require_plan()
    answer.current = current
    active = (*session.kept_parts(), part(query))
    hard = session.solve(SolveRequest(parts=active, near=current))
    stats.add(hard)
    alternative = None
    if hard.plan is not None:
        answer.outcome = Outcome.ALTERNATIVE
        answer.alternative = Alternative(
            compare(hard.plan.cost, current.cost, session.options.objective), hard.plan.cost, hard.plan
        )
        alternative = hard.plan
    elif hard.status == Status.UNSATISFIABLE:
        answer.outcome = Outcome.NECESSARY
        relevant = query.kind.relevant
        seen = None  # the revised current plan is a plan of the relaxed program too
        if query.kind.family in (Family.WAIT, Family.CHARGE):
            revised = revise(current, query)
            if revised is not None:
                fixed = session.solve(SolveRequest(relevant, active, fixed=revised))
                stats.add(fixed)
                answer.counterfactuals.append(
                    Counterfactual(ProgramKind.CURRENT_PLAN, fixed.violations, fixed.plan, fixed.proven)
                )
                seen = fixed if fixed.found else None
        answer.counterfactuals += _minimal_sets(session, relevant, active, ProgramKind.ANY_PLAN, stats, query, seen)
    answer.explanation = narrate(answer, query, session.options)
    return answer, alternative


def _explain_unsat(session: Asked, answer: Answer, stats: Stats) -> None:
    active = tuple(session.kept_parts())
    hard = session.solve(SolveRequest(parts=active))
    stats.add(hard)
    if hard.found:
        answer.outcome, answer.solution = Outcome.SOLVABLE, hard.plan
    elif hard.status == Status.UNSATISFIABLE:
        answer.outcome = Outcome.NO_SOLUTION
        answer.counterfactuals += _minimal_sets(
            session, ALL_RELEVANT - {Group.OBSTACLE}, active, ProgramKind.OBSTACLES_HARD, stats, None
        )
        answer.counterfactuals += _minimal_sets(
            session, frozenset({Group.OBSTACLE}), active, ProgramKind.OBSTACLES_ONLY, stats, None
        )


def _minimal_sets(
    session: Asked,
    relaxed: frozenset[Group],
    active: tuple[QueryPart, ...],
    program: ProgramKind,
    stats: Stats,
    query: Query | None,
    seen: SolveResult | None = None,
) -> list[Counterfactual]:
    """Up to ``ties`` distinct violation sets of the optimal answers (equal penalty and plan
    cost), most informative first; one solver call. ``seen``: a plan of the program known already."""
    result = session.solve(SolveRequest(relaxed, active, ties=session.options.ties, seen=seen))
    stats.add(result)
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
