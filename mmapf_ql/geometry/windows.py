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
        return {v: (early, cap - late) for _, _, v, early, late in cells}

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
