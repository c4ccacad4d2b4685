"""The query instances the paper's experiments ask about a plan (Section 6): every agent with
every wait, charge, visited place and move of its plan, and the QP1/QC4 bounds from the plan."""

from __future__ import annotations

from collections.abc import Iterator

from mmapf_ql.model import INTRANSIT, Instance, Plan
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


def foil_instances(plan: Plan, instance: Instance) -> Iterator[Query]:
    """Each of ``_foils``' questions once."""
    yield from dict.fromkeys(_foils(plan, instance))


def _foils(plan: Plan, instance: Instance) -> Iterator[Query]:
    """SEMANTICS.md 6's questions about a plan, for every agent: a cell next to its path that it
    does not visit (QN1, QR1 against a visited one), a visited cell at another time (QN2), a wait
    it does not make (QN3, QN4), a station it does not charge at (QN5, QR4), an edge it does not
    take (QN6, QR2), a wait it makes rather than a move (QR3), an earlier arrival (QR5) and its
    path with one step changed (QF2). For the property tests and the benchmark's question sets."""
    for p in plan:
        a, path = p.agent, p.path
        cells = [x for x in path if x != INTRANSIT]
        seen = set(cells)
        near = list(
            dict.fromkeys(
                e.dst
                for x in cells
                for e in instance.successors.get(x, ())
                if e.dst not in seen and e.dst not in instance.obstacles
            )
        )
        for y in near[:2]:
            yield Query(QueryId.QN1, a, y)
            yield Query(QueryId.QR1, a, cells[len(cells) // 2], foil=y)
        for t, x in enumerate(path):
            if x != INTRANSIT and path.count(x) == 1 and 0 < t < len(path) - 1:
                yield Query(QueryId.QN2, a, x, time=t + 1)
                break
        waits = list(plan.waits(a))
        for x in cells[1:-1]:
            if all(w != x for _, w in waits):
                yield Query(QueryId.QN3, a, x)
                yield Query(QueryId.QN4, a, x, time=cells.index(x))
                break
        charged = {path[t] for t in p.charges}
        for s in sorted(instance.charging - charged, key=str)[:1]:
            yield Query(QueryId.QN5, a, s)
            for t in p.charges[:1]:
                yield Query(QueryId.QR4, a, path[t], foil=s)
        moves = list(plan.moves(a))
        taken = {(x, y) for _, x, y in moves}
        for _, x, y in moves[:1]:
            others = [e.dst for e in instance.successors.get(x, ()) if e.dst != y and e.dst not in instance.obstacles]
            for z in others[:1]:
                yield Query(QueryId.QN6, a, x, z)
                yield Query(QueryId.QR2, a, x, y, foil=z)
        for x in cells:
            off = [
                e.dst
                for e in instance.successors.get(x, ())
                if (x, e.dst) not in taken and e.dst not in instance.obstacles
            ]
            if off:
                yield Query(QueryId.QN6, a, x, off[0])
                break
        for t, x in waits[:1] or [(0, path[0])]:  # a wait it makes, or its start (it need not wait there)
            for y in [e.dst for e in instance.successors.get(x, ()) if e.dst not in instance.obstacles][:1]:
                yield Query(QueryId.QR3, a, x, time=t, foil=y)
        if p.length > 0:
            yield Query(QueryId.QR5, a, count=p.length, foil=p.length - 1)
        if len(cells) > 2:
            steps = list(path[: min(len(path), 4)])
            if INTRANSIT not in steps:
                nbrs = [
                    e.dst
                    for e in instance.successors.get(steps[0], ())
                    if e.dst != steps[1] and not e.slow and e.dst not in instance.obstacles
                ]
                if nbrs:
                    yield Query(QueryId.QF2, a, path=(steps[0], nbrs[0]))
                yield Query(QueryId.QF2, a, path=(steps[0], steps[0], *steps[1:3]))
