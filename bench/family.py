"""Levers measured over a family of generated instances, not one bundled instance.

    python bench/family.py                                  # M2-sized family, seeds 0-9
    python bench/family.py --family m2 --seeds 20 --sample 2 --levers auto horizon bounded baseline
    python bench/family.py --at-goal stay                   # the same floors, arrived agents stay

For every seed, bench/generate.py makes an instance; the ones with a plan get the paper's
question set about their optimal plan (``--sample`` questions per type), and every lever answers
the same questions. Per lever: the median, the 90th percentile and the maximum time per question,
how many answers are not proven (the time limit cut them), and how many disagree with the first
lever's outcome and optimal costs (where both are proven). Instances without a plan have no plan
to ask about; they get the question QU, reported on its own line.

The plan asked about is the engine's own optimum, so a change to the encoding can change it (among
equally good plans) and with it the questions. ``--plans DIR`` keeps each seed's plan in DIR
(``FAMILY-SEED.json``, written on the first run, read on later ones): two versions of the engine
then answer the same questions. ``--at-goal stay`` asks about the same floors with arrived agents
kept on their goals (the Moving AI rule); its plans are kept as ``FAMILY-SEED-stay.json``.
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

from baseline import BaselineSession
from generate import FAMILIES, generate
from mmapf_ql.check import check_plan
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.answer import agreement
from mmapf_ql.errors import InputError
from mmapf_ql.formats.plans import load_plan, write_plan
from mmapf_ql.model import GOAL_RULES, LEAVE, Instance, Plan
from mmapf_ql.query import parse_script, print_query
from mmapf_ql.query.generate import query_instances
from mmapf_ql.solver import program as solver

REFERENCE = 10
"""How much longer than a question the reference plan (the plan asked about) may take to solve."""

TYPES = ["QW1", "QW2", "QW3", "QW4", "QC1", "QC2", "QC3", "QC4", "QP1", "QP2", "QP3", "QP4", "QP5", "QU"]
LEVERS = {
    "auto": "the engine as it ships: horizon or bounded programs by size",
    "horizon": "always the horizon program (windows, redundant constraints, warm groundings)",
    "bounded": "always cost-bounded programs with their certificates",
    "closeness": "as auto, but the closeness preference proven optimal (no effort cap)",
    "baseline": "the seed-style baseline: a fresh plain program per call",
    "known": "as auto, in a session that solved Π before its first question (Session.prepare: the language server, idle)",
}


def session(lever: str, instance, plan, limit: float | None) -> Session:
    options = SessionOptions(
        keep=False, time_limit=limit, strategy=lever if lever in ("horizon", "bounded") else "auto"
    )
    if lever == "baseline":
        return BaselineSession(instance, plan, options)
    if lever == "known":  # Π's optimum known to the session, as the language server prepares it (untimed)
        engine = Session(instance, plan, options)
        engine.prepare()
        return engine
    return Session(instance, plan, options)


def key(engine: Session, answer) -> tuple:
    return agreement(answer, engine.options.objective, engine.options.penalty)


def questions(instance, plan, sample: int, seed: int) -> list:
    if plan is None:
        return [parse_script("why does the instance have no solution")[0].statement]
    by_type = defaultdict(list)
    for q in query_instances(plan):
        by_type[q.type].append(q)
    rng = random.Random(seed)
    return [q for t in TYPES for q in rng.sample(by_type[t], min(sample, len(by_type[t])))]


def plan_asked_about(instance: Instance, limit: float | None, kept: Path | None) -> Plan | None:
    """The plan asked about: read from ``kept`` if it is there, else solved (with ten times the
    questions' limit, so that it does not depend on the lever measured) and written there."""
    if kept is not None and kept.exists():
        try:
            plan = load_plan(kept)
        except InputError as exc:
            raise SystemExit(str(exc)) from None
        if broken := check_plan(instance, plan):
            raise SystemExit(f"{kept}: not a plan of this instance ({broken[0].constraint}); delete it to solve again")
        return plan
    optimum = Session(instance, options=SessionOptions(time_limit=limit and REFERENCE * limit)).current_plan()
    if kept is not None and optimum is not None:
        kept.parent.mkdir(parents=True, exist_ok=True)
        write_plan(optimum, kept)
    return optimum


def quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def run(
    family: str,
    seeds: range,
    sample: int,
    levers: list[str],
    limit: float | None,
    verbose: bool,
    plans: Path | None = None,
    at_goal: str = LEAVE,
) -> bool:
    spec = FAMILIES[family]
    times: dict[str, list[float]] = defaultdict(list)
    by_type: dict[tuple[str, str], list[float]] = defaultdict(list)
    unproven: dict[str, int] = defaultdict(int)
    differ: dict[str, int] = defaultdict(int)
    made = solvable = 0
    rules = set()  # the goal rules of the instances asked about, as they are
    for seed in seeds:
        try:
            instance = generate(spec, seed).with_at_goal(at_goal)
        except ValueError:
            continue
        made += 1
        rules.add(instance.at_goal)
        name = f"{family}-{seed}" if at_goal == LEAVE else f"{family}-{seed}-{at_goal}"
        optimum = plan_asked_about(instance, limit, plans / f"{name}.json" if plans else None)
        solvable += optimum is not None
        asked = questions(instance, optimum, sample, seed)
        reference: dict[int, tuple] = {}
        for lever in levers:
            if lever == "closeness":
                solver.CLOSENESS_CONFLICTS, saved = 0, solver.CLOSENESS_CONFLICTS
            engine = session(lever, instance, optimum, limit)
            bucket = lever if optimum is not None else f"{lever} QU"
            for i, q in enumerate(asked):
                started = time.perf_counter()
                answer = engine.explain(q)
                seconds = time.perf_counter() - started
                times[bucket].append(seconds)
                by_type[lever, q.type].append(seconds)
                unproven[bucket] += not answer.optimal
                if answer.optimal:
                    if i in reference and reference[i] != key(engine, answer):
                        differ[bucket] += 1
                        print(
                            f"!! {lever} disagrees on seed {seed}, {print_query(q)}: {key(engine, answer)} vs {reference[i]}",
                            file=sys.stderr,
                        )
                    reference.setdefault(i, key(engine, answer))
                if verbose:
                    print(
                        f"   seed {seed:3} {lever:9} {q.type} {seconds:7.2f} s {answer.outcome:11} "
                        f"{'' if answer.optimal else '(not proven) '}{print_query(q)}",
                        flush=True,
                    )
            if lever == "closeness":
                solver.CLOSENESS_CONFLICTS = saved
    print(
        f"== family {family} (at goal: {', '.join(sorted(rules))}): {made} instances from seeds {seeds.start}-{seeds.stop - 1}, {solvable} with a plan; "
        f"{sample} questions per type; time limit {limit or 'none'} s per program"
    )
    print(f"{'lever':13} {'#q':>5} {'median s':>9} {'p90 s':>8} {'max s':>8} {'unproven':>9} {'differ':>7}  what")
    for bucket in [*levers, *(f"{lever} QU" for lever in levers)]:
        if bucket not in times:
            continue
        t = times[bucket]
        what = LEVERS.get(bucket, "QU on the instances without a plan")
        print(
            f"{bucket:13} {len(t):>5} {statistics.median(t):>9.3f} {quantile(t, 0.9):>8.3f} "
            f"{max(t):>8.3f} {unproven[bucket]:>9} {differ[bucket]:>7}  {what}"
        )
    first = levers[0]
    print(
        f"\nper type ({first}): "
        + ", ".join(
            f"{t} {statistics.median(by_type[first, t]):.2f}/{max(by_type[first, t]):.2f}"
            for t in TYPES
            if by_type[first, t]
        )
        + "  (median/max s)\n"
    )
    return not any(differ.values())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--family", choices=sorted(FAMILIES), default="m2")
    parser.add_argument("--seeds", type=int, default=10, help="seeds FIRST..FIRST+N-1")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--sample", type=int, default=2, help="questions per type")
    parser.add_argument("--levers", nargs="*", default=["auto", "horizon", "bounded"], choices=sorted(LEVERS))
    parser.add_argument("--time-limit", type=float, default=60.0, help="seconds per program (0: none)")
    parser.add_argument("--verbose", "-v", action="store_true", help="one line per question")
    parser.add_argument("--plans", type=Path, help="keep the plans asked about here (read them if they are there)")
    parser.add_argument("--at-goal", choices=GOAL_RULES, default=LEAVE, help="what an agent does once it arrives")
    args = parser.parse_args(argv)
    ok = run(
        args.family,
        range(args.first_seed, args.first_seed + args.seeds),
        args.sample,
        args.levers,
        args.time_limit or None,
        args.verbose,
        args.plans,
        args.at_goal,
    )
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
