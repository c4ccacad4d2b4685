"""Import of Moving AI benchmark maps (``.map``) and scenarios (``.scen``).

The benchmark has no batteries, charging stations or horizon: they come as options.
Blocked cells (``@ O T W``) become obstacles, so they stay vertices as SEMANTICS.md asks.
"""

from __future__ import annotations

from pathlib import Path

from mmapf_ql.errors import InputError
from mmapf_ql.formats.grid import build_floor
from mmapf_ql.formats.validate import validate
from mmapf_ql.model import Agent, Instance

PASSABLE, BLOCKED = set(".G"), set("@OTW")


def load_movingai(path: Path, scen: str | Path | None = None, agents: int = 2,
                  horizon: int | None = None, max_battery: int | None = None,
                  charging: tuple[int, ...] = ()) -> Instance:
    lines = path.read_text(encoding="utf-8").splitlines()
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
        raise InputError("a .map file starts with 'type octile', 'height H', 'width W', 'map'",
                         file=str(path), line=1) from None
    rows = lines[i + 1:i + 1 + height]
    if len(rows) != height:
        raise InputError(f"the map has {len(rows)} rows, the header says {height}", file=str(path))
    obstacles = set()
    for r, row in enumerate(rows, 1):
        if len(row) < width:
            raise InputError(f"map row {r} is shorter than width {width}", file=str(path), line=i + 1 + r)
        for c, char in enumerate(row[:width], 1):
            if char in BLOCKED:
                obstacles.add((r - 1) * width + c)
            elif char not in PASSABLE:
                raise InputError(f"unknown map character {char!r}", file=str(path), line=i + 1 + r, column=c)
    floor = build_floor(height, width, obstacles, set(charging), set())
    scen_path = Path(scen) if scen else path.with_suffix(path.suffix + ".scen")
    if not scen_path.is_file():
        scen_path = path.with_suffix(".scen")
    if not scen_path.is_file():
        raise InputError(f"scenario file not found for {path.name} (give --scen)", file=str(path))
    battery = max_battery if max_battery is not None else 2 * (height + width)
    chosen: list[Agent] = []
    longest = 0
    for number, line in enumerate(scen_path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip() or line.lower().startswith("version"):
            continue
        fields = line.split("\t")
        try:
            sx, sy, gx, gy = (int(f) for f in fields[4:8])
            longest = max(longest, int(float(fields[8])) if len(fields) > 8 else 0)
        except (ValueError, IndexError):
            raise InputError("a scenario line has 9 tab-separated fields: bucket, map, width, height, "
                             "start x, start y, goal x, goal y, optimal length",
                             file=str(scen_path), line=number) from None
        chosen.append(Agent(len(chosen) + 1, floor.grid.cell(sy + 1, sx + 1),
                            floor.grid.cell(gy + 1, gx + 1), battery))
        if len(chosen) == agents:
            break
    if len(chosen) < agents:
        raise InputError(f"the scenario has {len(chosen)} agents, {agents} asked for", file=str(scen_path))
    return validate(Instance(floor.vertices, floor.edges, floor.obstacles, floor.charging, tuple(chosen),
                             horizon if horizon is not None else 2 * longest + 2, battery, floor.grid,
                             path.stem), str(path))
