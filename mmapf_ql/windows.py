"""Reachability windows and the other distance facts behind the encoding's redundant constraints.

An agent can be at x at time T only if it can get there from its start by T and, unless the
goal is relaxed, can still reach its goal by the horizon; slow edges count 2. With obstacles
relaxed, obstacles are passable. Other agents and batteries are ignored, so the window never
cuts off a plan the program allows. The same distances give the shortest tours, the waypoint
legs, and (with the battery, but still without time) how far an agent gets between charges.
"""

from __future__ import annotations

import heapq
import itertools

from mmapf_ql.model import Agent, Instance, Name

UNREACHABLE = 1 << 30


def steps(instance: Instance, reverse: bool = False) -> dict[Name, list[tuple[Name, int]]]:
    """Per vertex, the vertices one edge away (along the edges, or against them) and the steps
    that edge takes: 2 for a slow one."""
    adjacency: dict[Name, list[tuple[Name, int]]] = {v: [] for v in instance.vertices}
    for e in instance.edges:
        a, b = (e.dst, e.src) if reverse else (e.src, e.dst)
        adjacency[a].append((b, 2 if e.slow else 1))
    return adjacency


def distances(instance: Instance, source: Name, passable, reverse: bool = False) -> dict[Name, int]:
    """Dijkstra over the edges (or the reversed edges) with slow edges weighing 2."""
    adjacency = steps(instance, reverse)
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


def windows(instance: Instance, relaxed: frozenset[str]) -> dict[Name, dict[Name, tuple[int, int]]]:
    """Per agent, per vertex, the time interval [earliest, latest] it may stand there."""
    passable = _passable(instance, relaxed)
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


def waypoint_legs(instance: Instance) -> list[tuple[Name, Name, Name, int, int, int]]:
    """(agent, vertex v, waypoint w, to w, ahead, behind): an agent standing on v that has yet to
    visit w needs ``to w`` more steps to get there and ``ahead`` to go on to its goal; one that
    has visited w took ``behind`` steps to reach v (start to w to v). Obstacles are impassable;
    beyond the horizon is horizon + 1."""
    passable = _passable(instance, frozenset())
    never = instance.horizon + 1
    out = []
    for agent in instance.agents:
        from_start = distances(instance, agent.start, passable)
        to_goal = distances(instance, agent.goal, passable, reverse=True)
        for w in dict.fromkeys(agent.waypoints):
            from_w, to_w = distances(instance, w, passable), distances(instance, w, passable, reverse=True)
            for v in instance.vertices:
                there = to_w.get(v, UNREACHABLE)
                ahead = there + to_goal.get(w, UNREACHABLE)
                behind = from_start.get(w, UNREACHABLE) + from_w.get(v, UNREACHABLE)
                if min(there, behind) < never:
                    out.append((agent.id, v, w, *(min(d, never) for d in (there, ahead, behind))))
    return out


def battery_reach(instance: Instance, agent: Agent, stations: frozenset[Name], crossings: int = 0) -> set[Name]:
    """The vertices ``agent`` can stand on before its battery runs out when it may charge only at
    ``stations`` and stand on at most ``crossings`` obstacle cells (time and other agents ignored,
    so no plan gets farther): the highest level it can arrive with on each vertex, after each
    number of crossings, found by a label-correcting search."""
    adjacency = steps(instance)
    best = {(agent.start, 0): agent.battery}
    queue = [(agent.start, 0)]
    while queue:
        x, used = state = queue.pop()
        if best[state] == 0:  # out of battery: it cannot take another step
            continue
        after = instance.max_battery if x in stations else best[state] - 1
        for y, duration in adjacency[x]:
            if duration == 2 and after == 0:  # in transit with 0 is out
                continue
            reached = (y, used + (y in instance.obstacles))
            arrive = after - (duration - 1)
            if reached[1] <= crossings and arrive > best.get(reached, -1):
                best[reached] = arrive
                queue.append(reached)
    return {x for x, _ in best}
