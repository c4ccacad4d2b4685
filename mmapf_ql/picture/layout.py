"""Where each vertex is drawn: grid cells where they lie on the floor; any other graph in
layers by distance from a peripheral vertex, ordered to keep edges short (no dependencies)."""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from mmapf_ql.model import Instance, Name

Point = tuple[float, float]


@dataclass(frozen=True)
class Layout:
    """Vertex centres in cell units, (0, 0) the top-left vertex; ``grid`` when they are cells."""

    points: Mapping[Name, Point]
    width: int
    height: int
    grid: bool

    def row_runs(self, cells: Iterable[Name]) -> list[tuple[float, float, float]]:
        """The cells as runs of neighbours along their rows, (y, first x, last x), top to
        bottom: one rectangle a run draws a large floor's obstacles in few path commands."""
        runs: list[list[float]] = []
        for v in sorted((v for v in cells if v in self.points), key=lambda v: self.points[v][::-1]):
            x, y = self.points[v]
            if runs and runs[-1][0] == y and runs[-1][2] == x - 1:
                runs[-1][2] = x
            else:
                runs.append([y, x, x])
        return [(y, a, b) for y, a, b in runs]


def layout_of(instance: Instance) -> Layout:
    cells = [v for v in instance.vertices if isinstance(v, int)]
    if instance.grid is not None and len(cells) == len(instance.vertices):
        grid = instance.grid
        points: dict[Name, Point] = {}
        for v in cells:
            row, col = grid.coords(v)
            points[v] = (float(col - 1), float(row - 1))
        return Layout(points, grid.cols, grid.rows, True)
    return layered(instance)


def _neighbours(instance: Instance) -> dict[Name, list[Name]]:
    out: dict[Name, set[Name]] = {v: set() for v in instance.vertices}
    for e in instance.edges:
        if e.src != e.dst:
            out[e.src].add(e.dst)
            out[e.dst].add(e.src)
    return {v: sorted(ns, key=str) for v, ns in out.items()}


def _bfs(start: Name, neighbours: Mapping[Name, list[Name]]) -> dict[Name, int]:
    depth = {start: 0}
    queue = deque([start])
    while queue:
        v = queue.popleft()
        for w in neighbours[v]:
            if w not in depth:
                depth[w] = depth[v] + 1
                queue.append(w)
    return depth


def layered(instance: Instance, sweeps: int = 6) -> Layout:
    """Each connected component in columns by distance from a pseudo-peripheral vertex (the far
    end of a breadth-first search), so corridors run left to right, the first robot's start on
    the left; within a column, vertices
    sorted by the mean row of their neighbours, sweeping both ways; components stacked."""
    neighbours = _neighbours(instance)
    points: dict[Name, Point] = {}
    top, width = 0, 1
    seen: set[Name] = set()
    for v in instance.vertices:
        if v in seen:
            continue
        component = _bfs(v, neighbours)
        far = max(component, key=lambda w: (component[w], str(w)))
        depth = _bfs(far, neighbours)
        seen |= depth.keys()
        last = max(depth.values())
        starts = [a.start for a in instance.agents if a.start in depth]
        if starts and depth[starts[0]] * 2 > last:  # the first robot starts on the left
            depth = {w: last - d for w, d in depth.items()}
        columns: list[list[Name]] = [[] for _ in range(last + 1)]
        for w in sorted(depth, key=lambda w: (depth[w], str(w))):
            columns[depth[w]].append(w)
        row = {w: float(i) for column in columns for i, w in enumerate(column)}
        for sweep in range(sweeps):
            order = columns[1:] if sweep % 2 == 0 else columns[-2::-1]
            for column in order:
                for w in column:
                    near = [row[n] for n in neighbours[w]]
                    row[w] = sum(near) / len(near) if near else row[w]
                column.sort(key=lambda w: row[w])
                for i, w in enumerate(column):
                    row[w] = float(i)
        height = max(len(column) for column in columns)
        for x, column in enumerate(columns):
            offset = (height - len(column)) / 2
            for i, w in enumerate(column):
                points[w] = (float(x), top + offset + i)
        top += height
        width = max(width, len(columns))
    return Layout(points, width, max(top, 1), False)
