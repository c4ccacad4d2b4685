"""Grid floors: cells numbered row-major from 1, 4-neighbour edges both ways (SEMANTICS.md 1)."""

from __future__ import annotations

from collections.abc import Set as AbstractSet
from dataclasses import dataclass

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
