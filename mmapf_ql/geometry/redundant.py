"""The facts behind the encoding's redundant constraints (encodings/mmapf.lp, "Redundant
constraints"): consequences of the rules, stated so that the solver need not rediscover them.

From each vertex, the waypoint legs still ahead and the time they took; the charge a vertex
needs to reach a station or the goal; each agent's own way still to go from every state it can
be in; how far a battery goes without a station. Other agents and time are ignored, so no fact
cuts off a plan the rules allow.
"""

from __future__ import annotations

from collections.abc import Iterable

from mmapf_ql.geometry.graph import UNREACHABLE, Graph
from mmapf_ql.geometry.tours import Tours
from mmapf_ql.model import Agent, Name

TO_GO_STATES = 40_000
"""The most (vertex, waypoints seen, level) states an agent's way still to go is searched over
(``RedundantFacts.still_to_go``): an M2-sized floor's agents have about 2,500."""


class RedundantFacts:
    def __init__(self, graph: Graph, tours: Tours):
        self.graph, self.tours = graph, tours
        self._to_go: dict[tuple[Agent, int, bool], tuple[dict[tuple, int], dict[Name, list]]] = {}
        self._binds: dict[tuple[Agent, ...], bool] = {}

    def waypoint_legs(self, agent: Agent, among: Iterable[Name]) -> list[tuple[Name, Name, int, int, int]]:
        """(vertex v, waypoint w, to w, ahead, behind) for v in ``among``: standing on v with w
        still to visit, the agent needs ``to w`` more steps to get there and ``ahead`` to go on
        to its goal; having visited w, it took ``behind`` steps to reach v (start to w to v).
        Obstacles are impassable; beyond the horizon is horizon + 1."""
        never = self.graph.instance.horizon + 1
        from_start = self.graph.distances(agent.start)
        to_goal = self.graph.distances(agent.goal, reverse=True)
        out = []
        vertices = list(among)
        for w in dict.fromkeys(agent.waypoints):
            from_w, to_w = self.graph.distances(w), self.graph.distances(w, reverse=True)
            for v in vertices:
                there = to_w.get(v, UNREACHABLE)
                ahead = there + to_goal.get(w, UNREACHABLE)
                behind = from_start.get(w, UNREACHABLE) + from_w.get(v, UNREACHABLE)
                if min(there, behind) < never:
                    out.append((v, w, min(there, never), min(ahead, never), min(behind, never)))
        return out

    def battery_need(self, agent: Agent, among: Iterable[Name]) -> list[tuple[Name, Name | None, int]]:
        """(vertex v, waypoint w or None, level) for v in ``among`` off the stations: standing on v
        (with w still to visit), the agent's battery must be at least ``level``, or it runs out
        before it can reach a station (one more step: it must not be empty there) or finish its
        tour. Obstacles are impassable. Only where the level says more than "not empty"; an
        agent whose battery outlasts the horizon never needs these."""
        instance = self.graph.instance
        if agent.battery >= instance.horizon:
            return []
        to_goal = self.graph.distances(agent.goal, reverse=True)
        stations = [self.graph.distances(s, reverse=True) for s in instance.charging]
        legs = [
            (w, self.graph.distances(w, reverse=True), to_goal.get(w, UNREACHABLE))
            for w in dict.fromkeys(agent.waypoints)
        ]
        out: list[tuple[Name, Name | None, int]] = []
        for v in among:
            if v in instance.charging:
                continue
            charge = min((d.get(v, UNREACHABLE) + 1 for d in stations), default=UNREACHABLE)
            finish = min(charge, to_goal.get(v, UNREACHABLE))
            never = instance.max_battery + 1  # no level is enough: it cannot be there at all
            if 1 < finish < UNREACHABLE:
                out.append((v, None, min(finish, never)))
            for w, to_w, after in legs:
                level = min(charge, to_w.get(v, UNREACHABLE) + after)
                if finish < level < UNREACHABLE and finish < never:
                    out.append((v, w, min(level, never)))
        return out

    def batteries_bind(self, agents: tuple[Agent, ...]) -> bool:
        """Whether some agent's battery forces a detour to a station (its charged tour is longer
        than its tour). Only then do the ways still to go pay for their grounding (docs/decisions.md,
        "The way still to go")."""
        if agents not in self._binds:
            self._binds[agents] = any(self.tours.charged(a) > self.tours.shortest(a, 0, True) for a in agents)
        return self._binds[agents]

    def still_to_go(
        self, agent: Agent, among: Iterable[Name], battery: bool = True, across: bool = False
    ) -> tuple[list[Name], list[tuple[Name, int, int, int]]]:
        """The agent's own shortest way to its goal from every state it can be in: its waypoints
        in the order of ``stops`` (the first returned), and (vertex v in ``among``, seen, level,
        steps) where standing on v having seen no waypoint outside the set ``seen`` (a bit per
        stop) and with at most ``level`` charge (``max_battery``: any charge), it needs at least
        ``steps`` more (horizon + 1: it cannot finish). The other agents are ignored; obstacles
        are impassable unless ``across``; without ``battery`` the charge is not counted (the way
        of an agent whose battery has run out, where that is allowed) and every level is
        ``max_battery``. Only where a state says more than a larger set or a higher level does,
        and more than one step; none for an agent with neither waypoints nor a battery that can
        run out (nor without ``battery`` for one whose battery cannot: the search with it is
        that search), nor where the states outnumber ``TO_GO_STATES``."""
        instance = self.graph.instance
        stops = list(dict.fromkeys(agent.waypoints))
        drains = agent.battery <= instance.horizon  # as the encoding's drains/1
        top = instance.max_battery if drains and battery else 0
        if not (stops or drains) or not (drains or battery):
            return stops, []
        cells = [v for v in instance.vertices if across or v not in instance.obstacles]
        if (len(cells) << len(stops)) * (top + 1) > TO_GO_STATES:
            return stops, []
        key = (agent, top, across)
        if key not in self._to_go:
            self._to_go[key] = (self._to_go_search(agent, stops, top, cells), {})
        steps, by_vertex = self._to_go[key]  # the facts of each vertex, found once for every program
        bit = {w: 1 << i for i, w in enumerate(stops)}
        never = instance.horizon + 1
        out = []
        for v in among:
            if v not in by_vertex:
                facts = []
                for seen in range(1 << len(stops)):
                    if v in bit and not seen & bit[v]:
                        continue  # standing on a waypoint, it has seen it
                    for level in range(top + 1):
                        d = min(steps.get((v, seen, level), never), never)
                        weaker = [steps.get((v, seen | b, level), never) for b in bit.values() if not seen & b]
                        if level < top:
                            weaker.append(steps.get((v, seen, level + 1), never))
                        if d > 1 and all(min(w, never) < d for w in weaker):
                            facts.append((v, seen, instance.max_battery if level == top else level, d))
                by_vertex[v] = facts
            out += by_vertex[v]
        return stops, out

    def _to_go_search(self, agent: Agent, stops: list[Name], top: int, cells: list[Name]) -> dict[tuple, int]:
        """Backwards from the goal with every stop seen, over (vertex, seen, level) for the vertices
        ``cells`` and level 0 to ``top`` (0 alone: the battery is not tracked); Dial's buckets,
        as ``distances``."""
        instance = self.graph.instance
        bit = {w: 1 << i for i, w in enumerate(stops)}
        done = (1 << len(stops)) - 1
        walls = set(instance.vertices) - set(cells)
        before: dict[tuple, list[tuple[tuple, int]]] = {}
        for x in cells:
            station = x in instance.charging
            for seen in range(done + 1):
                if x == agent.goal and seen == done:
                    continue  # its plan may end here
                for level in range(1, top + 1) if top else (0,):
                    state = (x, seen, level)
                    for after in {level - 1, top} if top and station else {max(level - 1, 0)}:
                        if top:  # waiting changes only the level
                            before.setdefault((x, seen, after), []).append((state, 1))
                        for y, duration in self.graph.forward[x]:
                            if y in walls:
                                continue
                            there = (y, seen | bit.get(y, 0), after if duration == 1 or not top else after - 1)
                            if duration == 1 or not top or after >= 1:  # not empty in transit
                                before.setdefault(there, []).append((state, duration))
        steps = {(agent.goal, done, level): 0 for level in range(top + 1)}
        buckets: list[list[tuple]] = [list(steps)]
        d = 0
        while d < len(buckets):
            for state in buckets[d]:
                if steps[state] != d:
                    continue
                for earlier, duration in before.get(state, ()):
                    if d + duration < steps.get(earlier, UNREACHABLE):
                        steps[earlier] = d + duration
                        buckets.extend([] for _ in range(d + duration + 1 - len(buckets)))
                        buckets[d + duration].append(earlier)
            d += 1
        return steps

    def battery_reach(self, agent: Agent, stations: frozenset[Name], crossings: int = 0) -> set[Name]:
        """The vertices ``agent`` can stand on before its battery runs out when it may charge only
        at ``stations`` and stand on at most ``crossings`` obstacle cells (time and other agents
        ignored, so no plan gets farther): the highest level it can arrive with on each vertex,
        after each number of crossings, found by a label-correcting search."""
        instance = self.graph.instance
        best = {(agent.start, 0): agent.battery}
        queue = [(agent.start, 0)]
        while queue:
            x, used = state = queue.pop()
            if best[state] == 0:  # out of battery: it cannot take another step
                continue
            after = instance.max_battery if x in stations else best[state] - 1
            for y, duration in self.graph.forward[x]:
                if duration == 2 and after == 0:  # in transit with 0 is out
                    continue
                reached = (y, used + (y in instance.obstacles))
                arrive = after - (duration - 1)
                if reached[1] <= crossings and arrive > best.get(reached, -1):
                    best[reached] = arrive
                    queue.append(reached)
        return {x for x, _ in best}
