"""``solve``: one program (the instance, its query parts, the soc objective; a relaxed program
too: some constraint groups relaxed into weighted violations) answered by the native core, with
the plan and its violations in the model's terms."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from mmapf_ql.cbs.native import module, native_floor
from mmapf_ql.constraints import broken_by
from mmapf_ql.model import INTRANSIT, STAY, AgentPlan, Cost, Instance, Name, Plan, Violation
from mmapf_ql.vocabulary import Group, Objective, Status

Part = tuple[str, tuple[Name, ...]]
"""A query part as the engine's QueryPart: (template, args), the agent id first."""

VERTEX_ARGS: dict[str, tuple[int, ...]] = {
    "qw1": (0,),
    "qw2": (0,),
    "qw3": (0,),
    "qw4": (0,),
    "qc1": (0,),
    "qc2": (),
    "qc3": (0,),
    "qc4": (),
    "qp1": (),
    "qp2": (0,),
    "qp3": (0,),
    "qp4": (0, 1),
    "qp5": (0, 1),
    "limit": (),
    "visit": (0,),
    "at": (0,),
    "traverse": (0, 1),
    "wait": (0,),
}
"""The templates the core takes, each with which of its arguments (after the agent) are vertices;
``follow`` (all vertices) and ``limit_soc`` (no agent: a bound on the sum) besides."""
TEMPLATES = frozenset(VERTEX_ARGS) | {"follow", "limit_soc"}
MAX_WAYPOINTS = 16
"""The low level's state holds the waypoints seen as a 16-bit mask."""
MAX_MONITORS = 24
"""qw3/qw4 windows and traverse and wait constraints share the automaton's 24 flag bits."""

_STATUS = {
    "optimal": Status.OPTIMAL,
    "infeasible": Status.UNSATISFIABLE,
    "unknown": Status.UNKNOWN,
    "feasible": Status.FEASIBLE,
}


@dataclass(frozen=True)
class CbsResult:
    """How a native solve ended. ``lower_bound``/``upper_bound`` bound the sum of plan lengths
    (proven: optimal means both equal the plan's); ``seconds`` is the whole call, ``native_seconds``
    the search alone (the difference is this adapter's overhead)."""

    status: Status
    plan: Plan | None
    lower_bound: int
    upper_bound: int | None
    nodes: int
    seconds: float
    cost: Cost | None = None
    native_seconds: float = 0.0
    stop: str | None = None  # what cut an unproven search: time, memory, nodes, cancelled
    found_by: str | None = None  # "prioritized" for a plan found after a stop
    message: str | None = None
    stats: Mapping[str, int] = field(default_factory=dict)
    penalty: int | None = None
    """A relaxed program: the plan's penalty (the sum of its violations' weights); then
    ``lower_bound`` and ``upper_bound`` bound the penalty, not the sum of plan lengths."""
    violations: tuple[Violation, ...] = ()
    ties: tuple[tuple[Plan, tuple[Violation, ...]], ...] = ()
    """Other optimal answers (same penalty, sum of costs and charges), each with other violations."""


Weights = Sequence[tuple[str, int, int]]
"""(constraint, weight, priority) for every constraint, as SessionOptions.weights."""


def available() -> bool:
    """Whether the native module is installed."""
    return module() is not None


def cancel_token() -> Any:
    """A token whose ``cancel()`` stops a running ``solve`` from another thread."""
    mod = module()
    if mod is None:
        raise RuntimeError("the native core (mmapf_cbs) is not installed")
    return mod.CancelToken()


def supports(
    instance: Instance,
    parts: Sequence[Part],
    objective: Objective = Objective.SOC,
    relaxed: frozenset[Group] = frozenset(),
    weights: Weights | None = None,
) -> bool:
    """Whether the core answers this program: the soc objective, known templates, agents and
    vertices of the instance, and what fits the low level's state (waypoints, monitors). A
    relaxed program: every violation it can derive pays at one priority (above the objective's),
    and no bound on the sum of plan lengths (``limit_soc``) among its parts."""
    if not available() or objective != Objective.SOC:
        return False
    if relaxed:
        table = {c: (w, p) for c, w, p in weights or ()}
        kinds = broken_by(relaxed)
        if not kinds or any(c.name not in table or table[c.name][0] < 1 for c in kinds):
            return False
        if len({table[c.name][1] for c in kinds}) != 1:
            return False
        if any(template == "limit_soc" for template, _ in parts):
            return False
    ids = set(instance.agent_ids)
    monitors: dict[Name, int] = {}
    visits: dict[Name, set[Name]] = {a.id: set(a.waypoints) for a in instance.agents}
    for template, args in parts:
        if template not in TEMPLATES:
            return False
        if template == "limit_soc":
            if len(args) != 1 or not isinstance(args[0], int):
                return False
            continue
        if not args or args[0] not in ids:
            return False
        rest = args[1:]
        spots = range(len(rest)) if template == "follow" else VERTEX_ARGS[template]
        if any(i >= len(rest) or not instance.has_vertex(rest[i]) for i in spots):
            return False
        if any(not isinstance(x, int) for i, x in enumerate(rest) if i not in spots):
            return False
        if template in ("qw3", "qw4", "traverse", "wait"):
            monitors[args[0]] = monitors.get(args[0], 0) + 1
        if template == "visit":
            visits[args[0]].add(rest[0])
    return all(n <= MAX_MONITORS for n in monitors.values()) and all(len(v) <= MAX_WAYPOINTS for v in visits.values())


def solve(
    instance: Instance,
    parts: Sequence[Part] = (),
    *,
    time_limit: float | None = None,
    lower_bound: int = 0,
    upper_bound: int | None = None,
    cancel: Any = None,
    progress: Callable[[int, int, float], None] | None = None,
    node_limit: int | None = None,
    memory_mb: int | None = None,
    options: Mapping[str, int] | None = None,
    anytime: float = 0.0,
    relaxed: frozenset[Group] = frozenset(),
    weights: Weights | None = None,
    ties: int = 1,
    penalty_lower_bound: int = 0,
) -> CbsResult:
    """The optimal plan (sum of plan lengths, then charges) under the query parts, or a proof that
    there is none within the horizon (and ``upper_bound`` on the sum), or, when stopped, the
    proven lower bound. ``progress(lower_bound, nodes, seconds)`` is called about every 0.5 s;
    ``anytime`` seconds of prioritised planning look for a plan after a stop.

    ``relaxed``: the relaxed program (Π_w) with these groups relaxed, ``weights`` as
    SessionOptions.weights (``supports``: one priority): the fewest violations (by weight), then
    the sum of plan lengths, then charges, and up to ``ties`` optimal answers with distinct
    violation sets; ``penalty_lower_bound``: a proven lower bound on the penalty (the least
    weight, where the hard program has no plan). When stopped, the bounds are on the penalty
    and the plan (if any) is one of the program's (every agent's own path, collisions relaxed)."""
    began = time.perf_counter()
    nf = native_floor(instance)
    index = nf.index
    agent_index = {a.id: i for i, a in enumerate(instance.agents)}
    agents = [(index[a.start], index[a.goal], [index[w] for w in a.waypoints], a.battery) for a in instance.agents]
    native_parts: list[tuple[int, str, list[int]]] = []
    for template, args in parts:
        if template == "limit_soc":
            native_parts.append((0, template, [int(args[0])]))
            continue
        rest = args[1:]
        spots = range(len(rest)) if template == "follow" else VERTEX_ARGS.get(template, ())
        native_parts.append(
            (agent_index[args[0]], template, [index[x] if i in spots else int(x) for i, x in enumerate(rest)])
        )
    extra: dict[str, Any] = {}
    if relaxed:
        table = {c: w for c, w, _ in weights or ()}
        order = sorted(range(len(instance.agents)), key=lambda i: _term_order(instance.agents[i].id))
        rank = [0] * len(order)
        for r, i in enumerate(order):
            rank[i] = r
        extra = {
            "relaxed": sorted(str(g) for g in relaxed),
            "weights": {c.name: table[c.name] for c in broken_by(relaxed) if c.name in table},
            "ties": max(1, ties),
            "penalty_lower_bound": max(0, penalty_lower_bound),
            "rank": rank,
        }
    out = nf.floor.solve(
        agents,
        instance.horizon,
        instance.at_goal == STAY,
        native_parts,
        time_limit=time_limit,
        node_limit=node_limit,
        memory_mb=memory_mb,
        lower_bound=lower_bound,
        upper_bound=upper_bound,
        cancel=cancel,
        progress=progress,
        options=dict(options) if options else None,
        anytime=anytime,
        **extra,
    )
    names = nf.names
    plan = _plan(instance, names, out["paths"], out["charges"]) if out["paths"] is not None else None
    violations = _violations(instance, names, out["violations"])
    found_ties = tuple(
        (_plan(instance, names, t["paths"], t["charges"]), _violations(instance, names, t["violations"]))
        for t in out["ties"]
    )
    return CbsResult(
        status=_STATUS[out["status"]],
        plan=plan,
        lower_bound=out["lower_bound"],
        upper_bound=out["upper_bound"],
        nodes=out["nodes"],
        seconds=time.perf_counter() - began,
        cost=plan.cost if plan is not None else None,
        native_seconds=out["seconds"],
        stop=out["stop"],
        found_by=out["found_by"],
        message=out["message"],
        stats=dict(out["stats"]),
        penalty=out["penalty"],
        violations=violations,
        ties=found_ties,
    )


def _term_order(name: Name) -> tuple[bool, int | str]:
    """clingo's order of terms: numbers by value, before constants, constants alphabetically."""
    return (True, name) if isinstance(name, str) else (False, name)


def _plan(instance: Instance, names: tuple[Name, ...], paths, charges) -> Plan:
    return Plan(
        tuple(
            AgentPlan(a.id, tuple(INTRANSIT if v < 0 else names[v] for v in path), tuple(ch))
            for a, path, ch in zip(instance.agents, paths, charges, strict=True)
        )
    )


def _violations(instance: Instance, names: tuple[Name, ...], atoms) -> tuple[Violation, ...]:
    """The core's atoms as the codec decodes clingo's (constraints.py's arguments)."""
    ids = instance.agent_ids

    def where(v: int | None) -> Name | None:
        return None if v is None else INTRANSIT if v < 0 else names[v]

    out = [
        Violation(name, tuple(ids[a] for a in agents), time, where(location), where(to))
        for name, agents, time, location, to in atoms
    ]
    return tuple(sorted(out, key=Violation.sort_key))
