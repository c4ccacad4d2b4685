"""Where an agent can be, and when: a window per vertex, for plans of a given length.

An agent can be at x at time T only if it can get there from its start by T and, while it must
reach its goal, can still get there by the end of its plan (slow edges count 2; obstacles are
passable where they are relaxed). Other agents and batteries are ignored, so a window never
cuts off a plan the program allows.
"""

from __future__ import annotations

import bisect

from mmapf_ql import interrupt
from mmapf_ql.geometry.graph import UNREACHABLE, Graph
from mmapf_ql.model import Agent, Name
from mmapf_ql.restriction import NONE, Restriction

Span = tuple[int, int]
"""The earliest and the latest time an agent may stand on a vertex."""


class Windows:
    def __init__(self, graph: Graph):
        self.graph = graph
        self._orders: dict[tuple, list] = {}

    def of(
        self, agent: Agent, cap: int, crossings: int | None = 0, to_goal: bool = True, restriction: Restriction = NONE
    ) -> dict[Name, Span]:
        """Per vertex, the times the agent may stand there in a plan of length at most ``cap``
        (that ends on its goal, if ``to_goal``) on at most ``crossings`` obstacle cells."""
        if restriction.longest is not None:
            cap = min(cap, restriction.longest)
        order = self._slack_order(agent, crossings, to_goal, restriction)
        cells = order[: bisect.bisect_right(order, (cap, UNREACHABLE))]
        spans = {v: (early, cap - late) for _, _, v, early, late in cells}
        if restriction.forced:
            spans = self._forced(agent, cap, crossings, to_goal, restriction, spans)
        return spans

    def _forced(
        self, agent: Agent, cap: int, crossings: int | None, to_goal: bool, r: Restriction, spans: dict[Name, Span]
    ) -> dict[Name, Span]:
        """The spans a plan that does what the restriction forces leaves: with every place p it
        must pass, a vertex v is on its way before p (from the start to v to p, and on to the
        goal) or after it (to p, then to v), and at a time each of those allows; where it must be
        at p at s, before means by s less the way from v to p, after means from s plus the way
        back. A vertex neither allows is left out. Each place alone prunes soundly, so all do."""
        g = self.graph
        start = g.distances(agent.start, crossings=crossings, restriction=r)
        goal = g.distances(agent.goal, reverse=True, crossings=crossings, restriction=r) if to_goal else {}
        rest = (lambda v: goal.get(v, UNREACHABLE)) if to_goal else (lambda v: 0)
        out = dict(spans)
        for p in sorted(r.places, key=str):
            to_p = g.distances(p, reverse=True, crossings=crossings, restriction=r)  # v -> p
            from_p = g.distances(p, crossings=crossings, restriction=r)  # p -> v
            times = [s for s, x in r.present if x == p]
            at = times[0] if len(times) == 1 else None  # it is at p at that time (else: at some time)
            reached = start.get(p, UNREACHABLE) if at is None else max(at, start.get(p, UNREACHABLE))
            pruned = {}
            for v, (lo, hi) in out.items():
                before = (
                    lo,
                    min(hi, cap - to_p.get(v, UNREACHABLE) - rest(p) if at is None else at - to_p.get(v, UNREACHABLE)),
                )
                after = (max(lo, reached + from_p.get(v, UNREACHABLE)), hi)
                kept = [b for b in (before, after) if b[0] <= b[1]]
                if kept:
                    pruned[v] = (min(b[0] for b in kept), max(b[1] for b in kept))
            out = pruned
        return out

    def _slack_order(self, agent: Agent, crossings: int | None, to_goal: bool, restriction: Restriction) -> list:
        """The vertices the agent can reach, by the shortest plan through them (start to there to
        goal, or start to there): a window for any cap is a prefix, so a real floor's windows cost
        what they hold, not the floor's size."""
        key = (agent, crossings, to_goal, restriction.vertices, restriction.edges)
        if key not in self._orders:
            interrupt.check()
            early = self.graph.distances(agent.start, crossings=crossings, restriction=restriction)
            late = (
                self.graph.distances(agent.goal, reverse=True, crossings=crossings, restriction=restriction)
                if to_goal
                else {}
            )
            order = []
            for i, (v, d) in enumerate(early.items()):
                rest = late.get(v, UNREACHABLE) if to_goal else 0
                if rest < UNREACHABLE:
                    order.append((d + rest, i, v, d, rest))
            order.sort()
            self._orders[key] = order
        return self._orders[key]
