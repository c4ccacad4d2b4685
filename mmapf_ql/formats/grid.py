"""Grid floors: cells numbered row-major from 1, 4-neighbour edges both ways (SEMANTICS.md 1)."""

from __future__ import annotations

from collections.abc import Set as AbstractSet
from dataclasses import dataclass

from mmapf_ql import memory_limit
from mmapf_ql.errors import InputError
from mmapf_ql.limits import MAX_VERTICES
from mmapf_ql.model import NORMAL, SLOW, Edge, Grid


@dataclass(frozen=True)
class Floor:
    grid: Grid
    edges: tuple[Edge, ...]
    obstacles: frozenset[int]
    charging: frozenset[int]
    slow_cells: frozenset[int]

    @property
    def vertices(self) -> tuple[int, ...]:
        return tuple(range(1, self.grid.rows * self.grid.cols + 1))


def check_floor(rows: int, cols: int, file: str | None = None) -> None:
    """A map's size, before its cells are read: at most MAX_VERTICES cells, and a floor that fits
    the memory limit (memory_limit.VERTEX_BYTES a cell, memory_limit.EDGE_BYTES for each of its four edges)."""
    cells = rows * cols
    if cells > MAX_VERTICES:
        raise InputError(f"the map has {rows:,} × {cols:,} = {cells:,} cells; the limit is {MAX_VERTICES:,}", file=file)
    memory_limit.require(
        "building the floor",
        (cells * memory_limit.VERTEX_BYTES + 4 * cells * memory_limit.EDGE_BYTES) / 1e6,
        f"a {rows:,} × {cols:,} map ({cells:,} cells, up to {4 * cells:,} edges)",
        file=file,
    )


def build_floor(
    rows: int,
    cols: int,
    obstacles: set[int],
    charging: set[int],
    slow_cells: set[int],
    water: AbstractSet[int] = frozenset(),
) -> Floor:
    """An edge that touches a slow-zone cell is slow; water cells are joined only to water cells
    (Moving AI's water is "traversable, but not passable from terrain")."""
    grid = Grid(rows, cols)
    edges = []
    for cell in range(1, rows * cols + 1):
        r, c = grid.coords(cell)
        for dr, dc in ((-1, 0), (0, -1), (0, 1), (1, 0)):
            nr, nc = r + dr, c + dc
            if 1 <= nr <= rows and 1 <= nc <= cols and (cell in water) == (grid.cell(nr, nc) in water):
                other = grid.cell(nr, nc)
                mode = SLOW if cell in slow_cells or other in slow_cells else NORMAL
                edges.append(Edge(cell, other, mode))
    return Floor(grid, tuple(edges), frozenset(obstacles), frozenset(charging), frozenset(slow_cells))
