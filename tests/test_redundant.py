"""The encoding's redundant constraints (windows, plan-length bounds, waypoint legs, battery
reach) only speed the solver up: every program's optimum is the one the plain encoding
(the seed-style baseline's, no windows, no bounds) finds, hard or relaxed, including answers
that skip a waypoint, stop short of the goal, run the battery down or cross an obstacle."""

from __future__ import annotations

import pytest

from conftest import DATA, example
from mmapf_ql.formats import load_instance
from mmapf_ql.program import ProgramKey
from mmapf_ql.query import parse_script
from mmapf_ql.query.types import ALL_RELEVANT
from mmapf_ql.solver import GroundedProgram, QueryPart
from mmapf_ql.vocabulary import Group
from mmapf_ql.windows import battery_reach

# Each query is necessary on M1 (its hard program has no plan), so its relaxed program must break
# something; the relaxation sets are the paper's (the query type's relevant constraints) and more.
NECESSARY = [
    ("why does not agent 1 have a plan shorter than 16", ALL_RELEVANT),  # stops short, or skips
    ("why does not agent 1 have a plan shorter than 16", frozenset({"goal", "battery"})),
    ("why does not agent 2 have a plan shorter than 15", frozenset({"waypoint"})),
    ("why does agent 1 visit 25", frozenset({"waypoint", "goal"})),  # 25 is one of its waypoints
    ("why does not agent 2 charge less than 1 time", frozenset({"battery"})),
    ("why does not agent 2 charge less than 1 time", frozenset({"battery", "obstacle", "waypoint"})),
    ("why does agent 1 charge at 17", frozenset({"battery", "goal", "obstacle", "waypoint"})),
    ("why does agent 1 visit 17", ALL_RELEVANT),  # 17 is a station: nor does it charge there
    ("why does not agent 1 have a plan shorter than 15", frozenset({"obstacle", "waypoint", "collision"})),
]


@pytest.fixture(scope="module")
def m1():
    return load_instance(example("m1.toml"))


def query_part(text: str):
    return QueryPart.of(parse_script(text)[0].statement)


@pytest.mark.parametrize("text,relaxed", NECESSARY)
def test_relaxed_optimum_is_the_plain_encodings(m1, text, relaxed):
    active = [query_part(text)]
    assert GroundedProgram(m1, ProgramKey()).solve(active).status == "unsatisfiable"
    fast = GroundedProgram(m1, ProgramKey(relaxed)).solve(active)
    plain = GroundedProgram(m1, ProgramKey(relaxed, pruning=False)).solve(active)
    assert fast.optimal and plain.optimal
    assert fast.cost[:-1] == plain.cost[:-1]  # penalty, plan cost, charges (closeness is off)
    assert fast.violations


@pytest.mark.parametrize(
    "text",
    [
        "why does agent 1 visit 12",
        "why does agent 2 wait at 30",
        "why does agent 1 move from 25 to 26",
        "why does agent 2 visit 6",
    ],
)
def test_hard_optimum_is_the_plain_encodings(m1, text):
    active = [query_part(text)]
    fast = GroundedProgram(m1, ProgramKey()).solve(active)
    plain = GroundedProgram(m1, ProgramKey(pruning=False)).solve(active)
    assert (fast.status, fast.cost) == (plain.status, plain.cost)


def test_every_group_relaxed_without_a_query(m1):
    """With nothing to break, the relaxed program's optimum is the hard one at penalty 0."""
    fast = GroundedProgram(m1, ProgramKey(frozenset(Group))).solve()
    plain = GroundedProgram(m1, ProgramKey(frozenset(Group), pruning=False)).solve()
    assert fast.cost == plain.cost and fast.cost[0] == 0


@pytest.fixture(scope="module")
def corridor():
    return load_instance(DATA / "corridor.toml")


def test_battery_reach_without_a_station(corridor):
    robot = corridor.agents[0]
    assert battery_reach(corridor, robot, corridor.charging) == set(corridor.vertices)
    assert battery_reach(corridor, robot, corridor.charging - {5}) == set(range(1, 7))  # 6 with 0 left


def test_battery_reach_across_obstacles():
    m3 = load_instance(example("m3.toml"))
    robot, stations = m3.agents[1], m3.charging - {27}  # from the east half to its goal 1
    assert 1 not in battery_reach(m3, robot, stations) | battery_reach(m3, robot, stations, crossings=1)
    assert 1 in battery_reach(m3, robot, stations, crossings=2)  # straight through 26 and 25


@pytest.mark.parametrize(
    "relaxed", [frozenset({"battery", "goal", "obstacle", "waypoint"}), frozenset({"battery"}), frozenset({"goal"})]
)
def test_a_station_it_cannot_do_without(corridor, relaxed):
    active = [query_part("why does agent 1 charge at 5")]
    for pruning in (True, False):
        assert GroundedProgram(corridor, ProgramKey(pruning=pruning)).solve(active).status == "unsatisfiable"
    fast = GroundedProgram(corridor, ProgramKey(relaxed)).solve(active)
    plain = GroundedProgram(corridor, ProgramKey(relaxed, pruning=False)).solve(active)
    assert fast.optimal and plain.optimal and fast.cost[:-1] == plain.cost[:-1]
