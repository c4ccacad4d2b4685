"""The query instances the paper's experiments ask about a plan (Section 6): every agent with
every wait, charge, visited place and move of its plan, and the QP1/QC4 bounds from the plan."""

from __future__ import annotations

from collections.abc import Iterator

from mmapf_ql.model import INTRANSIT, Plan
from mmapf_ql.query.ast import Query
from mmapf_ql.vocabulary import QueryId


def query_instances(plan: Plan) -> Iterator[Query]:
    for p in plan:
        a = p.agent
        waits = list(plan.waits(a))
        for x in dict.fromkeys(x for _, x in waits):
            yield Query(QueryId.QW1, a, x)
        for t, x in waits:
            yield Query(QueryId.QW2, a, x, time=t)
            run = 1
            while (t + run, x) in waits:
                run += 1
            yield Query(QueryId.QW3, a, x, time=t, count=run)
            yield Query(QueryId.QW4, a, x, time=t, count=run)
        for x in dict.fromkeys(p.path[t] for t in p.charges):
            yield Query(QueryId.QC1, a, x)
        for t in p.charges:
            yield Query(QueryId.QC2, a, time=t)
            yield Query(QueryId.QC3, a, p.path[t], time=t)
        if p.charges:
            yield Query(QueryId.QC4, a, count=len(p.charges))
        yield Query(QueryId.QP1, a, count=p.length)
        for x in dict.fromkeys(x for x in p.path if x != INTRANSIT):
            yield Query(QueryId.QP2, a, x)
        for t, x in enumerate(p.path):
            if x != INTRANSIT:
                yield Query(QueryId.QP3, a, x, time=t)
        moves = list(plan.moves(a))
        for x, y in dict.fromkeys((x, y) for _, x, y in moves):
            yield Query(QueryId.QP4, a, x, y)
        for t, x, y in moves:
            yield Query(QueryId.QP5, a, x, y, time=t)
