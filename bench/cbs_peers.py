"""The native core (mmapf_ql.cbs) against EECBS in its optimal mode on the MAPF benchmark: the
same optimum on every case both prove, and the time each takes. Not run in CI.

Maps and scenarios: the MAPF benchmark (Stern et al. 2019) as the MAPF tracker serves it, e.g.

    git -C MIRROR/ShortestPathLab+mapf-tracker/repo show \
        HEAD:client/public/download/benchmarks/room-32-32-4.zip > /tmp/room.zip
    unzip /tmp/room.zip -d DATA/room-32-32-4

(each zip holds the .map and its .scen files); then

    .venv/bin/python bench/cbs_peers.py --data DATA --eecbs ../shared/peers/bin/eecbs

Each case is one process per planner, run one at a time, with a memory cap and a time limit; a
timed-out process group is killed whole. EECBS runs as
``eecbs -m MAP -a SCEN -k N -t 60 --suboptimality=1`` (its printed search time is what counts);
the core runs on the same agents under the stay rule with a horizon that does not bind
(4 x the scenario's longest optimal length + 10) and batteries that never run out; its time is the
whole native solve call (heuristics included), and separately the Python adapter's overhead.
For each map the agent count grows by --step until EECBS proves none of the scenarios.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import resource
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

MAPS = [
    "room-32-32-4",
    "maze-32-32-2",
    "den312d",
    "empty-32-32",
    "random-64-64-10",
    "warehouse-10-20-10-2-1",
    "warehouse-20-40-10-2-1",
]
SUCCEED = re.compile(r"Succeed,(\d+),([0-9.eE+-]+)")
FLOOR = 0.25
"""Where EECBS takes less than this, the goal is the core within 0.5 s (2 x FLOOR)."""


@dataclass
class Case:
    map: str
    scen: int
    agents: int
    eecbs_cost: int | None = None
    eecbs_s: float | None = None
    ours_status: str = ""
    ours_cost: int | None = None
    ours_s: float | None = None
    adapter_s: float | None = None
    nodes: int | None = None

    @property
    def ratio(self) -> float | None:
        if self.eecbs_s is None or self.ours_s is None or self.ours_cost is None:
            return None
        return self.ours_s / max(self.eecbs_s, 1e-4)

    @property
    def floored(self) -> float | None:
        """Our time over max(EECBS's, FLOOR): at most 2 meets the team's goal."""
        if self.eecbs_s is None or self.ours_s is None or self.ours_cost is None:
            return None
        return self.ours_s / max(self.eecbs_s, FLOOR)


def _limits(memory_gb: float):
    def apply() -> None:
        os.setsid()
        cap = int(memory_gb * (1 << 30))
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    return apply


def _run(cmd: list[str], timeout: float, memory_gb: float) -> tuple[str, bool]:
    """Output, and whether it finished in time (else its whole process group is killed)."""
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, preexec_fn=_limits(memory_gb)
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
        return out, True
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return out, False


def files(data: Path, name: str, scen: int) -> tuple[Path, Path]:
    maps = list(data.rglob(f"{name}.map"))
    scens = list(data.rglob(f"{name}-random-{scen}.scen"))
    if not maps or not scens:
        sys.exit(f"{name}: no {name}.map or {name}-random-{scen}.scen under {data} (see this script's docstring)")
    return maps[0], scens[0]


def eecbs(binary: str, map_: Path, scen: Path, k: int, limit: float, memory_gb: float) -> tuple[int, float] | None:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [binary, "-m", str(map_), "-a", str(scen), "-k", str(k), "-t", str(limit), "--suboptimality=1"]
        cmd += ["-o", f"{tmp}/stats.csv", f"--outputPaths={tmp}/paths.txt"]
        out, done = _run(cmd, limit + 30, memory_gb)
    m = SUCCEED.search(out) if done else None
    return (int(m.group(1)), float(m.group(2))) if m else None


def horizon_of(scen: Path, k: int) -> int:
    lengths = [float(line.split("\t")[8]) for line in scen.read_text().splitlines()[1 : k + 1]]
    return 4 * math.ceil(max(lengths)) + 10


def ours(map_: Path, scen: Path, k: int, limit: float, memory_gb: float, options: str) -> dict | None:
    cmd = [sys.executable, __file__, "--worker", str(map_), str(scen), str(k), str(limit), options]
    out, done = _run(cmd, limit + 60, memory_gb)
    if not done:
        return {"status": "killed"}
    for line in out.splitlines()[::-1]:
        if line.startswith("{"):
            return json.loads(line)
    return {"status": "crashed", "output": out[-2000:]}


def worker(map_: str, scen: str, k: int, limit: float, options: str) -> None:
    from mmapf_ql import cbs
    from mmapf_ql.formats import load_instance

    h = horizon_of(Path(scen), k)
    instance = load_instance(map_, scen=scen, agents=k, horizon=h, max_battery=h + 1)
    flags = json.loads(options) if options else None
    got = cbs.solve(instance, [], time_limit=limit, memory_mb=6000, options=flags)
    binding = got.plan is not None and got.plan.makespan >= h
    record = {
        "status": got.status.value,
        "soc": got.cost.sum_of_costs if got.cost else None,
        "native_s": got.native_seconds,
        "adapter_s": got.seconds - got.native_seconds,
        "nodes": got.nodes,
        "lb": got.lower_bound,
        "horizon_binds": binding,
        "stats": dict(got.stats),
    }
    print(json.dumps(record))


def pct(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, max(0, math.ceil(q * len(s)) - 1))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, help="where the benchmark's .map and .scen files are")
    ap.add_argument("--eecbs", default=str(Path(__file__).resolve().parents[2] / "shared/peers/bin/eecbs"))
    ap.add_argument("--maps", nargs="*", default=MAPS)
    ap.add_argument("--scens", type=int, nargs="*", default=[1, 2, 3, 4, 5])
    ap.add_argument("--start", type=int, default=10)
    ap.add_argument("--step", type=int, default=10)
    ap.add_argument("--max-agents", type=int, default=400)
    ap.add_argument("--limit", type=float, default=60.0, help="EECBS's time limit (s)")
    ap.add_argument(
        "--ours-limit",
        type=float,
        default=None,
        help="the core's (default: 2 x EECBS's time + 5 s; 10 s where EECBS proves nothing)",
    )
    ap.add_argument("--memory-gb", type=float, default=8.0)
    ap.add_argument("--options", default="", help="the core's flags as JSON, e.g. '{\"wdg\": 0}'")
    ap.add_argument("--json", type=Path, help="also write the cases here")
    ap.add_argument("--worker", nargs=5, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        m, s, k, limit, options = args.worker
        worker(m, s, int(k), float(limit), options)
        return
    if args.data is None:
        ap.error("--data DIR is required: where the benchmark's maps and scenarios are (see the docstring)")
    cases: list[Case] = []
    print(f"{'map':24} {'scen':>4} {'k':>4} {'EECBS':>8} {'s':>8} {'core':>8} {'s':>8} {'adapter':>8} {'ratio':>7}")
    for name in args.maps:
        k = args.start
        while k <= args.max_agents:
            proved = 0
            for scen_no in args.scens:
                map_, scen = files(args.data, name, scen_no)
                if len(scen.read_text().splitlines()) - 1 < k:
                    continue
                case = Case(name, scen_no, k)
                peer = eecbs(args.eecbs, map_, scen, k, args.limit, args.memory_gb)
                if peer is not None:
                    case.eecbs_cost, case.eecbs_s = peer
                    proved += 1
                limit = args.ours_limit or (2 * case.eecbs_s + 5 if case.eecbs_s is not None else 10.0)
                got = ours(map_, scen, k, limit, args.memory_gb, args.options) or {}
                case.ours_status = got.get("status", "?")
                if case.ours_status == "optimal":
                    case.ours_cost, case.ours_s = got["soc"], got["native_s"]
                    case.adapter_s, case.nodes = got["adapter_s"], got["nodes"]
                elif "native_s" in got:
                    case.ours_s = got["native_s"]
                cases.append(case)
                flag = ""
                if case.eecbs_cost is not None and case.ours_cost is not None and case.eecbs_cost != case.ours_cost:
                    flag = "  COST MISMATCH"
                if got.get("horizon_binds"):
                    flag += "  horizon binds"
                print(
                    f"{name:24} {scen_no:>4} {k:>4} {case.eecbs_cost or '-'!s:>8} "
                    f"{case.eecbs_s if case.eecbs_s is not None else float('nan'):8.3f} "
                    f"{case.ours_cost or case.ours_status!s:>8} "
                    f"{case.ours_s if case.ours_s is not None else float('nan'):8.3f} "
                    f"{case.adapter_s if case.adapter_s is not None else float('nan'):8.3f} "
                    f"{case.ratio if case.ratio is not None else float('nan'):7.2f}{flag}",
                    flush=True,
                )
            if proved == 0:
                break
            k += args.step
    summarize(cases)
    if args.json:
        args.json.write_text(json.dumps([c.__dict__ for c in cases], indent=1))


def summarize(cases: list[Case]) -> None:
    print()
    print(
        f"{'map':24} {'both':>5} {'EECBS':>6} {'core':>5} {'median':>7} {'p90':>7} {'max':>7} {'goal met':>9} {'mismatch':>9}"
    )
    for name in dict.fromkeys(c.map for c in cases):
        mine = [c for c in cases if c.map == name]
        peer = [c for c in mine if c.eecbs_cost is not None]
        core = [c for c in mine if c.ours_cost is not None]
        both = [c for c in peer if c.ours_cost is not None]
        floored = [c.floored for c in both if c.floored is not None]
        missed = [c for c in peer if c.ours_cost is None]
        mismatch = sum(1 for c in both if c.ours_cost != c.eecbs_cost)
        met = sum(1 for f in floored if f <= 2.0) + 0
        if floored:
            print(
                f"{name:24} {len(both):>5} {len(peer):>6} {len(core):>5} {statistics.median(floored):7.2f} "
                f"{pct(floored, 0.9):7.2f} {max(floored):7.2f} {met:>4}/{len(peer):<4} {mismatch:>9}"
            )
        else:
            print(f"{name:24} {0:>5} {len(peer):>6} {len(core):>5}")
        for c in missed:
            print(f"    not proven by the core: scen {c.scen}, {c.agents} agents (EECBS {c.eecbs_s:.2f} s)")
    print("ratio = core's native solve time / max(EECBS's search time, 0.25 s); goal: at most 2")
    _ = time


if __name__ == "__main__":
    main()
