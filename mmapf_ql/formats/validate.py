"""Checks every loader shares: the agents stand on vertices the instance has."""

from __future__ import annotations

from mmapf_ql.errors import InputError
from mmapf_ql.model import Instance


def validate(instance: Instance, file: str | None = None) -> Instance:
    if not instance.agents:
        raise InputError("the instance has no agents", file=file)
    for a in instance.agents:
        for role, v in [("start", a.start), ("goal", a.goal)] + [("waypoint", w) for w in a.waypoints]:
            if not instance.has_vertex(v):
                raise InputError(f"agent {a.id}: {role} {v} is not a vertex of the instance", file=file)
        if not 0 <= a.battery <= instance.max_battery:
            raise InputError(f"agent {a.id}: initial battery {a.battery} is outside 0..{instance.max_battery}",
                             file=file)
    if instance.horizon < 0:
        raise InputError("the horizon must not be negative", file=file)
    return instance
