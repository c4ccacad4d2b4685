"""A foil plan (SEMANTICS.md section 6, QF1): "why not plan FILE".

The foil is read in any plan format (formats/plans.py) and goes through the independent checker
(mmapf_ql/check.py) and the kept constraints: ``invalid``, with every violation found (the
counterfactual of program ``foil-plan``), or ``valid``, the foil itself as the alternative,
compared with the current plan by the objective, and how far it is from Π's optimum. It changes
nothing in the session.
"""

from __future__ import annotations

from typing import Protocol

from mmapf_ql.engine.answer import Alternative, Answer, Counterfactual, Gap
from mmapf_ql.engine.applies import breaks, keeps
from mmapf_ql.engine.explain import compare
from mmapf_ql.engine.narrate import cost_change, stopped_at
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.model import Instance, Plan
from mmapf_ql.query.ast import Query
from mmapf_ql.query.printer import print_query
from mmapf_ql.solver import SolveResult
from mmapf_ql.vocabulary import Comparison, Objective, Outcome, ProgramKind
from mmapf_ql.wording import describe_violations, join_clauses


class Foiled(Protocol):
    """What the foil's check needs of the session (engine/session.py's Session)."""

    instance: Instance
    options: SessionOptions

    @property
    def constraints(self) -> tuple[Query, ...]: ...

    def require_plan(self) -> Plan: ...

    def optimum(self) -> SolveResult: ...


def explain(session: Foiled, query: Query, foil: Plan) -> Answer:
    instance, options = session.instance, session.options
    answer = Answer(print_query(query), query.type, Outcome.UNKNOWN, at_goal=instance.at_goal)
    current = session.require_plan()
    answer.current = current
    found = breaks(instance, foil, session.constraints)
    if found:
        answer.outcome = Outcome.INVALID
        answer.counterfactuals.append(Counterfactual(ProgramKind.FOIL_PLAN, tuple(found), foil))
    else:
        answer.outcome = Outcome.VALID
        answer.alternative = Alternative(compare(foil.cost, current.cost, options.objective), foil.cost, foil)
        best = session.optimum()  # how far the foil is from the best plan (solved once per session)
        if best.optimal and best.plan is not None:
            answer.foil_optimum = best.plan.cost.key(options.objective)[0]
        else:  # valid and compared with the current plan: proven; its distance from the optimum is not
            answer.stats.optimal, answer.stats.stopped = False, best.stopped
            upper = best.plan.cost.key(options.objective)[0] if best.plan is not None else None
            answer.gap = Gap(_record_level(options.objective), best.bound or 0, upper)
    answer.explanation = narrate(answer, session)
    return answer


def _record_level(objective: Objective) -> str:
    return "sum_of_costs" if objective == Objective.SOC else "makespan"


MOST_NAMED = 8
"""The violations of an invalid foil the words name (the record lists every one)."""


def _level(objective: Objective) -> str:
    return "sum of costs" if objective == Objective.SOC else "makespan"


def narrate(answer: Answer, session: Foiled) -> str:
    options = session.options
    name = answer.query.removeprefix("why not plan ").strip()
    if answer.outcome == Outcome.INVALID:
        cf = answer.counterfactuals[0]
        kept = [q for q in session.constraints if not keeps(q, cf.plan, session.instance)] if cf.plan else []
        shown = [v for v in cf.violations if v.constraint != "assumption"]
        words = describe_violations(tuple(shown[:MOST_NAMED]))
        if len(shown) > MOST_NAMED:
            words += f", and {len(shown) - MOST_NAMED} more (the record lists them all)"
        if kept:
            denials = [f"'agent {q.agent} {q.kind.denial.format(**q.words())}'" for q in kept]
            words = join_clauses([w for w in (words, f"it breaks the kept {join_clauses(denials)}") if w])
        return f"The plan {name} is not a plan of this instance: {words}."
    alt, current = answer.alternative, answer.current
    assert alt is not None and current is not None
    quality = {Comparison.BETTER: "better than", Comparison.SAME: "as good as", Comparison.WORSE: "worse than"}[
        alt.comparison
    ]
    change = cost_change(alt.cost, current.cost, options.objective)
    text = f"The plan {name} is valid, and {quality} the current plan{f' ({change})' if change else ''}."
    level = _level(options.objective)
    mine = alt.cost.key(options.objective)[0]
    if answer.foil_optimum is not None:
        over = mine - answer.foil_optimum
        text += (
            f" It is optimal: no plan has a {level} below {mine}."
            if over == 0
            else f" It is {over} above the best possible {level} ({answer.foil_optimum})."
        )
    elif answer.gap is not None:
        bound = answer.gap.lower
        text += (
            f" How far it is from the best plan is not proven (the search stopped at {stopped_at(answer, options)}): "
            f"no plan has a {level} below {bound}, so it is at most {mine - bound} above it."
        )
    return text
