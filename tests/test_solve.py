"""The mMAPF encoding through clingo: optimal costs, and every plan passes the independent checker."""

from __future__ import annotations

import json

import pytest

from conftest import LONG_SOLVE, example, run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.formats import load_instance
from mmapf_ql.solver import GroundedProgram, ProgramKey, solve_instance
from mmapf_ql.vocabulary import Group


@pytest.mark.parametrize(
    "name,soc,charges",
    [
        ("scenario1.toml", 7, 0),
        ("m1.toml", 31, 2),
        ("warehouse12.toml", 88, 0),
    ],
)
def test_optimal_costs(name, soc, charges):
    inst = load_instance(example(name))
    result = solve_instance(inst)
    assert result.optimal
    assert (result.plan.cost.sum_of_costs, result.plan.cost.charges) == (soc, charges)
    assert check_plan(inst, result.plan) == []


def test_makespan_objective():
    inst = load_instance(example("m1.toml"))
    result = solve_instance(inst, objective="makespan")
    assert result.optimal and result.plan.cost.makespan == 16
    assert check_plan(inst, result.plan) == []


def test_scenario6_has_no_plan_but_relaxed_programs_do():
    inst = load_instance(example("scenario6.toml"))
    assert solve_instance(inst).status == "unsatisfiable"
    relaxed = GroundedProgram(inst, ProgramKey(frozenset(Group) - {Group.OBSTACLE})).solve()
    assert [v.to_json() for v in relaxed.violations] == [
        {"constraint": "collision", "agents": [1, 2], "time": 3, "location": 8}
    ]


def test_windows_do_not_change_the_optimum():
    inst = load_instance(example("m1.toml"))
    pruned = GroundedProgram(inst, ProgramKey()).solve()
    full = GroundedProgram(inst, ProgramKey(pruning=False)).solve()
    assert pruned.plan.cost == full.plan.cost
    assert GroundedProgram(inst, ProgramKey()).solve() and pruned.optimal and full.optimal


def test_time_limit_reports_not_proven_optimal():
    inst = load_instance(LONG_SOLVE)
    result = solve_instance(inst, time_limit=1.0)
    assert result.status in ("feasible", "unknown")
    assert not result.optimal
    if result.found:
        assert check_plan(inst, result.plan) == []


def test_cli_solve_table_json_and_exit_codes(tmp_path):
    done = run_cli("solve", "examples/scenario1.toml")
    assert done.returncode == 0 and "sum of costs 7, makespan 4, charges 0 (optimal)" in done.stdout
    assert done.stdout.splitlines()[0].split() == ["Time", "A1", "A2"]
    done = run_cli("solve", "examples/scenario1.toml", "--json", "-o", str(tmp_path / "p.lp"))
    record = json.loads(done.stdout)
    assert record["cost"] == {"sum_of_costs": 7, "makespan": 4, "charges": 0} and record["optimal"]
    assert "planLength(1," in (tmp_path / "p.lp").read_text()
    done = run_cli("solve", "examples/scenario6.toml")
    assert done.returncode == 1 and "why does the instance have no solution" in done.stderr
    done = run_cli("solve", "examples/nope.toml")
    assert done.returncode == 2 and "not found" in done.stderr and "Traceback" not in done.stderr


def test_cli_convert_round_trips(tmp_path):
    out = tmp_path / "m1.lp"
    assert run_cli("convert", "examples/m1.toml", "-o", str(out)).returncode == 0
    done = run_cli("solve", str(out), "--json")
    assert json.loads(done.stdout)["cost"]["sum_of_costs"] == 31
