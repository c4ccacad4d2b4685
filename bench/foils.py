"""SEMANTICS.md 6's questions timed: contrastive and foil questions, what-ifs and minimal changes.

    python bench/foils.py                          # the M2-sized family, seeds 0-2, 2 per type
    python bench/foils.py --seeds 0 1 --sample 1 --at-goal stay
    python bench/foils.py --real random-32-32-10 --agents 10 --horizon 60

For every floor (a seed of bench/generate.py's M2-sized family, or a real map with LaCAM's plan
from bench/real/plans where it has one, else the engine's optimum) the questions are drawn from the
plan (``query.generate.foil_instances``; ``--sample`` per type), then a what-if (a cell of the
plan blocked, then undone) and a minimal change ("what would let" the first foil question's
event), each in a warm session, as a script asks them. Per type: the median, p90 and maximum
seconds, and how many answers are not proven within ``--time-limit``.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from generate import FAMILIES, generate
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.formats.movingai import load_movingai
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.query import Query, print_query
from mmapf_ql.query.generate import foil_instances
from mmapf_ql.query.semantic import problems
from mmapf_ql.vocabulary import QueryId

REAL = Path(__file__).resolve().parent / "real"


def floors(args):
    if args.real:
        instance = load_movingai(
            REAL / f"{args.real}.map",
            scen=REAL / f"{args.real}-random-1.scen",
            agents=args.agents,
            horizon=args.horizon,
            at_goal=args.at_goal,
        )
        lacam = REAL / "plans" / f"lacam-{args.real}-random-1-N{args.agents}.txt"
        yield args.real, instance, load_plan(lacam, instance) if lacam.exists() else None
        return
    for seed in args.seeds:
        try:
            instance = generate(FAMILIES["m2"], seed).with_at_goal(args.at_goal)
        except ValueError:
            continue
        yield f"m2-{seed}", instance, None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--sample", type=int, default=2, help="questions per type per floor")
    parser.add_argument("--at-goal", default="leave", choices=("leave", "stay"))
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--real", help="a map of bench/real (random-32-32-10, warehouse-10-20-10-2-1, ...)")
    parser.add_argument("--agents", type=int, default=10)
    parser.add_argument("--horizon", type=int, default=60)
    args = parser.parse_args()
    times: dict[str, list[float]] = defaultdict(list)
    unproven: dict[str, int] = defaultdict(int)
    for name, instance, given in floors(args):
        options = SessionOptions(keep=False, time_limit=args.time_limit)
        session = Session(instance, given, options)
        began = time.perf_counter()
        plan = session.current_plan()
        print(f"{name}: plan in {time.perf_counter() - began:.2f} s ({session.strategy})", file=sys.stderr)
        if plan is None:
            continue
        by_type = defaultdict(list)
        for q in foil_instances(plan, instance):
            if not problems(q, instance):
                by_type[q.type].append(q)
        rnd = random.Random(0)
        asked = [q for qs in by_type.values() for q in rnd.sample(qs, min(args.sample, len(qs)))]
        busiest = max(plan, key=lambda p: p.length)
        cell = busiest.path[len(busiest.path) // 2]
        changes = [Query(QueryId.WI1, place=cell)]
        if asked:
            changes.append(Query(QueryId.QM, asked[0].agent, inner=asked[0]))
        for q in [*asked, *changes]:
            began = time.perf_counter()
            answer = session.explain(q)
            seconds = time.perf_counter() - began
            if q.kind.change:
                session.undo()
            times[answer.type if not str(answer.type).startswith("QM") else "QM"].append(seconds)
            unproven[str(answer.type)[:3]] += not answer.optimal
            print(f"  {seconds:7.3f} s  {answer.outcome:12} {print_query(q)}", file=sys.stderr)
    print(f"{'type':6} {'n':>3} {'median':>8} {'p90':>8} {'max':>8}")
    for kind in sorted(times):
        found = sorted(times[kind])
        p90 = found[min(len(found) - 1, int(0.9 * len(found)))]
        print(f"{kind:6} {len(found):3} {statistics.median(found):8.3f} {p90:8.3f} {found[-1]:8.3f}")
    every = sorted(t for ts in times.values() for t in ts)
    if every:
        p90 = every[min(len(every) - 1, int(0.9 * len(every)))]
        print(f"{'all':6} {len(every):3} {statistics.median(every):8.3f} {p90:8.3f} {every[-1]:8.3f}")
    print(f"not proven: {sum(unproven.values())}")


if __name__ == "__main__":
    main()
