"""Solutions as the MAPF Tracker takes them (ShortestPathLab/mapf-tracker at 1f542fe).

One motion string per agent, in the scenario's order: ``u d l r`` move up, down, left and right,
``w`` waits, and a run may be written with its length (``5w`` for ``wwwww``;
``client/src/docs/format.mdx``, "Solution string format" and "Run-length encoding"). The origin is
the top left, so ``d`` increases y (format.mdx, "Coordinate system"), as the tracker's validator
applies the moves (``packages/validator/src/validate.ts`` lines 63-69: ``u: y - 1``, ``d: y + 1``,
``l: x - 1``, ``r: x + 1``, ``w: 0``) and reads run lengths (``src/core/Reader.ts`` line 12,
``(\\d*)([a-z])``). ``flip_up_down`` swaps ``u`` and ``d`` before anything else
(``server/src/validation/submissionRequestValidatorWorker.ts`` lines 131-135). An agent's cost is
the length of its string (``server/src/validation/submissionValidatorWorker.ts`` lines 70-87,
``sum(paths.map(path => path.length))`` over the decoded strings), and one whose string has ended
stays where it is, so a path is taken as it is written, waits and all.

A file is either the bare strings, one line per agent, or a submission in JSON, YAML or CSV with
the fields of ``client/src/docs/JSONSchema.mdx`` (``map_name``, ``scen_type``, ``type_id``,
``agents``, ``solution_plan`` as a list of strings or one string with a line per agent, optional
``flip_up_down``, ``solution_cost``, ``lower_cost``); the server's schema is
``submissionRequestValidatorWorker.ts`` lines 46-77 (strings of ``[lruwd0-9]``).
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mmapf_ql.errors import InputError, caret
from mmapf_ql.files import is_file, read_text
from mmapf_ql.formats.gridplan import count_message, jump, need_grid, plain_paths
from mmapf_ql.limits import MAX_HORIZON
from mmapf_ql.model import AgentPlan, Grid, Instance, Name, Plan

WHAT = "a MAPF Tracker solution"
MOVES = {"u": (0, -1), "d": (0, 1), "l": (-1, 0), "r": (1, 0), "w": (0, 0)}
FLIP = str.maketrans("ud", "du")
_RUN = re.compile(r"(\d*)([a-z])")
_BARE = re.compile(r"\s*(?:\d*[udlrw])+\s*\Z")
_KEY = re.compile(r"""^\s*(?:-\s*)?["']?solution_plan["']?\s*:|"solution_plan"\s*:""", re.M)
FIELDS = ("map_name", "scen_type", "type_id", "agents", "solution_plan")


def looks_like_tracker(text: str) -> bool:
    """By content: a submission has a ``solution_plan`` field (a JSON or YAML key, or a CSV
    header column); bare strings are lines of ``u d l r w`` and run lengths only."""
    if _KEY.search(text):
        return True
    first = next((line for line in text.splitlines() if line.strip()), "")
    if "solution_plan" in [f.strip().strip('"') for f in first.split(",")]:
        return True
    lines = [line for line in text.splitlines() if line.strip()]
    return bool(lines) and all(_BARE.match(line) for line in lines)


@dataclass
class Submission:
    """One solution: its strings, where each starts in the file (line, column), and its fields."""

    strings: list[str]
    where: list[tuple[int, int]]
    fields: dict[str, Any]
    line: int = 1  # where the submission starts

    @property
    def flip(self) -> bool | None:
        value = self.fields.get("flip_up_down")
        if value is None or value == "":
            return None
        if isinstance(value, str):
            return value.strip().upper() in ("TRUE", "1")
        return bool(value)

    @property
    def scenario(self) -> str | None:
        """The scenario file's name, as the benchmark names them (``<map>-<type>-<id>.scen``)."""
        f = self.fields
        if all(f.get(k) not in (None, "") for k in ("map_name", "scen_type", "type_id")):
            return f"{f['map_name']}-{f['scen_type']}-{f['type_id']}.scen"
        return None


# ---- reading the file ---------------------------------------------------------------------------


def _position(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def _locate(text: str, strings: list[str], start: int) -> tuple[list[tuple[int, int]], int]:
    """Where each string is in the text, searched in order from ``start`` (the strings hold only
    ``udlrw`` and digits, so JSON, YAML and CSV write them as they are), and where the last ends."""
    out = []
    pos = start
    for s in strings:
        found = text.find(s, pos) if s else -1
        if found >= 0:
            pos = found + len(s)
            out.append(_position(text, found))
        else:
            out.append(_position(text, pos))
    return out, pos


def _plan_strings(value: Any, file: str, line: int) -> list[str]:
    if isinstance(value, str):
        return re.split(r"\r\n|\r|\n", value.strip("\r\n")) if value.strip() else []
    if isinstance(value, list) and all(isinstance(s, str) for s in value):
        return list(value)
    raise InputError(
        "solution_plan is a list of motion strings or one string with a line per agent", file=file, line=line
    )


def _submissions_of(data: Any, file: str) -> list[dict[str, Any]]:
    items = data if isinstance(data, list) else [data]
    if not items or not all(isinstance(item, dict) for item in items):
        raise InputError("a MAPF Tracker submission is an object with map_name, ..., solution_plan", file=file)
    return items


def _key_offsets(text: str) -> list[int]:
    return [m.start() for m in re.finditer(r"solution_plan", text)]


def _structured(text: str, file: str) -> list[Submission]:
    """A JSON, YAML or CSV submission (one or several)."""
    first = text.lstrip()[:1]
    items: list[dict[str, Any]]
    if first in "{[":
        try:
            items = _submissions_of(json.loads(text), file)
        except json.JSONDecodeError as exc:
            raise InputError(f"invalid JSON: {exc.msg}", file, exc.lineno, exc.colno) from None
        except (RecursionError, ValueError) as exc:
            raise InputError(f"invalid JSON: {str(exc).split(';')[0]}", file) from None
    elif _KEY.search(text):
        items = _yaml(text, file)
    else:
        items = _csv(text, file)
    keys = _key_offsets(text)
    out = []
    end = 0
    for n, item in enumerate(items):
        key = keys[n] if n < len(keys) else end  # a CSV names the field once, in its header
        line = _position(text, max(key, end))[0]
        strings = _plan_strings(item.get("solution_plan", []), file, line)
        where, end = _locate(text, strings, max(key, end))
        out.append(Submission(strings, where, item, line))
    return out


def _yaml(text: str, file: str) -> list[dict[str, Any]]:
    import yaml

    try:
        docs = [d for d in yaml.safe_load_all(text) if d is not None]
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line, column = (mark.line + 1, mark.column + 1) if mark is not None else (None, None)
        raise InputError(f"invalid YAML: {getattr(exc, 'problem', None) or exc}", file, line, column) from None
    items: list[dict[str, Any]] = []
    for doc in docs:
        items += _submissions_of(doc, file)
    return items


def _csv(text: str, file: str) -> list[dict[str, Any]]:
    rows = list(csv.DictReader(io.StringIO(text)))
    if not rows or "solution_plan" not in rows[0]:
        raise InputError("a CSV submission has a header row naming solution_plan", file=file, line=1)
    items = []
    for row in rows:
        item: dict[str, Any] = {k.strip(): v for k, v in row.items() if k is not None}
        for key in ("type_id", "agents", "solution_cost", "lower_cost"):
            value = item.get(key)
            if isinstance(value, str) and value.strip().isdigit():
                item[key] = int(value)
        items.append(item)
    return items


def read_submissions(text: str, file: str) -> list[Submission]:
    """Every solution the file holds: bare strings are one submission without fields."""
    lines = text.splitlines()
    first = text.lstrip()[:1]
    header = next((line for line in lines if line.strip()), "")
    if not (first and first in "{[") and not _KEY.search(text) and "solution_plan" not in header:
        while lines and not lines[-1].strip():
            lines.pop()
        return [Submission([line.strip() for line in lines], [(n, 1) for n in range(1, len(lines) + 1)], {})]
    return _structured(text, file)


def choose(submissions: list[Submission], agents: int | None, file: str) -> Submission:
    """The one solution for an instance of ``agents`` agents (any, when there is only one)."""
    if len(submissions) == 1:
        return submissions[0]
    fitting = [s for s in submissions if agents is None or s.fields.get("agents", len(s.strings)) == agents]
    if len(fitting) == 1:
        return fitting[0]
    counts = ", ".join(str(s.fields.get("agents", len(s.strings))) for s in submissions)
    raise InputError(
        f"the file holds {len(submissions)} solutions (for {counts} agents); "
        + ("none" if not fitting else "more than one")
        + f" is for {agents} agents: give a file with one, or --agents to choose",
        file=file,
    )


# ---- a submission against its instance ----------------------------------------------------------


class _Reader:
    def __init__(self, text: str, instance: Instance | None, file: str, flip: bool):
        self.text, self.file, self.flip = text, file, flip
        self.instance, self.grid = need_grid(instance, file, WHAT)
        self.lines = text.splitlines()

    def fail(self, line: int, column: int, message: str, width: int = 1) -> InputError:
        context = caret(self.lines[line - 1], column, width) if 0 < line <= len(self.lines) else None
        return InputError(message, self.file, line, column, context)

    def fields(self, sub: Submission) -> None:
        """The submission's own checks: its agent count and its cost."""
        wanted = len(self.instance.agents)
        agents = sub.fields.get("agents")
        if agents is not None:
            if not isinstance(agents, int) or isinstance(agents, bool):
                raise InputError(f"agents is a number, not {agents!r}", file=self.file, line=sub.line)
            if agents != len(sub.strings):
                raise InputError(
                    f"agents says {agents}, solution_plan has {len(sub.strings)} paths", file=self.file, line=sub.line
                )
        if len(sub.strings) != wanted:
            line = sub.where[wanted][0] if len(sub.where) > wanted else sub.line
            raise InputError(count_message(len(sub.strings), self.instance), file=self.file, line=line)

    def path(self, index: int, string: str, where: tuple[int, int]) -> tuple[int, ...]:
        agent = self.instance.agents[index]
        line, column = where
        grid: Grid = self.grid
        if not isinstance(agent.start, int):
            raise InputError(f"agent {agent.id} does not start on a grid cell", file=self.file, line=line)
        row, col = grid.coords(agent.start)
        x, y = col - 1, row - 1
        cells = [agent.start]
        pos = 0
        for m in _RUN.finditer(string):
            if m.start() != pos:
                break
            at = column + m.start()
            count, move = m.group(1), m.group(2)
            if move not in MOVES:
                raise self.fail(line, at + len(count), f"{move!r} is not a move: the moves are u, d, l, r and w")
            n = int(count) if count else 1
            if count and (n == 0 or len(count) > 6 or n > MAX_HORIZON):
                raise self.fail(
                    line, at, f"a run of {count} moves: a run length is from 1 to {MAX_HORIZON:,}", len(m.group())
                )
            if len(cells) - 1 + n > MAX_HORIZON:
                raise self.fail(
                    line, at, f"agent {agent.id}'s path is longer than {MAX_HORIZON:,} steps", len(m.group())
                )
            dx, dy = MOVES[move.translate(FLIP) if self.flip else move]
            for _ in range(n):
                x, y = x + dx, y + dy
                if not (0 <= x < grid.cols and 0 <= y < grid.rows):
                    raise self.fail(
                        line,
                        at,
                        f"agent {agent.id} leaves the {grid.cols} x {grid.rows} map at step {len(cells)}: "
                        f"({x},{y}) after {move!r}" + (" (flip_up_down is on)" if self.flip else ""),
                        len(m.group()),
                    )
                cell = grid.cell(y + 1, x + 1)
                if jump(self.instance, cells[-1], cell):
                    raise self.fail(
                        line,
                        at,
                        f"agent {agent.id} cannot move {move!r} from ({x - dx},{y - dy}) to ({x},{y}) at step "
                        f"{len(cells)}: there is no edge between them",
                        len(m.group()),
                    )
                cells.append(cell)
            pos = m.end()
        if pos != len(string):
            bad = string[pos]
            raise self.fail(
                line,
                column + pos,
                f"{bad!r} is not a move: the moves are u, d, l, r and w, each with an optional run length (5w)",
            )
        return tuple(cells)

    def plan(self, sub: Submission) -> Plan:
        self.fields(sub)
        paths = tuple(
            AgentPlan(a.id, self.path(i, s, w))
            for i, (a, s, w) in enumerate(zip(self.instance.agents, sub.strings, sub.where, strict=True))
        )
        plan = Plan(paths)
        cost = sub.fields.get("solution_cost")
        if cost not in (None, "") and cost != plan.cost.sum_of_costs:
            raise InputError(
                f"solution_cost says {cost}, the paths' lengths sum to {plan.cost.sum_of_costs}",
                file=self.file,
                line=sub.line,
            )
        return plan


def plan_from_tracker(
    text: str, instance: Instance | None, file: str = "<tracker>", flip_up_down: bool = False
) -> Plan:
    """The instance's agents get the strings in order. ``flip_up_down`` (``--flip-up-down``)
    swaps u and d where the file does not say (a submission's own ``flip_up_down`` decides)."""
    need_grid(instance, file, WHAT)
    assert instance is not None
    sub = choose(read_submissions(text, file), len(instance.agents), file)
    flip = sub.flip if sub.flip is not None else flip_up_down
    return _Reader(text, instance, file, flip).plan(sub)


# ---- writing ------------------------------------------------------------------------------------


def _encode(moves: str) -> str:
    """Runs of two or more as ``<n><move>``, single moves alone (format.mdx: "encode single
    actions as w rather than as 1w")."""
    out = []
    for m in re.finditer(r"(.)\1*", moves):
        run = m.group()
        out.append(run if len(run) == 1 else f"{len(run)}{run[0]}")
    return "".join(out)


def motion_strings(plan: Plan, instance: Instance, flip_up_down: bool = False, encode: bool = True) -> list[str]:
    _, grid = need_grid(instance, "<plan>", WHAT)
    names = {delta: move for move, delta in MOVES.items()}
    out = []
    for path in plain_paths(plan, instance, WHAT):
        moves = []
        for a, b in itertools.pairwise(path):
            (ra, ca), (rb, cb) = grid.coords(_cell(a)), grid.coords(_cell(b))
            move = names.get((cb - ca, rb - ra))
            if move is None:
                raise InputError(f"the plan jumps from {a} to {b}: a tracker string moves one cell a step")
            moves.append(move.translate(FLIP) if flip_up_down else move)
        text = "".join(moves)
        out.append(_encode(text) if encode else text)
    return out


def _cell(v: Name) -> int:
    if not isinstance(v, int):
        raise InputError(f"{v} is not a grid cell: a tracker string moves on a grid")
    return v


def plan_to_tracker(plan: Plan, instance: Instance, flip_up_down: bool = False) -> str:
    """The bare strings, one line per agent in the instance's order."""
    return "".join(s + "\n" for s in motion_strings(plan, instance, flip_up_down))


def plan_to_submission(plan: Plan, instance: Instance, scenario: Path | None = None) -> str:
    """A JSON submission: the map and scenario named from the scenario file's name
    (``<map>-<type>-<id>.scen``, as the benchmark names them) where it has that form."""
    fields: dict[str, Any] = {"map_name": instance.name}
    if scenario is not None and (m := re.fullmatch(r"(.+)-([a-z]+)-(\d+)\.scen", scenario.name)):
        fields.update(map_name=m.group(1), scen_type=m.group(2), type_id=int(m.group(3)))
    fields.update(
        agents=len(instance.agents),
        solution_cost=plan.cost.sum_of_costs,
        solution_plan=motion_strings(plan, instance),
    )
    return json.dumps(fields, indent=2) + "\n"


# ---- the instance a submission names --------------------------------------------------------------


def named_instance(plan_file: Path, folder: Path) -> tuple[Path, Path, int] | None:
    """The map, scenario and number of agents a submission names, found in ``folder``; None for
    bare strings or a submission without the fields."""
    text = read_text(plan_file, "plan file")
    if not looks_like_tracker(text):
        return None
    subs = read_submissions(text, str(plan_file))
    if len(subs) != 1 or subs[0].scenario is None:
        return None
    sub = subs[0]
    names = (f"{sub.fields['map_name']}.map", str(sub.scenario))
    if any(Path(name).name != name or name.startswith(".") for name in names):  # files in the folder, not paths
        raise InputError(
            f"the submission's map_name and scenario must name files, not {' or '.join(map(repr, names))}",
            file=str(plan_file),
            line=sub.line,
        )
    map_path, scen_path = (folder / name for name in names)
    for path in (map_path, scen_path):
        if not is_file(path):
            raise InputError(
                f"the submission names {path.name} (map_name, scen_type, type_id), which is not in {folder}",
                file=str(plan_file),
                line=sub.line,
            )
    agents = sub.fields.get("agents")
    return map_path, scen_path, agents if isinstance(agents, int) and agents > 0 else len(sub.strings)
