"""``solve``: one program (the instance, its query parts, the soc objective) answered by the
native core, with the plan in the model's terms."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from mmapf_ql.cbs.native import module, native_floor
from mmapf_ql.model import INTRANSIT, STAY, AgentPlan, Cost, Instance, Name, Plan
from mmapf_ql.vocabulary import Objective, Status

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
}
"""The templates the core takes, each with which of its arguments (after the agent) are vertices;
``follow`` (all vertices) and ``limit_soc`` (no agent: a bound on the sum) besides."""
TEMPLATES = frozenset(VERTEX_ARGS) | {"follow", "limit_soc"}
MAX_WAYPOINTS = 16
"""The low level's state holds the waypoints seen as a 16-bit mask."""
MAX_MONITORS = 24
"""qw3/qw4 windows and traverse constraints share the automaton's 24 flag bits."""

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


def available() -> bool:
    """Whether the native module is installed."""
    return module() is not None


def cancel_token() -> Any:
    """A token whose ``cancel()`` stops a running ``solve`` from another thread."""
    mod = module()
    if mod is None:
        raise RuntimeError("the native core (mmapf_cbs) is not installed")
    return mod.CancelToken()


def supports(instance: Instance, parts: Sequence[Part], objective: Objective = Objective.SOC) -> bool:
    """Whether the core answers this program: the soc objective, known templates, agents and
    vertices of the instance, and what fits the low level's state (waypoints, monitors)."""
    if not available() or objective != Objective.SOC:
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
        if template in ("qw3", "qw4", "traverse"):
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
) -> CbsResult:
    """The optimal plan (sum of plan lengths, then charges) under the query parts, or a proof that
    there is none within the horizon (and ``upper_bound`` on the sum), or, when stopped, the
    proven lower bound. ``progress(lower_bound, nodes, seconds)`` is called about every 0.5 s;
    ``anytime`` seconds of prioritised planning look for a plan after a stop."""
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
    )
    plan = None
    if out["paths"] is not None:
        names = nf.names
        plan = Plan(
            tuple(
                AgentPlan(a.id, tuple(INTRANSIT if v < 0 else names[v] for v in path), tuple(charges))
                for a, path, charges in zip(instance.agents, out["paths"], out["charges"], strict=True)
            )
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
    )
