"""The facts an mMAPF program is grounded with: the instance, the windows, the relaxation set.

Every name written here comes from a validated Instance (numbers and lower-case constants),
never from query text, so nothing a user types can become ASP.
"""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.model import Instance
from mmapf_ql.windows import battery_reach, tour_lengths, waypoint_legs, windows

GROUPS = ("collision", "goal", "waypoint", "obstacle", "battery")
"""The constraint groups that can be relaxed, as the encoding names them."""

CONSTRAINTS = {  # violate_* suffix → (group, arity of the violate atom)
    "collision": ("collision", 4), "swap": ("collision", 5),
    "slow_collision1": ("collision", 5), "slow_collision2": ("collision", 5),
    "goal": ("goal", 2), "waypoint": ("waypoint", 2),
    "obstacle": ("obstacle", 3), "min_battery": ("battery", 3),
}
DEFAULT_PRIORITY = 7
OBJECTIVES = ("soc", "makespan")


@dataclass(frozen=True)
class ProgramKey:
    """What a grounding depends on besides the instance: one Control per distinct key."""

    relaxed: frozenset[str] = frozenset()
    objective: str = "soc"
    weights: tuple[tuple[str, int, int], ...] = ()  # (constraint, weight, priority)
    pruning: bool = True  # reachability windows on (off for the seed-style baseline)


def default_weights() -> tuple[tuple[str, int, int], ...]:
    return tuple((c, 1, DEFAULT_PRIORITY) for c in CONSTRAINTS)


def instance_facts(instance: Instance) -> list[str]:
    out = [f"vertex({v})." for v in instance.vertices]
    out += [f"edge({e.src},{e.dst}). mode({e.src},{e.dst},{e.mode})." for e in instance.edges]
    out += [f"obstacle({v})." for v in instance.obstacles]
    out += [f"charging({v})." for v in instance.charging]
    for a in instance.agents:
        out.append(f"agent({a.id}). init({a.id},{a.start}). goal({a.id},{a.goal}). "
                   f"init_battery({a.id},{a.battery}).")
        out += [f"waypoint({a.id},{w})." for w in a.waypoints]
    return out


def _bounds(instance: Instance, relaxed: frozenset[str]) -> list[str]:
    """Facts for the encoding's redundant constraints: hard windows, plan-length bounds, waypoint
    legs and how far the battery goes without each station."""
    out = []
    if relaxed:
        out.append("windowed.")
        for agent, spans in windows(instance, frozenset()).items():
            out += [f"window({agent},{lo}..{hi},{v})." for v, (lo, hi) in spans.items()]
    kinds = [("hard", frozenset())] + ([("soft", frozenset({"obstacle"}))] if "obstacle" in relaxed else [])
    for kind, assumed in kinds:
        for a, m in tour_lengths(instance, assumed, waypoints=False).items():
            out.append(f"goalDistance({a},{m},{kind}).")
        for a, m in tour_lengths(instance, assumed).items():
            out.append(f"tourLength({a},{m},{kind}).")
    for a, v, w, there, ahead, behind in waypoint_legs(instance):
        out.append(f"ahead({a},{v},{w},{there},waypoint). ahead({a},{v},{w},{ahead},goal). "
                   f"behind({a},{w},{v},{behind}).")
    for agent in instance.agents:  # for "never charges at s" (queries.lp, QC1)
        for s in sorted(instance.charging, key=str):
            for crossings in (0, 1) if "obstacle" in relaxed else (0,):
                reach = battery_reach(instance, agent, instance.charging - {s}, crossings)
                out += [f"beyond({agent.id},{s},{v},{crossings})." for v in instance.vertices if v not in reach]
    return out


def program_facts(instance: Instance, key: ProgramKey) -> str:
    out = instance_facts(instance)
    if key.pruning:
        for agent, spans in windows(instance, key.relaxed).items():
            out += [f"poss({agent},{lo}..{hi},{v})." for v, (lo, hi) in spans.items()]
        out += _bounds(instance, key.relaxed)
    else:
        out += [f"poss(A,0..{instance.horizon},X) :- agent(A), vertex(X)."]
    out += [f"relax({g})." for g in sorted(key.relaxed)]
    out += [f"weight({c},{w},{p})." for c, w, p in (key.weights or default_weights())]
    return "\n".join(out) + "\n"
