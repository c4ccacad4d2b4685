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
        cells: no plan that reaches its goal (and visits its waypoints) is shorter.
        UNREACHABLE when there is none."""
        stops = list(dict.fromkeys(agent.waypoints)) if waypoints else []
        dist = {p: self.graph.distances(p, crossings=crossings, restriction=restriction) for p in [agent.start, *stops]}
        far = lambda a, b: dist[a].get(b, UNREACHABLE)  # noqa: E731
        if len(stops) <= MOST_ORDERS:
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

    def charged(self, agent: Agent, restriction: Restriction = NONE) -> int:
        """The shortest plan that also keeps the battery above 0, charging where it can (obstacles
        impassable, other agents ignored): ``shortest`` unless the agent must charge on the way, and
        then often far longer (a detour to a station), which is what bounds an agent's delay on a
        floor with batteries. UNREACHABLE when there is none within the horizon."""
        plain = self.shortest(agent, 0, True, restriction)
        stops = list(dict.fromkeys(agent.waypoints))
        if (
            plain >= UNREACHABLE or plain <= agent.battery or len(stops) > MOST_ORDERS
        ):  # no charge needed, or too many orders
            return plain
        key = (
            agent,
            restriction.vertices,
            restriction.edges,
            restriction.longest,
            restriction.stations(self.graph.instance),
            restriction.charges,
        )
        if key not in self._charged:
            interrupt.check()
            self._charged[key] = self._charged_search(agent, stops, restriction)
        found = self._charged[key]
        return UNREACHABLE if restriction.longest is not None and found > restriction.longest else found

    def _charged_search(self, agent: Agent, stops: list[Name], restriction: Restriction) -> int:
        """Breadth first over time, per (vertex, waypoints visited, charges so far) the highest
        level it can have: a higher level at the same time is never worse, so that is all a state
        needs. Without a limit on charges (the count stays 0) it always charges on a station."""
        instance = self.graph.instance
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
                    for y, duration in self.graph.forward[x]:
                        if y in walls or (x, y) in restriction.edges:
                            continue
                        if duration == 1:
                            reach(t + 1, (y, seen | bit.get(y, 0), used), after)
                        elif after > 0:  # in transit it must not run out either
                            reach(t + 2, (y, seen | bit.get(y, 0), used), after - 1)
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
