"""The native core's relaxed programs (Π_w) against the clingo engine, the reference semantics:
on small random floors with slow edges, obstacles, stations and batteries, waypoints, both goal
rules and random query constraints, for every relaxation set the engine uses (QW's, QC's, QP's,
QU's two), both say whether a plan exists and agree on the penalty, the sum of plan lengths and
the charges. The core's violations are counted again here, from SEMANTICS.md's rules and apart
from both solvers (``recount``), for its plan and for each of its ties, which must differ in what
they violate and cost what the optimum does."""

from __future__ import annotations

from collections.abc import Iterable

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mmapf_ql import cbs
from mmapf_ql.constraints import broken_by
from mmapf_ql.model import INTRANSIT, NORMAL, SLOW, STAY, Instance, Name, Plan, Violation
from mmapf_ql.solver.key import default_weights
from mmapf_ql.vocabulary import Group, Status
from test_cbs import breaks, dumbbells, floors, parts

pytestmark = pytest.mark.skipif(
    not cbs.available(),
    reason="the native core (mmapf_cbs) is not installed: `make` builds it where cargo is available",
)

ALL = frozenset(Group)
RELAXATIONS = (
    frozenset({Group.COLLISION, Group.OBSTACLE, Group.WAYPOINT}),  # QW
    frozenset({Group.BATTERY, Group.GOAL, Group.OBSTACLE, Group.WAYPOINT}),  # QC
    ALL,  # QP
    ALL - {Group.OBSTACLE},  # QU's Π_w1
    frozenset({Group.OBSTACLE}),  # QU's Π_w2
)
PROVEN = (Status.OPTIMAL, Status.UNSATISFIABLE)


def reference(instance: Instance, query, relaxed, weights, ties: int = 3):
    """The clingo engine's horizon program with these groups relaxed."""
    from mmapf_ql.solver import GroundedProgram, ProgramKey, QueryPart, Search

    program = GroundedProgram(instance, ProgramKey(relaxed=relaxed, weights=weights))
    return program.solve([QueryPart(t, a) for t, a in query], Search(ties=ties, time_limit=120))


def _order(name: Name) -> tuple:
    return (isinstance(name, str), name)


def recount(instance: Instance, plan: Plan, relaxed: frozenset[Group]) -> set[Violation]:
    """Every violation of a relaxed program's plan (mmapf.lp's rules, written again): an agent off
    its goal stays parked until the horizon, one on its goal under ``stay`` until the longest plan
    ends; an empty battery stays empty (it pays when it runs out at an active time); pairs are
    written in clingo's term order."""
    out: set[Violation] = set()
    makespan = plan.makespan
    occupied: dict[tuple[int, Name], list[Name]] = {}
    normal: dict[tuple[int, Name, Name], list[Name]] = {}
    slow: dict[tuple[int, Name, Name], list[Name]] = {}
    for a in instance.agents:
        p = plan.of(a.id)
        path, length = p.path, p.length
        if Group.OBSTACLE in relaxed:
            out |= {Violation("obstacle", (a.id,), t, x) for t, x in enumerate(path) if x in instance.obstacles}
        if Group.GOAL in relaxed and path[-1] != a.goal:
            out.add(Violation("goal", (a.id,), None, a.goal))
        if Group.WAYPOINT in relaxed:
            out |= {Violation("waypoint", (a.id,), None, w) for w in a.waypoints if w not in path}
        if Group.BATTERY in relaxed and a.battery <= instance.horizon:
            level = a.battery
            if level == 0 and length > 0:
                out.add(Violation("min_battery", (a.id,), 0, path[0]))
            for t in range(length):
                after = instance.max_battery if t in p.charges else max(0, level - 1)
                if after == 0 and level >= 1 and t + 1 < length:
                    out.add(Violation("min_battery", (a.id,), t + 1, path[t + 1]))
                level = after
        for t, x in enumerate(path):
            if x != INTRANSIT:
                occupied.setdefault((t, x), []).append(a.id)
        until = instance.horizon if path[-1] != a.goal else makespan if instance.at_goal == STAY else length
        for t in range(length + 1, until + 1):
            occupied.setdefault((t, path[-1]), []).append(a.id)
        for t, x, y in plan.moves(a.id):
            (slow if path[t + 1] == INTRANSIT else normal).setdefault((t, x, y), []).append(a.id)
    if Group.COLLISION in relaxed:
        for (t, x), who in occupied.items():
            who = sorted(who, key=_order)
            out |= {Violation("collision", (p, q), t, x) for i, p in enumerate(who) for q in who[i + 1 :]}
        for (t, x, y), who in normal.items():
            for p in who:
                for q in normal.get((t, y, x), []):
                    if _order(p) < _order(q):
                        out.add(Violation("swap", (p, q), t, x, y))
        for (t, x, y), who in slow.items():
            for p in who:
                for q in slow.get((t, y, x), []):
                    if _order(p) < _order(q):
                        out.add(Violation("slow_collision2", (p, q), t, x, y))
                for q in slow.get((t - 1, y, x), []):
                    out.add(Violation("slow_collision1", (p, q), t, x, y))
    return out


def well_formed(instance: Instance, plan: Plan, relaxed: frozenset[Group]) -> list[str]:
    """What is wrong with the plan beyond its violations: starts, edges, the horizon, charges,
    and whatever a group that is not relaxed forbids."""
    problems = []
    for a in instance.agents:
        p = plan.of(a.id)
        path = p.path
        if path[0] != a.start or p.length > instance.horizon or path[-1] == INTRANSIT:
            problems.append(f"agent {a.id}: start, horizon or end")
        t = 0
        while t < p.length:
            x, y = path[t], path[t + 1]
            if y == INTRANSIT:
                if instance.edge_modes.get((x, path[t + 2])) != SLOW:
                    problems.append(f"agent {a.id}: no slow edge at {t}")
                t += 2
            else:
                if x != y and instance.edge_modes.get((x, y)) != NORMAL:
                    problems.append(f"agent {a.id}: no edge at {t}")
                t += 1
        if any(t >= p.length or path[t] not in instance.charging for t in p.charges):
            problems.append(f"agent {a.id}: a charge off a station")
        if Group.GOAL not in relaxed and path[-1] != a.goal:
            problems.append(f"agent {a.id}: off its goal")
        if Group.WAYPOINT not in relaxed and any(w not in path for w in a.waypoints):
            problems.append(f"agent {a.id}: a waypoint missed")
        if Group.OBSTACLE not in relaxed and any(x in instance.obstacles for x in path):
            problems.append(f"agent {a.id}: on an obstacle")
        if Group.BATTERY not in relaxed and a.battery <= instance.horizon:
            level = a.battery
            for t in range(p.length):
                if level <= 0:
                    problems.append(f"agent {a.id}: empty at {t}")
                level = instance.max_battery if t in p.charges else level - 1
    if Group.COLLISION not in relaxed and recount(instance, plan, frozenset({Group.COLLISION})):
        problems.append("a collision")
    return problems


def penalty(violations: Iterable[Violation], weights) -> int:
    table = {c: w for c, w, _ in weights}
    return sum(table[v.constraint] for v in violations)


def agree(
    instance: Instance, query, relaxed, weights, lower: int = 0, limit: float = 30, proof_limit: float | None = None
):
    """The core's answer is the engine's (or, with ``lower`` above the optimum, worse-proven).
    With ``proof_limit`` the core may also stop unproven after that many seconds, never wrong: a
    deadlock behind one door (one agent parked on the only way to the other's goal) makes it
    exhaust every hard plan the horizon allows before it pays a violation (the core's README,
    "Known gaps"), where the engine proves it at once."""
    ref = reference(instance, query, relaxed, weights)
    assert ref.status in PROVEN
    got = cbs.solve(instance, query, relaxed=relaxed, weights=weights, ties=3, time_limit=proof_limit or limit)
    if proof_limit is not None and got.status in (Status.UNKNOWN, Status.FEASIBLE) and got.stop == "time":
        best = penalty(ref.violations, weights) if ref.plan is not None else None
        assert best is None or got.lower_bound <= best
        if got.plan is not None:
            assert best is not None and got.penalty >= best
            assert set(got.violations) == recount(instance, got.plan, relaxed)
        return got, ref
    assert got.status == ref.status, (got.status, ref.status, got.message)
    if ref.status == Status.UNSATISFIABLE:
        return got, ref
    assert got.plan is not None and ref.plan is not None
    want = (penalty(ref.violations, weights), ref.plan.cost.sum_of_costs, ref.plan.cost.charges)
    assert (got.penalty, got.cost.sum_of_costs, got.cost.charges) == want, (got.plan, got.violations, ref.plan)
    seen = []
    for plan, violations in [(got.plan, got.violations), *got.ties]:
        assert well_formed(instance, plan, relaxed) == []
        assert set(violations) == recount(instance, plan, relaxed), plan
        assert len(set(violations)) == len(violations)
        assert (penalty(violations, weights), plan.cost.sum_of_costs, plan.cost.charges) == want
        for template, args in query:
            assert not breaks(plan, instance, template, args), (template, args, plan)
        assert set(violations) not in seen  # ties differ in what they violate
        seen.append(set(violations))
    assert got.lower_bound == got.upper_bound == got.penalty
    return got, ref


SLOW_OK = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SLOW_OK
@given(st.data())
def test_relaxed_optima_are_the_engines(data):
    instance = data.draw(floors())
    relaxed = data.draw(st.sampled_from(RELAXATIONS))
    agree(instance, data.draw(parts(instance)), relaxed, default_weights())


@SLOW_OK
@given(st.data())
def test_relaxed_optima_under_other_weights_are_the_engines(data):
    """Weights from 1 to 3, all at one priority (the core's condition: ``supports``)."""
    instance = data.draw(floors())
    relaxed = data.draw(st.sampled_from(RELAXATIONS))
    weights = tuple((c, data.draw(st.integers(1, 3)), 7) for c, _, _ in default_weights())
    agree(instance, data.draw(parts(instance)), relaxed, weights)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dumbbells(), st.sampled_from(RELAXATIONS))
def test_relaxed_optima_through_a_corridor_are_the_engines(instance, relaxed):
    agree(instance, [], relaxed, default_weights(), proof_limit=2.0)


def test_a_proven_lower_bound_on_the_penalty_is_used_not_trusted_blindly():
    """With the hard program infeasible (here: agent 1 may not visit its goal), the least weight
    is a lower bound the search starts from; the answer is the same."""
    from mmapf_ql.formats import load_instance
    from test_cbs import EXAMPLES

    instance = load_instance(EXAMPLES / "scenario1.toml")
    goal = instance.agent(1).goal
    query = [("qp2", (1, goal))]
    weights = default_weights()
    free = cbs.solve(instance, query, relaxed=ALL, weights=weights)
    bounded = cbs.solve(instance, query, relaxed=ALL, weights=weights, penalty_lower_bound=1)
    assert free.status == bounded.status == Status.OPTIMAL
    assert (free.penalty, free.cost) == (bounded.penalty, bounded.cost)
    assert any(v.constraint == "goal" for v in free.violations)


def test_supports_says_which_relaxed_programs_the_core_takes():
    from mmapf_ql.formats import load_instance
    from test_cbs import EXAMPLES

    instance = load_instance(EXAMPLES / "m2.toml")
    weights = default_weights()
    assert cbs.supports(instance, [("qw1", (1, 25))], relaxed=ALL, weights=weights)
    split = tuple((c, w, 8 if c == "goal" else p) for c, w, p in weights)
    assert not cbs.supports(instance, [], relaxed=ALL, weights=split)  # two priorities
    assert cbs.supports(instance, [], relaxed=frozenset({Group.OBSTACLE}), weights=split)  # one is relaxed
    assert not cbs.supports(instance, [("limit_soc", (70,))], relaxed=ALL, weights=weights)
    assert {c.name for c in broken_by(ALL)} == {c for c, _, _ in weights}
