"""A plan's events as questions: the waits, charges and detours an operator asks about.

Every wait is a QW2, a run of two or more waits at one place also a QW3 for the whole run; every
charge a QC3, an agent that charges more than once also a QC4 at its number of charges; an agent
whose plan is longer than its shortest tour (``geometry.tour_lengths``) a QP1 at its length.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

from mmapf_ql.geometry import tour_lengths
from mmapf_ql.model import Instance, Name, Plan
from mmapf_ql.query.ast import Query
from mmapf_ql.query.printer import print_query
from mmapf_ql.vocabulary import QueryId

WAIT, WAITS, CHARGE, CHARGES, DETOUR = QueryId.QW2, QueryId.QW3, QueryId.QC3, QueryId.QC4, QueryId.QP1
"""The query type each event is asked as."""
EVENTS = {WAIT: "wait", WAITS: "waits in a row", CHARGE: "charge", CHARGES: "charges", DETOUR: "detour"}
"""Each event's name in the report."""


@dataclass(frozen=True)
class Question:
    index: int  # its place in the report: the output's order
    query: Query

    @property
    def event(self) -> str:
        """The event's name, or a script's question's type (``report --script``: QR1, QM-QW1, ...)."""
        return EVENTS.get(self.query.type) or self.query.type_id

    @property
    def text(self) -> str:
        """The canonical sentence: the answer record's ``query``, which names the question in
        the JSON lines (no two questions of a report share it)."""
        return print_query(self.query)


def questions(
    instance: Instance, plan: Plan, agents: Collection[Name] = (), types: Collection[str] = ()
) -> tuple[Question, ...]:
    """The plan's events as questions, agent by agent in the instance's order, each agent's in
    time order; ``agents`` and ``types`` (query type ids) keep only those, when given."""
    tours = tour_lengths(instance, frozenset())
    found: list[Query] = []
    for p in plan:
        if agents and p.agent not in agents:
            continue
        waits = list(plan.waits(p.agent))
        for t, x in waits:
            found.append(Query(WAIT, p.agent, x, time=t))
            run = 1
            while (t + run, x) in waits:
                run += 1
            if run > 1 and (t - 1, x) not in waits:
                found.append(Query(WAITS, p.agent, x, time=t, count=run))
        found += [Query(CHARGE, p.agent, p.path[t], time=t) for t in p.charges]
        if len(p.charges) > 1:
            found.append(Query(CHARGES, p.agent, count=len(p.charges)))
        if p.length > tours[p.agent]:
            found.append(Query(DETOUR, p.agent, count=p.length))
    kept = [q for q in found if not types or q.type in types]
    return tuple(Question(i, q) for i, q in enumerate(kept))


def asked(events: tuple[Question, ...], queries: list[Query]) -> tuple[Question, ...]:
    """The events, then a script's questions (``report --script``), numbered on; a question the
    events ask already is asked once."""
    seen = {q.query for q in events}
    extra = [q for q in dict.fromkeys(queries) if q not in seen]
    return events + tuple(Question(len(events) + i, q) for i, q in enumerate(extra))
