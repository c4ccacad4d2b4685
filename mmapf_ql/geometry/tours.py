"""An agent's shortest tours: lower bounds on every plan length.

The shortest walk from its start through its waypoints to its goal; with its battery, charging
where it must (often a detour to a station, which is what bounds an agent's delay on a floor
with batteries); and with a budget of its own violations, what breaking them lets it save.
Other agents are ignored, so no plan is shorter. Each is searched once per agent and restriction.
"""

from __future__ import annotations

import itertools

from mmapf_ql import interrupt
from mmapf_ql.geometry.graph import UNREACHABLE, Graph
from mmapf_ql.model import Agent, Name
from mmapf_ql.restriction import NONE, Restriction
from mmapf_ql.vocabulary import Group

MOST_ORDERS = 6
"""Up to this many waypoints every visiting order is tried; past it a tour is only bounded."""

Stop = tuple[Name, Name, int]
"""A place a tour must pass: where it enters, where it leaves, the steps in between (a waypoint
or a forced visit: (x, x, 0); a forced wait: (x, x, 1); a forced edge: (x, y, 1 or 2))."""


def _start(agent: Agent) -> Stop:
    return (agent.start, agent.start, 0)


def _forced_stops(graph: Graph, r: Restriction, stopped: set[Name]) -> list[Stop]:
    """The stops a restriction forces beyond the ``stopped`` places (its waypoints): an edge it
    must take (UNREACHABLE steps where there is no such edge), a place it must wait at, a place
    it must visit or be at at some time."""
    if not r.forced:
        return []
    edges = [
        (x, y, next((d for z, d in graph.forward.get(x, ()) if z == y), UNREACHABLE))
        for x, y in sorted(r.traverses, key=str)
    ]
    waits = sorted({x for _, x in r.waits}, key=str)
    covered = stopped | set(waits) | {v for e in r.traverses for v in e}
    visits = sorted((r.visits | {x for _, x in r.present}) - covered, key=str)
    return edges + [(x, x, 1) for x in waits] + [(x, x, 0) for x in visits if x not in stopped]


def _extra_waits(r: Restriction, stops: list[Stop]) -> int:
    """The forced waits the stops do not count already (waits at one place at several times, or
    at a place it must be at at two times in a row)."""
    return max(0, r.least_waits - sum(1 for e, o, c in stops if e == o and c == 1))


def _timed(r: Restriction, agent: Agent, far) -> int:
    """What being at x at s says of the plan's length: it gets from its start to x by s, from
    each such place to the next by the next's time (else UNREACHABLE), and on from x to its goal
    after s (a plan ends no earlier than the latest time it must be somewhere)."""
    if not r.present and not r.waits:
        return 0
    timed = sorted(r.present)
    for (s, x), (s2, y) in itertools.pairwise(timed):
        if (s == s2 and x != y) or (s2 > s and far(x, y) > s2 - s):
            return UNREACHABLE
    if timed and far(agent.start, timed[0][1]) > timed[0][0]:
        return UNREACHABLE
    return max([r.latest] + [s + far(x, agent.goal) for s, x in timed])


class Tours:
    def __init__(self, graph: Graph):
        self.graph = graph
        self._charged: dict[tuple, int] = {}
        self._breaking: dict[tuple, int] = {}

    def shortest(
        self, agent: Agent, crossings: int | None = 0, waypoints: bool = True, restriction: Restriction = NONE
    ) -> int:
        """The shortest walk from the agent's start (through all its waypoints, in the best
        order, if ``waypoints``) to its goal, each leg standing on at most ``crossings`` obstacle
        cells: no plan that reaches its goal (and visits its waypoints) is shorter. What the
        restriction forces counts too, whatever ``waypoints`` says (a query constraint is never
        relaxed): a forced visit is a stop like a waypoint, a forced edge a stop entered at one
        end and left at the other, a forced wait a stop that costs a step, and being at x at s
        means getting there by s and on to the goal after. UNREACHABLE when there is none."""
        stops = [(w, w, 0) for w in dict.fromkeys(agent.waypoints)] if waypoints else []
        forced = _forced_stops(self.graph, restriction, {w for w, _, _ in stops})
        walls = restriction.vertices | (self.graph.instance.obstacles if crossings == 0 else frozenset())
        if any(c >= UNREACHABLE or e in walls or o in walls for e, o, c in forced):
            return UNREACHABLE  # a forced edge that is not one, or a forced place it may not stand on
        stops += forced
        ends = list(dict.fromkeys([agent.start, *(o for _, o, _ in stops), *(x for _, x in restriction.present)]))
        dist = {p: self.graph.distances(p, crossings=crossings, restriction=restriction) for p in ends}
        far = lambda a, b: dist[a].get(b, UNREACHABLE)  # noqa: E731
        if len(stops) <= MOST_ORDERS:
            best = min(
                (
                    sum(far(a[1], b[0]) + b[2] for a, b in zip((_start(agent), *order), order, strict=False))
                    + far(order[-1][1] if order else agent.start, agent.goal)
                    for order in itertools.permutations(stops)
                ),
                default=far(agent.start, agent.goal),
            )
        else:  # too many orders to try: the farthest single detour is still a bound
            best = max(
                [far(agent.start, agent.goal)] + [far(agent.start, e) + c + far(o, agent.goal) for e, o, c in stops]
            )
        best = min(best + _extra_waits(restriction, stops), UNREACHABLE)
        best = max(best, _timed(restriction, agent, far))
        if restriction.longest is not None and best > restriction.longest:
            return UNREACHABLE
        return min(best, UNREACHABLE)

    def charged(self, agent: Agent, restriction: Restriction = NONE) -> int:
        """The shortest plan that also keeps the battery above 0, charging where it can (obstacles
        impassable, other agents ignored): ``shortest`` unless the agent must charge on the way, and
        then often far longer (a detour to a station), which is what bounds an agent's delay on a
        floor with batteries. UNREACHABLE when there is none within the horizon."""
        plain = self.shortest(agent, 0, True, restriction)
        stops = list(dict.fromkeys(agent.waypoints))
        forced = _forced_stops(self.graph, restriction, set(stops))
        if (
            plain >= UNREACHABLE or plain <= agent.battery or len(stops) + len(forced) > MOST_ORDERS
        ):  # no charge needed, or too many orders
            return plain
        key = (
            agent,
            restriction.vertices,
            restriction.edges,
            restriction.longest,
            restriction.stations(self.graph.instance),
            restriction.charges,
            restriction.visits,
            restriction.present,
            restriction.traverses,
            restriction.waits,
        )
        if key not in self._charged:
            interrupt.check()
            self._charged[key] = max(plain, self._charged_search(agent, stops, restriction))
        found = self._charged[key]
        return UNREACHABLE if restriction.longest is not None and found > restriction.longest else found

    def _charged_search(self, agent: Agent, stops: list[Name], restriction: Restriction) -> int:
        """Breadth first over time, per (vertex, waypoints visited, charges so far) the highest
        level it can have: a higher level at the same time is never worse, so that is all a state
        needs. Without a limit on charges (the count stays 0) it always charges on a station.
        What the restriction forces are more bits of "visited" (a place, an edge taken, a wait
        made), and a place it must be at at a time leaves only the states there at that time."""
        instance = self.graph.instance
        bit = {w: 1 << i for i, w in enumerate(stops)}
        places = sorted((restriction.visits | {x for _, x in restriction.present}) - set(stops), key=str)
        bit.update({x: 1 << (len(stops) + i) for i, x in enumerate(places)})
        first = len(stops) + len(places)
        edge_bit = {e: 1 << (first + i) for i, e in enumerate(sorted(restriction.traverses, key=str))}
        first += len(edge_bit)
        wait_bit = {x: 1 << (first + i) for i, x in enumerate(sorted({x for _, x in restriction.waits}, key=str))}
        at = dict(restriction.present)
        done = (1 << (first + len(wait_bit))) - 1
        latest = max(restriction.latest, 0)
        walls = instance.obstacles | restriction.vertices
        stations = restriction.stations(instance)
        limit = restriction.charges
        layers: list[dict[tuple[Name, int, int], int]] = [{} for _ in range(instance.horizon + 2)]
        if at.get(0, agent.start) == agent.start:
            layers[0][agent.start, bit.get(agent.start, 0), 0] = agent.battery

        def reach(t: int, state: tuple[Name, int, int], level: int) -> None:
            # an empty battery ends the plan: only on the goal, with every waypoint visited
            if (
                t <= instance.horizon
                and (level > 0 or state[:2] == (agent.goal, done))
                and at.get(t, state[0]) == state[0]
            ):
                layers[t][state] = max(level, layers[t].get(state, -1))

        for t in range(instance.horizon + 1):
            if t >= latest and any(state[:2] == (agent.goal, done) for state in layers[t]):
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
                    reach(t + 1, (x, seen | wait_bit.get(x, 0), used), after)
                    for y, duration in self.graph.forward[x]:
                        if y in walls or (x, y) in restriction.edges:
                            continue
                        moved = seen | bit.get(y, 0) | edge_bit.get((x, y), 0)
                        if duration == 1:
                            reach(t + 1, (y, moved, used), after)
                        elif after > 0 and t + 1 not in at:  # in transit it must not run out, nor be due anywhere
                            reach(t + 2, (y, moved, used), after - 1)
        return UNREACHABLE

    def breaking(self, agent: Agent, costs: dict[Group, int], budget: int, restriction: Restriction = NONE) -> int:
        """The shortest plan whose own violations cost at most ``budget``, one violation of each
        group in ``costs`` (the relaxed ones) costing its weight: a missed goal, a skipped
        waypoint, a step on an obstacle, a battery that runs out (once empty it stays empty and
        costs nothing more). What a relaxed program's agent can save by breaking its own
        constraints is what its tour exceeds this by. UNREACHABLE when there is none."""
        stops = list(dict.fromkeys(agent.waypoints))
        if len(stops) > MOST_ORDERS:
            return 0  # too many orders: no plan is shorter than nothing
        key = (
            agent,
            tuple(sorted(costs.items())),
            budget,
            restriction.vertices,
            restriction.edges,
            restriction.stations(self.graph.instance),
        )
        if key not in self._breaking:
            interrupt.check()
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
        instance = self.graph.instance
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
                for y, duration in self.graph.forward[x]:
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
