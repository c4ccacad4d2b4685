"""The warehouse TOML format: the one a person writes (documented in docs/formats.md)."""

from __future__ import annotations

import re
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

from mmapf_ql.errors import InputError
from mmapf_ql.files import read_text
from mmapf_ql.formats.definitions import Definitions, InstanceSource, Location, MapRow
from mmapf_ql.formats.grid import build_floor, check_floor
from mmapf_ql.formats.validate import validate
from mmapf_ql.model import GOAL_RULES, LEAVE, NORMAL, SLOW, STAY, Agent, Edge, Instance, Name, parse_name

LEGEND = {".": "free", "#": "obstacle", "C": "charging", "S": "slow"}
_MODES = {"normal": NORMAL, "n": NORMAL, "slow": SLOW, "s": SLOW}


def load_toml(path: Path) -> Instance:
    return read_toml(path).instance


_DECODE_AT = re.compile(r"\s*\(at line (\d+), column (\d+)\)$")


def read_toml(path: Path) -> InstanceSource:
    """The instance, and the lines that define its agents and map rows (a benchmark floor's
    are in its map and scenario files)."""
    text = read_text(path, "instance file")
    if len(text) > PRESCAN_CHARS:
        _prescan(text, str(path))
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        at = _DECODE_AT.search(str(exc))  # tomllib says where only in its message (until 3.14)
        message = str(exc)[: at.start()] if at else str(exc)
        raise InputError(
            f"invalid TOML: {message}",
            file=str(path),
            line=int(at.group(1)) if at else None,
            column=int(at.group(2)) if at else None,
        ) from None
    except (RecursionError, ValueError) as exc:  # nested too deeply; a number of 5,000 digits
        raise InputError(f"invalid TOML: {str(exc).split(';')[0]}", file=str(path)) from None
    try:
        if "movingai" in data:
            source = _benchmark(data, path)
            return replace(
                source, definitions=replace(source.definitions, files=(str(path), *source.definitions.files))
            )
        instance = _instance(data, path.stem)
    except _TomlError as exc:
        raise InputError(exc.message, file=str(path), line=_line_of(text, exc.needle)) from None
    return InstanceSource(instance, _definitions(text, str(path), instance))


PRESCAN_CHARS = 1 << 20
"""Above this size, the map's rows and columns are counted before the TOML is parsed (parsing 4 MB
takes a second): a map too large for the limits is refused at once."""
_MAP = re.compile(r'^map\s*=\s*"""\n?(.*?)"""', re.MULTILINE | re.DOTALL)


def _prescan(text: str, file: str) -> None:
    found = _MAP.search(text)
    if found is None:
        return
    rows = [row for row in found.group(1).splitlines() if row.strip()]
    if rows:
        check_floor(len(rows), len(rows[0].replace(" ", "")), file)


def _definitions(text: str, file: str, instance: Instance) -> Definitions:
    """Each [[agent]] table's ``id`` line, in the order the reader took them, and the map's rows."""
    lines = text.splitlines()
    headers = [i for i, line in enumerate(lines) if re.match(r"\s*\[\[\s*agent\s*\]\]", line)]
    agents: dict[Name, Location] = {}
    if len(headers) == len(instance.agents):
        for agent, header in zip(instance.agents, headers, strict=True):
            where = Location(file, header + 1)
            for i in range(header + 1, len(lines)):
                if lines[i].lstrip().startswith("["):
                    break
                if found := re.match(r"\s*id\s*=\s*", lines[i]):
                    value = lines[i][found.end() :].split("#")[0].rstrip()
                    where = Location(file, i + 1, found.end() + 1, found.end() + 1 + len(value))
                    break
            agents[agent.id] = where
    return Definitions(agents, rows=_map_rows(lines, file), files=(file,))


def _map_rows(lines: list[str], file: str) -> tuple[MapRow, ...]:
    """The file lines of the ``map`` string's rows (blank lines are not rows, as for the reader)."""
    start = next((i for i, line in enumerate(lines) if re.match(r"\s*map\s*=", line)), None)
    if start is None:
        return ()
    rows: list[MapRow] = []
    for i in range(start, len(lines)):
        line, begin = lines[i], 0
        if i == start:  # map = """ opens the string; a one-line string is not placed
            begin = line.find('"""', line.index("=") + 1) + 3
            if begin < 3:
                return ()
        closes = line.find('"""', begin)
        end = closes if closes >= 0 else len(line)
        if line[begin:end].strip():
            rows.append(MapRow(file, i + 1, line[:end], begin))
        if closes >= 0:
            break
    return tuple(rows)


class _TomlError(Exception):
    """A semantic error in parsed TOML; ``needle`` is text that finds its line again."""

    def __init__(self, message: str, needle: str | None = None):
        super().__init__(message)
        self.message, self.needle = message, needle


def _line_of(text: str, needle: str | None) -> int | None:
    if needle:
        for number, line in enumerate(text.splitlines(), 1):
            if needle in line:
                return number
    return None


def _require(data: dict, key: str, kind: type, where: str) -> Any:
    if key not in data:
        raise _TomlError(f"{where}: missing key {key!r}")
    value = data[key]
    if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise _TomlError(f"{where}: {key!r} must be an integer, not {value!r}", f"{key}")
    if kind is not int and not isinstance(value, kind):
        raise _TomlError(f"{where}: {key!r} must be a {kind.__name__}", f"{key}")
    return value


def _tables(data: dict, key: str) -> list[dict]:
    """An array of tables (``[[agent]]``, ``[[edge]]``), empty where it is not given."""
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
        raise _TomlError(f"{key} is an array of tables: write each as [[{key}]] with its keys below it", key)
    return value


def _benchmark(data: dict, path: Path) -> InstanceSource:
    """A floor that is a Moving AI map and scenario (paths relative to the TOML file), with what
    the benchmark leaves out: how many agents, the horizon, batteries, stations, the goal rule.
    So a script can ``load`` a real floor with its settings, as ``--agents`` and friends give
    them on the command line."""
    from mmapf_ql.formats.movingai import read_movingai

    table = data["movingai"]
    if not isinstance(table, dict):
        raise _TomlError('[movingai] is a table: map = "x.map", agents = N (scen = "x.scen")', "movingai")
    agents = _require(table, "agents", int, "[movingai]")
    charging = table.get("charging", [])
    if not isinstance(charging, list) or not all(isinstance(c, int) and not isinstance(c, bool) for c in charging):
        raise _TomlError("[movingai] charging: a list of cell ids", "charging")
    optional = {}
    for key in ("horizon", "max_battery"):
        if key in data:
            optional[key] = _require(data, key, int, "instance")
    at_goal = data.get("at_goal", STAY)
    if at_goal not in GOAL_RULES:
        raise _TomlError(f'at_goal must be "leave" or "stay", not {at_goal!r}', "at_goal")
    scen = table.get("scen")
    source = read_movingai(
        path.parent / _require(table, "map", str, "[movingai]"),
        path.parent / scen if isinstance(scen, str) else None,
        agents,
        charging=tuple(charging),
        at_goal=at_goal,
        **optional,
    )
    return replace(source, instance=replace(source.instance, name=str(data.get("name", path.stem))))


def _instance(data: dict, default_name: str) -> Instance:
    horizon = _require(data, "horizon", int, "instance")
    max_battery = _require(data, "max_battery", int, "instance")
    if horizon < 0 or max_battery < 1:
        raise _TomlError("horizon must be ≥ 0 and max_battery ≥ 1", "horizon")
    rows = [row.replace(" ", "") for row in _require(data, "map", str, "instance").splitlines()]
    rows = [row for row in rows if row]
    if not rows:
        raise _TomlError("the map has no rows", "map")
    cols = len(rows[0])
    check_floor(len(rows), cols)
    cells: dict[str, set[int]] = {kind: set() for kind in LEGEND.values()}
    for r, row in enumerate(rows, 1):
        if len(row) != cols:
            raise _TomlError(f"map row {r} has {len(row)} cells, row 1 has {cols}", row)
        for c, char in enumerate(row, 1):
            if char not in LEGEND:
                raise _TomlError(
                    f"map row {r}, column {c}: unknown cell {char!r} "
                    f"(legend: . free, # obstacle, C charging station, S slow zone)",
                    row,
                )
            cells[LEGEND[char]].add((r - 1) * cols + c)
    floor = build_floor(len(rows), cols, cells["obstacle"], cells["charging"], cells["slow"])

    def cell(value: Any, where: str) -> int:
        if isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) for v in value):
            r, c = value
            if not (1 <= r <= floor.grid.rows and 1 <= c <= floor.grid.cols):
                raise _TomlError(f"{where}: [{r}, {c}] is outside the {floor.grid.rows}×{floor.grid.cols} map")
            return floor.grid.cell(r, c)
        if isinstance(value, int) and not isinstance(value, bool):
            if not 1 <= value <= floor.grid.rows * floor.grid.cols:
                raise _TomlError(
                    f"{where}: cell {value} is outside the map (cells 1..{floor.grid.rows * floor.grid.cols})"
                )
            return value
        raise _TomlError(f"{where}: a cell is a number or [row, col], not {value!r}")

    modes = {(e.src, e.dst): e.mode for e in floor.edges}
    for i, override in enumerate(_tables(data, "edge"), 1):
        where = f"edge #{i}"
        x, y = cell(override.get("from"), where), cell(override.get("to"), where)
        if (x, y) not in modes:
            raise _TomlError(f"{where}: cells {x} and {y} are not neighbours")
        mode = _MODES.get(str(override.get("mode", "")).lower())
        if mode is None:
            raise _TomlError(f"{where}: mode must be 'normal' or 'slow'")
        modes[(x, y)] = mode
        if override.get("both_ways", True):
            modes[(y, x)] = mode

    agents: list[Agent] = []
    for table in _tables(data, "agent"):
        raw_id = table.get("id")
        if isinstance(raw_id, bool) or not isinstance(raw_id, (int, str)):
            raise _TomlError("every [[agent]] needs an id (a number or an ASP constant)", "[[agent]]")
        try:
            agent_id: Name = parse_name(str(raw_id))
        except ValueError as exc:
            raise _TomlError(f"agent id: {exc}", f"{raw_id}") from None
        where = f"agent {agent_id}"
        if agent_id in {a.id for a in agents}:
            raise _TomlError(f"{where} is defined twice")
        waypoints = table.get("waypoints", [])
        if not isinstance(waypoints, list):
            raise _TomlError(f"{where}: waypoints is a list of cells, such as [7] or [[2, 3], 9]", "waypoints")
        battery = table.get("battery", max_battery)
        if isinstance(battery, bool) or not isinstance(battery, int) or not 0 <= battery <= max_battery:
            raise _TomlError(f"{where}: battery must be an integer in 0..{max_battery}")
        agents.append(
            Agent(
                id=agent_id,
                start=cell(table.get("start"), f"{where}: start"),
                goal=cell(table.get("goal"), f"{where}: goal"),
                battery=battery,
                waypoints=tuple(cell(w, f"{where}: waypoint") for w in waypoints),
            )
        )
    if not agents:
        raise _TomlError("the instance has no [[agent]] tables")
    edges = tuple(Edge(x, y, m) for (x, y), m in modes.items())
    at_goal = data.get("at_goal", LEAVE)
    if at_goal not in GOAL_RULES:
        raise _TomlError(f'at_goal must be "leave" or "stay", not {at_goal!r}', "at_goal")
    return validate(
        Instance(
            floor.vertices,
            edges,
            floor.obstacles,
            floor.charging,
            tuple(agents),
            horizon,
            max_battery,
            floor.grid,
            str(data.get("name", default_name)),
            at_goal,
        )
    )
