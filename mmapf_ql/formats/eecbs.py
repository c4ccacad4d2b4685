"""Paths as EECBS, CBSH2-RTC and MAPF-LNS2 write them (``--outputPaths=paths.txt``).

EECBS (Jiaoyang-Li/EECBS at ae3c594, ``src/CBS.cpp`` lines 1124-1137, ``CBS::savePaths``) writes
one line per agent, ``Agent i: (row,col)->(row,col)->...->``: ``i`` counts from 0 in the
scenario's order, each cell is ``getRowCoordinate(loc)``, ``getColCoordinate(loc)``
(``inc/Instance.h`` lines 29-30: ``loc / num_of_cols`` and ``loc % num_of_cols``, so row first,
from 0 at the top left), and every cell is followed by ``->``. CBSH2-RTC is the same code.
MAPF-LNS2 (Jiaoyang-Li/MAPF-LNS2 at 6da11e6, ``src/LNS.cpp`` lines 886-901,
``LNS::writePathsToFile``, the one its driver calls for ``--outputPaths``) writes the same with no
space after the colon. Its ``Instance::savePaths`` (``src/Instance.cpp`` line 485), which would
write (col,row) on Moving AI scenarios, is never called.

A path runs from the agent's start to its arrival on its goal, where the planners keep it (the
MAPF rule, ``at_goal = stay``); its cost is its number of steps, as the planners count it, so a
path is taken as it is written.
"""

from __future__ import annotations

import re

from mmapf_ql.errors import InputError
from mmapf_ql.formats.gridplan import Lines, count_message, jump, need_grid, plain_paths
from mmapf_ql.model import AgentPlan, Grid, Instance, Name, Plan

_AGENT = re.compile(r"Agent (\d{1,9}):")
_CELL = re.compile(r"\s*(\(\s*(-?\d{1,9})\s*,\s*(-?\d{1,9})\s*\))\s*")
WHAT = "an EECBS plan"


def looks_like_eecbs(text: str) -> bool:
    """By content: the first line that is not blank starts ``Agent <number>:``."""
    first = next((line for line in text.splitlines() if line.strip()), "")
    return _AGENT.match(first.strip()) is not None


def _rc(grid: Grid, cell: Name) -> str:
    if not isinstance(cell, int):
        return str(cell)
    row, col = grid.coords(cell)
    return f"({row - 1},{col - 1})"


class _Reader(Lines):
    def __init__(self, text: str, instance: Instance | None, file: str):
        super().__init__(text, file)
        self.instance, self.grid = need_grid(instance, file, WHAT)

    def path(self, number: int, start: int, index: int) -> tuple[int, ...]:
        """The cells of agent ``index``'s line from character ``start`` on."""
        text = self.lines[number - 1].rstrip()
        agent = self.instance.agents[index]
        cells: list[int] = []
        pos = start
        while pos < len(text):
            m = _CELL.match(text, pos)
            if m is None:
                raise self.fail(number, pos + 1, "expected a cell (row,column)")
            row, col, column = int(m.group(2)), int(m.group(3)), m.start(1) + 1
            if not (0 <= row < self.grid.rows and 0 <= col < self.grid.cols):
                hint = (
                    " (EECBS writes (row,column); this would fit as (x,y))"
                    if 0 <= col < self.grid.rows and 0 <= row < self.grid.cols
                    else ""
                )
                raise self.fail(
                    number,
                    column,
                    f"(row {row}, column {col}) is off the {self.grid.cols} x {self.grid.rows} map "
                    f"(rows 0..{self.grid.rows - 1}, columns 0..{self.grid.cols - 1}){hint}",
                    len(m.group(1)),
                )
            cell = self.grid.cell(row + 1, col + 1)
            if not cells and cell != agent.start:
                swapped = (
                    col < self.grid.rows and row < self.grid.cols and self.grid.cell(col + 1, row + 1) == agent.start
                )
                raise self.fail(
                    number,
                    column,
                    f"agent {agent.id} starts at {_rc(self.grid, cell)}, but the instance says "
                    f"{_rc(self.grid, agent.start)}" + (" (the cells are (row,column), not (x,y))" if swapped else ""),
                    len(m.group(1)),
                )
            if cells and jump(self.instance, cells[-1], cell):
                raise self.fail(
                    number,
                    column,
                    f"agent {agent.id} jumps from {_rc(self.grid, cells[-1])} to {_rc(self.grid, cell)}: a step "
                    "waits or moves to a neighbour along an edge of the instance",
                    len(m.group(1)),
                )
            cells.append(cell)
            pos = m.end()
            if text.startswith("->", pos):
                pos += 2
            elif pos < len(text):
                raise self.fail(number, pos + 1, "expected '->' between cells")
        if not cells:
            raise self.fail(number, start + 1, f"agent {agent.id} has an empty path")
        return tuple(cells)

    def plan(self) -> Plan:
        agents = self.instance.agents
        paths: list[AgentPlan] = []
        for number, raw in enumerate(self.lines, 1):
            if not raw.strip():
                continue
            m = _AGENT.match(raw)
            if m is None:
                raise self.fail(number, 1, "expected a path line 'Agent i: (row,col)->(row,col)->...'")
            index = int(m.group(1))
            if len(paths) == len(agents):
                total = sum(1 for line in self.lines if _AGENT.match(line))
                raise self.fail(number, 1, count_message(total, self.instance), len(m.group()))
            if index != len(paths):
                raise self.fail(
                    number,
                    7,
                    f"Agent {index} where Agent {len(paths)} was expected (EECBS numbers the agents "
                    "0, 1, 2, ... in the scenario's order)",
                    len(m.group(1)),
                )
            paths.append(AgentPlan(agents[index].id, self.path(number, m.end(), index)))
        if len(paths) != len(agents):
            raise InputError(count_message(len(paths), self.instance), self.file, max(len(self.lines), 1))
        return Plan(tuple(paths))


def plan_from_eecbs(text: str, instance: Instance | None, file: str = "<eecbs>") -> Plan:
    """Line i + 1 is the instance's agent i + 1 (``Agent i``); no charges (the format has none)."""
    return _Reader(text, instance, file).plan()


def plan_to_eecbs(plan: Plan, instance: Instance, space: bool = True) -> str:
    """The plan as EECBS writes one (``space=False``: as MAPF-LNS2 does); read back it is the same."""
    _, grid = need_grid(instance, "<plan>", WHAT)
    paths = plain_paths(plan, instance, WHAT)
    colon = ": " if space else ":"
    return "".join(
        f"Agent {i}{colon}" + "".join(f"{_rc(grid, v)}->" for v in path) + "\n" for i, path in enumerate(paths)
    )
