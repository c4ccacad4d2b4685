"""asprilo warehouses: domain M and Md instances as init(object(..),value(..)) facts, their
occurs(...move...) plans, the destinations (stated, or from the order → product → shelf chain),
each robot's goal (the destination it ends on, or the least sum of distances), and every refusal
with its line and column. tests/data/README.md says where each file comes from."""

from __future__ import annotations

import itertools
import os
import subprocess
from pathlib import Path

import pytest

from conftest import DATA, run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance, read_instance
from mmapf_ql.formats.asprilo import (
    instance_to_asprilo,
    looks_like_asprilo,
    plan_from_asprilo,
    plan_to_asprilo,
    read_asprilo,
    read_warehouse,
)
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.geometry.graph import Graph
from mmapf_ql.model import STAY, AgentPlan, Plan

M = DATA / "asprilo-m-9x6.lp"
MD = DATA / "asprilo-md-7x5.lp"
ASPRILO = Path(os.environ.get("ASPRILO_REPO", "/work/.mirror/potassco+asprilo/repo"))


def xy(instance, cell: int) -> tuple[int, int]:
    row, col = instance.grid.coords(cell)
    return col, row


def test_an_m_instance_takes_its_destinations_from_the_order_product_shelf_chain():
    instance = load_instance(M)
    assert instance.grid.cols == 9 and instance.grid.rows == 6 and not instance.obstacles
    assert [a.id for a in instance.agents] == [1, 2, 3] and instance.at_goal == STAY
    assert [xy(instance, a.start) for a in instance.agents] == [(1, 6), (2, 6), (3, 6)]
    # order 1: product 1 on shelf 1 at (2,3); order 2: product 8 on shelf 8 at (3,4); order 3: shelf 6 at (8,3)
    assert sorted(xy(instance, a.goal) for a in instance.agents) == [(2, 3), (3, 4), (8, 3)]


@pytest.mark.parametrize("path", [M, MD])
def test_without_a_plan_the_goals_are_the_least_sum_of_distances(path):
    instance = load_instance(path)
    house = read_warehouse(path.read_text(), str(path))
    graph = Graph(instance)
    chosen = sum(graph.distances(a.start)[a.goal] for a in instance.agents)
    best = min(
        sum(graph.distances(a.start)[d] for a, d in zip(instance.agents, order, strict=True))
        for order in itertools.permutations(house.destinations)
    )
    assert chosen == best
    assert sorted(a.goal for a in instance.agents) == sorted(house.destinations)


def test_an_md_instance_is_a_partial_grid_with_destination_objects():
    source = read_instance(MD)
    instance = source.instance
    assert {xy(instance, v) for v in instance.obstacles} == {(4, 2), (4, 3), (4, 4)}  # no nodes there
    assert sorted(xy(instance, a.goal) for a in instance.agents) == [(2, 1), (6, 1), (6, 5)]
    assert (
        source.definitions.agent(2).line
        == MD.read_text().splitlines().index("init(object(robot,2),value(at,(2,5))).") + 1
    )
    assert source.definitions.place(instance, instance.grid.cell(1, 1)).line == 7  # node 1 at (1,1)


def test_a_plan_gives_each_robot_the_destination_it_ends_on(write):
    # robot 1 ends at (2,1), robot 2 at (6,5), robot 3 at (6,1): each ends on a destination
    moves = {1: [(0, -1), (0, -1), (1, 0)], 2: [(1, 0)] * 4, 3: [(0, -1), (0, -1), (-1, 0)]}
    text = "".join(
        f"occurs(object(robot,{r}),action(move,({dx},{dy})),{t}).\n"
        for r, steps in moves.items()
        for t, (dx, dy) in enumerate(steps, 1)
    )
    plan_file = write("plan.lp", text)
    instance = read_asprilo(MD, plan_file).instance
    assert [xy(instance, a.goal) for a in instance.agents] == [(2, 1), (6, 5), (6, 1)]
    plan = load_plan(plan_file, instance)
    assert [p.length for p in plan] == [3, 4, 3]  # a robot's plan ends at its last move
    assert check_plan(instance, plan) == []
    assert plan_to_asprilo(plan, instance) == "".join(sorted(text.splitlines(True), key=_by_step))
    done = run_cli("check", str(MD), str(plan_file))
    assert done.returncode == 0 and "the plan is valid" in done.stdout, done.stderr


def _by_step(fact: str) -> tuple[int, int]:
    robot, step = fact.split("robot,")[1].split(")")[0], fact.rsplit(",", 1)[1].split(")")[0]
    return int(step), int(robot)


def test_a_robot_that_ends_off_every_destination_misses_the_one_left_over(write):
    text = "occurs(object(robot,1),action(move,(1,0)),1).\n"  # robot 1 steps right and stops
    instance = read_asprilo(MD, write("plan.lp", text)).instance
    plan = load_plan(write("plan.lp", text), instance)
    assert {v.constraint for v in check_plan(instance, plan)} == {"goal"}
    assert len(check_plan(instance, plan)) == 3  # every robot misses its destination


def test_a_planted_collision_is_what_check_finds(write):
    text = (
        "occurs(object(robot,1),action(move,(0,1)),1).\n"  # (1,3) -> (1,4)
        "occurs(object(robot,2),action(move,(0,-1)),1).\n"  # (2,5) -> (2,4), and waits there at 2
        "occurs(object(robot,1),action(move,(1,0)),2).\n"  # (1,4) -> (2,4), where robot 2 stands
        "occurs(object(robot,1),action(move,(0,1)),3).\n"
        "occurs(object(robot,2),action(move,(1,0)),3).\n"
    )
    instance = load_instance(MD)
    plan = plan_from_asprilo(text, instance)
    found = [(v.constraint, v.agents, v.time) for v in check_plan(instance, plan) if v.constraint == "collision"]
    assert found == [("collision", (1, 2), 2)]
    done = run_cli("check", str(MD), str(write("plan.lp", text)))
    assert done.returncode == 1 and "agents 1 and 2 collide" in done.stdout


@pytest.mark.parametrize(
    "text,message,line,column",
    [
        ("occurs(object(robot,1),action(pickup,()),1).", "pickup is not a move", 1, 31),
        ("occurs(object(robot,1),action(deliver,(1,2,3)),4).", "deliver is not a move", 1, 31),
        (
            "occurs(object(robot,1),action(move,(1,1)),1).",
            "move (1,1): a move is (1,0), (-1,0), (0,1) or (0,-1)",
            1,
            36,
        ),
        ("occurs(object(robot,1),action(move,(1,0)),0).", "the time of an action is a step from 1", 1, 43),
        (
            "occurs(object(robot,1),action(move,(1,0)),1).\noccurs(object(robot,1),action(move,(0,1)),1).",
            "robot 1 has two actions at step 1",
            2,
            43,
        ),
        ("occurs(object(robot,9),action(move,(1,0)),1).", "the instance has no robot 9", 1, 43),
        ("occurs(object(robot,1),action(move,(-1,0)),1).", "robot 1 leaves the 7 x 5 grid at step 1: (0,3)", 1, 44),
        ("occurs(object(shelf,1),action(move,(1,0)),1).", "expected object(robot,R)", 1, 8),
        ("occurs(object(robot,1),action(move,(1,0)),T).", "expected a number, a constant or a term", 1, 43),
        ("occurs(object(robot,1),action(move,(1,0)),1) :- go.", "expected '.' after the fact", 1, 46),
    ],
)
def test_plan_refusals_name_line_and_column(text, message, line, column):
    with pytest.raises(InputError) as err:
        plan_from_asprilo(text + "\n", load_instance(MD), "plan.lp")
    assert message in err.value.message
    assert (err.value.file, err.value.line, err.value.column) == ("plan.lp", line, column)


ROBOT = "init(object(robot,1),value(at,(1,1))).\n"
NODE = "init(object(node,1),value(at,(1,1))).\ninit(object(node,2),value(at,(2,1))).\n"


@pytest.mark.parametrize(
    "text,message,line,column",
    [
        (
            NODE + ROBOT + "init(object(robot,1),value(carries,5)).",
            "a robot carrying a shelf is domain A, B or C",
            4,
            22,
        ),
        (
            NODE + ROBOT + "init(object(order,1),value(pickingStation,1)).",
            "an order for a picking station is domain A, B or C",
            4,
            22,
        ),
        (NODE + ROBOT + "init(object(forklift,1),value(at,(1,1))).", "unknown object type 'forklift'", 4, 13),
        (NODE + ROBOT + "init(object(robot,2),value(at,(5,1))).", "robot 2 at (5,1) is off the 2 x 1 grid", 4, 31),
        (
            NODE + ROBOT + "init(object(destination,1),value(at,(1,2))).",
            "destination 1 at (1,2) is off the 2 x 1 grid",
            4,
            37,
        ),
        (
            NODE + ROBOT + "init(object(order,1),value(line,(7,1))).",
            "order 1 asks for product 7, which is on no shelf",
            4,
            33,
        ),
        (NODE + ROBOT + "goal(1,2).", "goal/2 is not asprilo instance data", 4, 1),
        (NODE + ROBOT + '#include "other.lp".', "#include is not allowed", 4, 1),
        (NODE + ROBOT + "init(object(robot,1),value(at,(X,1))).", "expected a number, a constant or a term", 4, 32),
        (NODE + "init(object(node,3),value(at,(0,1))).", "node 3: a place is (X,Y), two numbers from 1", 3, 30),
    ],
)
def test_instance_refusals_name_line_and_column(write, text, message, line, column):
    with pytest.raises(InputError) as err:
        load_instance(write("house.lp", text + "\n"))
    assert message in err.value.message
    assert (err.value.line, err.value.column) == (line, column)


def test_instance_refusals_of_the_whole_file(write):
    with pytest.raises(InputError, match="no robots"):
        load_instance(write("house.lp", NODE))
    with pytest.raises(InputError, match="no destinations"):
        load_instance(write("house.lp", NODE + ROBOT))
    two = NODE + ROBOT + "init(object(destination,1),value(at,(1,1))).\ninit(object(destination,2),value(at,(2,1))).\n"
    with pytest.raises(InputError, match="2 destinations and 1 robots: no plan puts a robot on every destination"):
        load_instance(write("house.lp", two))


def test_the_papers_facts_are_not_mistaken_for_asprilo():
    assert looks_like_asprilo(M.read_text()) and looks_like_asprilo("occurs(object(robot,1),action(move,(1,0)),1).")
    assert not looks_like_asprilo("#const t=8.\nvertex(1..4). init(1,1). goal(1,4).")
    assert not looks_like_asprilo("init(1,5). goal(1,7).")


def test_an_instance_written_as_asprilo_md_reads_back_the_same(tmp_path):
    instance = load_instance(MD)
    again = tmp_path / "again.lp"
    again.write_text(instance_to_asprilo(instance))
    back = read_asprilo(again).instance
    assert (back.vertices, back.edges, back.obstacles, back.grid) == (
        instance.vertices,
        instance.edges,
        instance.obstacles,
        instance.grid,
    )
    assert [(a.id, a.start, a.goal) for a in back.agents] == [(a.id, a.start, a.goal) for a in instance.agents]
    done = run_cli("convert", str(MD), "--to", "asprilo")
    assert done.returncode == 0 and done.stdout == instance_to_asprilo(instance)


def _asprilo_file(path: str) -> str:
    try:
        return subprocess.run(
            ["git", "-C", str(ASPRILO), "show", f"HEAD:{path}"], capture_output=True, text=True, check=True, timeout=30
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip(f"no copy of potassco/asprilo at {ASPRILO} (set ASPRILO_REPO): its example is not committed here")


def test_asprilos_own_domain_a_example_is_refused_where_it_leaves_domain_m(write):
    instance = _asprilo_file("examples/dom-a/small/x11_y6_n66_r3_s12_ps2_pr5_u50_o3_N001.lp")
    with pytest.raises(InputError, match="an order for a picking station is domain A, B or C") as err:
        load_instance(write("x11_y6.lp", instance))
    assert instance.splitlines()[err.value.line - 1] == "init(object(order,1),value(pickingStation,1))."
    plan = _asprilo_file("examples/dom-a/small/outcome.txt")
    with pytest.raises(InputError, match="pickup is not a move") as err:
        plan_from_asprilo(plan, load_instance(M), "outcome.txt")
    assert "pickup" in plan.splitlines()[err.value.line - 1][err.value.column - 1 :]


def test_an_asprilo_plan_against_a_moving_ai_instance_moves_agent_r_as_robot_r(tmp_path):
    from conftest import example

    instance = load_instance(example("scenario1.toml"))  # a 3 x 4 grid
    plan = load_plan(example("scenario1-plan1.json"))
    text = plan_to_asprilo(plan, instance)
    assert text.splitlines()[0] == "occurs(object(robot,1),action(move,(0,-1)),1)."  # 11 -> 7: a row up
    assert plan_from_asprilo(text, instance) == Plan((AgentPlan(1, plan.of(1).path), AgentPlan(2, plan.of(2).path)))
