"""Minimal changes (SEMANTICS.md section 6): "what would let agent a <event>".

The fewest changes of the floor among removing an obstacle, making a slow edge normal and adding
a station on a free cell, such that the event's hard constraint (the inner question's) has a plan
no costlier than the current plan: ``none-needed`` (there is one on the floor as it is),
``changes`` (the changes, each as a what-if's record, and the plan on the changed floor) or
``none-found`` (not within ``set change-budget``, default 3).

First the floor as it is (Π_h, by whichever program answers it: the native core on large floors);
then one program on the floor with every change made (encodings/changes.lp), which counts the
changes a plan needs and minimises them above the objective. Its bounds hold every plan no
costlier than the current one: each agent's length is at least its tour on that floor (its query
parts' forced visits counted), and the sum at most the current plan's. So its optimum is exact.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from typing import Protocol

from mmapf_ql.engine.answer import Alternative, Answer, Gap
from mmapf_ql.engine.applies import keeps
from mmapf_ql.engine.bounded.programs import restrictions
from mmapf_ql.engine.context import Cancelled, Context
from mmapf_ql.engine.explain import compare
from mmapf_ql.engine.narrate import cost_change, stopped_at
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.request import SolveRequest, parts
from mmapf_ql.engine.whatif import change_record
from mmapf_ql.formats.validate import validate
from mmapf_ql.geometry import geometry
from mmapf_ql.model import NORMAL, SLOW, Instance, Name, Plan
from mmapf_ql.query.ast import Query
from mmapf_ql.query.printer import print_query
from mmapf_ql.query.semantic import check_query
from mmapf_ql.restriction import NONE
from mmapf_ql.solver import Bounds, ProgramKey, QueryPart, Search, SolveResult
from mmapf_ql.solver.estimate import TooLarge, check_fits
from mmapf_ql.solver.key import Changes
from mmapf_ql.vocabulary import Comparison, Objective, Outcome, QueryId, Status

FLOOR_SHARE = 0.4
"""The share of the question's budget the floor as it is gets (none needed?); the program of
changes takes the rest."""


class Changeable(Protocol):
    """What the search needs of the session (engine/session.py's Session)."""

    instance: Instance
    options: SessionOptions

    def require_plan(self) -> Plan: ...

    def kept_parts(self) -> list[QueryPart]: ...

    def solve(self, request: SolveRequest) -> SolveResult: ...

    def context(self, share: float = 1.0) -> Context: ...


def every_change(instance: Instance) -> tuple[Instance, Changes]:
    """The floor with every change made (no obstacles, every slow edge normal, a station on every
    free cell where a battery can run out within the horizon), and what the floor was."""
    slow = tuple((e.src, e.dst) for e in instance.edges if e.slow)
    drains = any(a.battery <= instance.horizon for a in instance.agents)
    free = frozenset(v for v in instance.vertices if v not in instance.obstacles)
    stations = instance.charging | free if drains else instance.charging
    edges = tuple(replace(e, mode=NORMAL) if e.slow else e for e in instance.edges)
    changed = replace(instance, obstacles=frozenset(), edges=edges, charging=stations)
    return validate(changed), Changes(instance.obstacles, slow, instance.charging)


def changes_of(instance: Instance, plan: Plan) -> list[Query]:
    """The changes a plan of the changed floor needs, as what-if changes: the obstacles it stands
    on, the slow edges it takes in one step, the free cells it charges on."""
    removed: set[Name] = set()
    normal: set[tuple[Name, Name]] = set()
    added: set[Name] = set()
    modes = instance.edge_modes
    for p in plan:
        path = p.path
        removed |= {x for x in path if x in instance.obstacles}
        for x, y in itertools.pairwise(path):
            if x != y and modes.get((x, y)) == SLOW:
                normal.add(min((x, y), (y, x), key=lambda e: (_order(e[0]), _order(e[1]))))
        added |= {path[t] for t in p.charges if 0 <= t < len(path) and path[t] not in instance.charging}
    out = [Query(QueryId.WI2, place=x) for x in sorted(removed, key=_order)]
    out += [
        Query(QueryId.WI5, place=x, to=y, what="normal")
        for x, y in sorted(normal, key=lambda e: (_order(e[0]), _order(e[1])))
    ]
    out += [Query(QueryId.WI3, place=x) for x in sorted(added, key=_order)]
    return out


def _order(name: Name) -> tuple:
    """Numbers before names, each in their own order (cell 6 before cell 11)."""
    return (isinstance(name, str), name if isinstance(name, int) else 0, str(name))


def _bounds(instance: Instance, active, current: Plan, objective: Objective) -> Bounds | None:
    """Bounds that hold every plan no costlier than ``current`` on the changed floor ``instance``;
    None where no plan can be (the agents' tours alone cost more)."""
    first = current.cost.key(objective)[0]
    horizon = instance.horizon
    if objective == Objective.MAKESPAN:
        return Bounds(tuple((a.id, min(horizon, first)) for a in instance.agents))
    found, g = restrictions(active), geometry(instance)
    tours = {a.id: g.tours.charged(a, found.get(a.id, NONE)) for a in instance.agents}
    slack = first - sum(tours.values())
    if slack < 0:
        return None
    return Bounds(tuple((a, min(horizon, d + slack)) for a, d in tours.items()), soc=first)


def explain(session: Changeable, query: Query) -> Answer:
    inner = query.inner
    assert inner is not None  # the parser gives every QM its event
    instance, options = session.instance, session.options
    check_query(query, instance)
    answer = Answer(print_query(query), query.type_id, Outcome.UNKNOWN, at_goal=instance.at_goal)
    answer.changes = []
    current = session.require_plan()
    answer.current = current
    objective = options.objective
    now = current.cost.key(objective)
    active = (*session.kept_parts(), *parts(inner, instance))
    if keeps(inner, current, instance):  # the current plan does it already
        answer.outcome = Outcome.NONE_NEEDED
        answer.alternative = Alternative(Comparison.SAME, current.cost, current)
        answer.explanation = narrate(answer, query, options)
        return answer
    floor = session.solve(SolveRequest(parts=active, near=current, share=FLOOR_SHARE))
    answer.stats.add(floor)
    if floor.plan is not None and floor.plan.cost.key(objective) <= now:
        answer.outcome = Outcome.NONE_NEEDED
        answer.alternative = Alternative(compare(floor.plan.cost, current.cost, objective), floor.plan.cost, floor.plan)
        answer.explanation = narrate(answer, query, options)
        return answer
    result = _fewest(session, instance, active, current)
    answer.stats.add(result)
    if result.plan is not None:
        found = changes_of(instance, result.plan)
        answer.outcome = Outcome.CHANGES if found else Outcome.NONE_NEEDED
        answer.changes = [change_record(c) for c in found]
        comparison = compare(result.plan.cost, current.cost, objective)
        answer.alternative = Alternative(comparison, result.plan.cost, result.plan)
        if not result.optimal:
            answer.gap = Gap("changes", 1 if floor.proven else 0, len(found))
    elif result.status == Status.UNSATISFIABLE:
        answer.outcome = Outcome.NONE_FOUND
    answer.explanation = narrate(answer, query, options)
    return answer


def _fewest(session: Changeable, instance: Instance, active, current: Plan) -> SolveResult:
    """The fewest changes (within the budget) and the best plan with them: one search of the
    program on the floor with every change made."""
    options = session.options
    objective = options.objective
    changed, was = every_change(instance)
    bounds = _bounds(changed, active, current, objective)
    if bounds is None:  # the tours alone, on a floor with every change made, cost more
        return SolveResult(Status.UNSATISFIABLE)
    found = sorted(restrictions(active).items(), key=lambda kv: str(kv[0]))
    key = ProgramKey(objective=objective, bounds=bounds, restrictions=tuple(found), changes=was)
    first, charges = current.cost.key(objective)
    cost = QueryPart("no_costlier" if objective == Objective.SOC else "no_costlier_makespan", (first, charges))
    program_parts = [*active, QueryPart("change_budget", (options.change_budget,)), cost]
    ctx = session.context()
    try:
        check_fits(changed, key, options.memory_mb, ctx.time_left())
    except TooLarge as exc:
        return SolveResult(Status.UNKNOWN, stopped=exc.stop)
    program = ctx.program(key, changed)  # an interruption stops the waiting for its grounding
    result = program.solve(program_parts, Search(near=current, time_limit=ctx.time_left()), ctx.progress, ctx.owner)
    if result.status == Status.INTERRUPTED:  # stopped, not answered: nothing to keep
        raise Cancelled()
    ctx.check()
    return result


# ---- words ---------------------------------------------------------------------------------

_KINDS = "removing obstacles, making slow edges normal or adding stations"


def _change_words(change: dict) -> str:
    match change["type"]:
        case "WI2":
            return f"the obstacle at {change['place']} were removed"
        case "WI5":
            return f"the edge between {change['place']} and {change['to']} were normal"
        case "WI3":
            return f"there were a station at {change['place']}"
    return change["text"]


def narrate(answer: Answer, query: Query, options: SessionOptions) -> str:
    inner = query.inner
    assert inner is not None
    agent = f"agent {query.agent}"
    event = inner.event()
    alt, current = answer.alternative, answer.current
    stopped = stopped_at(answer, options)
    match answer.outcome:
        case Outcome.NONE_NEEDED:
            assert alt is not None and current is not None
            if alt.plan == current:
                return f"Nothing needs to change: the current plan already lets {agent} {event}."
            change = cost_change(alt.cost, current.cost, options.objective)
            quality = "better than" if alt.comparison == Comparison.BETTER else "as good as"
            return (
                f"Nothing needs to change: the floor as it is lets {agent} {event}, with a plan "
                f"{quality} the current one{f' ({change})' if change else ''} (shown)."
            )
        case Outcome.CHANGES:
            assert alt is not None and current is not None
            changes = answer.changes or []
            words = " and ".join(_change_words(c) for c in changes)
            n = len(changes)
            change = cost_change(alt.cost, current.cost, options.objective)
            quality = "better than" if alt.comparison == Comparison.BETTER else "as good as"
            text = (
                f"{agent[0].upper()}{agent[1:]} could {event} if {words}: {n} change{'s' if n != 1 else ''}, "
                f"with a plan {quality} the current one{f' ({change})' if change else ''} (shown)."
            )
            if answer.optimal:
                return text + f" No fewer change{'s' if n != 2 else ''} would do."
            return f"{text} That no fewer would do is not proven (the search stopped at {stopped})."
        case Outcome.NONE_FOUND:
            return (
                f"No {options.change_budget} change{'s' if options.change_budget != 1 else ''} or fewer ({_KINDS}) "
                f"would let {agent} {event} with a plan no costlier than the current one "
                f"(the change budget is {options.change_budget}: 'set change-budget' raises it)."
            )
    return (
        f"No answer: the search stopped at {stopped} before it found changes that would let {agent} "
        f"{event} or proved that none within the budget of {options.change_budget} would."
    )
