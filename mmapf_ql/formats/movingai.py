"""Import of Moving AI benchmark maps (``.map``) and scenarios (``.scen``).

The benchmark has no batteries, charging stations or horizon: they come as options. Its agents
stay on their goals (the MAPF rule), so the import's goal rule is ``stay`` unless told otherwise.
Terrain follows the benchmark's definition (Sturtevant 2012): ``. G`` passable; ``@ O T``
blocked, imported as obstacles (so they stay vertices, as SEMANTICS.md asks); ``S`` swamp,
passable from regular terrain, a slow zone; ``W`` water, traversable but not passable from
terrain, cells joined only to other water cells.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mmapf_ql.errors import InputError
from mmapf_ql.files import is_file, read_text
from mmapf_ql.formats.definitions import Definitions, InstanceSource, Location, MapRow
from mmapf_ql.formats.grid import build_floor, check_floor
from mmapf_ql.formats.validate import validate
from mmapf_ql.limits import MAX_HORIZON
from mmapf_ql.model import STAY, Agent, Grid, Instance

TERRAIN = {".": "free", "G": "free", "@": "obstacle", "O": "obstacle", "T": "obstacle", "S": "swamp", "W": "water"}


@dataclass(frozen=True)
class _Map:
    grid: Grid
    cells: dict[str, set[int]]  # terrain kind (TERRAIN's values) → its cell ids
    rows: tuple[MapRow, ...]


def load_movingai(path: Path, **options: Any) -> Instance:
    """The instance alone (``read_movingai`` names the options)."""
    return read_movingai(path, **options).instance


def read_movingai(
    path: Path,
    scen: str | Path | None = None,
    agents: int = 2,
    horizon: int | None = None,
    max_battery: int | None = None,
    charging: tuple[int, ...] = (),
    at_goal: str = STAY,
) -> InstanceSource:
    """The instance, and where its agents (scenario lines) and cells (map lines) are."""
    terrain = _read_map(path)
    grid = terrain.grid
    floor = build_floor(
        grid.rows, grid.cols, terrain.cells["obstacle"], set(charging), terrain.cells["swamp"], terrain.cells["water"]
    )
    battery = max_battery if max_battery is not None else 2 * (grid.rows + grid.cols)
    scen_path = _scenario_path(path, scen)
    chosen, longest, lines = _read_scenario(scen_path, grid, agents, battery)
    instance = validate(
        Instance(
            floor.vertices,
            floor.edges,
            floor.obstacles,
            floor.charging,
            chosen,
            horizon if horizon is not None else 2 * longest + 2,
            battery,
            floor.grid,
            path.stem,
            at_goal,
        ),
        str(path),
    )
    agents_at = {a.id: Location(str(scen_path), line) for a, line in zip(chosen, lines, strict=True)}
    return InstanceSource(instance, Definitions(agents_at, rows=terrain.rows, files=(str(path), str(scen_path))))


def _read_map(path: Path) -> _Map:
    lines = read_text(path, "map file").splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip().lower() != "map":
        key, _, value = lines[i].strip().partition(" ")
        if key:
            header[key.lower()] = value.strip()
        i += 1
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise InputError(
            "a .map file starts with 'type octile', 'height H', 'width W', 'map'", file=str(path), line=1
        ) from None
    if height < 1 or width < 1:
        raise InputError(f"the map is {height} × {width}: a map has rows and columns", file=str(path), line=1)
    check_floor(height, width, str(path))
    rows = lines[i + 1 : i + 1 + height]
    if len(rows) != height:
        raise InputError(f"the map has {len(rows)} rows, the header says {height}", file=str(path))
    cells: dict[str, set[int]] = {kind: set() for kind in TERRAIN.values()}
    for r, row in enumerate(rows, 1):
        if len(row) < width:
            raise InputError(f"map row {r} is shorter than width {width}", file=str(path), line=i + 1 + r)
        for c, char in enumerate(row[:width], 1):
            if char not in TERRAIN:
                raise InputError(
                    f"unknown map character {char!r} (the terrains are {''.join(TERRAIN)})",
                    file=str(path),
                    line=i + 1 + r,
                    column=c,
                )
            cells[TERRAIN[char]].add((r - 1) * width + c)
    return _Map(Grid(height, width), cells, tuple(MapRow(str(path), i + 1 + r, row) for r, row in enumerate(rows, 1)))


def _scenario_path(path: Path, scen: str | Path | None) -> Path:
    scen_path = Path(scen) if scen else path.with_suffix(path.suffix + ".scen")
    if not is_file(scen_path):
        scen_path = path.with_suffix(".scen")
    if not is_file(scen_path):
        raise InputError(f"scenario file not found for {path.name} (give --scen)", file=str(path))
    return scen_path


_FIELDS = "bucket, map, width, height, start x, start y, goal x, goal y, optimal length"


def _read_scenario(path: Path, grid: Grid, agents: int, battery: int) -> tuple[tuple[Agent, ...], int, tuple[int, ...]]:
    """The first ``agents`` agents of the scenario, numbered 1.., the longest optimal length, and
    the line of each agent."""
    if agents < 1:
        raise InputError(f"the number of agents (--agents) must be at least 1, not {agents}", file=str(path))
    chosen: list[Agent] = []
    lines: list[int] = []
    longest = 0
    for number, line in enumerate(read_text(path, "scenario file").splitlines(), 1):
        if not line.strip() or line.lower().startswith("version"):
            continue
        fields = line.split("\t")
        try:
            sx, sy, gx, gy = (int(f) for f in fields[4:8])
            length = float(fields[8]) if len(fields) > 8 else 0.0
            if not 0 <= length <= MAX_HORIZON:  # also nan and inf
                raise ValueError(length)
            longest = max(longest, int(length))
        except (ValueError, IndexError):
            raise InputError(
                f"a scenario line has 9 tab-separated fields: {_FIELDS}", file=str(path), line=number
            ) from None
        for index, (x, y) in ((4, (sx, sy)), (6, (gx, gy))):
            if not (0 <= x < grid.cols and 0 <= y < grid.rows):
                raise InputError(
                    f"({x}, {y}) is outside the {grid.cols} x {grid.rows} map "
                    f"(x in 0..{grid.cols - 1}, y in 0..{grid.rows - 1})",
                    file=str(path),
                    line=number,
                    column=sum(len(f) + 1 for f in fields[:index]) + 1,
                )
        chosen.append(Agent(len(chosen) + 1, grid.cell(sy + 1, sx + 1), grid.cell(gy + 1, gx + 1), battery))
        lines.append(number)
        if len(chosen) == agents:
            break
    if len(chosen) < agents:
        raise InputError(f"the scenario has {len(chosen)} agents, {agents} asked for", file=str(path))
    return tuple(chosen), longest, tuple(lines)
