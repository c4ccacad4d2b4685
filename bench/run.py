"""mmapf-ql benchmarks: `make bench` (or `python bench/run.py [--quick]`).

1. parse: a 1,000-line script through the query parser.
2. pipe: a script through the daemon twice (cold, then warm) against the in-process run.
3. explain: the paper's experiment (Tables 1-2). For each bundled instance, the optimal plan, every
   query instance the paper would ask about it, each explained by mmapf-ql and by the seed-style
   baseline (bench/baseline.py). Prints the table in the paper's form plus the baseline ratio, and
   exits non-zero if the two disagree on any outcome or optimal cost.
4. scaling: agents 2 -> 8 on a fixed floor, width 10 -> 40 with 2 agents; table and SVG plots in
   bench/results/.
5. real floors (``--instances real``, bench/real.py): random-32-32-10 and warehouse-10-20-10-2-1
   (scenario random-1) with 10, 20 and 50 agents (and 5 on the warehouse), both goal rules, LaCAM's
   plans, ``--exact``, and EECBS where it is installed; ``--quick`` runs one case. The whole
   real-floor benchmark is ``bench/real.py``.
6. a family of generated instances (``--family m2``, bench/family.py): every lever over seeds.

``--workers N`` / ``--ray ADDRESS`` answer the questions of 3 and 5 on the report's workers
instead (bench/fleet.py: N processes, or Ray actors; the baseline, sequential, is left out).
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from baseline import BaselineSession  # noqa: E402
from mmapf_ql.engine import Session, SessionOptions  # noqa: E402
from mmapf_ql.engine.answer import agreement  # noqa: E402
from mmapf_ql.formats import load_instance  # noqa: E402
from mmapf_ql.query import parse_script, print_query  # noqa: E402
from mmapf_ql.query.generate import query_instances  # noqa: E402

TYPES = ["QW1", "QW2", "QW3", "QW4", "QC1", "QC2", "QC3", "QC4", "QP1", "QP2", "QP3", "QP4", "QP5"]


def bench_parse() -> None:
    lines = [
        "why does robot 2 wait at cell 8 at time 3 for 2 steps?",
        "why doesn't agent 1 have a plan whose length is less than 22",
        "set weight collision 2",
        "# a comment",
        "why does agent 1 move from 4 to 14 at 5",
    ]
    script = "\n".join(lines[i % len(lines)] for i in range(1000))
    parse_script("why is there no solution")  # build the parser once, as a process does
    runs = []
    for _ in range(5):
        started = time.perf_counter()
        parsed = parse_script(script)
        runs.append(time.perf_counter() - started)
    assert all(entry.error is None for entry in parsed)
    print(
        f"parse: 1,000-line script, median {statistics.median(runs) * 1000:.0f} ms over 5 runs "
        f"({len(parsed)} statements)\n"
    )


def bench_pipe(script: Path) -> None:
    """A script through the daemon twice: the second run finds groundings and answers warm."""
    import subprocess
    import tempfile

    def timed(*args: str) -> float:
        started = time.perf_counter()
        subprocess.run([sys.executable, "-m", "mmapf_ql", *args], check=True, capture_output=True, cwd=ROOT)
        return time.perf_counter() - started

    with tempfile.TemporaryDirectory() as tmp:
        sock = Path(tmp) / "bench.sock"
        daemon = subprocess.Popen(
            [sys.executable, "-m", "mmapf_ql", "daemon", "--socket", str(sock)], stderr=subprocess.DEVNULL
        )
        try:
            while not sock.exists():
                time.sleep(0.05)
            local = timed("run", str(script))
            first = timed("run", "--connect", str(sock), str(script))
            second = timed("run", "--connect", str(sock), str(script))
        finally:
            daemon.terminate()
            daemon.wait()
    print(
        f"pipe: {script.name} in-process {local:.2f} s; through the daemon: first run {first:.2f} s, "
        f"second run {second:.2f} s (warm, {first / second:.0f}x faster)\n"
    )


def outcome_key(answer, options: SessionOptions) -> tuple:
    return agreement(answer, options.objective, options.penalty)


def bench_explain(name: str, sample: int | None, seed: int, with_baseline: bool, threads: int = 1) -> bool:
    instance = load_instance(ROOT / "examples" / f"{name}.toml")
    options = SessionOptions(keep=False, threads=threads, time_limit=None)  # the paper's experiment: proofs
    fast = Session(instance, options=options)
    started = time.perf_counter()
    plan = fast.current_plan()
    print(
        f"== {name}: {len(instance.agents)} agents, {len(instance.vertices)} vertices, horizon "
        f"{instance.horizon}; optimal plan {plan.cost.to_json()} in {time.perf_counter() - started:.2f} s"
    )
    queries = list(query_instances(plan))
    if sample is not None:
        by_type = defaultdict(list)
        for q in queries:
            by_type[q.type].append(q)
        rng = random.Random(seed)
        queries = [q for t in TYPES for q in rng.sample(by_type[t], min(sample, len(by_type[t])))]
    base = BaselineSession(instance, plan, options) if with_baseline else None
    rows: dict[str, dict] = defaultdict(lambda: {"n": 0, "calls": 0, "models": 0, "t": [], "b": []})
    agree = True
    for q in queries:
        started = time.perf_counter()
        answer = fast.explain(q)
        row = rows[q.type]
        row["t"].append(time.perf_counter() - started)
        row["n"] += 1
        row["calls"] += answer.stats.calls
        row["models"] += answer.stats.models
        if base is not None:
            started = time.perf_counter()
            reference = base.explain(q)
            row["b"].append(time.perf_counter() - started)
            if outcome_key(reference, options) != outcome_key(answer, options):
                agree = False
                print(
                    f"!! DISAGREEMENT on {print_query(q)}: mmapf-ql {outcome_key(answer, options)} "
                    f"vs baseline {outcome_key(reference, options)}",
                    file=sys.stderr,
                )
    header = f"{'query':6} {'#inst':>5} {'#calls [#models]':>18} {'mean s':>8} {'median s':>9}"
    if base is not None:
        header += f" {'base mean':>10} {'ratio':>7}"
    print(header)
    all_t, all_b = [], []
    for t in TYPES:
        if t not in rows:
            continue
        row = rows[t]
        line = (
            f"{t:6} {row['n']:>5} {row['calls']:>8} [{row['models']:>6}] "
            f"{statistics.mean(row['t']):>8.3f} {statistics.median(row['t']):>9.3f}"
        )
        all_t += row["t"]
        if row["b"]:
            all_b += row["b"]
            line += f" {statistics.mean(row['b']):>10.3f} {sum(row['b']) / sum(row['t']):>6.1f}x"
        print(line)
    summary = f"{'all':6} {len(all_t):>5} {'':>18} {statistics.mean(all_t):>8.3f} {statistics.median(all_t):>9.3f}"
    if all_b:
        summary += f" {statistics.mean(all_b):>10.3f} {sum(all_b) / sum(all_t):>6.1f}x"
    print(summary)
    for who, session in (("mmapf-ql", fast), ("baseline", base)):
        if session is not None:
            print(
                f"grounded by {who} (atoms/rules): "
                + ", ".join(f"{k}: {v['atoms']}/{v['rules']}" for k, v in sorted(session.ground_sizes().items()))
            )
    print(
        "same outcomes and optimal costs as the baseline"
        if base is not None and agree
        else ""
        if base is None
        else "!! the baseline disagrees (see above)"
    )
    print()
    return agree


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="two query instances per type, M1 and 12x12 only")
    parser.add_argument("--instances", nargs="*", help="instances from examples/, or real (default: all)")
    parser.add_argument("--sample", type=int, help="this many query instances per type (default: all)")
    parser.add_argument("--no-baseline", action="store_true")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--threads", type=int, default=1, help="clingo threads, for both engines")
    parser.add_argument("--no-scaling", action="store_true")
    parser.add_argument("--workers", type=int, help="answer on N worker processes (bench/fleet.py)")
    parser.add_argument("--ray", metavar="ADDRESS", help="answer on Ray actors: local, auto or HOST:PORT")
    parser.add_argument("--family", help="also measure the levers over a family of generated instances (m2, ...)")
    parser.add_argument("--seeds", type=int, default=10, help="with --family: seeds 0..N-1")
    args = parser.parse_args()
    bench_parse()
    bench_pipe(ROOT / "examples" / "tour.mmq")
    default = ["m1", "warehouse12", "real"] if args.quick else ["m1", "m2", "m3", "warehouse12", "real"]
    names = args.instances or default
    ok = True
    for name in names:
        if args.workers or args.ray:
            import fleet

            jobs = fleet.real_jobs(None) if name == "real" else [(name, fleet.paper_job(name, args.sample, args.seed))]
            counts = [] if args.ray and not args.workers else [args.workers]
            ok &= all(fleet.measure(label, job, counts, args.ray, args.workers) for label, job in jobs)
            continue
        if name == "real":
            import real

            # the floors and counts it started with (their plans are committed); the whole real-floor
            # benchmark is bench/real.py's own
            quick = ["--maps", "random-32-32-10", "--scens", "random-1", "--agents", "10", "--sample", "1"]
            rest = ["--scens", "random-1", "--rules", "stay", "leave", "--sample", str(args.sample or 3), "--exact"]
            if args.quick:
                ok &= real.main(quick) == 0
            else:
                ok &= real.main(["--maps", "random-32-32-10", "--agents", "10", "20", "50", *rest]) == 0
                ok &= real.main(["--maps", "warehouse-10-20-10-2-1", "--agents", "5", "10", "20", "50", *rest]) == 0
            continue
        ok &= bench_explain(name, 2 if args.quick else args.sample, args.seed, not args.no_baseline, args.threads)
    if args.family:
        import family

        ok &= family.run(args.family, range(args.seeds), args.sample or 2, ["auto", "horizon", "bounded"], 60.0, False)
    if not args.no_scaling:
        from scaling import run as run_scaling

        run_scaling(ROOT / "bench" / "results", args.quick)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
