"""The paper's experiment and the real floors on the report's workers (mmapf_ql/report).

    python bench/fleet.py --instances m2 --workers 1 2          # the 1.7x goal: needs a quiet machine
    python bench/fleet.py --instances m2 --workers 2 --ray local  # Ray's overhead per question
    python bench/fleet.py --instances real --workers 2            # LaCAM's plans: the report's questions

For a bundled instance the questions are the paper's (every query instance of its optimal plan,
as bench/run.py asks them); for ``real`` they are the report's (every event of LaCAM's plan on
random-32-32-10 and warehouse-10-20-10-2-1 with 10, 20 and 50 agents, Moving AI's goal rule). Each worker count answers the same
questions; the answers must be byte-identical without ``stats.seconds`` (the harness exits 1
otherwise). It prints the wall time of each run, the speedup over the first, and, with ``--ray``,
Ray's overhead per question against local workers of the same count. Each worker holds its own
groundings: on the real floors run it under a memory cap (``ulimit -v``), as bench/real.py does
per case.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import random
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from mmapf_ql.engine import Session, SessionOptions  # noqa: E402
from mmapf_ql.formats import load_instance  # noqa: E402
from mmapf_ql.query.ast import Query  # noqa: E402
from mmapf_ql.query.generate import query_instances  # noqa: E402
from mmapf_ql.report.events import questions  # noqa: E402
from mmapf_ql.report.runner import run_job  # noqa: E402
from mmapf_ql.report.worker import Job, Result  # noqa: E402

OPTIONS = SessionOptions(keep=False, time_limit=None)  # proofs: the same answers on any number of workers


def timeless(line: str) -> str:
    """A record as the byte-identical comparison defines it: without its ``stats.seconds``."""
    record = json.loads(line)
    record.get("stats", {}).pop("seconds", None)
    return json.dumps(record)


def answer(job: Job, workers: int | None, ray: str | None) -> tuple[list[str], float, float]:
    """Every question of the job: the answer lines in question order, the wall time, and the
    steady time per question (first answer to last, so without starting workers and warming up)."""
    found: dict[int, Result] = {}
    arrived: list[float] = []

    def deliver(result: Result) -> None:
        found[result.index] = result
        arrived.append(time.perf_counter())

    started = time.perf_counter()
    run_job(job, range(len(job.questions)), workers, ray, deliver)
    steady = (arrived[-1] - arrived[0]) / (len(arrived) - 1) if len(arrived) > 1 else 0.0
    return [found[i].line for i in range(len(job.questions))], time.perf_counter() - started, steady


def paper_job(name: str, sample: int | None, seed: int) -> Job:
    instance = load_instance(ROOT / "examples" / f"{name}.toml")
    plan = Session(instance, options=OPTIONS).require_plan()
    asked = list(query_instances(plan))
    if sample is not None:
        by_type: dict[str, list[Query]] = defaultdict(list)
        for q in asked:
            by_type[q.type].append(q)
        rng = random.Random(seed)
        asked = [q for t in sorted(by_type) for q in rng.sample(by_type[t], min(sample, len(by_type[t])))]
    return Job(instance, plan, OPTIONS, tuple(asked), pictures=False)


def real_jobs(agents: list[int] | None) -> list[tuple[str, Job]]:
    """The report's questions on the two floors bench/real started with (random-1; 10, 20 and 50
    agents unless ``agents``), under bench/real.py's horizon rule."""
    import cases

    out = []
    for case in cases.case_list(["random-32-32-10", "warehouse-10-20-10-2-1"], ["random-1"], agents or [10, 20, 50]):
        instance, plan = cases.load_case(case, cases.horizon(case).value)
        asked = tuple(q.query for q in questions(instance, plan))
        if asked:
            out.append((f"{case.map} N{case.agents}", Job(instance, plan, OPTIONS, asked, pictures=False)))
    return out


def measure(label: str, job: Job, counts: list[int], ray: str | None, actors: int | None = None) -> bool:
    """``counts`` runs on local workers, then one on Ray with ``actors`` (default: the last count,
    else one per CPU of the cluster)."""
    n = len(job.questions)
    print(f"== {label}: {n} questions")
    runs: list[tuple[str, int, list[str], float, float]] = []
    for workers in counts:
        runs.append(("local", workers, *answer(job, workers, None)))
    if ray:
        actors = actors or (counts[-1] if counts else None)
        runs.append((f"ray {ray}", actors or 0, *answer(job, actors, ray)))
    reference = [timeless(line) for line in runs[0][2]]
    same = True
    for where, workers, lines, wall, steady in runs:
        mine = [timeless(line) for line in lines]
        digest = hashlib.sha256("\n".join(mine).encode()).hexdigest()[:12]
        agrees = mine == reference
        same &= agrees
        solving = sum(json.loads(line).get("stats", {}).get("seconds", 0.0) for line in lines)
        print(
            f"{where:>12} {workers:>2} workers: {wall:8.2f} s wall, {steady * 1000:7.1f} ms per answer once warm, "
            f"{solving:8.2f} s solving, {runs[0][3] / wall:5.2f}x, answers {digest}{'' if agrees else '  !! DIFFERENT'}"
        )
    local = next((run for run in runs if run[0] == "local" and run[1] == actors), None)
    if ray and local is not None:
        print(
            f"  Ray's overhead against {actors} local workers: {(runs[-1][4] - local[4]) * 1000:+.1f} ms per "
            f"answer once warm; {runs[-1][3] - local[3]:+.2f} s in all (starting the cluster included)"
        )
    print()
    return same


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--instances", nargs="*", default=["m2"], help="instances from examples/, or real")
    parser.add_argument("--workers", nargs="*", type=int, default=[1, 2], help="worker counts, the first the baseline")
    parser.add_argument("--ray", metavar="ADDRESS", help="also on Ray (local, auto or HOST:PORT) with the last count")
    parser.add_argument("--sample", type=int, help="this many questions per type (default: all)")
    parser.add_argument("--agents", nargs="*", type=int, help="real: these agent counts only")
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args(argv)
    ok = True
    for name in args.instances:
        jobs = real_jobs(args.agents) if name == "real" else [(name, paper_job(name, args.sample, args.seed))]
        for label, job in jobs:
            ok &= measure(label, job, args.workers, args.ray)
    print("the same answers on every run" if ok else "!! the runs disagree (see above)")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
