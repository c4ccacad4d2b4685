"""The plan checker catches each kind of violation SEMANTICS.md section 2 names."""

from __future__ import annotations

from conftest import example, run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.formats import load_instance
from mmapf_ql.model import INTRANSIT, AgentPlan, Plan

SLOW_FLOOR = '''horizon = 6
max_battery = 3
map = """
C.S..
"""
[[agent]]
id = 1
start = 1
goal = 5
[[agent]]
id = 2
start = 5
goal = 1
'''


def kinds(inst, plan):
    return [(v.constraint, v.agents, v.time, v.location) for v in check_plan(inst, plan)]


def test_valid_plans_pass():
    inst = load_instance(example("scenario1.toml"))
    from mmapf_ql.formats.plans import load_plan

    for name in ("scenario1-plan1.json", "scenario1-plan2.json"):
        assert check_plan(inst, load_plan(example(name))) == []


def test_collision_swap_waypoint_goal_horizon_non_edge():
    inst = load_instance(example("scenario1.toml"))
    collide = Plan((AgentPlan(1, (11, 7, 6, 5)), AgentPlan(2, (8, 7, 6, 2))))
    assert kinds(inst, collide) == [("collision", (1, 2), 1, 7), ("collision", (1, 2), 2, 6)]
    swap = Plan((AgentPlan(1, (11, 7, 8, 7, 6, 5)), AgentPlan(2, (8, 8, 7, 6, 2))))
    found = kinds(inst, swap)
    assert ("swap", (1, 2), 1, 7) in found and ("horizon", (1,), 5, None) in found
    lazy = Plan((AgentPlan(1, (11, 10, 9, 5)), AgentPlan(2, (8, 7, 3, 4))))
    assert kinds(inst, lazy) == [("waypoint", (1,), None, 7), ("goal", (2,), None, 2)]
    jump = Plan((AgentPlan(1, (11, 7, 5)), AgentPlan(2, (8, 8, 7, 6, 2))))
    assert ("non_edge", (1,), 1, 7) in kinds(inst, jump)


def test_obstacle_and_start():
    inst = load_instance(example("scenario6.toml"))
    plan = Plan((AgentPlan(1, (1, 2, 3)), AgentPlan(2, (4, 7, 8, 9, 6, 3))))
    found = kinds(inst, plan)
    assert ("obstacle", (1,), 1, 2) in found and ("start", (2,), 0, 4) in found


def test_battery_and_slow_edge_conflicts(write):
    inst = load_instance(write("slow.toml", SLOW_FLOOR))
    # 1 -> 5 over the slow cell 3: edges 2-3 and 3-4 take two steps each
    one = (1, 2, INTRANSIT, 3, INTRANSIT, 4, 5)
    two = (5, 4, INTRANSIT, 3, INTRANSIT, 2, 1)
    found = kinds(inst, Plan((AgentPlan(1, one), AgentPlan(2, two))))
    assert ("min_battery", (1,), 3, 3) in found
    assert ("collision", (1, 2), 3, 3) in found
    both_ways = Plan((AgentPlan(1, (1, 2, INTRANSIT, 3)), AgentPlan(2, (4, INTRANSIT, 3, INTRANSIT, 2))))
    assert ("slow_collision1", (2, 1), 2, 3) in kinds(inst, both_ways)
    same_time = Plan((AgentPlan(1, (2, INTRANSIT, 3)), AgentPlan(2, (3, INTRANSIT, 2))))
    assert ("slow_collision2", (1, 2), 0, 2) in kinds(inst, same_time)


def test_charging_resets_the_battery(write):
    inst = load_instance(write("slow.toml", SLOW_FLOOR))
    plan = Plan((AgentPlan(1, (1, 1, 2, INTRANSIT, 3), (1,)), AgentPlan(2, (5,))))
    assert kinds(inst, plan)[:1] == [("goal", (1,), None, 5)]
    assert not any(k == "min_battery" for k, *_ in kinds(inst, plan))
    off_station = Plan((AgentPlan(1, (1, 2, 2), (1,)), AgentPlan(2, (5,))))
    assert ("charge_off_station", (1,), 1, 2) in kinds(inst, off_station)


def test_cli_check_lists_violations_and_exits_1(write):
    plan = write("bad.json", '{"plan": {"1": [11, 7, 6, 5], "2": [8, 7, 6, 2]}}')
    done = run_cli("check", "examples/scenario1.toml", str(plan))
    assert done.returncode == 1
    assert "agents 1 and 2 collide at 7 at step 1" in done.stdout
    assert run_cli("check", "examples/scenario1.toml", "examples/scenario1-plan1.json").returncode == 0
