"""The facts an mMAPF program is grounded with: the instance, the windows, the relaxation set,
the bounds and the redundant constraints' facts.

Every name written here comes from a validated Instance (numbers and lower-case constants),
never from query text, so nothing a user types can become ASP.
"""

from __future__ import annotations

from functools import lru_cache

from mmapf_ql import interrupt
from mmapf_ql.geometry import geometry
from mmapf_ql.model import INTRANSIT, STAY, Instance, Name, Plan
from mmapf_ql.solver.key import ProgramKey, default_weights
from mmapf_ql.vocabulary import Group


def instance_facts(instance: Instance, within: set[Name] | None = None) -> list[str]:
    """The instance's facts; ``within``: only these vertices and the edges between them (the
    windows': a program never needs the rest of a large floor)."""
    keep = (lambda v: True) if within is None else within.__contains__
    out = [f"vertex({v})." for v in instance.vertices if keep(v)]
    out += [
        f"edge({e.src},{e.dst}). mode({e.src},{e.dst},{e.mode})." for e in instance.edges if keep(e.src) and keep(e.dst)
    ]
    out += [f"obstacle({v})." for v in instance.obstacles if keep(v)]
    out += [f"charging({v})." for v in instance.charging if keep(v)]
    for a in instance.agents:
        out.append(f"agent({a.id}). init({a.id},{a.start}). goal({a.id},{a.goal}). init_battery({a.id},{a.battery}).")
        out += [f"waypoint({a.id},{w})." for w in a.waypoints]
    if instance.at_goal == STAY:
        out.append("at_goal(stay).")
    return out


@lru_cache(maxsize=64)
def windows(instance: Instance, key: ProgramKey) -> dict[Name, list[tuple[Name, int, int]]]:
    """Per agent the program plans, (vertex, earliest, latest): when it may stand there (a vertex
    may appear twice, for the hard and the relaxed window). Read-only: the result is cached."""
    g = geometry(instance)
    relaxed_crossings = None if Group.OBSTACLE in key.relaxed else 0
    to_goal = Group.GOAL not in key.relaxed
    out: dict[Name, list[tuple[Name, int, int]]] = {}
    for a in key.free(instance):
        interrupt.check()  # a real floor's windows take a second: a cancel need not wait for them
        r = key.restriction(a.id)
        if key.bounds is None:  # the horizon program: every agent as the relaxation allows
            spans = [g.windows.of(a, instance.horizon, relaxed_crossings, to_goal, r)]
        else:
            spans = [g.windows.of(a, dict(key.bounds.caps)[a.id], 0, True, r)]
            loose = dict(key.bounds.loose).get(a.id)
            if loose is not None:
                crossings = key.bounds.crossings if relaxed_crossings is None else 0
                spans.append(g.windows.of(a, loose, crossings, to_goal, r))
        out[a.id] = _union(spans)
    return out


def _union(windows: list[dict[Name, tuple[int, int]]]) -> list[tuple[Name, int, int]]:
    """Per vertex, the times of any of the windows, as few intervals as they make."""
    if len(windows) == 1:
        return [(v, lo, hi) for v, (lo, hi) in windows[0].items()]
    out = []
    for v in dict.fromkeys(v for w in windows for v in w):
        spans = sorted(w[v] for w in windows if v in w)
        lo, hi = spans[0]
        for nlo, nhi in spans[1:]:
            if nlo > hi + 1:
                out.append((v, lo, hi))
                lo = nlo
            hi = max(hi, nhi)
        out.append((v, lo, hi))
    return out


def window_size(spans: dict[Name, list[tuple[Name, int, int]]]) -> int:
    """How many (agent, time, vertex) triples the windows hold: what a grounding grows with."""
    return sum(hi - lo + 1 for agent in spans.values() for _, lo, hi in agent)


def grounding_size(instance: Instance, key: ProgramKey) -> int:
    """The windows' triples, and where the goal is relaxed, the steps an agent that stops short
    may stay parked (until the horizon, from each cell it may stop on)."""
    if not key.pruning:
        return len(instance.agents) * len(instance.vertices) * (instance.horizon + 1)
    spans = windows(instance, key)
    size = window_size(spans) + sum(len(p.path) for p in key.fixed or ())
    if Group.GOAL in key.relaxed:
        loose = None if key.bounds is None else dict(key.bounds.loose)
        for agent, cells in spans.items():
            if loose is None or agent in loose:
                size += sum(instance.horizon - lo for _, lo, _ in cells)
    return size


def _fixed_windows(plan: Plan) -> list[str]:
    """A fixed plan's windows: each agent only where and when the plan puts it."""
    return [f"poss({p.agent},{t},{x})." for p in plan for t, x in enumerate(p.path) if x != INTRANSIT]


TO_GO_KINDS = (("kept", True, False), ("empty", False, False), ("across", True, True), ("both", False, True))
"""The agent's ways still to go (mmapf.lp's toGo/6): with the battery counted or not (it may run
out where the battery is relaxed), obstacles impassable or not (where they are relaxed)."""


def _bounds(instance: Instance, key: ProgramKey, spans: dict[Name, list[tuple[Name, int, int]]]) -> list[str]:
    """Facts for the encoding's redundant constraints: hard windows, plan-length bounds, waypoint
    legs, the charge each vertex needs, the way still to go from each state and how far the
    battery goes without each station."""
    g = geometry(instance)
    relaxed = key.relaxed
    out = []
    agents = key.free(instance)
    if relaxed:
        out.append("windowed.")
        out += [f"window({p.agent},{t},{x})." for p in key.fixed or () for t, x in enumerate(p.path) if x != INTRANSIT]
        for a in agents:
            cap = instance.horizon if key.bounds is None else key.bounds.cap(a.id)
            hard = g.windows.of(a, cap, restriction=key.restriction(a.id))
            out += [f"window({a.id},{lo}..{hi},{v})." for v, (lo, hi) in hard.items()]
    kinds = [("hard", 0)] + ([("soft", None)] if Group.OBSTACLE in relaxed else [])
    for kind, crossings in kinds:
        for a in agents:
            r = key.restriction(a.id)
            out.append(f"goalDistance({a.id},{g.tours.shortest(a, crossings, False, r)},{kind}).")
            out.append(f"tourLength({a.id},{g.tours.shortest(a, crossings, True, r)},{kind}).")
    for a in agents:
        vertices = list(dict.fromkeys(v for v, _, _ in spans[a.id]))
        for v, w, there, ahead, behind in g.facts.waypoint_legs(a, vertices):
            out.append(
                f"ahead({a.id},{v},{w},{there},waypoint). ahead({a.id},{v},{w},{ahead},goal). "
                f"behind({a.id},{w},{v},{behind})."
            )
        for v, via, level in g.facts.battery_need(a, vertices):
            out.append(f"need({a.id},{v},{level})." if via is None else f"needVia({a.id},{v},{via},{level}).")
        ways = []
        for kind, battery, across in TO_GO_KINDS if g.facts.batteries_bind(instance.agents) else ():
            if (battery or Group.BATTERY in relaxed) and (not across or Group.OBSTACLE in relaxed):
                stops, found = g.facts.still_to_go(a, vertices, battery, across)
                ways += [f"toGo({a.id},{v},{seen},{level},{steps},{kind})." for v, seen, level, steps in found]
        if ways:
            out += ways + [
                f"unvisited({a.id},{seen},{w})."
                for seen in range(1 << len(stops))
                for i, w in enumerate(stops)
                if not seen >> i & 1
            ]
        built = instance.charging if key.changes is None else key.changes.built  # a minimal-change program's own
        for s in sorted(built, key=str):  # for "never charges at s" (queries.lp, QC1)
            for crossings in (0, 1) if Group.OBSTACLE in relaxed else (0,):
                reach = g.facts.battery_reach(a, instance.charging - {s}, crossings)
                out += [f"beyond({a.id},{s},{v},{crossings})." for v in vertices if v not in reach]
    return out


def program_facts(instance: Instance, key: ProgramKey) -> str:
    if not key.pruning:
        out = [*instance_facts(instance), f"poss(A,0..{instance.horizon},X) :- agent(A), vertex(X)."]
    else:
        spans = windows(instance, key)
        cells = {v for agent in spans.values() for v, _, _ in agent} | {x for p in key.fixed or () for x in p.path}
        out = instance_facts(instance, cells) + _fixed_windows(key.fixed or Plan())
        for agent, agent_spans in spans.items():
            out += [f"poss({agent},{lo}..{hi},{v})." for v, lo, hi in agent_spans]
        if spans:
            out += _bounds(instance, key, spans)
        if key.bounds is not None:
            if key.bounds.soc is not None:
                out.append(f"socBound({key.bounds.soc}).")
            if key.relaxed:
                loose = dict(key.bounds.loose)
                out += [f"strict({a.id})." for a in key.free(instance) if a.id not in loose]
    if key.changes is not None:  # what the floor was (encodings/changes.lp)
        out += [f"removable({x})." for x in sorted(key.changes.removable, key=str)]
        out += [f"slowEdge({x},{y}). mode({x},{y},s)." for x, y in key.changes.slow]
        out += [f"built({x})." for x in sorted(key.changes.built, key=str)]
    out += [f"relax({g})." for g in sorted(key.relaxed)]
    out += [f"weight({c},{w},{p})." for c, w, p in (key.weights or default_weights())]
    return "\n".join(out) + "\n"
