"""Plans as LaCAM, LaCAM3 and PIBT2 write them (Okumura's planners; bench/real/README.md).

LaCAM (Kei18/lacam at 9891d57, ``src/post_processing.cpp`` lines 133-185, ``make_log``) and
LaCAM3 (Kei18/lacam3 at 1a269b7, ``lacam3/src/post_processing.cpp`` lines 79-132, with
``Planner::MSG``'s ``checkpoints=`` ... lines from ``src/planner.cpp`` lines 363-370) write
``(k % width, k / width)``; PIBT2 (Kei18/pibt2 at faab5b9, ``pibt2/src/solver.cpp`` lines 211-250,
``makeLogBasicInfo`` and ``makeLogSolution``) writes ``instance=`` first and ``lb_soc``, and its
nodes' ``pos.x``, ``pos.y``. Their costs count each agent to its last arrival where it ends
(lacam3 ``src/metrics.cpp`` lines 19-26; pibt2 ``src/plan.cpp`` lines 55-62).

``key=value`` header lines (``agents``, ``map_file``, ``soc``, ``starts``, ``goals``, ...), then
``solution=`` and one line per time step, ``t:(x,y),(x,y),...``: one cell per agent, in scenario
order. Cell (x, y) is column x, row y from 0 at the top left, the grid's cell y * W + x + 1, so a
file only means something next to the instance it was planned for. The planners keep every agent
on its goal until the last line (the MAPF rule, ``at_goal = stay``): an agent's plan ends when it
last arrives on its goal, which is how they count its cost.
"""

from __future__ import annotations

import re

from mmapf_ql.errors import InputError, caret
from mmapf_ql.model import INTRANSIT, AgentPlan, Grid, Instance, Name, Plan

_KEY = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)=(.*)\Z")
_STEP = re.compile(r"(\d{1,9}):")  # numbers beyond any map or horizon do not match
_CELL = re.compile(r"\s*(\(\s*(-?\d{1,9})\s*,\s*(-?\d{1,9})\s*\))\s*")
SOLUTION = "solution="


def looks_like_lacam(text: str) -> bool:
    """By content, since the files end in .txt like the paper's tables: the first line is
    ``key=value`` or some line is ``solution=``."""
    first = next((line for line in text.splitlines() if line.strip()), "")
    return bool(_KEY.match(first.strip())) or re.search(r"^solution=\s*$", text, re.M) is not None


def _grid(instance: Instance | None, file: str) -> Grid:
    if instance is None or instance.grid is None:
        raise InputError(
            "a LaCAM plan names cells by (x, y): read it with the grid instance it was planned "
            "for (a Moving AI .map or a TOML floor)",
            file=file,
        )
    return instance.grid


def _xy(grid: Grid, cell: Name) -> str:
    if not isinstance(cell, int):  # a named vertex (an ASP instance's) has no (x, y)
        return str(cell)
    row, col = grid.coords(cell)
    return f"({col - 1},{row - 1})"


class _Reader:
    """One file's lines, read against the instance; every refusal names its line and column."""

    def __init__(self, text: str, file: str, instance: Instance | None, check_goals: bool = True):
        self.grid = _grid(instance, file)
        self.check_goals = check_goals
        assert instance is not None  # _grid refuses a missing instance
        self.lines, self.file, self.instance = text.splitlines(), file, instance
        self.agents = instance.agents
        self.totals: dict[str, tuple[int, str]] = {}  # makespan: the header's line and value

    def fail(self, number: int, column: int, message: str, width: int = 1) -> InputError:
        return InputError(message, self.file, number, column, caret(self.lines[number - 1], column, width))

    def cells(self, number: int, start: int) -> list[tuple[int, int]]:
        """The cells listed on line ``number`` from character ``start`` on: (vertex, column)."""
        text = self.lines[number - 1].rstrip()
        out, pos = [], start
        while pos < len(text):
            m = _CELL.match(text, pos)
            if m is None:
                raise self.fail(number, pos + 1, "expected a cell (x,y)")
            x, y, column = int(m.group(2)), int(m.group(3)), m.start(1) + 1
            if not (0 <= x < self.grid.cols and 0 <= y < self.grid.rows):
                raise self.fail(
                    number, column, f"({x},{y}) is off the {self.grid.cols} x {self.grid.rows} map", len(m.group(1))
                )
            out.append((y * self.grid.cols + x + 1, column))
            pos = m.end()
            if pos < len(text):
                if text[pos] != ",":
                    raise self.fail(number, pos + 1, "expected ',' between cells")
                pos += 1
        return out

    def one_per_agent(self, number: int, start: int, what: str) -> list[tuple[int, int]]:
        cells = self.cells(number, start)
        if len(cells) != len(self.agents):
            raise self.fail(
                number,
                start + 1,
                f"{len(self.agents)} {what} expected, one for each agent of the instance, not {len(cells)}",
            )
        return cells

    def expect(self, number: int, cells: list[tuple[int, int]], wanted: list[Name], what: str) -> None:
        """Each agent's cell is its scenario start (or goal)."""
        for agent, (cell, column), want in zip(self.agents, cells, wanted, strict=True):
            if cell != want:
                raise self.fail(
                    number,
                    column,
                    f"agent {agent.id} {what} {_xy(self.grid, cell)}, but the instance says {_xy(self.grid, want)}",
                )

    def header(self) -> int:
        """Check the header lines; the number of the ``solution=`` line."""
        for number, raw in enumerate(self.lines, 1):
            line = raw.rstrip()
            if not line.strip():
                continue
            if line == SOLUTION:
                return number
            m = _KEY.match(line)
            if m is None:
                raise self.fail(number, 1, "expected a key=value header line or solution=")
            key, value = m.groups()
            if key == "agents":
                self.count(number, len(key) + 2, value)
            elif key == "makespan":
                self.totals[key] = (number, value)
            elif key == "starts" or (key == "goals" and self.check_goals):
                cells = self.one_per_agent(number, len(key) + 1, key)
                wanted = [a.start if key == "starts" else a.goal for a in self.agents]
                self.expect(number, cells, wanted, "starts at" if key == "starts" else "has the goal")
        raise InputError(
            "no solution= line: a LaCAM plan lists its time steps after solution=",
            file=self.file,
            line=max(len(self.lines), 1),
        )

    def count(self, number: int, column: int, value: str) -> None:
        if not (value.strip().isascii() and value.strip().isdigit() and len(value.strip()) <= 9):
            raise self.fail(number, column, f"agents= takes a number, not {value!r}")
        if int(value) != len(self.agents):
            raise self.fail(
                number,
                column,
                f"the plan is for {int(value)} agents, the instance has "
                f"{len(self.agents)} (a Moving AI instance takes --agents {int(value)})",
            )

    def steps(self, first: int) -> list[tuple[int, ...]]:
        """The configurations of the time steps 0, 1, 2, ... after the ``solution=`` line."""
        steps: list[tuple[int, ...]] = []
        for number in range(first, len(self.lines) + 1):
            line = self.lines[number - 1]
            if not line.strip():
                continue
            m = _STEP.match(line)
            if m is None:
                raise self.fail(number, 1, "expected a time step t:(x,y),(x,y),...")
            if int(m.group(1)) != len(steps):
                raise self.fail(
                    number,
                    1,
                    f"time step {m.group(1)} where {len(steps)} was expected (the steps count 0, 1, 2, ...)",
                    len(m.group(1)),
                )
            cells = self.one_per_agent(number, m.end(), "cells")
            if steps:
                self.moves(number, steps[-1], cells)
            else:
                self.expect(number, cells, [a.start for a in self.agents], "starts at")
            steps.append(tuple(cell for cell, _ in cells))
        if not steps:
            raise InputError(
                "the solution= section is empty (solved=0: the planner found no plan)", file=self.file, line=first - 1
            )
        return steps

    def makespan_fits(self, makespan: int) -> None:
        """The header's makespan is the last time step (a file cut short at a line's end)."""
        if "makespan" in self.totals:
            number, value = self.totals["makespan"]
            if value.strip() != str(makespan):
                raise self.fail(
                    number,
                    len("makespan") + 2,
                    f"makespan={value.strip()}, but the last time step is {makespan}: is the file cut short?",
                    max(len(value), 1),
                )

    def moves(self, number: int, before: tuple[int, ...], cells: list[tuple[int, int]]) -> None:
        for agent, x, (y, column) in zip(self.agents, before, cells, strict=True):
            if x != y and (x, y) not in self.instance.edge_modes:
                raise self.fail(
                    number,
                    column,
                    f"agent {agent.id} jumps from {_xy(self.grid, x)} to "
                    f"{_xy(self.grid, y)}: a step waits or moves to a neighbour "
                    "along an edge of the instance",
                )


def _last_arrival(path: list[int], goal: Name) -> int:
    """The smallest t from which the agent stays on its goal; the last step if it ends elsewhere."""
    end = len(path) - 1
    while path[end] == goal and end > 0 and path[end - 1] == goal:
        end -= 1
    return end


def plan_from_lacam(text: str, instance: Instance | None, file: str = "<lacam>", check_goals: bool = True) -> Plan:
    """The instance's agents, in order, get the file's columns; no charges (the format has none)."""
    reader = _Reader(text, file, instance, check_goals)
    steps = reader.steps(reader.header() + 1)
    agents = []
    for i, agent in enumerate(reader.agents):
        path = [step[i] for step in steps]
        agents.append(AgentPlan(agent.id, tuple(path[: _last_arrival(path, agent.goal) + 1])))
    reader.makespan_fits(len(steps) - 1)
    return Plan(tuple(agents))


def plan_to_lacam(plan: Plan, instance: Instance) -> str:
    """The plan as LaCAM writes one: every agent on the floor until the makespan, one whose plan
    has ended standing where it ended (its goal). Read back it gives the plan again, as long as
    no plan ends with waits on its goal (a LaCAM plan ends at the last arrival)."""
    grid = _grid(instance, "<plan>")
    if any(INTRANSIT in p.path or p.charges for p in plan):
        raise InputError("a LaCAM plan has no slow edges (intransit) and no charges")
    try:
        paths = [plan.of(a.id).path for a in instance.agents]
    except KeyError as missing:
        raise InputError(f"the plan has no path for agent {missing.args[0]}") from None
    columns = [path + path[-1:] * (plan.makespan + 1 - len(path)) for path in paths]

    def cells(vertices) -> str:
        return "".join(f"{_xy(grid, v)}," for v in vertices)

    lines = [
        f"agents={len(instance.agents)}",
        f"map_file={instance.name}.map",
        "solver=mmapf-ql",
        "solved=1",
        f"soc={plan.cost.sum_of_costs}",
        f"makespan={plan.makespan}",
        f"starts={cells(a.start for a in instance.agents)}",
        f"goals={cells(a.goal for a in instance.agents)}",
        SOLUTION,
    ]
    lines += [f"{t}:{cells(column[t] for column in columns)}" for t in range(plan.makespan + 1)]
    return "\n".join(lines) + "\n"
