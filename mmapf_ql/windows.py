"""Reachability windows: where an agent can possibly be at each time (the main speed lever).

An agent can be at x at time T only if it can get there from its start by T and, unless the
goal is relaxed, can still reach its goal by the horizon; slow edges count 2. With obstacles
relaxed, obstacles are passable. Other agents and batteries are ignored, so the window never
cuts off a plan the program allows.
"""

from __future__ import annotations

import heapq
import itertools

from mmapf_ql.model import Instance, Name

UNREACHABLE = 1 << 30


def distances(instance: Instance, source: Name, passable, reverse: bool = False) -> dict[Name, int]:
    """Dijkstra over the edges (or the reversed edges) with slow edges weighing 2."""
    adjacency: dict[Name, list[tuple[Name, int]]] = {v: [] for v in instance.vertices}
    for e in instance.edges:
        a, b = (e.dst, e.src) if reverse else (e.src, e.dst)
        adjacency[a].append((b, 2 if e.slow else 1))
    dist = {source: 0}
    queue = [(0, 0, source)]
    counter = 0
    while queue:
        d, _, v = heapq.heappop(queue)
        if d > dist.get(v, UNREACHABLE):
            continue
        for w, cost in adjacency[v]:
            if passable(w) and d + cost < dist.get(w, UNREACHABLE):
                dist[w] = d + cost
                counter += 1
                heapq.heappush(queue, (d + cost, counter, w))
    return dist


def _passable(instance: Instance, relaxed: frozenset[str]):
    if "obstacle" in relaxed:
        return lambda v: True
    return lambda v: v not in instance.obstacles


def tour_lengths(instance: Instance, relaxed: frozenset[str], waypoints: bool = True) -> dict[Name, int]:
    """Per agent, the shortest walk from its start (through all its waypoints, in the best
    order, if ``waypoints``) to its goal: no plan that reaches its goal (and visits its
    waypoints) is shorter. Obstacles count as passable when they are relaxed."""
    passable = _passable(instance, relaxed)
    out: dict[Name, int] = {}
    for agent in instance.agents:
        stops = list(dict.fromkeys(agent.waypoints)) if waypoints else []
        points = [agent.start, *stops, agent.goal]
        dist = {p: distances(instance, p, passable) for p in points}
        far = lambda a, b: dist[a].get(b, UNREACHABLE)  # noqa: E731
        if len(stops) <= 6:
            best = min((sum(far(a, b) for a, b in zip((agent.start, *order), (*order, agent.goal)))
                        for order in itertools.permutations(stops)), default=far(agent.start, agent.goal))
        else:  # too many orders to try: the farthest single detour is still a bound
            best = max([far(agent.start, agent.goal)] + [far(agent.start, w) + far(w, agent.goal) for w in stops])
        out[agent.id] = min(best, UNREACHABLE)
    return out


def windows(instance: Instance, relaxed: frozenset[str],
            lengths: dict[Name, int] | None = None) -> dict[Name, dict[Name, tuple[int, int]]]:
    """Per agent, per vertex, the time interval [earliest, latest] it may stand there; an agent
    in ``lengths`` has a plan no longer than that (a cost bound, see engine/bounded.py)."""
    passable = _passable(instance, relaxed)
    out: dict[Name, dict[Name, tuple[int, int]]] = {}
    for agent in instance.agents:
        early = distances(instance, agent.start, passable)
        late = None if "goal" in relaxed else distances(instance, agent.goal, passable, reverse=True)
        end = min(instance.horizon, (lengths or {}).get(agent.id, instance.horizon))
        spans = {}
        for v, d in early.items():
            last = end if late is None else end - late.get(v, UNREACHABLE)
            if d <= last:
                spans[v] = (d, last)
        out[agent.id] = spans
    return out
