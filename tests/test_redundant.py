"""The encoding's redundant constraints (windows, plan-length bounds, waypoint legs, battery
reach) only speed the solver up: every program's optimum is the one the plain encoding
(the seed-style baseline's, no windows, no bounds) finds, hard or relaxed, including answers
that skip a waypoint, stop short of the goal, run the battery down or cross an obstacle."""

from __future__ import annotations

import os
import sys
from dataclasses import replace

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from conftest import DATA, ROOT, example
from mmapf_ql.check import check_plan
from mmapf_ql.engine.request import part
from mmapf_ql.formats import load_instance
from mmapf_ql.geometry import UNREACHABLE, geometry
from mmapf_ql.query import parse_script
from mmapf_ql.query.generate import query_instances
from mmapf_ql.query.types import ALL_RELEVANT
from mmapf_ql.restriction import Restriction
from mmapf_ql.solver import GroundedProgram, ProgramKey, Search, solve_instance
from mmapf_ql.solver.facts import program_facts
from mmapf_ql.vocabulary import Group

sys.path.insert(0, str(ROOT / "bench"))
from generate import FamilySpec, generate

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
    return part(parse_script(text)[0].statement)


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
    assert geometry(corridor).facts.battery_reach(robot, corridor.charging) == set(corridor.vertices)
    assert geometry(corridor).facts.battery_reach(robot, corridor.charging - {5}) == set(range(1, 7))  # 6 with 0 left


def test_battery_reach_across_obstacles():
    m3 = load_instance(example("m3.toml"))
    robot, stations = m3.agents[1], m3.charging - {27}  # from the east half to its goal 1
    assert 1 not in geometry(m3).facts.battery_reach(robot, stations) | geometry(m3).facts.battery_reach(
        robot, stations, crossings=1
    )
    assert 1 in geometry(m3).facts.battery_reach(robot, stations, crossings=2)  # straight through 26 and 25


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


# ---- batteries: tours that must charge, the charge each vertex needs --------------------------
battery_floors = st.builds(
    FamilySpec,
    rows=st.integers(2, 3),
    cols=st.integers(3, 5),
    agents=st.integers(1, 2),
    obstacles=st.integers(0, 1),
    stations=st.integers(1, 2),
    slow_edges=st.integers(0, 2),
    waypoints=st.integers(0, 2),
    battery=st.integers(3, 6),  # short batteries: most tours must charge on the way
    slack=st.integers(1, 4),
)


def to_go(g, agent, vertex, seen: set, level: int) -> int | None:
    """The strongest of the agent's ``toGo`` bounds that holds on ``vertex`` having seen the
    waypoints ``seen`` with charge ``level``: a fact whose set holds them and whose level is at
    least as high (None: none, one step or less to go)."""
    stops, ways = g.facts.still_to_go(agent, [vertex])
    mask = sum(1 << stops.index(w) for w in seen | ({vertex} & set(stops)))
    fits = [d for _, s, k, d in ways if s & mask == mask and k >= min(level, g.graph.instance.max_battery)]
    return max(fits) if fits else None


def to_go_from_start(g, agent) -> int | None:
    return to_go(g, agent, agent.start, set(), agent.battery)


@settings(max_examples=int(os.environ.get("BATTERY_EXAMPLES", 25)), deadline=None)
@given(spec=battery_floors, seed=st.integers(0, 10_000), pick=st.integers(0, 10_000))
def test_battery_bounds_agree_with_the_plain_encoding(spec, seed, pick):
    """An agent's charged tour is its one-agent optimum; a plan that breaks nothing of its own
    is no shorter than that, and with a budget of violations no shorter than its breaking tour.
    The need/needVia facts change no optimum, hard or relaxed."""
    try:
        instance = generate(spec, seed)
    except ValueError:
        assume(False)
    g = geometry(instance)
    for agent in instance.agents:
        solo = replace(instance, agents=(agent,))
        alone = solve_instance(solo)
        assert g.tours.charged(agent) == alone.plan.cost.sum_of_costs
        for fewer in (1, 2):  # QC4's Π_h: it charges at most fewer - 1 times
            asked = query_part(
                f"why does not agent {agent.id} charge less than {fewer} {'time' if fewer == 1 else 'times'}"
            )
            limited = GroundedProgram(solo, ProgramKey(pruning=False)).solve([asked])
            tour = g.tours.charged(agent, Restriction(charges=fewer - 1))
            assert (tour if tour < UNREACHABLE else None) == (limited.cost[0] if limited.found else None), fewer
        assert to_go_from_start(g, agent) in (g.tours.charged(agent), None)  # None: one step or none
        every = {group: 1 for group in (Group.GOAL, Group.WAYPOINT, Group.OBSTACLE, Group.BATTERY)}
        lengths = [g.tours.breaking(agent, every, budget) for budget in range(4)]
        assert lengths[0] == g.tours.charged(agent) and lengths == sorted(lengths, reverse=True)
    fast = GroundedProgram(instance, ProgramKey())
    optimum = fast.solve()
    plain = GroundedProgram(instance, ProgramKey(pruning=False)).solve()
    assert (optimum.status, optimum.cost[:2]) == (plain.status, plain.cost[:2])  # plan cost, charges
    if not optimum.found:
        return
    questions = list(query_instances(optimum.plan))
    active = [part(questions[pick % len(questions)])]
    for relaxed in (frozenset(), ALL_RELEVANT):
        got = GroundedProgram(instance, ProgramKey(relaxed)).solve(active)
        want = GroundedProgram(instance, ProgramKey(relaxed, pruning=False)).solve(active)
        levels = 3 if relaxed else 2  # (penalty,) plan cost, charges: not the closeness preference
        assert (got.status, got.cost[:levels]) == (want.status, want.cost[:levels]), (relaxed, active)
        if relaxed and got.found:  # the breaking tours bound the agents that break their own
            penalty = {a: 0 for a in instance.agent_ids}
            for v in got.violations:
                if len(v.agents) == 1:
                    penalty[v.agents[0]] += 1
            for p in got.plan:
                assert p.length >= g.tours.breaking(instance.agent(p.agent), every, penalty[p.agent])


@settings(max_examples=int(os.environ.get("BATTERY_EXAMPLES", 25)), deadline=None)
@given(
    spec=battery_floors,
    seed=st.integers(0, 10_000),
    charges=st.integers(0, 1),
    empty=st.booleans(),
    relaxed=st.sampled_from([frozenset({Group.BATTERY}), ALL_RELEVANT]),
)
def test_battery_levels_are_the_checkers(spec, seed, charges, empty, relaxed):
    """The encoding counts the battery as "at least K at T" (an order encoding); the checker
    replays SEMANTICS.md's levels step by step. With an agent allowed ``charges`` charges at most
    (QC4's Π_h), and its battery empty at the start if ``empty``, a program that relaxes the
    battery reports exactly the moments the checker finds the answer's plan running out, and a
    hard program's plan runs out nowhere."""
    try:
        instance = generate(spec, seed)
    except ValueError:
        assume(False)
    first = instance.agents[0]
    if empty:
        instance = replace(instance, agents=(replace(first, battery=0), *instance.agents[1:]))
    count = charges + 1
    active = [query_part(f"why does not agent {first.id} charge less than {count} {'time' if count == 1 else 'times'}")]
    for program in (ProgramKey(), ProgramKey(relaxed)):
        result = GroundedProgram(instance, program).solve(active)
        if not result.found:
            assert Group.GOAL not in program.relaxed  # a missed goal always leaves a plan
            continue
        checked = [(v.agents, v.time) for v in check_plan(instance, result.plan) if v.constraint == "min_battery"]
        reported = sorted((v.agents, v.time) for v in result.violations if v.constraint == "min_battery")
        assert reported == sorted(checked), program.relaxed


def test_a_tour_that_must_charge_on_the_way():
    """A generated M2-sized floor whose agents' batteries do not last their tours: the detours to
    a station are what their plans' lower bounds (and so the bounded programs' caps) start from."""
    instance = generate(FamilySpec(), 3)
    g = geometry(instance)
    assert [g.tours.shortest(a) for a in instance.agents] == [16, 28, 21, 14]
    assert [g.tours.charged(a) for a in instance.agents] == [17, 33, 24, 20]
    twice = Restriction(charges=2)  # the second agent charges more than twice on its tour
    assert [g.tours.charged(a, twice) for a in instance.agents] == [17, UNREACHABLE, 24, 20]
    first = instance.agents[0]  # skipping its far waypoint 18 is worth one violation: 5 steps
    assert g.tours.breaking(first, {Group.WAYPOINT: 1}, 1) == 5
    assert g.tours.breaking(first, {Group.GOAL: 1}, 1) == 16  # stops after its last waypoint
    second, nowhere = instance.agents[1], Restriction(uncharged=instance.charging)
    assert g.tours.breaking(second, {}, 0) == 33  # remembered per restriction, stations included:
    assert g.tours.breaking(second, {}, 0, nowhere) == g.tours.charged(second, nowhere) == UNREACHABLE
    # the way still to go, searched backwards over (vertex, waypoints seen, level), is the
    # charged tour from where each agent starts; with every waypoint seen, the way to the goal
    assert [to_go_from_start(g, a) for a in instance.agents] == [17, 33, 24, 20]
    assert (
        to_go(g, first, first.start, {18, 11, 21}, first.battery)
        == g.graph.distances(first.goal, reverse=True)[first.start]
    )
    assert to_go(g, first, first.start, {18, 11, 21}, 1) == instance.horizon + 1  # stuck: it cannot be there
    need = {(v, w): level for v, w, level in g.facts.battery_need(first, instance.vertices)}
    assert all(v not in instance.charging for v, _ in need)
    assert need[first.start, None] <= first.battery  # it can start


def test_the_way_still_to_go_settles_the_charging_schedule():
    """Seed 3's agents must charge five times between them more than alone (its optimum is 110
    against 94 for their charged tours). Bounding each agent's plan length by its own way still
    to go from every state (``toGo``) proves that optimum within 5,000 conflicts; without those
    facts the proof took 57,000 (a count, the same on every machine)."""
    instance = generate(FamilySpec(), 3)
    result = GroundedProgram(instance, ProgramKey()).solve((), Search(conflicts=5_000))
    assert (result.status, result.cost) == ("optimal", (110, 12, 0))


def test_the_ways_still_to_go_only_where_a_battery_forces_a_detour(m1):
    """M1's agents charge on their way, so its programs get no ``toGo`` facts (they would double
    M3's grounding time and save nothing); seed 3's agents must detour to a station."""
    assert not geometry(m1).facts.batteries_bind(m1.agents) and "toGo(" not in program_facts(m1, ProgramKey())
    detour = generate(FamilySpec(), 3)
    assert geometry(detour).facts.batteries_bind(detour.agents) and "toGo(" in program_facts(detour, ProgramKey())
