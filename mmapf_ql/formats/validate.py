"""Checks every loader shares: the agents stand on vertices the instance has, and every number
fits what clingo can hold (32-bit integers) and what a machine can ground."""

from __future__ import annotations

from mmapf_ql.errors import InputError
from mmapf_ql.limits import MAX_HORIZON, MAX_VERTICES, in_range
from mmapf_ql.model import INTRANSIT, Instance


def _name(name, what: str, file: str | None) -> None:
    if isinstance(name, int):
        in_range(name, what, file=file)
    elif name == INTRANSIT:
        raise InputError(f"{what}: {INTRANSIT} is reserved for agents on slow edges", file=file)


def validate(instance: Instance, file: str | None = None) -> Instance:
    if not instance.agents:
        raise InputError("the instance has no agents", file=file)
    if len(instance.vertices) > MAX_VERTICES:
        raise InputError(f"the floor has {len(instance.vertices):,} vertices; the limit is {MAX_VERTICES:,}", file=file)
    for v in instance.vertices:
        _name(v, "a vertex", file)
    in_range(instance.horizon, "the horizon", high=MAX_HORIZON, file=file)
    in_range(instance.max_battery, "the maximum battery", file=file)
    for v in instance.charging:
        if not instance.has_vertex(v):
            raise InputError(f"charging station {v} is not a vertex of the instance", file=file)
    for a in instance.agents:
        _name(a.id, "an agent id", file)
        for role, v in [("start", a.start), ("goal", a.goal)] + [("waypoint", w) for w in a.waypoints]:
            if not instance.has_vertex(v):
                raise InputError(f"agent {a.id}: {role} {v} is not a vertex of the instance", file=file)
        if not 0 <= a.battery <= instance.max_battery:
            raise InputError(
                f"agent {a.id}: initial battery {a.battery} is outside 0..{instance.max_battery}", file=file
            )
    return instance
