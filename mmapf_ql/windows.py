"""Where an agent can be and when: the distances behind the windows, the plan-length bounds and
the encoding's redundant constraints.

An agent can be at x at time T only if it can get there from its start by T and, while it must
reach its goal, can still get there by the end of its plan; slow edges count 2. Where obstacles
are relaxed they are passable. Other agents and batteries are ignored, so a window never cuts
off a plan the program allows. The same distances give the shortest tours (lower bounds on
every plan length), the waypoint legs, and, with the battery but still without time, how far an
agent gets between charges.

A ``Geometry`` holds one instance's distances, computed once: on a real floor (thousands of
cells, tens of agents) every program of a session asks for them again.
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Iterable
from dataclasses import dataclass
from functools import lru_cache

from mmapf_ql.model import Agent, Instance, Name
from mmapf_ql.vocabulary import Group

UNREACHABLE = 1 << 30


@dataclass(frozen=True)
class Restriction:
    """What an agent's hard query constraints rule out before any solving (``never visits x``,
    ``never moves from x to y``, ``a plan shorter than l``, ``not at x at s``): its windows and
    bounds leave them out."""

    vertices: frozenset[Name] = frozenset()
    edges: frozenset[tuple[Name, Name]] = frozenset()
    longest: int | None = None
    absent: frozenset[tuple[int, Name]] = frozenset()  # (s, x): not at x at time s

    def __and__(self, other: Restriction) -> Restriction:
        longest = min((x for x in (self.longest, other.longest) if x is not None), default=None)
        return Restriction(
            self.vertices | other.vertices, self.edges | other.edges, longest, self.absent | other.absent
        )


NONE = Restriction()
Span = tuple[int, int]  # the earliest and the latest time an agent may stand on a vertex


class Geometry:
    """One instance's graph as adjacency lists, and its distances (cached)."""

    def __init__(self, instance: Instance):
        self.instance = instance
        self.forward: dict[Name, list[tuple[Name, int]]] = {v: [] for v in instance.vertices}
        self.backward: dict[Name, list[tuple[Name, int]]] = {v: [] for v in instance.vertices}
        for e in instance.edges:
            cost = 2 if e.slow else 1
            self.forward[e.src].append((e.dst, cost))
            self.backward[e.dst].append((e.src, cost))
        self._distances: dict[tuple, dict[Name, int]] = {}
        self._orders: dict[tuple, list] = {}

    def distances(
        self, source: Name, reverse: bool = False, crossings: int | None = 0, restriction: Restriction = NONE
    ) -> dict[Name, int]:
        """Steps from ``source`` along the edges (to it, with ``reverse``) standing on at most
        ``crossings`` obstacle cells (None: any number). Edges cost 1 or 2, so buckets by
        distance (Dial's algorithm) do Dijkstra's work without a heap."""
        key = (source, reverse, crossings, restriction.vertices, restriction.edges)  # not the times
        if key not in self._distances:
            self._distances[key] = self._search(source, reverse, crossings, restriction)
        return self._distances[key]

    def _search(self, source: Name, reverse: bool, crossings: int | None, restriction: Restriction) -> dict[Name, int]:
        if source in restriction.vertices:
            return {}
        adjacency = self.backward if reverse else self.forward
        cut = {(b, a) for a, b in restriction.edges} if reverse else set(restriction.edges)
        if crossings is None or crossings == 0:  # obstacles are plain cells, or walls
            walls = restriction.vertices if crossings is None else restriction.vertices | self.instance.obstacles
            return _dial(source, adjacency, walls, cut)
        return self._layered(source, adjacency, crossings, restriction.vertices, cut)

    def _layered(self, source: Name, adjacency, crossings: int, walls: frozenset[Name], cut) -> dict[Name, int]:
        """Dial's search over (vertex, obstacle cells stood on so far), at most ``crossings``."""
        obstacles = self.instance.obstacles
        start = (source, int(source in obstacles))
        dist = {start: 0}
        buckets: list[list[tuple[Name, int]]] = [[start]]
        d = 0
        while d < len(buckets):
            for state in buckets[d]:
                if dist[state] != d:  # a stale entry: reached sooner
                    continue
                v, used = state
                for w, cost in adjacency[v]:
                    nxt = (w, used + (w in obstacles))
                    if nxt[1] > crossings or w in walls or (v, w) in cut or d + cost >= dist.get(nxt, UNREACHABLE):
                        continue
                    dist[nxt] = d + cost
                    while len(buckets) <= d + cost:
                        buckets.append([])
                    buckets[d + cost].append(nxt)
            d += 1
        out: dict[Name, int] = {}
        for (v, _), steps in dist.items():
            if steps < out.get(v, UNREACHABLE):
                out[v] = steps
        return out

    # ---- tours ---------------------------------------------------------------------------
    def tour(
        self, agent: Agent, crossings: int | None = 0, waypoints: bool = True, restriction: Restriction = NONE
    ) -> int:
        """The shortest walk from the agent's start (through all its waypoints, in the best
        order, if ``waypoints``) to its goal, each leg standing on at most ``crossings`` obstacle
        cells: no plan that reaches its goal (and visits its waypoints) is shorter.
        UNREACHABLE when there is none."""
        stops = list(dict.fromkeys(agent.waypoints)) if waypoints else []
        dist = {p: self.distances(p, crossings=crossings, restriction=restriction) for p in [agent.start, *stops]}
        far = lambda a, b: dist[a].get(b, UNREACHABLE)  # noqa: E731
        if len(stops) <= 6:
            best = min(
                (
                    sum(far(a, b) for a, b in zip((agent.start, *order), (*order, agent.goal), strict=True))
                    for order in itertools.permutations(stops)
                ),
                default=far(agent.start, agent.goal),
            )
        else:  # too many orders to try: the farthest single detour is still a bound
            best = max([far(agent.start, agent.goal)] + [far(agent.start, w) + far(w, agent.goal) for w in stops])
        best = min(best, UNREACHABLE)
        if restriction.longest is not None and best > restriction.longest:
            return UNREACHABLE
        return best

    # ---- windows -------------------------------------------------------------------------
    def window(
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
            early = self.distances(agent.start, crossings=crossings, restriction=restriction)
            late = (
                self.distances(agent.goal, reverse=True, crossings=crossings, restriction=restriction)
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

    def waypoint_legs(self, agent: Agent, among: Iterable[Name]) -> list[tuple[Name, Name, int, int, int]]:
        """(vertex v, waypoint w, to w, ahead, behind) for v in ``among``: standing on v with w
        still to visit, the agent needs ``to w`` more steps to get there and ``ahead`` to go on
        to its goal; having visited w, it took ``behind`` steps to reach v (start to w to v).
        Obstacles are impassable; beyond the horizon is horizon + 1."""
        never = self.instance.horizon + 1
        from_start = self.distances(agent.start)
        to_goal = self.distances(agent.goal, reverse=True)
        out = []
        vertices = list(among)
        for w in dict.fromkeys(agent.waypoints):
            from_w, to_w = self.distances(w), self.distances(w, reverse=True)
            for v in vertices:
                there = to_w.get(v, UNREACHABLE)
                ahead = there + to_goal.get(w, UNREACHABLE)
                behind = from_start.get(w, UNREACHABLE) + from_w.get(v, UNREACHABLE)
                if min(there, behind) < never:
                    out.append((v, w, min(there, never), min(ahead, never), min(behind, never)))
        return out

    def battery_reach(self, agent: Agent, stations: frozenset[Name], crossings: int = 0) -> set[Name]:
        """The vertices ``agent`` can stand on before its battery runs out when it may charge only
        at ``stations`` and stand on at most ``crossings`` obstacle cells (time and other agents
        ignored, so no plan gets farther): the highest level it can arrive with on each vertex,
        after each number of crossings, found by a label-correcting search."""
        instance = self.instance
        best = {(agent.start, 0): agent.battery}
        queue = [(agent.start, 0)]
        while queue:
            x, used = state = queue.pop()
            if best[state] == 0:  # out of battery: it cannot take another step
                continue
            after = instance.max_battery if x in stations else best[state] - 1
            for y, duration in self.forward[x]:
                if duration == 2 and after == 0:  # in transit with 0 is out
                    continue
                reached = (y, used + (y in instance.obstacles))
                arrive = after - (duration - 1)
                if reached[1] <= crossings and arrive > best.get(reached, -1):
                    best[reached] = arrive
                    queue.append(reached)
        return {x for x, _ in best}


def _dial(source: Name, adjacency: dict[Name, list[tuple[Name, int]]], walls, cut) -> dict[Name, int]:
    """Distances with edges of cost 1 and 2: buckets by distance instead of a heap."""
    dist = {source: 0}
    buckets: list[list[Name]] = [[source]]
    d = 0
    while d < len(buckets):
        for v in buckets[d]:
            if dist[v] != d:  # a stale entry: v was reached sooner
                continue
            for w, cost in adjacency[v]:
                if w in walls or (cut and (v, w) in cut):
                    continue
                if d + cost < dist.get(w, UNREACHABLE):
                    dist[w] = d + cost
                    while len(buckets) <= d + cost:
                        buckets.append([])
                    buckets[d + cost].append(w)
        d += 1
    return dist


@lru_cache(maxsize=16)
def geometry(instance: Instance) -> Geometry:
    return Geometry(instance)


def tour_lengths(instance: Instance, relaxed: frozenset[Group], waypoints: bool = True) -> dict[Name, int]:
    """Per agent, its shortest tour (``Geometry.tour``); obstacles passable when relaxed."""
    g = geometry(instance)
    return {a.id: g.tour(a, None if Group.OBSTACLE in relaxed else 0, waypoints) for a in instance.agents}


def battery_reach(instance: Instance, agent: Agent, stations: frozenset[Name], crossings: int = 0) -> set[Name]:
    return geometry(instance).battery_reach(agent, stations, crossings)
