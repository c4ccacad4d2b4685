"""LaCAM / PIBT result files: read natively wherever a plan is taken, refused with file, line and
column when they do not fit the instance, written back, and the real planners' plans in
bench/real/plans check out under the stay rule."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from conftest import ROOT, example, run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.asp_facts import parse_facts
from mmapf_ql.formats.lacam import looks_like_lacam, plan_from_lacam, plan_to_lacam
from mmapf_ql.formats.plans import load_plan, plan_table
from mmapf_ql.model import AgentPlan, Plan

REAL = ROOT / "bench" / "real"
PLANS = REAL / "plans"

# 4 x 3, an obstacle at (3,2) (cell 12) and water at (0,2) (cell 9)
TINY_MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n....\nW..@\n"
TINY_SCEN = (
    "version 1\n"
    "0\ttiny.map\t4\t3\t0\t1\t1\t1\t1\n"  # agent 1: (0,1) -> (1,1)
    "0\ttiny.map\t4\t3\t3\t1\t2\t0\t2\n"  # agent 2: (3,1) -> (2,0)
    "0\ttiny.map\t4\t3\t0\t0\t3\t0\t3\n"
)  # agent 3, not used by the plans
HEADER = (
    "agents=2\nmap_file=tiny.map\nsolver=planner\nsolved=1\nsoc=4\nsoc_lb=3\nmakespan=3\nmakespan_lb=2\n"
    "sum_of_loss=4\nsum_of_loss_lb=3\ncomp_time=0\nseed=0\nstarts=(0,1),(3,1),\ngoals=(1,1),(2,0),\n"
)
STEPS = "0:(0,1),(3,1),\n1:(1,1),(2,1),\n2:(1,1),(2,1),\n3:(1,1),(2,0),\n"
GOOD = HEADER + "solution=\n" + STEPS  # lines 1-14 header, 15 solution=, 16-19 the steps 0-3


@pytest.fixture
def tiny(write):
    write("tiny.map.scen", TINY_SCEN)
    return load_instance(write("tiny.map", TINY_MAP), agents=2, horizon=10)


def replace_line(text: str, number: int, new: str) -> str:
    lines = text.splitlines()
    lines[number - 1] = new
    return "\n".join(lines) + "\n"


def test_reads_the_plan_ending_each_agent_at_its_last_arrival(tiny):
    plan = plan_from_lacam(GOOD, tiny)
    assert plan == Plan((AgentPlan(1, (5, 6)), AgentPlan(2, (8, 7, 7, 3))))
    assert check_plan(tiny, plan) == []
    there_and_back = (
        HEADER.replace("soc=4", "soc=5").replace("makespan=3", "makespan=5")
        + "solution=\n0:(0,1),(3,1),\n1:(1,1),(2,1),\n2:(1,1),(2,0),\n3:(1,1),(2,1),\n"
        "4:(1,1),(2,0),\n5:(1,1),(2,0),\n"
    )  # agent 2 is on its goal at 2, leaves, is back at 4
    assert plan_from_lacam(there_and_back, tiny).of(2).path == (8, 7, 3, 7, 3)


def test_an_agent_off_its_goal_at_the_end_keeps_its_path_and_check_says_so(tiny):
    short = replace_line(GOOD, 19, "3:(1,1),(2,1),")
    plan = plan_from_lacam(short, tiny)
    assert plan.of(2).path == (8, 7, 7, 7)
    assert [(v.constraint, v.agents) for v in check_plan(tiny, plan)] == [("goal", (2,))]


def test_standing_on_an_obstacle_is_for_check_to_report(tiny):
    text = replace_line(GOOD, 18, "2:(1,1),(3,1),")
    text = replace_line(text, 19, "3:(1,1),(3,2),")
    text = text.replace("makespan=3", "makespan=6") + "4:(1,1),(3,1),\n5:(1,1),(2,1),\n6:(1,1),(2,0),\n"
    found = check_plan(tiny, plan_from_lacam(text, tiny))
    assert [(v.constraint, v.agents, v.time, v.location) for v in found] == [("obstacle", (2,), 3, 12)]


@pytest.mark.parametrize(
    "number,line,message,column",
    [
        (1, "agents=3", "the plan is for 3 agents, the instance has 2", 8),
        (1, "agents=two", "agents= takes a number", 8),
        (13, "starts=(0,1),(3,0),", "agent 2 starts at (3,0), but the instance says (3,1)", 14),
        (14, "goals=(1,1),(2,0),(3,0),", "2 goals expected, one for each agent of the instance, not 3", 7),
        (14, "goals=(1,2),(2,0),", "agent 1 has the goal (1,2), but the instance says (1,1)", 7),
        (16, "0:(0,1),(3,1),(0,0),", "2 cells expected, one for each agent of the instance, not 3", 3),
        (17, "1:(1,1),", "2 cells expected, one for each agent of the instance, not 1", 3),
        (16, "0:(0,0),(3,1),", "agent 1 starts at (0,0), but the instance says (0,1)", 3),
        (17, "1:(1,1),(1,1),", "agent 2 jumps from (3,1) to (1,1)", 9),
        (17, "1:(1,1),(4,1),", "(4,1) is off the 4 x 3 map", 9),
        (17, "1:(1,1),(2,-1),", "(2,-1) is off the 4 x 3 map", 9),
        (17, "2:(1,1),(2,1),", "time step 2 where 1 was expected", 1),
        (17, "1 (1,1),(2,1),", "expected a time step", 1),
        (17, "1:(1,1)(2,1),", "expected ',' between cells", 8),
        (17, "1:(1,1),(2;1),", "expected a cell (x,y)", 9),
        (5, "soc 4", "expected a key=value header line or solution=", 1),
    ],
)
def test_refusals_name_line_and_column(tiny, number, line, message, column):
    with pytest.raises(InputError) as err:
        plan_from_lacam(replace_line(GOOD, number, line), tiny, "plan.txt")
    assert message in err.value.message
    assert (err.value.file, err.value.line, err.value.column) == ("plan.txt", number, column)
    assert line in err.value.context


def test_a_move_between_water_and_land_is_a_jump(tiny):
    # agent 1 starts on land at (0,1); (0,2) below it is water, a neighbour with no edge to it
    with pytest.raises(InputError, match=r"agent 1 jumps from \(0,1\) to \(0,2\)") as err:
        plan_from_lacam(replace_line(GOOD, 17, "1:(0,2),(2,1),"), tiny)
    assert (err.value.line, err.value.column) == (17, 3)


def test_refusals_of_the_whole_file(tiny, write):
    with pytest.raises(InputError, match="no solution= line") as err:
        plan_from_lacam(HEADER, tiny, "plan.txt")
    assert err.value.line == 14
    with pytest.raises(InputError, match="the solution= section is empty") as err:
        plan_from_lacam(HEADER + "solution=\n", tiny, "plan.txt")
    assert err.value.line == 15
    with pytest.raises(InputError, match="with the grid instance it was planned for"):
        plan_from_lacam(GOOD, None)
    no_grid = parse_facts("#const t=3. #const b=5.\nvertex(1..2). edge(1,2). agent(1). init(1,1). goal(1,2).")
    with pytest.raises(InputError, match="with the grid instance it was planned for"):
        plan_from_lacam(GOOD, no_grid)
    path = write("plan.txt", "")
    path.write_bytes(GOOD.encode().replace(b"solver=planner", b"solver=plan\xe9r"))
    with pytest.raises(InputError, match="not UTF-8 text: byte 0xe9") as err:
        load_plan(path, tiny)
    assert (err.value.line, err.value.column) == (3, 12)


def test_the_format_is_told_by_its_content_not_its_extension(tiny, write):
    plan = plan_from_lacam(GOOD, tiny)
    assert looks_like_lacam(GOOD) and looks_like_lacam("\nsolution=\n" + STEPS)
    assert not looks_like_lacam(plan_table(plan))
    for name in ("lacam.txt", "lacam.log", "result"):
        assert load_plan(write(name, GOOD), tiny) == plan
    assert load_plan(write("bare.txt", "solution=\n" + STEPS), tiny) == plan
    assert load_plan(write("table.txt", plan_table(plan) + "\n"), tiny) == plan  # .txt is still the table


def test_round_trip_json_lacam_plan():
    instance = load_instance(example("scenario1.toml"))  # a grid without slow edges
    plan = load_plan(example("scenario1-plan1.json"))
    text = plan_to_lacam(plan, instance)
    assert "soc=7" in text and "\n4:(0,1),(1,0),\n" in text  # agent 1 waits on its goal 5 at step 4
    assert plan_from_lacam(text, instance) == plan
    with pytest.raises(InputError, match="no slow edges"):
        plan_to_lacam(Plan((AgentPlan(1, (11, "intransit", 7)),)), instance)


@pytest.mark.parametrize("path", sorted(PLANS.glob("lacam-*.txt")), ids=lambda p: p.stem)
def test_real_plans_are_valid_under_stay_and_cost_what_the_file_says(path):
    header = dict(line.split("=", 1) for line in path.read_text().split("solution=")[0].split())
    floor, scen, agents = re.match(r"lacam-(.+)-(random-\d+)-N(\d+)", path.stem).groups()
    makespan = int(header["makespan"])  # the benchmark has no batteries: they last the plan (bench/real.py)
    instance = load_instance(
        REAL / f"{floor}.map",
        scen=REAL / f"{floor}-{scen}.scen",
        agents=int(agents),
        horizon=makespan,
        max_battery=makespan + 1,
    )
    assert instance.at_goal == "stay"
    plan = load_plan(path, instance)
    assert check_plan(instance, plan) == []
    assert plan.cost.sum_of_costs == int(header["soc"]) and plan.makespan == int(header["makespan"])
    assert plan_from_lacam(plan_to_lacam(plan, instance), instance) == plan


def real_check(*args: str) -> dict:
    """`mmapf-ql check --json` on the random 32 x 32 floor or the warehouse; exit code and record."""
    result = run_cli("check", *args, "--json")
    assert result.returncode in (0, 1), result.stderr
    return {"exit": result.returncode, **json.loads(result.stdout)}


def random_floor(agents: int) -> list[str]:
    return [
        str(REAL / "random-32-32-10.map"),
        "--scen",
        str(REAL / "random-32-32-10-random-1.scen"),
        "--agents",
        str(agents),
        "--horizon",
        "60",
    ]


def test_cli_checks_the_real_plans():
    assert real_check(*random_floor(10), str(PLANS / "lacam-random-32-32-10-random-1-N10.txt"))["exit"] == 0
    warehouse = [
        str(REAL / "warehouse-10-20-10-2-1.map"),
        "--scen",
        str(REAL / "warehouse-10-20-10-2-1-random-1.scen"),
        "--agents",
        "5",
        "--horizon",
        "180",
    ]
    assert real_check(*warehouse, str(PLANS / "lacam-warehouse-10-20-10-2-1-random-1-N5.txt"))["exit"] == 0
    result = run_cli("check", *random_floor(5), str(PLANS / "lacam-random-32-32-10-random-1-N10.txt"))
    assert result.returncode == 2 and "N10.txt:1:8: the plan is for 10 agents, the instance has 5" in result.stderr


def plant(source: Path, target: Path, agent: int, step: int, onto: int) -> Path:
    """The plan with ``agent`` standing at ``step`` where agent ``onto`` stands then (or stays)."""
    lines = source.read_text().splitlines()
    row = lines.index("solution=") + 1 + step
    cells = re.findall(r"\(\d+,\d+\)", lines[row])
    cells[agent - 1] = cells[onto - 1]
    lines[row] = f"{step}:" + "".join(f"{c}," for c in cells)
    target.write_text("\n".join(lines) + "\n")
    return target


def test_cli_catches_a_planted_collision(tmp_path):
    # agent 5 waits at (7,15) from step 28 to 30; at 29 agent 2 passes below it, at (7,16)
    planted = plant(PLANS / "lacam-random-32-32-10-random-1-N10.txt", tmp_path / "planted.txt", 5, 29, 2)
    record = real_check(*random_floor(10), str(planted))
    assert record["exit"] == 1
    assert [v for v in record["violations"] if v["constraint"] == "collision"] == [
        {"constraint": "collision", "agents": [2, 5], "time": 29, "location": 16 * 32 + 7 + 1}
    ]


def test_cli_catches_a_collision_with_an_agent_that_stays_on_its_goal(tmp_path):
    # agent 10 has stood on its goal (10,22) since step 19; agent 8 passes by it at (11,22) at
    # step 35 and (10,23) at 37, and at 36 steps onto it
    source = PLANS / "lacam-random-32-32-10-random-1-N20.txt"
    planted = plant(source, tmp_path / "planted.txt", 8, 36, 10)
    goal = 22 * 32 + 10 + 1
    stay = real_check(*random_floor(20), str(planted))
    assert stay["exit"] == 1
    assert stay["violations"] == [{"constraint": "collision", "agents": [8, 10], "time": 36, "location": goal}]
    assert real_check(*random_floor(20), "--at-goal", "leave", str(planted))["exit"] == 0
