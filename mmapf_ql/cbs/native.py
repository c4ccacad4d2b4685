"""The native module and the floors built for it: one per floor, kept, so that a session's many
questions reuse the agents' heuristics (the native floor caches them) instead of rebuilding them."""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from mmapf_ql.model import Instance, Name

FLOORS = 8
"""Floors kept (the least recently used dropped): a session works on one or a few."""


def module() -> ModuleType | None:
    """The compiled ``mmapf_cbs`` module, or None where it is not installed."""
    try:
        import mmapf_cbs  # type: ignore[import-not-found,import-untyped,unused-ignore]
    except ImportError:
        return None
    return mmapf_cbs


@dataclass(frozen=True)
class NativeFloor:
    """The native floor and the vertex numbering it uses (instance order)."""

    floor: Any
    index: dict[Name, int]
    names: tuple[Name, ...]


_by_instance: OrderedDict[Instance, NativeFloor] = OrderedDict()
_by_floor: OrderedDict[tuple, NativeFloor] = OrderedDict()
_lock = threading.Lock()


def native_floor(instance: Instance) -> NativeFloor:
    """The instance's native floor, shared by every instance with the same floor (a what-if on an
    agent or the horizon keeps the floor, and with it the heuristics of the unchanged agents)."""
    with _lock:
        found = _by_instance.get(instance)
        if found is not None:
            _by_instance.move_to_end(instance)
            return found
    key = (instance.vertices, instance.edges, instance.obstacles, instance.charging, instance.max_battery)
    with _lock:
        found = _by_floor.get(key)
    if found is None:
        found = _build(instance)
    with _lock:
        _by_floor[key] = found
        _by_instance[instance] = found
        for cache in (_by_floor, _by_instance):
            while len(cache) > FLOORS:
                cache.popitem(last=False)
    return found


def _build(instance: Instance) -> NativeFloor:
    mod = module()
    if mod is None:
        raise RuntimeError("the native core (mmapf_cbs) is not installed")
    names = tuple(instance.vertices)
    index = {v: i for i, v in enumerate(names)}
    edges = [(index[e.src], index[e.dst], e.slow) for e in instance.edges]
    grid = None
    if instance.grid is not None and names == tuple(range(1, instance.grid.rows * instance.grid.cols + 1)):
        grid = (instance.grid.rows, instance.grid.cols)  # index i is cell i + 1, row-major
    floor = mod.Floor(
        len(names),
        edges,
        sorted(index[o] for o in instance.obstacles),
        sorted(index[c] for c in instance.charging),
        instance.max_battery,
        grid,
    )
    return NativeFloor(floor, index, names)


def clear() -> None:
    with _lock:
        _by_instance.clear()
        _by_floor.clear()
