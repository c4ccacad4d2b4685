"""The real-floor benchmark: Moving AI maps, LaCAM's plans (bench/real/, see its README).

    python bench/real.py                    # every map and N, both goal rules
    python bench/real.py --maps random-32-32-10 --agents 10 --rules stay --sample 2
    python bench/real.py --exact            # also the unbounded program, where it fits

Each case (map, N, goal rule) runs in a child process with its memory capped, so its peak RSS is
its own: the optimal plan, then a sample of questions about LaCAM's plan (waits, visits, moves,
plan lengths, charges where there are stations), each timed. ``--exact`` answers the same
questions with the horizon program (no cost bounds) where it finishes, and checks that the
outcomes and optimal costs agree.
"""

from __future__ import annotations

import argparse
import json
import random
import resource
import statistics
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REAL = ROOT / "bench" / "real"
HORIZONS = {"random-32-32-10": 60, "warehouse-10-20-10-2-1": 180}
TYPES = ("QW2", "QP1", "QP2", "QP3", "QP4", "QP5", "QC1", "QC2", "QC4")
MEMORY_CAP = 6 << 30  # bytes of address space per case: a runaway grounding fails, not the machine
EXACT_CAP = 16 << 30  # the unbounded reference needs more (random-32-32-10 N10: about 12 GB under stay)
EXACT_CASES = {("random-32-32-10", 10), ("warehouse-10-20-10-2-1", 5)}  # the unbounded program fits


def cases(maps: list[str] | None, agents: list[int] | None) -> list[tuple[str, int]]:
    out = []
    for path in sorted(REAL.glob("plans/lacam-*-random-1-N*.txt")):
        name, n = path.stem[len("lacam-") :].rsplit("-random-1-N", 1)
        if (not maps or name in maps) and (not agents or int(n) in agents):
            out.append((name, int(n)))
    return sorted(out, key=lambda c: (c[0], c[1]))


def run_case(name: str, n: int, rule: str, sample: int, seed: int, limit: float | None, strategy: str) -> dict:
    """One case in this process: the numbers as a JSON-able record."""
    from mmapf_ql.engine import Session, SessionOptions
    from mmapf_ql.engine.request import SolveRequest
    from mmapf_ql.errors import InputError
    from mmapf_ql.formats.movingai import load_movingai
    from mmapf_ql.formats.plans import load_plan
    from mmapf_ql.query import print_query
    from mmapf_ql.query.generate import query_instances

    instance = load_movingai(
        REAL / f"{name}.map", scen=REAL / f"{name}-random-1.scen", agents=n, horizon=HORIZONS[name], at_goal=rule
    )
    plan = load_plan(REAL / "plans" / f"lacam-{name}-random-1-N{n}.txt", instance)
    # the unbounded reference may take what its process is allowed (it is refused otherwise)
    memory = (EXACT_CAP >> 20) * 0.9 if strategy == "horizon" else None
    options = SessionOptions(keep=False, time_limit=limit, strategy=strategy, memory_limit=memory)
    session = Session(instance, options=options)
    started = time.perf_counter()
    optimum = session.solve(SolveRequest())
    solve = {
        "seconds": time.perf_counter() - started,
        "status": optimum.status,
        "cost": optimum.plan.cost.sum_of_costs if optimum.found else None,
    }
    session.use_plan(plan)
    by_type = defaultdict(list)
    for q in query_instances(plan):
        by_type[q.type].append(q)
    rng = random.Random(seed)
    questions = [q for t in TYPES for q in rng.sample(by_type[t], min(sample, len(by_type[t])))]
    answers = []
    for q in questions:
        started = time.perf_counter()
        asked = {"query": print_query(q), "type": q.type}
        try:
            answer = session.explain(q)
        except InputError as refused:  # the unbounded reference: a program over its memory limit
            answers.append({**asked, "seconds": 0.0, "outcome": "refused", "optimal": False, "key": str(refused)})
            continue
        alt = answer.alternative
        answers.append(
            {
                **asked,
                "seconds": time.perf_counter() - started,
                "outcome": answer.outcome,
                "optimal": answer.optimal,
                "key": [
                    answer.outcome,
                    alt.comparison if alt else None,
                    alt.cost.sum_of_costs if alt else None,
                    min((len(c.violations) for c in answer.counterfactuals if c.plan), default=None),
                ],
            }
        )
    largest = max((p.triples for p in session.pool.programs(instance)), default=0)
    return {
        "map": name,
        "agents": n,
        "rule": rule,
        "strategy": strategy,
        "lacam_cost": plan.cost.sum_of_costs,
        "solve": solve,
        "answers": answers,
        "largest_triples": largest,
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024,
    }


def in_child(args: list[str], timeout: float) -> dict | None:
    """A case in a child process under the memory cap; None when it failed (its reason on stderr)."""
    limit = EXACT_CAP if args[-1] == "horizon" else MEMORY_CAP

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    try:
        done = subprocess.run(
            [sys.executable, __file__, "--case", *args], capture_output=True, text=True, timeout=timeout, preexec_fn=cap
        )
    except subprocess.TimeoutExpired:
        print(f"   case {args[:3]} ran out of its {timeout:.0f} s", file=sys.stderr)
        return None
    if done.returncode != 0:
        print(f"   case {args[:3]} failed: {done.stderr.strip().splitlines()[-1:]}", file=sys.stderr)
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])


def _quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def table(records: list[dict]) -> str:
    lines = [
        f"{'map':24} {'N':>3} {'rule':5} {'solve s':>8} {'cost':>6} {'LaCAM':>6} {'#q':>4} {'median s':>9} "
        f"{'p90 s':>7} {'max s':>7} {'unproven':>8} {'peak MB':>8} {'triples':>8}"
    ]
    for r in records:
        times = [a["seconds"] for a in r["answers"]] or [0.0]
        unproven = sum(not a["optimal"] for a in r["answers"])
        solve = r["solve"]
        lines.append(
            f"{r['map']:24} {r['agents']:>3} {r['rule']:5} {solve['seconds']:>8.2f} "
            f"{solve['cost'] if solve['status'] == 'optimal' else '-':>6} {r['lacam_cost']:>6} "
            f"{len(r['answers']):>4} {statistics.median(times):>9.2f} {_quantile(times, 0.9):>7.2f} "
            f"{max(times):>7.2f} {unproven:>8} {r['rss_mb']:>8} {r['largest_triples']:>8}"
        )
    return "\n".join(lines)


def agree(bounded: dict, unbounded: dict) -> list[str]:
    """The questions on which the two programs differ in outcome, comparison, optimal cost or the
    number of violations (only where both proved their answer)."""
    out = []
    for a, b in zip(bounded["answers"], unbounded["answers"], strict=False):
        if a["optimal"] and b["optimal"] and a["key"] != b["key"]:
            out.append(f"{a['query']}: bounded {a['key']} vs unbounded {b['key']}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--maps", nargs="*", help="map names (default: every map in bench/real)")
    parser.add_argument("--agents", nargs="*", type=int, help="agent counts (default: every plan's)")
    parser.add_argument("--rules", nargs="*", default=["stay", "leave"], choices=("stay", "leave"))
    parser.add_argument("--sample", type=int, default=3, help="questions per type")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--time-limit", type=float, default=60.0, help="seconds per program (0: none)")
    parser.add_argument("--case-timeout", type=float, default=1800.0, help="seconds per case")
    parser.add_argument("--exact", action="store_true", help="compare with the unbounded program where it fits")
    parser.add_argument("--records", help="also write each case's record (its answers) as a JSON line to this file")
    parser.add_argument("--case", nargs=7, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.case:  # in the child: one case, one JSON line
        name, n, rule, sample, seed, limit, strategy = args.case
        print(json.dumps(run_case(name, int(n), rule, int(sample), int(seed), float(limit) or None, strategy)))
        return 0
    records, ok = [], True
    for name, n in cases(args.maps, args.agents):
        for rule in args.rules:
            record = in_child(
                [name, str(n), rule, str(args.sample), str(args.seed), str(args.time_limit), "auto"], args.case_timeout
            )
            if record is None:
                ok = False
                continue
            records.append(record)
            print(table([record]).splitlines()[-1], flush=True)
            if args.exact and (name, n) in EXACT_CASES:
                reference = in_child(
                    [name, str(n), rule, str(args.sample), str(args.seed), str(args.time_limit), "horizon"],
                    args.case_timeout,
                )
                if reference is None:
                    print(f"   unbounded program for {name} N{n} {rule}: did not finish", flush=True)
                    continue
                differ = agree(record, reference)
                compared = sum(
                    a["optimal"] and b["optimal"] for a, b in zip(record["answers"], reference["answers"], strict=False)
                )
                ran = [b["seconds"] for b in reference["answers"] if b["outcome"] != "refused"]
                refused = len(reference["answers"]) - len(ran)
                print(
                    f"   exactness {name} N{n} {rule}: {compared} questions proven by both, "
                    f"{len(differ)} differ, {refused} too large for the unbounded program; unbounded median "
                    f"{statistics.median(ran or [0.0]):.2f} s, "
                    f"peak {reference['rss_mb']} MB",
                    flush=True,
                )
                for line in differ:
                    print(f"!! {line}", file=sys.stderr)
                ok &= not differ
    print("\n" + table(records))
    if args.records:  # to compare two versions' answers (``agree``) after the fact
        Path(args.records).write_text("".join(json.dumps(r) + "\n" for r in records))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
