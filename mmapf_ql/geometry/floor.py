"""One geometry per floor, computed once and kept for the most recently used instances.

On a real floor (thousands of cells, tens of agents) every program of a session asks for the
same distances again; the pairs of agents (engine/pairs.py) ask on the same floor with fewer
agents, and share them.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, field

from mmapf_ql import memory_limit
from mmapf_ql.geometry.graph import Graph
from mmapf_ql.geometry.redundant import RedundantFacts
from mmapf_ql.geometry.tours import Tours
from mmapf_ql.geometry.windows import Windows
from mmapf_ql.model import Agent, Instance, Name
from mmapf_ql.vocabulary import Group


@dataclass(frozen=True)
class Geometry:
    """A floor's graph and what is computed from it: tours, windows, the redundant facts."""

    graph: Graph
    tours: Tours = field(init=False)
    windows: Windows = field(init=False)
    facts: RedundantFacts = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "tours", Tours(self.graph))
        object.__setattr__(self, "windows", Windows(self.graph))
        object.__setattr__(self, "facts", RedundantFacts(self.graph, self.tours))


GEOMETRIES = 16
"""Instances whose geometry is kept (the least recently used dropped)."""
_geometries: OrderedDict[Instance, Geometry] = OrderedDict()
_lock = threading.Lock()


def geometry(instance: Instance) -> Geometry:
    with _lock:
        found = _geometries.get(instance)
    if found is None:
        with memory_limit.stage("computing the geometry"):
            found = Geometry(Graph(instance))
    return _keep(instance, found)


def _keep(instance: Instance, g: Geometry) -> Geometry:
    with _lock:
        _geometries[instance] = g
        _geometries.move_to_end(instance)
        while len(_geometries) > GEOMETRIES:
            _geometries.popitem(last=False)
    return g


def among(instance: Instance, agents: tuple[Agent, ...]) -> Instance:
    """The instance with only these agents. A geometry reads only the floor, so the sub-instance
    gets the floor's (the warehouse floor's distances would take 80 ms to compute again, per
    pair of agents)."""
    sub = instance.with_agents(agents)
    with _lock:
        known = sub in _geometries
    if not known:
        _keep(sub, geometry(instance))
    return sub


def tour_lengths(instance: Instance, relaxed: frozenset[Group], waypoints: bool = True) -> dict[Name, int]:
    """Per agent, its shortest tour (``Tours.shortest``); obstacles passable when relaxed."""
    tours = geometry(instance).tours
    return {a.id: tours.shortest(a, None if Group.OBSTACLE in relaxed else 0, waypoints) for a in instance.agents}
