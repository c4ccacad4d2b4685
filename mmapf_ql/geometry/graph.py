"""A floor as adjacency lists, and its distances, each searched once.

Edges cost 1 or 2 steps (slow ones 2), so buckets by distance (Dial's algorithm) do Dijkstra's
work without a heap. Only the floor is read, never who stands on it: an instance with fewer
agents on the same floor shares the same distances.
"""

from __future__ import annotations

from mmapf_ql import interrupt, memory_limit
from mmapf_ql.model import Instance, Name
from mmapf_ql.restriction import NONE, Restriction

UNREACHABLE = 1 << 30

Adjacency = dict[Name, list[tuple[Name, int]]]
"""Per vertex, (neighbour, steps) along its edges, out of it (forward) or into it (backward)."""


class Graph:
    def __init__(self, instance: Instance):
        memory_limit.require(
            "the geometry",
            (
                len(instance.vertices) * memory_limit.ADJACENCY_VERTEX_BYTES
                + len(instance.edges) * memory_limit.ADJACENCY_EDGE_BYTES
            )
            / 1e6,
            f"the adjacency lists of {len(instance.vertices):,} vertices and {len(instance.edges):,} edges",
        )
        self.instance = instance
        self.forward: Adjacency = {v: [] for v in instance.vertices}
        self.backward: Adjacency = {v: [] for v in instance.vertices}
        for e in instance.edges:
            cost = 2 if e.slow else 1
            self.forward[e.src].append((e.dst, cost))
            self.backward[e.dst].append((e.src, cost))
        self._distances: dict[tuple, dict[Name, int]] = {}

    def distances(
        self, source: Name, reverse: bool = False, crossings: int | None = 0, restriction: Restriction = NONE
    ) -> dict[Name, int]:
        """Steps from ``source`` along the edges (to it, with ``reverse``) standing on at most
        ``crossings`` obstacle cells (None: any number), avoiding what ``restriction`` rules out
        (its vertices and edges; its times are the windows' business)."""
        key = (source, reverse, crossings, restriction.vertices, restriction.edges)
        if key not in self._distances:
            interrupt.check()
            layers = 1 if not crossings else crossings + 1
            vertices = len(self.instance.vertices)
            memory_limit.require(
                "the geometry",
                vertices * layers * memory_limit.DISTANCE_BYTES / 1e6,
                f"a table of distances over {vertices:,} vertices",
            )
            self._distances[key] = self._search(source, reverse, crossings, restriction)
        return self._distances[key]

    def _search(self, source: Name, reverse: bool, crossings: int | None, restriction: Restriction) -> dict[Name, int]:
        if source in restriction.vertices:
            return {}
        adjacency = self.backward if reverse else self.forward
        cut = {(b, a) for a, b in restriction.edges} if reverse else set(restriction.edges)
        if crossings is None or crossings == 0:  # obstacles are plain cells, or walls
            walls = restriction.vertices if crossings is None else restriction.vertices | self.instance.obstacles
            return _dial(source, adjacency, walls, cut)
        return self._layered(source, adjacency, crossings, restriction.vertices, cut)

    def _layered(self, source: Name, adjacency: Adjacency, crossings: int, walls, cut) -> dict[Name, int]:
        """Dial's search over (vertex, obstacle cells stood on so far), at most ``crossings``."""
        obstacles = self.instance.obstacles
        start = (source, int(source in obstacles))
        dist = {start: 0}
        buckets: list[list[tuple[Name, int]]] = [[start]]
        d = 0
        while d < len(buckets):
            for state in buckets[d]:
                if dist[state] != d:  # a stale entry: reached sooner
                    continue
                v, used = state
                for w, cost in adjacency[v]:
                    nxt = (w, used + (w in obstacles))
                    if nxt[1] > crossings or w in walls or (v, w) in cut or d + cost >= dist.get(nxt, UNREACHABLE):
                        continue
                    dist[nxt] = d + cost
                    while len(buckets) <= d + cost:
                        buckets.append([])
                    buckets[d + cost].append(nxt)
            d += 1
        out: dict[Name, int] = {}
        for (v, _), steps in dist.items():
            if steps < out.get(v, UNREACHABLE):
                out[v] = steps
        return out


def _dial(source: Name, adjacency: Adjacency, walls, cut) -> dict[Name, int]:
    """Distances with edges of cost 1 and 2: buckets by distance instead of a heap."""
    dist = {source: 0}
    buckets: list[list[Name]] = [[source]]
    d = 0
    while d < len(buckets):
        for v in buckets[d]:
            if dist[v] != d:  # a stale entry: v was reached sooner
                continue
            for w, cost in adjacency[v]:
                if w in walls or (cut and (v, w) in cut):
                    continue
                if d + cost < dist.get(w, UNREACHABLE):
                    dist[w] = d + cost
                    while len(buckets) <= d + cost:
                        buckets.append([])
                    buckets[d + cost].append(w)
        d += 1
    return dist
