"""The real-floor benchmark's harness (bench/real.py, bench/plans.py): its case list, its horizon
rule, what it reads of EECBS, its statistics, its processes, and that the committed plans are what
the default run needs and fit their horizons. Nothing here solves more than one 10-agent case."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT
from mmapf_ql.check import check_plan

sys.path.insert(0, str(ROOT / "bench"))
import cases
import plans
import real

EECBS_SUCCEED = "WDG+R+C+T+BP with AStar            : Succeed,305,0.001876,1,416,305,304,305,"
"""EECBS (../shared/peers/bin/eecbs) on room-32-32-4 random-1 with 10 agents, -t 60 --suboptimality=1."""
EECBS_TIMEOUT = "WDG+R+C+T+BP with AStar            : Timeout,-1,1.00036,35,139492,1360,1320,1357,\nFailed to find solutions in Run 0\n"
"""The same with 50 agents and -t 1."""


def first(name: str) -> cases.Case:
    return cases.Case(name, "random-1", 10)


# ---- the case list ---------------------------------------------------------------------------


def test_the_default_cases_are_every_family_with_its_counts_on_three_scenarios_up_to_50_agents():
    listed = cases.case_list()
    assert len(listed) == len(set(listed)) == 83
    assert {c.map for c in listed} == set(cases.FAMILIES) and {c.rule for c in listed} == {"stay"}
    for name, counts in cases.FAMILIES.items():
        mine = [c for c in listed if c.map == name]
        assert sorted({c.agents for c in mine}) == list(counts)
        for n in counts:
            scens = [c.scen for c in mine if c.agents == n]
            assert scens == (["random-1", "random-2", "random-3"] if n <= 50 else ["random-1"])
    assert cases.FAMILIES["warehouse-20-40-10-2-1"] == (10, 20, 50, 100, 200)
    assert max(cases.FAMILIES["room-32-32-4"]) == 100


def test_the_default_run_needs_no_lacam_every_plan_is_committed():
    assert [c.plan_file.name for c in cases.case_list() if not c.plan_file.exists()] == []
    assert plans.main(["--missing"]) == 0


def test_slices_select_maps_scenarios_agents_and_rules():
    listed = cases.case_list(["maze-32-32-2"], ["2", "random-3"], [10, 100], ["stay", "leave"])
    assert [(c.scen, c.agents, c.rule) for c in listed] == [
        (s, n, r) for n in (10, 100) for s in ("random-2", "random-3") for r in ("stay", "leave")
    ]
    assert [c.scen for c in cases.case_list(["den312d"], None, [200])] == ["random-1"]
    assert cases.scenario("even-4") == "even-4"
    with pytest.raises(SystemExit, match="no map lak303d"):
        cases.case_list(["lak303d"])


def test_list_prints_the_cases_without_solving(capsys):
    assert real.main(["--list", "--maps", "empty-32-32", "--agents", "100", "150"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [
        "empty-32-32            random-1  100 stay  plan",
        "empty-32-32            random-1  150 stay  no plan",
    ]


# ---- the horizon -----------------------------------------------------------------------------


def test_the_horizon_rule():
    # an agent's cost in an optimal plan is at most its shortest path plus LaCAM's total loss
    assert cases.never_binds(35, [10, 20]) == 25
    # where that bound is below 2 x the longest path, H reaches it: proven not to bind
    assert cases.horizon_rule(makespan=45, longest=45, safe=53) == 63
    # else max(makespan, 2 x longest) + SLACK
    assert cases.horizon_rule(makespan=386, longest=386, safe=7815) == 782
    assert cases.horizon_rule(makespan=130, longest=60, safe=500) == 140
    h = cases.horizon(first("room-32-32-4"))
    assert (h.value, h.longest, h.makespan, h.safe, h.proven) == (63, 45, 45, 53, True)
    assert not cases.horizon(cases.Case("room-32-32-4", "random-1", 50)).proven


@pytest.mark.parametrize("name", list(cases.FAMILIES))
def test_shortest_paths_are_lacams_lower_bounds(name):
    case = first(name)
    header = cases.lacam_header(case.plan_file)
    paths = cases.shortest_paths(case.map_file, case.scen_file, case.agents)
    assert (sum(paths), max(paths)) == (int(header["soc_lb"]), int(header["makespan_lb"]))


@pytest.mark.parametrize("name", list(cases.FAMILIES))
def test_a_committed_plan_is_valid_on_its_map_under_its_horizon(name):
    case = first(name)
    h = cases.horizon(case)
    instance, plan = cases.load_case(case, h.value)
    assert (instance.horizon, instance.at_goal, len(instance.agents)) == (h.value, "stay", 10)
    assert all(a.battery > h.value for a in instance.agents)  # batteries never run out
    assert check_plan(instance, plan) == []
    assert plan.cost.sum_of_costs == int(cases.lacam_header(case.plan_file)["soc"])
    assert plan.makespan == h.makespan < h.value


# ---- EECBS -----------------------------------------------------------------------------------


def test_eecbs_output():
    assert real.parse_eecbs("...\n" + EECBS_SUCCEED + "\n") == (305, 0.001876)
    assert real.parse_eecbs(EECBS_TIMEOUT) is None
    assert real.eecbs_lower_bound(EECBS_TIMEOUT) == 1360
    assert real.parse_eecbs("") is None and real.parse_eecbs("Succeed") is None


# ---- statistics ------------------------------------------------------------------------------


def test_median_p90_and_max():
    assert cases.spread([7, 1, 10, 2, 9, 3, 8, 4, 6, 5]) == (5.5, 9, 10)  # nearest rank: the 9th of 10
    assert cases.spread([0.3, 0.1, 0.2]) == (0.2, 0.3, 0.3)
    assert cases.spread([4.0]) == (4.0, 4.0, 4.0)
    assert cases.spread([]) is None
    assert cases.quantile(list(range(1, 21)), 0.9) == 18
    assert cases.quantile([5, 1], 0.5) == 1


def record(eecbs: tuple[int, float] | None, ours: tuple[str, int | None, float], seconds=(), budget=10.0) -> dict:
    """A case's record as run_case writes it, with answers taking ``seconds``."""
    answers = [
        {"query": f"q{i}", "seconds": s, "outcome": "necessary", "optimal": s < budget} for i, s in enumerate(seconds)
    ]
    out = {
        "case": {"map": "room-32-32-4", "scen": "random-1", "agents": 10, "rule": "stay"},
        "horizon": {"value": 63, "longest": 45, "makespan": 45, "safe": 53},
        "solve": {"status": ours[0], "cost": ours[1], "seconds": ours[2], "wall": ours[2] + 0.5, "rss_mb": 100},
        "questions": {"asked": len(answers), "answers": answers, "rss_mb": 300},
        "errors": [],
    }
    if eecbs is not None:
        out["eecbs"] = {"cost": eecbs[0], "seconds": eecbs[1]}
    return out


def test_ratio_agreement_and_the_goal():
    fast = record((305, 0.01), ("optimal", 305, 0.4))
    assert real.ratio(fast) == pytest.approx(40) and real.goal_met(fast)  # 0.4 s is within the 0.5 s floor
    assert not real.goal_met(record((305, 0.01), ("optimal", 305, 0.6)))
    assert real.goal_met(record((305, 3.0), ("optimal", 305, 6.0)))
    assert not real.goal_met(record((305, 3.0), ("feasible", 310, 120.0)))  # unproven: missed
    wrong = record((305, 0.01), ("optimal", 306, 0.4))
    assert real.mismatch(wrong) and "!!" in real.row(wrong, 10.0)
    assert not real.mismatch(record(None, ("optimal", 306, 0.4)))
    line = real.row(record((305, 0.002), ("optimal", 305, 0.11), [0.04, 0.17, 12.0]), 10.0)
    assert "63*" in line and "55x" in line and "2/3" in line  # proven horizon; ratio; 2 of 3 proven and in time
    assert real.peak_mb(fast) == 300


def test_summary_and_goals():
    records = [
        record((305, 0.01), ("optimal", 305, 0.4), [0.1, 0.2, 0.3]),
        record((569, 1.0), ("optimal", 569, 5.0), [1.0, 2.0, 15.0]),
        record(None, ("unknown", None, 120.0), [11.5]),
    ]
    table = real.summary(records, 10.0)
    family = next(line for line in table.splitlines() if line.startswith("room-32-32-4"))
    # 3 cases, 2 proved by EECBS, 2 by us, 2 agree; ratios 40x and 5x; goal 1/2; 7 answers
    assert family.split()[:5] == ["room-32-32-4", "3", "2", "2", "2"]
    assert "22.5x" in family and "40.0x" in family and "1/2" in family and " 7 " in family
    said = real.goals(records, 10.0)
    assert "1/2 cases" in said and "5/7" in said  # 15 s and 11.5 s are late: over the budget + 1 s
    assert "not met" in said  # 15 s at p90 of the EECBS-proven cases' questions


def test_the_exactness_check_compares_only_answers_both_proved():
    mine = {"answers": [{"query": "a", "optimal": True, "key": [1]}, {"query": "b", "optimal": False, "key": [2]}]}
    ref = {"answers": [{"query": "a", "optimal": True, "key": [3]}, {"query": "b", "optimal": True, "key": [4]}]}
    assert real.agree(mine, ref) == ["a: bounded [1] vs unbounded [3]"]


# ---- processes -------------------------------------------------------------------------------


def gone(pid: int) -> bool:
    """The process has ended (a zombie waiting for whoever adopted it counts)."""
    for _ in range(50):
        try:
            state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.1)
    return False


def test_a_process_group_is_killed_whole_at_its_time_limit(tmp_path):
    pid_file = tmp_path / "pid"
    started = time.perf_counter()
    done = cases.run_limited(["sh", "-c", f"sleep 30 & echo $! > {pid_file}; echo begun; wait"], 0.5, 1.0)
    assert done.code is None and done.stdout == "begun\n" and time.perf_counter() - started < 10
    assert gone(int(pid_file.read_text()))
    quick = cases.run_limited([sys.executable, "-c", "print('ok')"], 30, 1.0)
    assert (quick.code, quick.stdout, quick.rss_mb > 0) == (0, "ok\n", True)


def test_a_case_end_to_end_and_a_peer_that_disagrees(tmp_path, capsys):
    """room-32-32-4 random-1 with 10 agents (Π in 0.1 s); a fake EECBS that claims another optimum
    makes the run fail with !!."""
    argv = ["--maps", "room-32-32-4", "--scens", "1", "--agents", "10", "--sample", "1", "--no-eecbs"]
    assert real.main([*argv, "--records", str(tmp_path / "r.jsonl")]) == 0
    out = capsys.readouterr().out
    assert "room-32-32-4           random-1  10 stay    63* |      -       - |     305" in out
    assert "peak RSS under 2048 MB everywhere: yes" in out
    fake = tmp_path / "eecbs"
    fake.write_text("#!/bin/sh\necho 'WDG+R+C+T+BP with AStar : Succeed,300,0.5,1,1,300,300,300,'\n")
    fake.chmod(0o755)
    argv = [*argv[:-1], "--eecbs", str(fake), "--no-questions"]
    assert real.main(argv) == 1
    out = capsys.readouterr().out
    assert "!! room-32-32-4 random-1 N10: EECBS's optimum 300, ours 305 (H=63)" in out


def test_the_seed_style_baseline_answers_as_the_engine():
    """bench/run.py's baseline grounds every program anew through its own pool: the pool's
    interface must stay the engine's (a changed ``get`` broke `make bench-quick`)."""
    from baseline import BaselineSession
    from mmapf_ql.engine import Session
    from mmapf_ql.engine.answer import agreement
    from mmapf_ql.formats import load_instance
    from mmapf_ql.query import parse_query

    instance = load_instance(ROOT / "examples" / "scenario1.toml")
    query = parse_query("why does robot 2 wait at cell 8")
    ours, seed = (cls(instance).explain(query) for cls in (Session, BaselineSession))
    options = Session(instance).options
    assert agreement(ours, options.objective, options.penalty) == agreement(seed, options.objective, options.penalty)
