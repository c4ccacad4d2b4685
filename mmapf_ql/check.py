"""An independent plan checker: every way a plan breaks SEMANTICS.md section 2.

It does not use clingo, so it doubles as an oracle for the solver in the tests.
"""

from __future__ import annotations

from mmapf_ql.model import INTRANSIT, NORMAL, SLOW, AgentPlan, Instance, Name, Plan, Violation


def check_plan(instance: Instance, plan: Plan) -> list[Violation]:
    found: list[Violation] = []
    planned = {p.agent for p in plan}
    for a in instance.agents:
        if a.id not in planned:
            found.append(Violation("missing_agent", (a.id,)))
    known = set(instance.agent_ids)
    for p in plan:
        if p.agent not in known:
            found.append(Violation("unknown_agent", (p.agent,)))
            continue
        found += _check_agent(instance, plan, p.agent)
    found += _check_collisions(plan, instance)
    return sorted(found, key=Violation.sort_key)


def _check_agent(instance: Instance, plan: Plan, agent_id) -> list[Violation]:
    agent, p = instance.agent(agent_id), plan.of(agent_id)
    path, a = p.path, (agent_id,)
    out: list[Violation] = []
    if path[0] != agent.start:
        out.append(Violation("start", a, 0, path[0]))
    if p.length > instance.horizon:
        out.append(Violation("horizon", a, p.length))
    for t, x in enumerate(path):
        if x != INTRANSIT and not instance.has_vertex(x):
            out.append(Violation("unknown_vertex", a, t, x))
        elif x in instance.obstacles:
            out.append(Violation("obstacle", a, t, x))
    t = 0
    while t < p.length:
        x, y = path[t], path[t + 1]
        if x == INTRANSIT:
            out.append(Violation("non_edge", a, t, x))
            t += 1
        elif y == INTRANSIT:
            z = path[t + 2] if t + 2 < len(path) else None
            if z is None or instance.edge_modes.get((x, z)) != SLOW:
                out.append(Violation("non_edge", a, t, x, z))
            t += 2
        else:
            if x != y and instance.edge_modes.get((x, y)) != NORMAL:
                out.append(Violation("non_edge", a, t, x, y))
            t += 1
    if path[-1] != agent.goal:
        out.append(Violation("goal", a, None, agent.goal))
    visited = set(path)
    out += [Violation("waypoint", a, None, w) for w in agent.waypoints if w not in visited]
    level = agent.battery
    for t in range(p.length):
        if level == 0:
            out.append(Violation("min_battery", a, t, path[t]))
        if t in p.charges:
            if path[t] not in instance.charging:
                out.append(Violation("charge_off_station", a, t, path[t]))
            level = instance.max_battery
        else:
            level -= 1
    out += [Violation("charge_off_station", a, t, p.at(t)) for t in p.charges if not 0 <= t < p.length]
    return out


def _check_collisions(plan: Plan, instance: Instance) -> list[Violation]:
    """Vertex collisions (under STAY also with the agents that stand on their goals after their
    plans end), swaps on normal edges, slow edges used both ways at overlapping times."""
    out: list[Violation] = []
    agents = sorted(plan.agents, key=lambda p: (isinstance(p.agent, str), p.agent))
    steps = {p.agent: _traversals(plan, p) for p in agents}
    floor = plan.occupancy(instance)
    for i, p in enumerate(agents):
        for q in agents[i + 1 :]:
            pair = (p.agent, q.agent)
            here, there = floor[p.agent], floor[q.agent]
            for t in range(min(len(here), len(there))):
                if here[t] == there[t] != INTRANSIT:
                    out.append(Violation("collision", pair, t, here[t]))
            normal_p, slow_p = steps[p.agent]
            normal_q, slow_q = steps[q.agent]
            out += [Violation("swap", pair, t, x, y) for t, x, y in normal_p if (t, y, x) in normal_q]
            out += [Violation("slow_collision2", pair, t, x, y) for t, x, y in slow_p if (t, y, x) in slow_q]
            for first, second, slow_first, slow_second in ((p, q, slow_p, slow_q), (q, p, slow_q, slow_p)):
                out += [
                    Violation("slow_collision1", (first.agent, second.agent), t, x, y)
                    for t, x, y in slow_first
                    if (t - 1, y, x) in slow_second
                ]
    return out


def _traversals(plan: Plan, p: AgentPlan) -> tuple[set[tuple[int, Name, Name]], set[tuple[int, Name, Name]]]:
    """The agent's normal moves and slow-edge starts, as (T, x, y)."""
    normal: set[tuple[int, Name, Name]] = set()
    slow: set[tuple[int, Name, Name]] = set()
    for t, x, y in plan.moves(p.agent):
        (slow if p.path[t + 1] == INTRANSIT else normal).add((t, x, y))
    return normal, slow
