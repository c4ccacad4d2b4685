"""What-if questions (SEMANTICS.md section 6, WI1-WI8): a change of the instance, not of the plan.

``apply`` makes the changed instance; ``answer`` says what the change does to the current plan:
``unchanged`` (the plan is valid on the changed floor and no plan there is better), ``replanned``
(the changed floor's optimum, compared with the current plan, and what the current plan breaks
there) or ``no-solution`` (QU's explanation of the changed floor, with the obstacles to remove).
The session keeps the change like an assumption (engine/session.py): later questions are asked
about the changed floor, ``undo`` takes it back, snapshots list it.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Protocol

from mmapf_ql.engine.answer import Alternative, Answer, Counterfactual, Gap
from mmapf_ql.engine.applies import breaks
from mmapf_ql.engine.explain import HARD_SHARE, compare, explain_no_solution
from mmapf_ql.engine.narrate import cost_change, gap_sentence, no_solution, stopped_at
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.request import SolveRequest
from mmapf_ql.errors import InputError
from mmapf_ql.formats.validate import validate
from mmapf_ql.geometry import among
from mmapf_ql.model import NORMAL, SLOW, Agent, Instance, Name, Plan
from mmapf_ql.query.ast import Query, given
from mmapf_ql.query.printer import print_query
from mmapf_ql.query.types import QUERY_TYPES
from mmapf_ql.solver import QueryPart, SolveResult
from mmapf_ql.vocabulary import Comparison, Objective, Outcome, ProgramKind, QueryId, Status
from mmapf_ql.wording import describe_violations


class Changed(Protocol):
    """What ``answer`` needs of the session, on the changed floor (engine/session.py's Session)."""

    instance: Instance
    options: SessionOptions

    @property
    def constraints(self) -> tuple[Query, ...]: ...

    def kept_parts(self) -> list[QueryPart]: ...

    def solve(self, request: SolveRequest) -> SolveResult: ...

    def found_optimum(self, result: SolveResult) -> None: ...


KINDS = {  # the record's change.kind, by type
    QueryId.WI1: "block",
    QueryId.WI2: "free",
    QueryId.WI3: "add-station",
    QueryId.WI4: "remove-station",
    QueryId.WI5: "edge-mode",
    QueryId.WI6: "agent",
    QueryId.WI7: "remove-agent",
    QueryId.WI8: "horizon",
}


def change_record(query: Query) -> dict:
    """The record's ``change`` (SEMANTICS.md 6): the type, what kind of change, and its arguments."""
    out: dict = {"type": str(query.type), "kind": KINDS[query.type], "text": print_query(query)}
    for field in QUERY_TYPES[query.type].fields:
        value = getattr(query, field)
        if value is not None:
            out["mode" if query.type == QueryId.WI5 and field == "what" else field] = value
    if query.type == QueryId.WI6 and query.what == "battery":
        out["battery"] = out.pop("count")
    if query.type == QueryId.WI8:
        out["horizon"] = out.pop("count")
    return out


def _edges(instance: Instance, x: Name, y: Name, mode: str):
    """The edge (x, y), and (y, x) where it exists, in ``mode``; every other edge as it was."""
    return tuple(replace(e, mode=mode) if {e.src, e.dst} == {x, y} else e for e in instance.edges)


def _agent(agent: Agent, query: Query) -> Agent:
    match query.what:
        case "start":
            return replace(agent, start=given(query.place))
        case "goal":
            return replace(agent, goal=given(query.place))
        case "battery":
            return replace(agent, battery=given(query.count))
        case "waypoint":
            return replace(agent, waypoints=tuple(dict.fromkeys((*agent.waypoints, given(query.place)))))
        case "no-waypoint":
            return replace(agent, waypoints=tuple(w for w in agent.waypoints if w != query.place))
    raise InputError(f"unknown change of an agent: {query.what}")


def apply(instance: Instance, query: Query) -> Instance:
    """The instance the change makes, checked as every loaded instance is (formats/validate.py).
    A change of the agents keeps the floor's geometry (its distances are the floor's)."""
    x = query.place
    match query.type:
        case QueryId.WI1:
            changed = replace(instance, obstacles=instance.obstacles | {given(x)})
        case QueryId.WI2:
            changed = replace(instance, obstacles=instance.obstacles - {given(x)})
        case QueryId.WI3:
            changed = replace(instance, charging=instance.charging | {given(x)})
        case QueryId.WI4:
            changed = replace(instance, charging=instance.charging - {given(x)})
        case QueryId.WI5:
            mode = SLOW if query.what == "slow" else NORMAL
            changed = replace(instance, edges=_edges(instance, given(x), given(query.to), mode))
        case QueryId.WI6:
            agents = tuple(_agent(a, query) if a.id == query.agent else a for a in instance.agents)
            changed = among(instance, agents)
        case QueryId.WI7:
            changed = among(instance, tuple(a for a in instance.agents if a.id != query.agent))
        case QueryId.WI8:
            changed = instance.with_horizon(given(query.count))
        case _:
            raise InputError(f"not a what-if change: {print_query(query)}")
    return validate(changed)


def restricting(before: Instance, query: Query) -> bool:
    """Whether every plan of the changed instance is a plan of the instance before: then its
    optimum costs at least the old one, and a plan that was optimal and is still valid stays
    optimal (a block, a station removed, a waypoint added, a smaller battery or horizon)."""
    match query.type:
        case QueryId.WI1 | QueryId.WI4:
            return True
        case QueryId.WI6 if query.what == "waypoint":
            return True
        case QueryId.WI6 if query.what == "battery":
            return given(query.count) <= before.agent(given(query.agent)).battery
        case QueryId.WI8:
            return given(query.count) <= before.horizon
    return False


def carried_over(plan: Plan | None, query: Query) -> Plan | None:
    """The current plan on the changed floor: without a removed agent (its plan is gone with it,
    the others' stay), else as it was."""
    if plan is None or query.type != QueryId.WI7:
        return plan
    return Plan(tuple(p for p in plan if p.agent != query.agent))


def stands_on_obstacles(instance: Instance) -> list[Agent]:
    """The agents that start on an obstacle or must reach one (goal, waypoint): no plan keeps them."""
    return [a for a in instance.agents if {a.start, a.goal, *a.waypoints} & instance.obstacles]


def answer(
    session: Changed, query: Query, before: Plan | None, was_optimal: bool, before_instance: Instance
) -> tuple[Answer, Plan | None, Status]:
    """The what-if's answer on the changed floor (the session's instance now), the plan that is
    current after it and how that plan came about."""
    instance = session.instance
    record = Answer(print_query(query), query.type, Outcome.UNKNOWN, at_goal=instance.at_goal)
    record.change = change_record(query)
    current = carried_over(before, query)
    record.current = current
    kept = session.kept_parts()
    broken = breaks(instance, current, session.constraints) if current is not None else None
    same_floor = instance == before_instance
    if current is not None and not broken and was_optimal and (restricting(before_instance, query) or same_floor):
        record.outcome = Outcome.UNCHANGED  # proven without a search: nothing on the new floor is cheaper
        record.explanation = narrate(record, query, session.options, same_floor)
        return record, current, Status.OPTIMAL
    objective = session.options.objective
    if stands_on_obstacles(instance):
        result = SolveResult(Status.UNSATISFIABLE)
    else:
        result = session.solve(SolveRequest(parts=tuple(kept), near=current, share=HARD_SHARE))
        record.stats.add(result)
        session.found_optimum(result)  # the next question's lower bound, not solved again
    if not result.proven and result.bound is not None:
        upper = result.plan.cost.key(objective)[0] if result.plan is not None else None
        record.gap = Gap("sum_of_costs" if objective == Objective.SOC else "makespan", result.bound, upper)
    plan, status = current, Status.OPTIMAL
    if result.status == Status.UNSATISFIABLE:
        record.outcome = Outcome.NO_SOLUTION
        explain_no_solution(session, record, tuple(kept))
        plan, status = None, Status.UNSATISFIABLE
    elif (
        current is not None
        and not broken
        and (result.plan is None or result.plan.cost.key(objective) >= current.cost.key(objective))
    ):
        record.outcome = Outcome.UNCHANGED
        status = Status.OPTIMAL if result.optimal else Status.FEASIBLE
    elif result.plan is not None:
        record.outcome = Outcome.REPLANNED
        comparison = compare(result.plan.cost, current.cost, objective) if current is not None else Comparison.BETTER
        record.alternative = Alternative(comparison, result.plan.cost, result.plan)
        record.comparison_proven = result.optimal or comparison == Comparison.BETTER
        if current is not None:
            record.counterfactuals.append(Counterfactual(ProgramKind.CURRENT_PLAN, tuple(broken or ()), current))
        plan, status = result.plan, result.status
    else:  # neither a plan nor a proof that there is none
        plan, status = None, Status.UNKNOWN
    record.explanation = narrate(record, query, session.options, same_floor)
    return record, plan, status


# ---- words ---------------------------------------------------------------------------------


def narrate(record: Answer, query: Query, options: SessionOptions, same_floor: bool = False) -> str:
    change = QUERY_TYPES[query.type].denial.format(**query.words())
    subject = f"If {change}"
    nothing = f" ({change} already: nothing changes)" if same_floor else ""
    stopped = stopped_at(record, options)
    match record.outcome:
        case Outcome.UNCHANGED:
            text = f"{subject}, the current plan stays as it is: it is still valid, and no plan is better{nothing}."
            if not record.optimal:
                text = (
                    f"{subject}, the current plan is still valid; no better plan was found before the search "
                    f"stopped at {stopped}, but that none exists is not proven.{gap_sentence(record)}"
                )
            return text
        case Outcome.REPLANNED:
            alt, current = record.alternative, record.current
            assert alt is not None
            cf = record.counterfactuals[0] if record.counterfactuals else None
            if current is None:
                head = f"{subject}, there would be a plan (there is none now)"
            elif cf is not None and cf.violations:
                head = f"{subject}, the current plan would not work: {describe_violations(cf.violations)}"
            else:
                head = f"{subject}, the current plan would still work, but a better one exists"
            change_words = cost_change(alt.cost, current.cost, options.objective) if current is not None else ""
            quality = {Comparison.BETTER: "better than", Comparison.SAME: "as good as", Comparison.WORSE: "worse than"}[
                alt.comparison
            ]
            tail = (
                f"The best plan there is {quality} the current one{f' ({change_words})' if change_words else ''}; "
                "it is now the current plan."
            )
            if not record.optimal:
                tail += f" That it is the best is not proven (the search stopped at {stopped}).{gap_sentence(record)}"
            return f"{head}. {tail}"
        case Outcome.NO_SOLUTION:
            return f"{subject}, the instance would have no solution. {no_solution(record, stopped)}"
    return (
        f"{subject}: no plan was found before the search stopped at {stopped}, and that none exists is "
        f"not proven; there is no current plan now ('undo' takes the change back).{gap_sentence(record)}"
    )
