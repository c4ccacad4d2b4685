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
import copy
import itertools
import threading
from collections import OrderedDict
from collections.abc import Iterable
from dataclasses import dataclass

from mmapf_ql.model import Agent, Instance, Name
from mmapf_ql.vocabulary import Group

UNREACHABLE = 1 << 30
TO_GO_STATES = 40_000
"""The most (vertex, waypoints seen, level) states an agent's way still to go is searched over
(``Geometry.still_to_go``): an M2-sized floor's agents have about 2,500."""


@dataclass(frozen=True)
class Restriction:
    """What an agent's hard query constraints rule out before any solving (``never visits x``,
    ``never moves from x to y``, ``a plan shorter than l``, ``not at x at s``): its windows and
    bounds leave them out."""

    vertices: frozenset[Name] = frozenset()
    edges: frozenset[tuple[Name, Name]] = frozenset()
    longest: int | None = None
    absent: frozenset[tuple[int, Name]] = frozenset()  # (s, x): not at x at time s
    uncharged: frozenset[Name] = frozenset()  # stations it must not charge at
    charges: int | None = None  # the most times it may charge

    def __and__(self, other: Restriction) -> Restriction:
        return Restriction(
            self.vertices | other.vertices,
            self.edges | other.edges,
            _least(self.longest, other.longest),
            self.absent | other.absent,
            self.uncharged | other.uncharged,
            _least(self.charges, other.charges),
        )

    def stations(self, instance: Instance) -> frozenset[Name]:
        """Where the agent may charge (the breaking search models of a count of charges only
        "never": a tour that may charge more often is no longer, so its bounds stay sound)."""
        return frozenset() if self.charges == 0 else instance.charging - self.uncharged


def _least(a: int | None, b: int | None) -> int | None:
    return min((x for x in (a, b) if x is not None), default=None)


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
        self._charged: dict[tuple, int] = {}
        self._breaking: dict[tuple, int] = {}
        self._to_go: dict[tuple[Agent, int, bool], tuple[dict[tuple, int], dict[Name, list]]] = {}
        self._binds: bool | None = None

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

    def charged_tour(self, agent: Agent, restriction: Restriction = NONE) -> int:
        """The shortest plan that also keeps the battery above 0, charging where it can (obstacles
        impassable, other agents ignored): ``tour`` unless the agent must charge on the way, and
        then often far longer (a detour to a station), which is what bounds an agent's delay on a
        floor with batteries. UNREACHABLE when there is none within the horizon."""
        plain = self.tour(agent, 0, True, restriction)
        stops = list(dict.fromkeys(agent.waypoints))
        if plain >= UNREACHABLE or plain <= agent.battery or len(stops) > 6:  # no charge needed, or too many orders
            return plain
        key = (
            agent,
            restriction.vertices,
            restriction.edges,
            restriction.longest,
            restriction.stations(self.instance),
            restriction.charges,
        )
        if key not in self._charged:
            self._charged[key] = self._charged_search(agent, stops, restriction)
        found = self._charged[key]
        return UNREACHABLE if restriction.longest is not None and found > restriction.longest else found

    def _charged_search(self, agent: Agent, stops: list[Name], restriction: Restriction) -> int:
        """Breadth first over time, per (vertex, waypoints visited, charges so far) the highest
        level it can have: a higher level at the same time is never worse, so that is all a state
        needs. Without a limit on charges (the count stays 0) it always charges on a station."""
        instance = self.instance
        bit = {w: 1 << i for i, w in enumerate(stops)}
        done = (1 << len(stops)) - 1
        walls = instance.obstacles | restriction.vertices
        stations = restriction.stations(instance)
        limit = restriction.charges
        layers: list[dict[tuple[Name, int, int], int]] = [{} for _ in range(instance.horizon + 2)]
        layers[0][agent.start, bit.get(agent.start, 0), 0] = agent.battery

        def reach(t: int, state: tuple[Name, int, int], level: int) -> None:
            # an empty battery ends the plan: only on the goal, with every waypoint visited
            if t <= instance.horizon and (level > 0 or state[:2] == (agent.goal, done)):
                layers[t][state] = max(level, layers[t].get(state, -1))

        for t in range(instance.horizon + 1):
            if any(state[:2] == (agent.goal, done) for state in layers[t]):
                return t
            for (x, seen, k), level in layers[t].items():
                if level == 0:
                    continue
                if x not in stations:
                    choices = [(level - 1, k)]
                elif limit is None:
                    choices = [(instance.max_battery, k)]
                else:
                    choices = [(level - 1, k)] + ([(instance.max_battery, k + 1)] if k < limit else [])
                for after, used in choices:
                    reach(t + 1, (x, seen, used), after)
                    for y, duration in self.forward[x]:
                        if y in walls or (x, y) in restriction.edges:
                            continue
                        if duration == 1:
                            reach(t + 1, (y, seen | bit.get(y, 0), used), after)
                        elif after > 0:  # in transit it must not run out either
                            reach(t + 2, (y, seen | bit.get(y, 0), used), after - 1)
        return UNREACHABLE

    def breaking_tour(self, agent: Agent, costs: dict[Group, int], budget: int, restriction: Restriction = NONE) -> int:
        """The shortest plan whose own violations cost at most ``budget``, one violation of each
        group in ``costs`` (the relaxed ones) costing its weight: a missed goal, a skipped
        waypoint, a step on an obstacle, a battery that runs out (once empty it stays empty and
        costs nothing more). What a relaxed program's agent can save by breaking its own
        constraints is what its tour exceeds this by. UNREACHABLE when there is none."""
        stops = list(dict.fromkeys(agent.waypoints))
        if len(stops) > 6:
            return 0  # too many orders: no plan is shorter than nothing
        key = (
            agent,
            tuple(sorted(costs.items())),
            budget,
            restriction.vertices,
            restriction.edges,
            restriction.stations(self.instance),
        )
        if key not in self._breaking:
            self._breaking[key] = self._breaking_search(agent, stops, costs, budget, restriction)
        return self._breaking[key]

    def _breaking_search(
        self, agent: Agent, stops: list[Name], costs: dict[Group, int], budget: int, restriction: Restriction
    ) -> int:
        """Breadth first over time; per (vertex, waypoints visited, level) the least cost so far.
        Level -1: empty and already paid for; a battery that outlasts the horizon is not tracked.
        (``_charged_search`` is this search without violations, where the highest level alone
        decides: it keeps one state per vertex and waypoints, 5x faster on M2-sized floors and
        the level count times fewer states on a large one, which is why both exist.)"""
        instance = self.instance
        bit = {w: 1 << i for i, w in enumerate(stops)}
        done = (1 << len(stops)) - 1
        goal, waypoint, obstacle, battery = (
            costs.get(g) for g in (Group.GOAL, Group.WAYPOINT, Group.OBSTACLE, Group.BATTERY)
        )
        endless = agent.battery >= instance.horizon
        walls = restriction.vertices | (instance.obstacles if obstacle is None else frozenset())
        layer: dict[tuple[Name, int, int], int] = {(agent.start, bit.get(agent.start, 0), agent.battery): 0}
        arriving: dict[tuple[Name, int, int], int] = {}  # at t + 1, from slow edges started at t - 1
        stations = restriction.stations(instance)

        def step(into: dict, state: tuple[Name, int, int], paid: int) -> None:
            paid += (obstacle or 0) if state[0] in instance.obstacles else 0
            if paid <= budget and paid < into.get(state, budget + 1):
                into[state] = paid

        for t in range(instance.horizon + 1):
            for (x, seen, _), paid in layer.items():
                missed = bin(done & ~seen).count("1")
                ends = (x == agent.goal or goal is not None) and (missed == 0 or waypoint is not None)
                if ends and paid + (goal or 0) * (x != agent.goal) + (waypoint or 0) * missed <= budget:
                    return t
            after_layer: dict[tuple[Name, int, int], int] = arriving
            later: dict[tuple[Name, int, int], int] = {}
            for (x, seen, level), paid in layer.items():
                if level == 0:  # it goes on with an empty battery: that is the violation
                    if battery is None:
                        continue
                    paid, level = paid + battery, -1
                after = level if endless else instance.max_battery if x in stations else max(-1, level - 1)
                step(after_layer, (x, seen, after), paid)
                for y, duration in self.forward[x]:
                    if y in walls or (x, y) in restriction.edges:
                        continue
                    seen_y = seen | bit.get(y, 0)
                    if duration == 1:
                        step(after_layer, (y, seen_y, after), paid)
                    elif after != 0 or battery is not None:  # empty in transit: paid for then
                        in_transit = paid + ((battery or 0) if after == 0 else 0)
                        arrive = after if endless else max(-1, after - 1) if after != 0 else -1
                        step(later, (y, seen_y, arrive), in_transit)
            layer, arriving = after_layer, later
        return UNREACHABLE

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

    def battery_need(self, agent: Agent, among: Iterable[Name]) -> list[tuple[Name, Name | None, int]]:
        """(vertex v, waypoint w or None, level) for v in ``among`` off the stations: standing on v
        (with w still to visit), the agent's battery must be at least ``level``, or it runs out
        before it can reach a station (one more step: it must not be empty there) or finish its
        tour. Obstacles are impassable. Only where the level says more than "not empty"; an
        agent whose battery outlasts the horizon never needs these."""
        instance = self.instance
        if agent.battery >= instance.horizon:
            return []
        to_goal = self.distances(agent.goal, reverse=True)
        stations = [self.distances(s, reverse=True) for s in instance.charging]
        legs = [
            (w, self.distances(w, reverse=True), to_goal.get(w, UNREACHABLE)) for w in dict.fromkeys(agent.waypoints)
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

    def batteries_bind(self) -> bool:
        """Whether some agent's battery forces a detour to a station (its charged tour is longer
        than its tour). Only then do the ways still to go pay for their grounding: M3's Π grounds
        in 0.40 s with them and 0.15 s without, and solves no faster, where every agent charges
        on its way; on a generated floor whose agents must detour they take it from 28 s to 0.9 s."""
        if self._binds is None:
            self._binds = any(self.charged_tour(a) > self.tour(a, 0, True) for a in self.instance.agents)
        return self._binds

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
        instance = self.instance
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
        instance = self.instance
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
                        for y, duration in self.forward[x]:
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


GEOMETRIES = 16
"""Instances whose geometry is kept (the least recently used dropped)."""
_geometries: OrderedDict[Instance, Geometry] = OrderedDict()
_lock = threading.Lock()


def geometry(instance: Instance) -> Geometry:
    with _lock:
        found = _geometries.get(instance)
    return _keep(instance, found or Geometry(instance))


def _keep(instance: Instance, g: Geometry) -> Geometry:
    with _lock:
        _geometries[instance] = g
        _geometries.move_to_end(instance)
        while len(_geometries) > GEOMETRIES:
            _geometries.popitem(last=False)
    return g


def among(instance: Instance, agents: tuple[Agent, ...]) -> Instance:
    """The instance with only these agents. Its distances are the whole floor's, so it shares
    them (the warehouse floor's would take 80 ms to compute again, per pair of agents)."""
    sub = instance.with_agents(agents)
    with _lock:
        known = sub in _geometries
    if not known:
        shared = copy.copy(geometry(instance))  # the same caches: they depend on the graph, not on who is on it
        shared.instance = sub
        _keep(sub, shared)
    return sub


def tour_lengths(instance: Instance, relaxed: frozenset[Group], waypoints: bool = True) -> dict[Name, int]:
    """Per agent, its shortest tour (``Geometry.tour``); obstacles passable when relaxed."""
    g = geometry(instance)
    return {a.id: g.tour(a, None if Group.OBSTACLE in relaxed else 0, waypoints) for a in instance.agents}


def battery_reach(instance: Instance, agent: Agent, stations: frozenset[Name], crossings: int = 0) -> set[Name]:
    return geometry(instance).battery_reach(agent, stations, crossings)
