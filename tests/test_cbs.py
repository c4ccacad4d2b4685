"""The native search core (mmapf_ql.cbs) against the clingo engine, the reference semantics: on
small random floors with slow edges, obstacles, stations and batteries, waypoints, both goal
rules and random query constraints of every template, both say whether a plan exists and agree
on the optimum (sum of plan lengths, then charges); the core's plan passes the independent plan
checker and each query constraint (checked here again, apart from both solvers)."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from mmapf_ql import cbs
from mmapf_ql.check import check_plan
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.grid import build_floor
from mmapf_ql.model import LEAVE, STAY, Agent, Instance, Name, Plan
from mmapf_ql.vocabulary import Status

pytestmark = pytest.mark.skipif(
    not cbs.available(),
    reason="the native core (mmapf_cbs) is not installed: `make` builds it where cargo is available",
)

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
REAL = ROOT / "bench" / "real"
PROVEN = (Status.OPTIMAL, Status.UNSATISFIABLE)


def reference(instance: Instance, parts: list[tuple[str, tuple]]):
    """The clingo engine's answer (the one place that knows where the engine lives)."""
    from mmapf_ql.solver import GroundedProgram, ProgramKey, QueryPart, Search

    return GroundedProgram(instance, ProgramKey()).solve([QueryPart(t, a) for t, a in parts], Search(time_limit=60))


def breaks(plan: Plan, instance: Instance, template: str, args: tuple) -> bool:
    """Whether the plan breaks the query constraint (queries.lp's templates, written again from
    SEMANTICS.md section 3: times beyond an agent's plan length are not its plan's)."""
    agent, rest = args[0], args[1:]
    p = plan.of(agent)
    path, length = p.path, p.length
    waits = set(plan.waits(agent))
    moves = {(t, x, y) for t, x, y in plan.moves(agent)}

    def at(t: int) -> Name | None:
        return path[t] if 0 <= t <= length else None

    match template, rest:
        case "qw1", (x,):
            return any(w == x for _, w in waits)
        case "qw2", (x, s):
            return (s, x) in waits
        case "qw3", (x, s, n):
            times = [t for t in range(s, s + n + 1) if 0 <= t <= instance.horizon]
            return all(at(t) == x for t in times)
        case "qw4", (x, s, n):
            return sum(1 for t, w in waits if w == x and s <= t < s + n) >= n
        case "qc1", (x,):
            return any(path[t] == x for t in p.charges)
        case "qc2", (s,):
            return s in p.charges
        case "qc3", (x, s):
            return s in p.charges and path[s] == x
        case "qc4", (m,):
            return len(p.charges) >= m
        case "qp1", (l,):
            return length >= l
        case "qp2", (x,):
            return x in path
        case "qp3", (x, s):
            return at(s) == x
        case "qp4", (x, y):
            return any((mx, my) == (x, y) for _, mx, my in moves)
        case "qp5", (x, y, s):
            return (s, x, y) in moves
        case "limit", (l,):
            return length > l
        case "visit", (x,):  # SEMANTICS.md 6: what an agent must do
            return x not in path
        case "at", (x, s):
            return at(s) != x
        case "traverse", (x, y):
            return all((mx, my) != (x, y) for _, mx, my in moves)
        case "wait", (x,):
            return all(w != x for _, w in waits)
        case "follow", steps:
            return any(at(i) != x for i, x in enumerate(steps))
    raise AssertionError(f"unknown template {template}")


def on_floor(floor, agents, horizon: int, max_battery: int, name: str, rule: str) -> Instance:
    """An instance on a built floor (``formats.grid.build_floor``)."""
    fields = (floor.vertices, floor.edges, floor.obstacles, floor.charging, tuple(agents))
    return Instance(*fields, horizon, max_battery, floor.grid, name, rule)


@st.composite
def floors(draw) -> Instance:
    rows, cols = draw(st.integers(2, 4)), draw(st.integers(2, 4))
    cells = list(range(1, rows * cols + 1))
    obstacles = set(draw(st.lists(st.sampled_from(cells), max_size=2)))
    free = [c for c in cells if c not in obstacles] or cells
    slow = set(draw(st.lists(st.sampled_from(cells), max_size=2)))
    stations = set(draw(st.lists(st.sampled_from(free), max_size=2)))
    floor = build_floor(rows, cols, obstacles, stations, slow)
    rule = draw(st.sampled_from([LEAVE, STAY]))
    horizon = draw(st.integers(4, 10))
    max_battery = draw(st.integers(2, 8))
    n = draw(st.integers(1, min(3, len(free))))
    starts = draw(st.lists(st.sampled_from(free), min_size=n, max_size=n, unique=True))
    goals = draw(st.lists(st.sampled_from(free), min_size=n, max_size=n, unique=rule == STAY))
    agents = []
    for i in range(n):
        waypoints = tuple(dict.fromkeys(draw(st.lists(st.sampled_from(free), max_size=2))))
        battery = draw(st.integers(1, max_battery)) if draw(st.booleans()) else max_battery
        agents.append(Agent(i + 1, starts[i], goals[i], battery, waypoints))
    return on_floor(floor, agents, horizon, max_battery, "random", rule)


@st.composite
def parts(draw, instance: Instance) -> list[tuple[str, tuple]]:
    cells = list(instance.vertices)
    ids = list(instance.agent_ids)
    times = st.integers(0, instance.horizon)
    out = []
    for _ in range(draw(st.integers(0, 3))):
        a = draw(st.sampled_from(ids))
        x, y = draw(st.sampled_from(cells)), draw(st.sampled_from(cells))
        edge = draw(st.sampled_from(instance.edges))
        template = draw(
            st.sampled_from(
                [
                    *("qw1", "qw2", "qw3", "qw4", "qc1", "qc2", "qc3", "qc4", "qp1", "qp2", "qp3", "qp4", "qp5"),
                    *("limit", "visit", "at", "traverse", "wait", "follow"),
                ]
            )
        )
        s, n = draw(times), draw(st.integers(0, 3))
        args: tuple = {
            "qw1": (x,),
            "qw2": (x, s),
            "qw3": (x, s, n),
            "qw4": (x, s, n + 1),
            "qc1": (x,),
            "qc2": (s,),
            "qc3": (x, s),
            "qc4": (draw(st.integers(1, 3)),),
            "qp1": (draw(st.integers(1, instance.horizon + 1)),),
            "qp2": (x,),
            "qp3": (x, s),
            "qp4": (edge.src, edge.dst) if draw(st.booleans()) else (x, y),
            "qp5": (edge.src, edge.dst, s),
            "limit": (draw(st.integers(0, instance.horizon)),),
            "visit": (x,),
            "at": (x, s),
            "traverse": (edge.src, edge.dst) if draw(st.booleans()) else (x, y),
            "wait": (x,),
            "follow": tuple(draw(st.lists(st.sampled_from(cells), min_size=1, max_size=3))),
        }[template]
        out.append((template, (a, *args)))
    return out


@st.composite
def dumbbells(draw) -> Instance:
    """Two rooms joined by a one-cell-wide corridor, agents crossing both ways (corridor and
    target reasoning's home ground)."""
    height, width, length = draw(st.integers(2, 3)), draw(st.integers(1, 2)), draw(st.integers(1, 4))
    cols = 2 * width + length
    middle = (height + 1) // 2
    walls = {
        (r - 1) * cols + c for r in range(1, height + 1) for c in range(width + 1, width + length + 1) if r != middle
    }
    floor = build_floor(height, cols, walls, set(), set())
    left = [(r - 1) * cols + c for r in range(1, height + 1) for c in range(1, width + 1)]
    right = [(r - 1) * cols + c for r in range(1, height + 1) for c in range(width + length + 1, cols + 1)]
    rule = draw(st.sampled_from([LEAVE, STAY]))
    n = draw(st.integers(2, min(3, len(left))))
    sides = [draw(st.booleans()) for _ in range(n)]
    pick = lambda pool, k: draw(st.lists(st.sampled_from(pool), min_size=k, max_size=k, unique=True))  # noqa: E731
    lefts, rights = sides.count(True), sides.count(False)
    starts_l, starts_r = pick(left, lefts), pick(right, rights)
    goals_r, goals_l = pick(right, lefts), pick(left, rights)
    agents = []
    for i, from_left in enumerate(sides):
        start = starts_l.pop() if from_left else starts_r.pop()
        goal = goals_r.pop() if from_left else goals_l.pop()
        agents.append(Agent(i + 1, start, goal, 100))
    return on_floor(floor, agents, cols + height + 2 * n + 2, 100, "dumbbell", rule)


def agree(instance: Instance, query: list[tuple[str, tuple]], proof_limit: float | None = None) -> None:
    """The core's answer is the engine's. With ``proof_limit`` the core may also stop unproven
    after that many seconds (never wrong): CBS proves infeasibility only by exhausting its tree,
    which a deadlock behind one door makes as large as the horizon allows, and an ordering puzzle
    there (three agents through one door under ``stay``) takes it longer than the engine."""
    ref = reference(instance, query)
    assert ref.status in PROVEN
    got = cbs.solve(instance, query, time_limit=proof_limit or 30)
    if proof_limit is not None and got.status == Status.UNKNOWN:
        assert got.plan is None and got.stop == "time"
        assert ref.status == Status.UNSATISFIABLE or got.lower_bound <= ref.plan.cost.sum_of_costs
        return
    assert got.status == ref.status, (got, ref.status)
    if ref.status == Status.UNSATISFIABLE:
        return
    assert got.plan is not None and ref.plan is not None
    assert (got.cost.sum_of_costs, got.cost.charges) == (ref.plan.cost.sum_of_costs, ref.plan.cost.charges)
    assert check_plan(instance, got.plan) == []
    for template, args in query:
        assert not breaks(got.plan, instance, template, args), (template, args, got.plan)
    assert got.lower_bound == got.upper_bound == got.cost.sum_of_costs


SLOW_OK = settings(max_examples=160, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SLOW_OK
@given(floors())
def test_the_optimum_is_the_engines(instance):
    agree(instance, [])


@SLOW_OK
@given(st.data())
def test_the_optimum_under_query_constraints_is_the_engines(data):
    instance = data.draw(floors())
    agree(instance, data.draw(parts(instance)))


@SLOW_OK
@given(st.data())
def test_a_wait_somewhere_is_the_engines(data):
    """QN3's template (``wait``: a waits at x at some time), with another agent's wait beside it:
    the low level marks a wait with its traverse flags, and ``traverse`` (x, x) stays impossible."""
    instance = data.draw(floors())
    cells, ids = list(instance.vertices), list(instance.agent_ids)
    query = [("wait", (data.draw(st.sampled_from(ids)), data.draw(st.sampled_from(cells)))) for _ in range(2)]
    if data.draw(st.booleans()):
        a, x = query[0][1]
        query.append(("traverse", (a, x, x)))
    agree(instance, query)


@st.composite
def crossings(draw) -> Instance:
    """Open grids (at most two obstacles, to make doorways) whose agents all head the same way,
    from the top-left band to the bottom-right one: rectangle reasoning's home ground, with its
    anchors on MDD singletons where an obstacle funnels an agent."""
    rows, cols = draw(st.integers(3, 5)), draw(st.integers(3, 5))
    cell = lambda r, c: r * cols + c + 1  # noqa: E731
    inner = [cell(r, c) for r in range(1, rows - 1) for c in range(1, cols - 1)]
    obstacles = set(draw(st.lists(st.sampled_from(inner), max_size=2))) if inner else set()
    band = lambda near: [  # noqa: E731
        cell(r, c) for r in range(rows) for c in range(cols) if near(r + c) and cell(r, c) not in obstacles
    ]
    top, bottom = band(lambda d: d <= 2), band(lambda d: d >= rows + cols - 4)
    floor = build_floor(rows, cols, obstacles, set(), set())
    rule = draw(st.sampled_from([LEAVE, STAY]))
    n = draw(st.integers(2, min(4, len(top), len(bottom))))
    starts = draw(st.lists(st.sampled_from(top), min_size=n, max_size=n, unique=True))
    goals = draw(st.lists(st.sampled_from(bottom), min_size=n, max_size=n, unique=rule == STAY))
    agents = [Agent(i + 1, starts[i], goals[i], 100) for i in range(n)]
    return on_floor(floor, agents, rows + cols + n + 2, 100, "crossing", rule)


@SLOW_OK
@given(crossings())
def test_the_optimum_across_an_open_floor_is_the_engines(instance):
    agree(instance, [], proof_limit=2.0)  # a ring around an obstacle can deadlock (see agree)


def reached(strategy, stat: str) -> Instance:
    """An instance of the strategy on which the core's search does use the technique the stat
    counts (else the strategy's agreement with the engine says nothing about it)."""
    from hypothesis import find

    def uses(instance: Instance) -> bool:
        return cbs.solve(instance, [], time_limit=10).stats.get(stat, 0) > 0

    once = settings(max_examples=400, database=None, deadline=None, phases=[Phase.generate])  # the first, unshrunk
    return find(strategy, uses, settings=once)


def test_rectangles_anchored_on_mdd_singletons_are_used():
    agree(reached(crossings(), "anchored_rectangles"), [])


def test_rectangles_placed_by_an_mdd_level_are_used():
    """Anchors neither of which is above-right of the other (one inside the other's rectangle),
    the earlier agent's MDD level at the later anchor's time placing them (rectangle.rs)."""
    agree(reached(crossings(), "level_rectangles"), [])


def test_rectangles_whose_barriers_every_mdd_path_crosses_are_used():
    """The far corner from exit singletons: both branches cost their agent a step."""
    agree(reached(crossings(), "crossed_rectangles"), [])


def test_corridor_splits_are_used():
    agree(reached(dumbbells(), "corridor_splits"), [])


def test_forced_segments_are_used():
    """A conflict on a run of one agent's MDD singletons splits into "not on the run's last cell"
    and "the other avoids the whole run" (segment.rs); the optimum stays the engine's."""
    agree(reached(crossings(), "segment_splits"), [])


def test_the_cardinal_conflict_graph_raises_a_nodes_bound():
    """A cardinal conflict between agents that cannot charge costs one of them a step: the sub-
    searches, which have no heuristic of their own, and the search take that bound."""
    agree(reached(dumbbells(), "cardinal_raises"), [])


def test_groups_take_in_the_agents_a_free_pair_meets():
    """The heuristic's groups (a conflict-free pair whose joint plan meets a third agent asks a
    sub-search of the three) are drawn by the crossings, and the optimum stays the engine's."""
    agree(reached(crossings(), "group_growths"), [])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dumbbells())
def test_the_optimum_through_a_corridor_is_the_engines(instance):
    agree(instance, [], proof_limit=1.0)


@pytest.mark.parametrize(
    "name", ["m1.toml", "m2.toml", "m3.toml", "scenario1.toml", "scenario6.toml", "warehouse12.toml"]
)
def test_the_bundled_warehouses(name):
    agree(load_instance(EXAMPLES / name), [])


def test_the_paper_questions_on_scenario1():
    instance = load_instance(EXAMPLES / "scenario1.toml")
    for query in ([("qw1", (2, 8))], [("qw1", (2, 8)), ("qw1", (1, 11))], [("qp2", (1, 7))]):
        agree(instance, query)


def test_a_real_floor_with_20_agents():
    """random-32-32-10, scenario random-1, the first 20 agents, stay rule (horizon 80, the
    import's default, does not bind). Optimum 474: EECBS (Jiaoyang-Li/EECBS at ae3c594, optimal
    mode: `eecbs -m random-32-32-10.map -a random-32-32-10-random-1.scen -k 20 -t 60
    --suboptimality=1` prints `Succeed,474,...`); the clingo engine needs minutes here."""
    instance = load_instance(REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=20)
    got = cbs.solve(instance, [], time_limit=30)
    assert got.status == Status.OPTIMAL
    assert got.cost.sum_of_costs == 474
    assert check_plan(instance, got.plan) == []


def test_an_upper_bound_below_the_optimum_is_infeasible_within_it():
    instance = load_instance(EXAMPLES / "m2.toml")
    assert cbs.solve(instance, [], upper_bound=63).status == Status.UNSATISFIABLE
    at = cbs.solve(instance, [], upper_bound=64)
    assert at.status == Status.OPTIMAL and at.cost.sum_of_costs == 64
    assert cbs.solve(instance, [("limit_soc", (63,))]).status == Status.UNSATISFIABLE


def test_a_stopped_search_reports_a_lower_bound():
    instance = load_instance(REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=20)
    got = cbs.solve(instance, [], node_limit=1, options={"bypass": 0})
    assert got.status == Status.UNKNOWN and got.stop == "nodes"
    assert 0 < got.lower_bound <= 474
    assert cbs.solve(instance, [], node_limit=1, lower_bound=470, options={"bypass": 0}).lower_bound >= 470


def test_cancel_from_another_thread_stops_the_search_promptly():
    instance = load_instance(REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=120)
    token = cbs.cancel_token()
    reports: list[tuple[int, int, float]] = []
    threading.Timer(0.8, token.cancel).start()
    began = time.perf_counter()
    got = cbs.solve(instance, [], cancel=token, progress=lambda *r: reports.append(r))
    assert time.perf_counter() - began < 5
    if got.status == Status.UNKNOWN:
        assert got.stop == "cancelled"
        assert reports and all(lb <= got.lower_bound for lb, _, _ in reports)


def test_a_time_limit_stops_the_search_and_anytime_finds_a_plan():
    instance = load_instance(REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=120)
    got = cbs.solve(instance, [], time_limit=0.5, anytime=5.0)
    assert got.seconds < 8
    if got.status != Status.OPTIMAL:
        assert got.stop == "time"
        if got.status == Status.FEASIBLE:
            assert got.found_by == "prioritized" and check_plan(instance, got.plan) == []
            assert got.lower_bound <= got.cost.sum_of_costs


def test_every_technique_can_be_switched_off_and_the_optimum_stays():
    instance = load_instance(EXAMPLES / "m2.toml")
    for flags in (
        {},
        {"prioritize": 0},
        {"bypass": 0},
        {"wdg": 0},
        {"target": 0},
        {"group_max": 0},
        {"segment": 0},
        {"cg": 0},
        dict.fromkeys(("prioritize", "bypass", "wdg", "target", "group_max", "segment", "cg"), 0),
    ):
        got = cbs.solve(instance, [], options=flags)
        assert got.status == Status.OPTIMAL and got.cost.sum_of_costs == 64 and got.cost.charges == 5


def test_the_floor_is_built_once_per_session():
    from mmapf_ql.cbs.native import native_floor

    instance = load_instance(EXAMPLES / "m2.toml")
    cbs.solve(instance, [])
    first = native_floor(instance)
    cbs.solve(instance, [("qw1", (1, 25))])
    assert native_floor(instance) is first
    assert first.floor.cached_heuristics >= len(instance.agents)


def test_supports_says_what_the_core_takes():
    from mmapf_ql.vocabulary import Objective

    instance = load_instance(EXAMPLES / "m2.toml")
    assert cbs.supports(instance, [("qw1", (1, 25)), ("limit_soc", (70,))])
    assert not cbs.supports(instance, [], Objective.MAKESPAN)
    assert not cbs.supports(instance, [("nonsense", (1,))])
    assert not cbs.supports(instance, [("qp2", (1, "nowhere"))])
    assert not cbs.supports(instance, [("qp2", (99, 3))])


def test_a_step_pinned_by_two_constraints_has_no_plan():
    """A kept `at` and a `follow` through another place at the same step: the path overwrote
    the kept place, and the core answered with a plan that breaks it."""
    corridor = load_instance(EXAMPLES / "corridor.toml")
    for query in ([("at", (1, 2, 2)), ("follow", (1, 1, 1, 1))], [("follow", (1, 1, 2)), ("follow", (1, 1, 1))]):
        assert cbs.solve(corridor, query).status == Status.UNSATISFIABLE
        agree(corridor, query)
