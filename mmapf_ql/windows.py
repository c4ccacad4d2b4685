"""Reachability windows: where an agent can possibly be at each time (the main speed lever).

An agent can be at x at time T only if it can get there from its start by T and, unless the
goal is relaxed, can still reach its goal by the horizon; slow edges count 2. With obstacles
relaxed, obstacles are passable. Other agents and batteries are ignored, so the window never
cuts off a plan the program allows.
"""

from __future__ import annotations

import heapq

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


def windows(instance: Instance, relaxed: frozenset[str]) -> dict[Name, dict[Name, tuple[int, int]]]:
    """Per agent, per vertex, the time interval [earliest, latest] it may stand there."""
    through_obstacles = "obstacle" in relaxed
    passable = (lambda v: True) if through_obstacles else (lambda v: v not in instance.obstacles)
    out: dict[Name, dict[Name, tuple[int, int]]] = {}
    for agent in instance.agents:
        early = distances(instance, agent.start, passable)
        late = None if "goal" in relaxed else distances(instance, agent.goal, passable, reverse=True)
        spans = {}
        for v, d in early.items():
            last = instance.horizon if late is None else instance.horizon - late.get(v, UNREACHABLE)
            if d <= last:
                spans[v] = (d, last)
        out[agent.id] = spans
    return out
