"""The real floors' cases: maps, scenarios and LaCAM's plans in bench/real/, the horizon rule,
and running a process with its memory capped and its time limited (bench/real.py, bench/plans.py)."""

from __future__ import annotations

import contextlib
import math
import os
import resource
import signal
import statistics
import subprocess
import tempfile
import threading
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REAL = ROOT / "bench" / "real"
PLANS = REAL / "plans"
PEERS = [ROOT.parent / "shared" / "peers" / "bin", Path("/work/shared/peers/bin")]
"""Where the peers are looked for (../shared/peers/README.md): the first that has the binary."""

SMALL = (10, 20, 50, 100)
LARGE = (10, 20, 50, 100, 200)
FAMILIES: dict[str, tuple[int, ...]] = {
    "room-32-32-4": SMALL,
    "maze-32-32-2": SMALL,
    "den312d": LARGE,
    "empty-32-32": SMALL,
    "random-32-32-10": SMALL,
    "random-64-64-10": LARGE,
    "warehouse-10-20-10-2-1": SMALL,
    "warehouse-20-40-10-2-1": LARGE,
}
"""The maps (bench/real/README.md) and their default agent counts (the plans committed): 200 on the
large maps but the small warehouse, whose 200-agent plan would be the largest file (0.7 MB;
``--agents 200`` and bench/plans.py make it). The 32 x 32 floors hold 333 to 512 agents in a
scenario, the others 1,000."""
SCENARIOS = ("random-1", "random-2", "random-3")
EVERY_SCENARIO_UP_TO = 50
"""Up to this many agents a case runs on every scenario of SCENARIOS, above on the first only."""
SLACK = 10
FLOOR = 0.25
"""Issue 39's goal: Π within 2 x EECBS's time, and within 0.5 s (2 x FLOOR) where EECBS takes less."""
EECBS_LIMIT = 60.0
TYPES = ("QW2", "QP1", "QP2", "QP3", "QP4", "QP5", "QC1", "QC2", "QC4")
"""The question types sampled (the benchmark has no charging stations: no QC questions)."""
GRACE = 1.0
"""An answer is in time when it takes at most its budget plus this."""
MEMORY_GB = 6.0  # address space per process: a runaway grounding fails, not the machine
EXACT_GB = 16.0  # the unbounded reference needs more (random-32-32-10 N10: about 12 GB under stay)
EXACT_CASES = {("random-32-32-10", "random-1", 10), ("warehouse-10-20-10-2-1", "random-1", 5)}
"""Where ``--exact`` also answers with the horizon program (no cost bounds) and compares."""
GOAL_RSS_MB = 2048


# ---- cases -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    map: str
    scen: str
    agents: int
    rule: str = "stay"

    @property
    def map_file(self) -> Path:
        return REAL / f"{self.map}.map"

    @property
    def scen_file(self) -> Path:
        return REAL / f"{self.map}-{self.scen}.scen"

    @property
    def plan_file(self) -> Path:
        return PLANS / f"lacam-{self.map}-{self.scen}-N{self.agents}.txt"

    @property
    def exact(self) -> bool:
        return (self.map, self.scen, self.agents) in EXACT_CASES


def scenario(name: str) -> str:
    """``2`` or ``random-2``: the scenario's name (``even-1`` too)."""
    return f"random-{name}" if name.isdigit() else name


def case_list(
    maps: Sequence[str] | None = None,
    scens: Sequence[str] | None = None,
    agents: Sequence[int] | None = None,
    rules: Sequence[str] = ("stay",),
) -> list[Case]:
    """Every map (FAMILIES' order) x agent count (the map's, or ``agents``) x scenario (``scens``,
    or SCENARIOS up to EVERY_SCENARIO_UP_TO agents and the first above) x goal rule."""
    out = []
    for name in maps or FAMILIES:
        if name not in FAMILIES and not (REAL / f"{name}.map").is_file():
            raise SystemExit(f"no map {name} in bench/real (the maps: {', '.join(FAMILIES)})")
        for n in agents or FAMILIES.get(name, LARGE[:3]):
            chosen = [scenario(s) for s in scens] if scens else SCENARIOS[: 3 if n <= EVERY_SCENARIO_UP_TO else 1]
            out += [Case(name, s, n, rule) for s in chosen for rule in rules]
    return out


# ---- the horizon -----------------------------------------------------------------------------


def lacam_header(path: Path) -> dict[str, str]:
    """A LaCAM result's ``key=value`` lines before ``solution=``."""
    out = {}
    for line in path.read_text().splitlines():
        if line.strip() == "solution=":
            break
        key, sep, value = line.partition("=")
        if sep:
            out[key.strip()] = value.strip()
    return out


def grid_of(map_file: Path) -> tuple[int, int, list[bool]]:
    """Width, height and which cells are passable (``.`` and ``G``) of a Moving AI map."""
    lines = map_file.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().lower() == "map") + 1
    header = dict(line.split(maxsplit=1) for line in lines[: start - 1] if line.strip())
    width, height = int(header["width"]), int(header["height"])
    rows = [row[:width] for row in lines[start : start + height]]
    if set("".join(rows)) - set(".G@OT"):
        raise ValueError(f"{map_file.name}: the horizon rule knows the terrains .G@OT only")
    return width, height, [c in ".G" for row in rows for c in row]


def scenario_agents(scen_file: Path, n: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """The first n agents' start and goal (x, y)."""
    out = []
    for line in scen_file.read_text().splitlines()[1:]:
        f = line.split("\t")
        if len(f) >= 8:
            out.append(((int(f[4]), int(f[5])), (int(f[6]), int(f[7]))))
        if len(out) == n:
            return out
    raise ValueError(f"{scen_file.name} has {len(out)} agents, not {n}")


def shortest_paths(map_file: Path, scen_file: Path, n: int) -> list[int]:
    """Each agent's shortest path length (moves, 4-connected), by breadth-first search."""
    width, height, free = grid_of(map_file)
    size = width * height
    out = []
    for (sx, sy), (gx, gy) in scenario_agents(scen_file, n):
        source, target = sy * width + sx, gy * width + gx
        dist = {source: 0}
        queue = deque([source])
        while queue and target not in dist:
            v = queue.popleft()
            x = v % width
            for u, inside in (
                (v - width, v >= width),
                (v + width, v + width < size),
                (v - 1, x > 0),
                (v + 1, x < width - 1),
            ):
                if inside and free[u] and u not in dist:
                    dist[u] = dist[v] + 1
                    queue.append(u)
        if target not in dist:
            raise ValueError(f"agent {len(out) + 1} cannot reach its goal")
        out.append(dist[target])
    return out


def never_binds(lacam_soc: int, paths: Sequence[int]) -> int:
    """The horizon from which on no optimal plan is cut: in a plan that costs at most LaCAM's sum
    of costs, an agent costs at most its shortest path plus the others' and its own losses."""
    return max(paths) + lacam_soc - sum(paths)


def horizon_rule(makespan: int, longest: int, safe: int) -> int:
    """H = max(LaCAM's makespan, min(never_binds, 2 x the longest shortest path)) + SLACK."""
    return max(makespan, min(safe, 2 * longest)) + SLACK


@dataclass(frozen=True)
class Horizon:
    value: int
    longest: int
    makespan: int
    safe: int  # never_binds

    @property
    def proven(self) -> bool:
        return self.value >= self.safe


def horizon(case: Case) -> Horizon:
    header = lacam_header(case.plan_file)
    paths = shortest_paths(case.map_file, case.scen_file, case.agents)
    makespan, safe = int(header["makespan"]), never_binds(int(header["soc"]), paths)
    return Horizon(horizon_rule(makespan, max(paths), safe), max(paths), makespan, safe)


def load_case(case: Case, h: int):
    """The instance under horizon ``h`` (batteries that never run out) and LaCAM's plan."""
    from mmapf_ql.formats.movingai import load_movingai
    from mmapf_ql.formats.plans import load_plan

    instance = load_movingai(
        case.map_file, scen=case.scen_file, agents=case.agents, horizon=h, max_battery=h + 1, at_goal=case.rule
    )
    return instance, load_plan(case.plan_file, instance)


# ---- statistics ------------------------------------------------------------------------------


def quantile(values: Sequence[float], q: float) -> float:
    """The nearest-rank q-quantile: the smallest value with at least q of them at or below it."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))]


def spread(values: Sequence[float]) -> tuple[float, float, float] | None:
    """Median, 90th percentile and maximum; None for no values."""
    if not values:
        return None
    return statistics.median(values), quantile(values, 0.9), max(values)


# ---- processes -------------------------------------------------------------------------------


@dataclass
class Run:
    stdout: str
    stderr: str
    code: int | None  # None: killed at its time limit
    wall: float
    rss_mb: int


def run_limited(cmd: list[str], timeout: float, memory_gb: float, cwd: str | None = None) -> Run:
    """A command in its own process group with its address space capped; at ``timeout`` seconds
    the whole group is killed. Its peak RSS comes from wait4, so it counts a killed run too."""

    def limits() -> None:
        cap = int(memory_gb * (1 << 30))
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        started = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, cwd=cwd, start_new_session=True, preexec_fn=limits)
        killed = threading.Event()

        def kill() -> None:
            killed.set()
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)

        timer = threading.Timer(timeout, kill)
        timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except BaseException:  # Ctrl-C: take the case's processes along
            kill()
            raise
        finally:
            timer.cancel()
        wall = time.perf_counter() - started
        proc.returncode = os.waitstatus_to_exitcode(status)
        with contextlib.suppress(ProcessLookupError):  # what the child left running in its group
            os.killpg(proc.pid, signal.SIGKILL)
        out.seek(0)
        err.seek(0)
        code = None if killed.is_set() else proc.returncode
        return Run(out.read(), err.read(), code, wall, usage.ru_maxrss // 1024)


def find_peer(name: str) -> str | None:
    return next((str(d / name) for d in PEERS if (d / name).is_file() and os.access(d / name, os.X_OK)), None)
