"""The real-floor benchmark against peers (issue 39, item 4): the MAPF benchmark's maps, LaCAM's
plans, EECBS's proofs and mmapf-ql's, side by side.

    python bench/real.py                                # the whole benchmark (hours: docs/benchmarks.md)
    python bench/real.py --maps room-32-32-4 --agents 10 --scens random-1 --sample 1
    python bench/real.py --no-questions --agents 10 20  # Π only, every family
    python bench/real.py --no-eecbs --exact ...         # no peer; also the unbounded program, where it fits

A case is (map, scenario, N, goal rule): the first N agents of the scenario, arrived agents kept on
their goals (``stay``, the MAPF rule and EECBS's) unless ``--rules`` says otherwise. The default run
is every family in FAMILIES with its agent counts, on scenarios random-1 to random-3 up to
EVERY_SCENARIO_UP_TO agents and on random-1 above (the plans committed in bench/real/plans/).

Per case, one at a time, each process in its own process group with its address space capped
(``--memory-gb``) and a time limit (its whole group is killed when it runs out):

1. EECBS in its optimal mode, ``eecbs -m MAP -a SCEN -k N -t 60 --suboptimality=1 -o stats.csv``
   (``--eecbs PATH``; by default ../shared/peers/bin/eecbs where it exists; ``--no-eecbs``): the
   optimal sum of costs and EECBS's own search time (its ``Succeed,COST,SECONDS`` line). Only under
   ``stay``: that is EECBS's rule.
2. Π's optimum in a child process: ``Session.solve(SolveRequest())`` with ``--solve-limit`` seconds
   (the engine picks its programs, or the native core where one is installed), timed as the solve
   call and as the child's whole wall time (start-up, loading, grounding). ``ratio`` is the solve
   call over EECBS's time; the optima must agree (a mismatch prints ``!!`` and the exit code is 1).
3. Questions about LaCAM's plan in another child, as a user's fresh session gets them: the plan
   given, ``--sample`` questions per type (TYPES) drawn with ``--seed``, each with the default
   budget of a question (``SessionOptions().time_limit``; ``--budget``), each timed; ``--no-questions``
   skips them. The first one pays for the grounding and for Π's proof as a lower bound, as in
   ``mmapf-ql explain``.

The horizon of a case (``horizon``): with L the longest shortest path of the N agents and S the
horizon from which on Π's optimum cannot be cut, H = max(LaCAM's makespan, min(S, 2 x L)) + SLACK.
S = L + (LaCAM's sum of costs - the sum of the shortest paths): in a plan that costs no more than
LaCAM's, an agent costs at most its own shortest path plus all the agents' losses in LaCAM's plan.
Where LaCAM's plan is close to optimal (most cases EECBS proves) S is small and H >= S, so H
provably does not bind; elsewhere H is max(makespan, 2 x L) + SLACK, and the optimum agreeing with
EECBS's (which has no horizon) shows it did not bind. The table marks an H >= S with ``*``. The
shortest paths are breadth-first on the map (4-connected, as EECBS's and LaCAM's; they equal
LaCAM's ``soc_lb`` and ``makespan_lb``). LaCAM's plan must be valid under H (the case fails
otherwise). The agents' batteries are H + 1, so they never run out (the benchmark has none). The
cost-bounded programs cap each agent's plan length by its own bounds, so a loose H costs the
engine little there.

Columns: ``H`` the horizon; ``EECBS`` its optimum and seconds ('-': no proof within its limit, or
not run); ``ours`` Π's optimum ('~C': a plan of cost C, not proven; '>=B': no plan, B proven a
lower bound), the solve call's wall and CPU seconds and the child's wall seconds; ``ratio`` the
solve call's wall time over EECBS's seconds ('>R': ours unproven after R times EECBS's time);
``agree`` yes, or ``!!``; ``#q`` questions answered (of asked, where some are missing); ``med s``,
``p90 s`` (nearest rank) and ``max s`` seconds per question; ``proven`` answers with
``answer.optimal``; ``in time`` answers within the budget + 1 s; ``peak MB`` the largest peak RSS
of the case's processes. EECBS's seconds are CPU time (its ``clock()``): on a busy machine compare
them with ``cpu s``. The summary gives per family the medians, 90th percentiles and maxima of the
ratio and of the question times, the shares proven and in time, then issue 39's goals, met or not.

This replaces the core branch's bench/cbs_peers.py for the timing of Π: it times whatever
``Session.solve(SolveRequest())`` uses, so one harness serves the clingo engine and the native
core alike (the core's own counters, nodes and adapter overhead, stay with its tests).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import os
import random
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from cases import (
    EECBS_LIMIT,
    EXACT_GB,
    FAMILIES,
    FLOOR,
    GOAL_RSS_MB,
    GRACE,
    MEMORY_GB,
    ROOT,
    TYPES,
    Case,
    Run,
    case_list,
    find_peer,
    horizon,
    load_case,
    run_limited,
    spread,
)

# ---- EECBS -----------------------------------------------------------------------------------

RESULT = re.compile(r":\s*(Succeed|Timeout|No solutions|Nodesout),(-?\d+),([0-9.eE+-]+),(\d+),(\d+),(-?\d+),")
"""EECBS's result line (CBS::printResults): status, cost, seconds, high- and low-level nodes
expanded, lower bound, ..."""


def parse_eecbs(output: str) -> tuple[int, float] | None:
    """EECBS's optimum and search time from its ``... : Succeed,COST,SECONDS,...`` line."""
    m = RESULT.search(output)
    return (int(m.group(2)), float(m.group(3))) if m and m.group(1) == "Succeed" else None


def eecbs_lower_bound(output: str) -> int | None:
    """What EECBS proved about the optimum where it stopped without one (its cost_lowerbound)."""
    m = RESULT.search(output)
    return int(m.group(6)) if m else None


def run_eecbs(binary: str, case: Case, limit: float, memory_gb: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [binary, "-m", str(case.map_file), "-a", str(case.scen_file), "-k", str(case.agents)]
        cmd += ["-t", f"{limit:g}", "--suboptimality=1", "-o", "stats.csv"]
        done = run_limited(cmd, limit + 30, memory_gb, cwd=tmp)
    found = parse_eecbs(done.stdout) if done.code == 0 else None
    said = next((line.strip() for line in done.stdout.splitlines() if RESULT.search(line)), None)
    return {
        "cost": found[0] if found else None,
        "seconds": found[1] if found else None,
        "lower_bound": eecbs_lower_bound(done.stdout),
        "wall": done.wall,
        "rss_mb": done.rss_mb,
        "said": said or (done.stdout.strip()[-300:] if done.code is not None else f"killed after {limit + 30:g} s"),
    }


# ---- the children ----------------------------------------------------------------------------


def child_solve(spec: dict) -> None:
    """Π's optimum: one JSON line."""
    from mmapf_ql.check import check_plan
    from mmapf_ql.engine import Session, SessionOptions
    from mmapf_ql.engine.request import SolveRequest
    from mmapf_ql.wording import describe_violation

    case = Case(spec["map"], spec["scen"], spec["agents"], spec["rule"])
    instance, plan = load_case(case, spec["horizon"])
    broken = check_plan(instance, plan)
    session = Session(instance, options=SessionOptions(keep=False, time_limit=spec["limit"]))
    started, cpu = time.perf_counter(), time.process_time()
    result = session.solve(SolveRequest())
    seconds, cpu = time.perf_counter() - started, time.process_time() - cpu
    record = {
        "status": str(result.status),
        "cost": result.plan.cost.sum_of_costs if result.plan is not None else None,
        "makespan": result.plan.makespan if result.plan is not None else None,
        "bound": result.bound,
        "seconds": seconds,
        "cpu": cpu,
        "lacam_cost": plan.cost.sum_of_costs,
        "lacam_problems": [describe_violation(v) for v in broken[:5]],
        "strategy": str(session.strategy),
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024,
    }
    print(json.dumps(record), flush=True)


def sample_questions(plan, sample: int, seed: int) -> list:
    from mmapf_ql.query.generate import query_instances

    by_type: dict[str, list] = {}
    for q in query_instances(plan):
        by_type.setdefault(str(q.type), []).append(q)
    rng = random.Random(seed)
    return [q for t in TYPES for q in rng.sample(by_type.get(t, []), min(sample, len(by_type.get(t, []))))]


def child_questions(spec: dict) -> None:
    """The questions about LaCAM's plan: a JSON line per answer as it comes, then one with the
    process's peak RSS and largest grounding."""
    from mmapf_ql.engine import Session, SessionOptions
    from mmapf_ql.engine.answer import agreement
    from mmapf_ql.errors import InputError
    from mmapf_ql.query import print_query

    case = Case(spec["map"], spec["scen"], spec["agents"], spec["rule"])
    instance, plan = load_case(case, spec["horizon"])
    questions = sample_questions(plan, spec["sample"], spec["seed"])
    print(json.dumps({"asked": len(questions)}), flush=True)
    # the unbounded reference may take what its process is allowed (it is refused otherwise)
    memory = spec["memory_gb"] * 1024 * 0.9 if spec["strategy"] == "horizon" else None
    options = SessionOptions(keep=False, time_limit=spec["budget"], strategy=spec["strategy"], memory_limit=memory)
    session = Session(instance, options=options)
    session.use_plan(plan)
    for q in questions:
        asked = {"query": print_query(q), "type": str(q.type)}
        started = time.perf_counter()
        try:
            answer = session.explain(q)
        except InputError as refused:  # the unbounded reference: a program over its memory limit
            print(json.dumps({**asked, "seconds": 0.0, "outcome": "refused", "optimal": False, "key": str(refused)}))
            continue
        seconds = time.perf_counter() - started
        record = answer.to_json()
        answer_line = {
            **asked,
            "seconds": seconds,
            "outcome": str(answer.outcome),
            "optimal": answer.optimal,
            "bounds": record.get("bounds"),
            "key": agreement(answer, options.objective, options.penalty),
        }
        print(json.dumps(answer_line), flush=True)
    largest = max((p.triples for p in session.pool.programs(instance)), default=0)
    print(json.dumps({"rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024, "triples": largest}))


def in_child(spec: dict, timeout: float, memory_gb: float) -> tuple[list[dict], Run]:
    """A child's JSON lines (all it printed before it ended or was killed) and how it ran."""
    done = run_limited([sys.executable, __file__, "--child", json.dumps(spec)], timeout, memory_gb)
    lines = []
    for line in done.stdout.splitlines():
        if line.startswith("{"):
            with contextlib.suppress(json.JSONDecodeError):
                lines.append(json.loads(line))
    return lines, done


def why(done: Run, timeout: float) -> str:
    if done.code is None:
        return f"killed after {timeout:.0f} s"
    last = (done.stderr.strip().splitlines() or [f"exit code {done.code}"])[-1]
    return f"failed: {last[-300:]}"


# ---- one case --------------------------------------------------------------------------------


def run_case(case: Case, args: argparse.Namespace) -> dict:
    """Everything measured about one case, as a JSON-able record (``errors`` lists what broke)."""
    record: dict = {"case": asdict(case), "errors": []}
    h = horizon(case)
    record["horizon"] = asdict(h)
    if case.rule == "stay" and args.eecbs:
        record["eecbs"] = run_eecbs(args.eecbs, case, args.eecbs_limit, args.memory_gb)
    spec = {**asdict(case), "horizon": h.value}
    timeout = args.solve_limit + 120
    lines, done = in_child({**spec, "what": "solve", "limit": args.solve_limit}, timeout, args.memory_gb)
    if lines and done.code == 0:
        record["solve"] = {**lines[-1], "wall": done.wall, "rss_mb": done.rss_mb}
        if lines[-1]["lacam_problems"]:
            record["errors"].append(f"LaCAM's plan is not valid under H={h.value}: {lines[-1]['lacam_problems']}")
    else:
        record["solve"] = {"status": "failed", "wall": done.wall, "rss_mb": done.rss_mb}
        record["errors"].append(f"Π {why(done, timeout)}")
    if not args.no_questions:
        record["questions"] = questions(case, spec, args, "auto", args.memory_gb, record["errors"])
        if args.exact and case.exact:
            record["exact"] = questions(case, spec, args, "horizon", EXACT_GB, [])
    return record


def questions(case: Case, spec: dict, args, strategy: str, memory_gb: float, errors: list[str]) -> dict:
    child = {**spec, "what": "questions", "sample": args.sample, "seed": args.seed, "budget": args.budget}
    child |= {"strategy": strategy, "memory_gb": memory_gb}
    per = (args.budget or 600) + GRACE
    timeout = args.case_timeout or 180 + len(TYPES) * args.sample * per
    lines, done = in_child(child, timeout, memory_gb)
    asked = next((line["asked"] for line in lines if "asked" in line), None)
    answers = [line for line in lines if "query" in line]
    tail = next((line for line in lines if "rss_mb" in line), {})
    if done.code != 0 or asked is None or len(answers) < asked:
        errors.append(f"questions ({strategy}) {why(done, timeout)} after {len(answers)} of {asked or '?'} answers")
    refused = [a for a in answers if a["outcome"] == "refused"]
    if refused and strategy == "auto":  # the engine as it ships must answer every question
        errors.append(f"{len(refused)} questions refused, e.g. {refused[0]['query']}: {refused[0]['key']}")
    return {
        "asked": asked,
        "answers": answers,
        "triples": tail.get("triples"),
        "wall": done.wall,
        "rss_mb": done.rss_mb,
    }


# ---- what a record says ----------------------------------------------------------------------


def eecbs_proved(r: dict) -> bool:
    return r.get("eecbs", {}).get("cost") is not None


def ours_proved(r: dict) -> bool:
    return r["solve"].get("status") == "optimal"


def mismatch(r: dict) -> bool:
    return eecbs_proved(r) and ours_proved(r) and r["eecbs"]["cost"] != r["solve"]["cost"]


def ratio(r: dict, floor: float = 1e-4) -> float | None:
    """Our solve time over EECBS's (at least ``floor``); None unless both proved."""
    if not (eecbs_proved(r) and ours_proved(r)):
        return None
    return r["solve"]["seconds"] / max(r["eecbs"]["seconds"], floor)


def goal_met(r: dict) -> bool:
    """Issue 39: within 2 x EECBS's time, or within 0.5 s where EECBS takes less than 0.25 s."""
    floored = ratio(r, FLOOR)
    return floored is not None and floored <= 2.0


def answers(r: dict) -> list[dict]:
    return [a for a in r.get("questions", {}).get("answers", []) if a["outcome"] != "refused"]


def in_time(a: dict, budget: float | None) -> bool:
    return budget is None or a["seconds"] <= budget + GRACE


def peak_mb(r: dict) -> int:
    return max(r["solve"].get("rss_mb") or 0, r.get("questions", {}).get("rss_mb") or 0)


def _s(x: float | None, width: int, digits: int = 2) -> str:
    return f"{'-':>{width}}" if x is None else f"{x:>{width}.{digits}f}"


HEADER = (
    f"{'map':22} {'scen':8} {'N':>3} {'rule':5} {'H':>5} | {'EECBS':>6} {'s':>7} | {'ours':>7} {'solve s':>7} "
    f"{'cpu s':>7} {'wall s':>7} | {'ratio':>7} {'agree':>5} | {'#q':>5} {'med s':>6} {'p90 s':>6} {'max s':>6} "
    f"{'proven':>7} {'in time':>7} | {'peak MB':>7}"
)


def row(r: dict, budget: float | None) -> str:
    c, h, solve = r["case"], r["horizon"], r["solve"]
    peer = r.get("eecbs")
    eecbs = f"{'-':>6} {'-':>7}" if peer is None else f"{peer['cost'] or '-':>6} {_s(peer['seconds'], 7, 4)}"
    if ours_proved(r):
        ours = str(solve["cost"])
    elif solve.get("cost") is not None:
        ours = f"~{solve['cost']}"
    elif solve.get("bound") is not None:
        ours = f">={solve['bound']}"
    else:
        ours = "-" if solve.get("status") != "failed" else "failed"
    rate = ratio(r)
    if rate is not None:
        shown = f"{rate:.0f}x" if rate >= 10 else f"{rate:.2f}x"
    elif eecbs_proved(r) and "seconds" in solve:
        shown = f">{solve['seconds'] / max(peer['seconds'], 1e-4):.0f}x"  # type: ignore[index]
    else:
        shown = "-"
    agree = "!!" if mismatch(r) else ("yes" if ratio(r) is not None else "-")
    line = (
        f"{c['map']:22} {c['scen']:8} {c['agents']:>3} {c['rule']:5} {str(h['value']) + ('*' if h['value'] >= h['safe'] else ''):>5} | "
        f"{eecbs} | {ours:>7} {_s(solve.get('seconds'), 7)} {_s(solve.get('cpu'), 7)} {_s(solve.get('wall'), 7)} | {shown:>7} {agree:>5} | "
    )
    if "questions" not in r:
        return line + f"{'-':>5} {'':6} {'':6} {'':6} {'':7} {'':7} | {peak_mb(r):>7}"
    got, asked = answers(r), r["questions"]["asked"]
    times = spread([a["seconds"] for a in got]) or (None, None, None)
    proven = sum(a["optimal"] for a in got)
    timely = sum(in_time(a, budget) for a in got)
    count = f"{len(got)}" if asked is not None and len(got) == asked else f"{len(got)}/{asked or '?'}"
    return line + (
        f"{count:>5} {_s(times[0], 6)} {_s(times[1], 6)} {_s(times[2], 6)} "
        f"{f'{proven}/{len(got)}':>7} {f'{timely}/{len(got)}':>7} | {peak_mb(r):>7}"
    )


def _spread_text(values: Sequence[float], digits: int = 2, suffix: str = "") -> str:
    s = spread(values)
    if s is None:
        return f"{'-':>8} {'-':>8} {'-':>8}"
    return " ".join(f"{f'{v:.{digits}f}{suffix}':>8}" for v in s)


def percent(k: int, n: int) -> str:
    return f"{100 * k / n:.0f} %" if n else "-"


def summary(records: list[dict], budget: float | None) -> str:
    """Per map family: the ratio's and the questions' medians, p90s and maxima, shares proven."""
    lines = [
        f"{'family':22} {'cases':>5} {'EECBS':>5} {'ours':>5} {'agree':>5} | {'ratio med':>8} {'p90':>8} "
        f"{'max':>8} {'goal':>7} | {'#q':>5} {'med s':>8} {'p90 s':>8} {'max s':>8} {'proven':>7} "
        f"{'in time':>7} | {'peak MB':>7}"
    ]
    for name in dict.fromkeys(r["case"]["map"] for r in records):
        mine = [r for r in records if r["case"]["map"] == name]
        peer = [r for r in mine if eecbs_proved(r)]
        both = [ratio(r) for r in mine if ratio(r) is not None]
        got = [a for r in mine for a in answers(r)]
        lines.append(
            f"{name:22} {len(mine):>5} {len(peer):>5} {sum(map(ours_proved, mine)):>5} "
            f"{sum(1 for r in mine if ratio(r) is not None and not mismatch(r)):>5} | "
            f"{_spread_text(both, 1, 'x')} {f'{sum(map(goal_met, peer))}/{len(peer)}':>7} | {len(got):>5} "
            f"{_spread_text([a['seconds'] for a in got])} {percent(sum(a['optimal'] for a in got), len(got)):>7} "
            f"{percent(sum(in_time(a, budget) for a in got), len(got)):>7} | {max(map(peak_mb, mine)):>7}"
        )
    lines.append(
        "cases: run; EECBS: proved within its limit; ours: Π proven; agree: both proved and equal; "
        "ratio over cases both proved; goal: Π within 2x EECBS (0.5 s floor) where EECBS proved"
    )
    return "\n".join(lines)


def goals(records: list[dict], budget: float | None) -> str:
    """Issue 39's goals, as far as this run measured them."""
    peer = [r for r in records if eecbs_proved(r)]
    out = []
    if peer:
        met = sum(map(goal_met, peer))
        out.append(f"Π within 2x EECBS (0.5 s floor), where EECBS proved within its limit: {met}/{len(peer)} cases")
        got = [a for r in peer for a in answers(r)]
        if got:
            med, p90, _ = spread([a["seconds"] for a in got]) or (0, 0, 0)
            proven = sum(a["optimal"] for a in got) / len(got)
            ok = med < 2 and p90 < 10 and proven >= 0.95
            out.append(
                f"questions there: median {med:.2f} s (< 2), p90 {p90:.2f} s (< 10), {100 * proven:.0f} % proven "
                f"(>= 95): {'met' if ok else 'not met'}"
            )
    got = [a for r in records for a in answers(r)]
    if got and budget is not None:
        late = [a for a in got if not in_time(a, budget)]
        unbounded = [a for a in got if not a["optimal"] and a.get("bounds") is None]
        missing = sum((r["questions"]["asked"] or 0) - len(answers(r)) for r in records if "questions" in r)
        out.append(
            f"answers within the budget + {GRACE:g} s: {len(got) - len(late)}/{len(got)}, "
            f"{missing} questions not answered (their case killed or refused); "
            f"unproven without bounds stated: {len(unbounded)}"
        )
    big = [r for r in records if r["case"]["map"] == "warehouse-20-40-10-2-1" and r["case"]["agents"] in (100, 200)]
    if big and budget is not None and any("questions" in r for r in big):
        late = sum(not in_time(a, budget) for r in big for a in answers(r))
        lost = sum(bool(r.get("questions", {}).get("asked")) and len(answers(r)) < r["questions"]["asked"] for r in big)
        out.append(f"warehouse-20-40-10-2-1 with 100 and 200 agents: {late} answers late, {lost} cases cut short")
    if records:
        worst = max(records, key=peak_mb)
        c = worst["case"]
        out.append(
            f"peak RSS under {GOAL_RSS_MB} MB everywhere: {'yes' if peak_mb(worst) < GOAL_RSS_MB else 'no'} "
            f"(largest {peak_mb(worst)} MB, {c['map']} {c['scen']} N{c['agents']} {c['rule']})"
        )
    return "\n".join(out)


def agree(bounded: dict, unbounded: dict) -> list[str]:
    """The questions on which the two programs differ in outcome, comparison, optimal cost or the
    number of violations (only where both proved their answer)."""
    out = []
    for a, b in zip(bounded["answers"], unbounded["answers"], strict=False):
        if a["optimal"] and b["optimal"] and a["key"] != b["key"]:
            out.append(f"{a['query']}: bounded {a['key']} vs unbounded {b['key']}")
    return out


def exactness(r: dict) -> tuple[str, list[str]]:
    c, mine, ref = r["case"], r["questions"], r["exact"]
    differ = agree(mine, ref)
    compared = sum(a["optimal"] and b["optimal"] for a, b in zip(mine["answers"], ref["answers"], strict=False))
    ran = [b["seconds"] for b in ref["answers"] if b["outcome"] != "refused"]
    line = (
        f"   exactness {c['map']} {c['scen']} N{c['agents']} {c['rule']}: {compared} questions proven by both, "
        f"{len(differ)} differ, {len(ref['answers']) - len(ran)} too large for the unbounded program; "
        f"unbounded median {statistics.median(ran or [0.0]):.2f} s, peak {ref['rss_mb']} MB"
    )
    return line, differ


# ---- main ------------------------------------------------------------------------------------


def engine_line() -> str:
    import mmapf_ql

    try:
        commit = subprocess.run(
            ["git", "-C", str(ROOT), "describe", "--always", "--dirty"], capture_output=True, text=True, check=False
        ).stdout.strip()
    except OSError:
        commit = "?"
    native = importlib.util.find_spec("mmapf_cbs") is not None
    return (
        f"mmapf-ql {mmapf_ql.__version__} ({commit or '?'}), native core {'installed' if native else 'not installed'}"
    )


def budget_arg(text: str) -> float | None:
    if text.lower() in ("none", "0"):
        return None
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"a budget is a positive number of seconds or none, not {text}")
    return value


def parser() -> argparse.ArgumentParser:
    from mmapf_ql.engine import SessionOptions

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--maps", nargs="*", help=f"map names (default: {' '.join(FAMILIES)})")
    p.add_argument(
        "--scens", nargs="*", help="scenarios, random-2 or 2 (default: random-1..3, random-1 above 50 agents)"
    )
    p.add_argument("--agents", nargs="*", type=int, help="agent counts (default: each map's, FAMILIES)")
    p.add_argument("--rules", nargs="*", default=["stay"], choices=("stay", "leave"), help="goal rules (default: stay)")
    p.add_argument("--sample", type=int, default=3, help="questions per type (default 3)")
    p.add_argument("--seed", type=int, default=0, help="of the questions drawn")
    default = SessionOptions().time_limit
    p.add_argument(
        "--budget",
        type=budget_arg,
        default=default,
        help=f"seconds per question, or none (default: the engine's, {default:g})"
        if default
        else "seconds per question",
    )
    p.add_argument("--solve-limit", type=float, default=120.0, help="seconds for Π's optimum (default 120)")
    p.add_argument("--no-questions", action="store_true", help="Π only")
    p.add_argument("--eecbs", default=find_peer("eecbs"), help="EECBS binary (default: ../shared/peers/bin/eecbs)")
    p.add_argument("--no-eecbs", action="store_true", help="do not run EECBS")
    p.add_argument("--eecbs-limit", type=float, default=EECBS_LIMIT, help="EECBS's -t (default 60)")
    p.add_argument("--lacam", default=find_peer("lacam"), help="LaCAM binary, to make a plan not in bench/real/plans")
    p.add_argument("--memory-gb", type=float, default=MEMORY_GB, help="address space per process (default 6)")
    p.add_argument("--case-timeout", type=float, help="seconds for a case's questions (default: by the budget)")
    p.add_argument("--exact", action="store_true", help="compare with the unbounded program on EXACT_CASES")
    p.add_argument("--records", help="also write each case's record as a JSON line to this file")
    p.add_argument("--list", action="store_true", help="print the cases and whether their plans are here, and stop")
    p.add_argument("--child", help=argparse.SUPPRESS)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.child:  # in a child: one part of one case
        spec = json.loads(args.child)
        (child_solve if spec["what"] == "solve" else child_questions)(spec)
        return 0
    if args.no_eecbs:
        args.eecbs = None
    for peer in (args.eecbs, args.lacam):
        if peer and not os.access(peer, os.X_OK):
            print(f"error: {peer} is not an executable (see ../shared/peers/README.md)", file=sys.stderr)
            return 2
    cases = case_list(args.maps, args.scens, args.agents, args.rules)
    if args.list:
        for c in cases:
            print(f"{c.map:22} {c.scen:8} {c.agents:>4} {c.rule:5} {'plan' if c.plan_file.exists() else 'no plan'}")
        return 0
    budget = f"{args.budget:g} s" if args.budget else "none"
    print(f"# {engine_line()}; {len(cases)} cases; budget {budget} a question, Π {args.solve_limit:g} s")
    print(f"# EECBS: {args.eecbs or 'not run'}; LaCAM: {args.lacam or 'not found (plans from bench/real/plans)'}")
    print(HEADER, flush=True)
    records: list[dict] = []
    ok = True
    for case in cases:
        if not case.plan_file.exists():
            import plans

            if not args.lacam or plans.make(case.map, case.scen, case.agents, args.lacam) is None:
                print(
                    f"!! {case.map} {case.scen} N{case.agents}: no plan {case.plan_file.name} (bench/plans.py makes it)"
                )
                ok = False
                continue
        record = run_case(case, args)
        records.append(record)
        print(row(record, args.budget), flush=True)
        for error in record["errors"]:
            print(f"   {error}", flush=True)
        ok &= not record["errors"]
        if mismatch(record):
            print(
                f"!! {case.map} {case.scen} N{case.agents}: EECBS's optimum {record['eecbs']['cost']}, "
                f"ours {record['solve']['cost']} (H={record['horizon']['value']})",
                flush=True,
            )
            ok = False
        if "exact" in record:
            line, differ = exactness(record)
            print(line, flush=True)
            for d in differ:
                print(f"!! {d}", flush=True)
            ok &= not differ
    if records:
        print("\n" + summary(records, args.budget))
        print("\n" + goals(records, args.budget), flush=True)
    if args.records:  # to compare two versions' answers (``agree``) after the fact
        Path(args.records).write_text("".join(json.dumps(r) + "\n" for r in records))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
