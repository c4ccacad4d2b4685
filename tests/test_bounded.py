"""Cost-bounded programs (engine/bounded.py) give the horizon program's answers: the same outcome,
comparison and optimal costs, and counterfactuals with the same penalty and cost, for every query
type, under both goal rules; and where they cannot prove an answer in time, they say so."""

from __future__ import annotations

import os
import sys
from collections import defaultdict
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import ROOT, example
from mmapf_ql import cbs
from mmapf_ql.check import check_plan
from mmapf_ql.constraints import broken_alone
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.answer import agreement
from mmapf_ql.engine.bounded import hard
from mmapf_ql.engine.bounded import relaxed as relaxed_search
from mmapf_ql.engine.bounded.hard import impossible
from mmapf_ql.engine.bounded.programs import limits, restrictions
from mmapf_ql.engine.memo import HardProof, Shared
from mmapf_ql.engine.request import SolveRequest, part
from mmapf_ql.engine.strategy import choose
from mmapf_ql.formats import load_instance
from mmapf_ql.geometry import geometry
from mmapf_ql.model import STAY, AgentPlan, Plan
from mmapf_ql.query import parse_script
from mmapf_ql.query.generate import query_instances
from mmapf_ql.restriction import Restriction
from mmapf_ql.solver import Bounds, ProgramKey, QueryPart
from mmapf_ql.solver.facts import window_size, windows
from mmapf_ql.vocabulary import Group, Objective, Strategy

sys.path.insert(0, str(ROOT / "bench"))
from family_floors import family_floors
from generate import FAMILIES, FamilySpec, generate

REAL = ROOT / "bench" / "real"


def bounded_relaxed(engine: Session, relaxed, active, seen=None):
    """The bounded search of a relaxed program, as the strategy runs it."""
    ctx = engine.context()
    return relaxed_search.solve(ctx, relaxed, tuple(active), 1, ctx.deadline, seen)


def summary(session: Session, answer) -> tuple:
    """What two engines must agree on (ties may differ in which plan or which violations), and
    whether the answer is proven."""
    return agreement(answer, session.options.objective, session.options.penalty), answer.optimal


small_floors = family_floors(slack=(1, 4))


@settings(
    max_examples=int(os.environ.get("BOUNDED_EXAMPLES", 40)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    spec=small_floors,
    seed=st.integers(0, 10_000),
    rule=st.sampled_from(["leave", "stay"]),
    pick=st.integers(0, 10_000),
    objective=st.sampled_from(["soc", "soc", "makespan"]),
)
def test_bounded_programs_answer_as_the_horizon_program(spec, seed, rule, pick, objective):
    try:
        instance = generate(spec, seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    engines = {
        s: Session(instance, options=SessionOptions(keep=False, objective=objective, strategy=s))
        for s in ("horizon", "bounded")
    }
    optimum = {s: e.solve(SolveRequest()) for s, e in engines.items()}
    assert optimum["horizon"].status == optimum["bounded"].status
    if not optimum["horizon"].found:  # no plan: both explain why
        qu = parse_script("why does the instance have no solution")[0].statement
        answers = {s: summary(e, e.explain(qu)) for s, e in engines.items()}
        assert answers["horizon"] == answers["bounded"]
        return
    plan = optimum["horizon"].plan
    assert optimum["bounded"].plan.cost.key(objective) == plan.cost.key(objective)
    assert check_plan(instance, optimum["bounded"].plan) == []
    questions = list(query_instances(plan))
    query = questions[pick % len(questions)]
    answers = {}
    for strategy, engine in engines.items():
        engine.use_plan(plan)
        answers[strategy] = summary(engine, engine.explain(query))
    assert answers["horizon"] == answers["bounded"], query


@pytest.mark.skipif(not cbs.available(), reason="the native core (mmapf_cbs) is not installed")
@settings(
    max_examples=int(os.environ.get("NATIVE_EXAMPLES", 40)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    spec=small_floors, seed=st.integers(0, 10_000), rule=st.sampled_from(["leave", "stay"]), pick=st.integers(0, 10_000)
)
def test_the_native_core_answers_as_the_horizon_program(spec, seed, rule, pick):
    """The native core answers the hard programs (Π, Π_h) of a session that uses it; its answers
    agree with the horizon program's, the counterfactuals (clingo's bounded programs) included."""
    try:
        instance = generate(spec, seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    engines = {
        s: Session(instance, options=SessionOptions(keep=False, strategy=s, time_limit=None))
        for s in ("horizon", "native")
    }
    optimum = {s: e.solve(SolveRequest()) for s, e in engines.items()}
    assert optimum["horizon"].status == optimum["native"].status
    if not optimum["horizon"].found:
        return
    plan = optimum["horizon"].plan
    assert optimum["native"].plan.cost.key(Objective.SOC) == plan.cost.key(Objective.SOC)
    assert check_plan(instance, optimum["native"].plan) == []
    questions = list(query_instances(plan))
    query = questions[pick % len(questions)]
    answers = {}
    for strategy, engine in engines.items():
        engine.use_plan(plan)
        answers[strategy] = summary(engine, engine.explain(query))
    assert answers["horizon"] == answers["native"], query


@pytest.mark.parametrize(
    "text",
    [
        "why does agent 1 wait at 11",
        "why does agent 2 wait at 8",  # necessary, alternative
        "why does agent 1 visit 7",
        "why does not agent 1 have a plan shorter than 3",
        "why does agent 2 move from 8 to 7",
        "why does agent 1 visit 11 at 0",
    ],
)
@pytest.mark.parametrize("rule", ["leave", "stay"])
def test_scenario1_questions(text, rule):
    instance = load_instance(example("scenario1.toml")).with_at_goal(rule)
    query = parse_script(text)[0].statement
    plan = Session(instance).current_plan()
    answers = {}
    for strategy in ("horizon", "bounded"):
        engine = Session(instance, plan, SessionOptions(keep=False, strategy=strategy))
        answers[strategy] = summary(engine, engine.explain(query))
    assert answers["horizon"] == answers["bounded"]


def test_what_queries_rule_out():
    parts = [
        part(parse_script(t)[0].statement)
        for t in (
            "why does agent 1 visit 7",
            "why does agent 1 move from 11 to 7",
            "why does not agent 2 have a plan shorter than 5",
            "why does agent 2 visit 8 at 0",
        )
    ]
    found = restrictions(parts)
    assert found[1] == Restriction(vertices=frozenset({7}), edges=frozenset({(11, 7)}))
    assert found[2] == Restriction(longest=4, absent=frozenset({(0, 8)}))
    instance = load_instance(example("scenario1.toml"))
    assert impossible(instance, instance.agent(2), found[2])  # agent 2 starts on 8
    assert impossible(instance, instance.agent(1), found[1])  # 7 is its waypoint
    assert impossible(instance, instance.agent(1), Restriction(vertices=frozenset({6})))  # the detour is too long
    assert not impossible(instance, instance.agent(1), Restriction(vertices=frozenset({12})))
    start = frozenset({instance.agent(1).start})  # every plan starts there, whatever is relaxed
    assert impossible(instance, instance.agent(1), Restriction(vertices=start), frozenset(Group))
    never, once = (
        restrictions([part(parse_script(f"why does not agent 1 charge less than {n} {t}")[0].statement)])[1]
        for n, t in ((1, "time"), (2, "times"))
    )
    assert (never, once) == (Restriction(charges=0), Restriction(charges=1))
    battery = generate(FAMILIES["m2"], 3)  # its agents' batteries do not last their tours
    g = geometry(battery)
    for agent in battery.agents:
        assert impossible(battery, agent, never) == (g.tours.shortest(agent, 0, True) > agent.battery), agent.id
    assert [impossible(battery, a, once) for a in battery.agents] == [True] * 4  # each charges twice or more
    assert [impossible(battery, a, Restriction(charges=2)) for a in battery.agents] == [False, True, False, False]


def test_an_agent_in_the_middle_of_a_slow_edge_is_not_on_a_cell():
    """Found by the property test above: agent 1 (battery 4, horizon 4) goes 9, 5, a slow edge,
    1. Told not to be at 1 at time 3, where its window has no other cell, it waits once and is in
    transit then: the question has an alternative, not a proof without a search that none exists."""
    spec = FamilySpec(rows=3, cols=4, agents=2, obstacles=2, stations=1, slow_edges=2, waypoints=0, battery=5, slack=1)
    instance = generate(spec, 1)
    agent = instance.agent(1)
    assert (agent.start, agent.goal, agent.battery, instance.horizon) == (9, 1, 4, 4)
    assert not impossible(instance, agent, Restriction(absent=frozenset({(3, 1)})))
    assert impossible(instance, agent, Restriction(absent=frozenset({(0, 9)})))  # it starts there
    answer = Session(instance).explain(parse_script("why does agent 1 visit 1 at 3")[0].statement)
    path = answer.alternative.plan.of(1).path  # (9, 9, 5, ...) or (9, 5, 5, ...): the wait is anywhere
    assert answer.outcome == "alternative" and path[0] == 9 and path[3:] == ("intransit", 1)
    assert check_plan(instance, answer.alternative.plan) == []


def test_caps_shape_the_windows():
    instance = load_instance(example("scenario1.toml"))
    tight = windows(instance, ProgramKey(bounds=Bounds(((1, 3), (2, 3)))))
    assert {v for v, _, _ in tight[1]} == {11, 10, 9, 7, 6, 5}  # its shortest paths (waypoints aside)
    roomy = windows(instance, ProgramKey(bounds=Bounds(((1, 4), (2, 3)))))
    assert window_size({1: roomy[1]}) > window_size({1: tight[1]}) and roomy[2] == tight[2]
    pinned = windows(instance, ProgramKey(bounds=Bounds(((1, 4),)), fixed=Plan((AgentPlan(2, (8, 7, 6, 2)),))))
    assert set(pinned) == {1}  # agent 2 follows its plan


def test_the_strategy_follows_the_size_of_the_floor():
    assert choose(load_instance(example("m2.toml"))) == "horizon"
    from mmapf_ql.formats.movingai import load_movingai

    floor = load_movingai(
        REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=10, horizon=60
    )
    assert choose(floor) == ("native" if cbs.available() else "bounded")


def test_anytime_answers_say_what_is_not_proven():
    """Eight robots through one door: proving the optimum takes a minute, so within a 2 s limit the
    answer is the best plan found, marked not optimal, in words too."""
    instance = load_instance(ROOT / "tests" / "data" / "bottleneck.toml")
    for strategy in ("horizon", "bounded"):
        engine = Session(instance, options=SessionOptions(keep=False, time_limit=2, strategy=strategy))
        result = engine.solve(SolveRequest())
        assert not result.proven
        plan = result.plan if result.found else None
        if plan is None:
            continue
        engine.use_plan(plan)
        question = next(q for q in query_instances(plan) if q.type == "QW2")
        answer = engine.explain(question)
        assert not answer.optimal and answer.to_json()["optimal"] is False
        assert "not proven" in answer.explanation or answer.outcome == "unknown"


def test_stay_blocks_a_goal():
    """Under stay, an agent on its goal in a corridor blocks it for the others; the bounded and
    the horizon programs agree that the cost goes up."""
    instance = load_instance(example("scenario1.toml"))
    costs = {}
    for rule in ("leave", STAY):
        for strategy in ("horizon", "bounded"):
            engine = Session(replace(instance, at_goal=rule), options=SessionOptions(strategy=strategy))
            costs[rule, strategy] = engine.solve(SolveRequest()).plan.cost.sum_of_costs
    assert costs["leave", "horizon"] == costs["leave", "bounded"]
    assert costs[STAY, "horizon"] == costs[STAY, "bounded"] >= costs["leave", "horizon"]


def test_over_the_memory_budget_a_repair_answers():
    """When no exact program fits the budget, the answer is a repair of the current plan that
    moves the asking agent: a valid plan, its outcome proven by it, its optimality not."""
    instance = load_instance(example("m1.toml"))
    plan = Session(instance).current_plan()
    question = next(q for q in query_instances(plan) if q.type == "QP4")
    # 2.5 MB hold 227 triples; the exact programs need 248 and more
    engine = Session(instance, plan, SessionOptions(keep=False, strategy="bounded", memory_limit=2.5))
    answer = engine.explain(question)
    assert answer.outcome == "alternative" and not answer.optimal
    assert check_plan(instance, answer.alternative.plan) == []
    assert "memory budget" in answer.explanation and "not proven" in answer.explanation
    moved = {p.agent for p in answer.alternative.plan if p.path != plan.of(p.agent).path}
    assert moved <= {question.agent}


def test_a_relaxed_program_that_does_not_prove_in_its_effort_goes_to_the_bounded_search(monkeypatch):
    """Small floors answer with the horizon program; a relaxed program that does not prove its
    optimum within HORIZON_CONFLICTS is answered by the bounded search, with the same answer."""
    from mmapf_ql.engine import strategy as strategy_module

    instance = load_instance(example("m1.toml"))
    plan = Session(instance).current_plan()
    necessary = [q for q in query_instances(plan) if q.type in ("QP1", "QP2")][:4]
    reference = Session(instance, plan, SessionOptions(keep=False, strategy="horizon"))
    expected = [reference.explain(q) for q in necessary]
    assert any(a.outcome == "necessary" for a in expected)
    monkeypatch.setattr(strategy_module, "HORIZON_CONFLICTS", 1)  # no relaxed program proves in one conflict
    engine = Session(instance, plan, SessionOptions(keep=False))
    assert engine.strategy == "horizon"
    for q, want in zip(necessary, expected, strict=True):
        got = engine.explain(q)
        assert (got.outcome, got.optimal, [c.violations for c in got.counterfactuals][:1]) == (
            want.outcome,
            want.optimal,
            [c.violations for c in want.counterfactuals][:1],
        ), q
    bounded = [p for p in engine.pool.programs(instance) if p.key.bounds is not None and p.key.relaxed]
    assert bounded, "the bounded search answered the relaxed programs"


def test_a_known_optimum_bounds_the_questions_about_it():
    """Π_h has Π's plans and fewer, so it costs at least Π's optimum: once that is known, the
    first Π_h plan that reaches it is optimal without a proof search. Same answers as without."""
    from mmapf_ql.solver import GroundedProgram, ProgramKey, Search

    instance = load_instance(example("m1.toml"))
    program = GroundedProgram(instance, ProgramKey())
    optimum = program.solve()
    assert program.solve(search=Search(lower_bound=optimum.cost)).optimal
    # a lower bound is trusted: the first plan stops it
    anything = program.solve(search=Search(lower_bound=[10**6] * len(optimum.cost)))
    assert anything.models == 1 and anything.optimal
    engine = Session(instance, options=SessionOptions(keep=False))  # its current plan is Π's optimum: known
    plan = engine.current_plan()
    reference = Session(instance, plan, SessionOptions(keep=False, strategy=Strategy.HORIZON))  # no floor
    for q in [q for q in query_instances(plan) if q.type in ("QW1", "QP3", "QP5", "QC2")][:8]:
        got, want = engine.explain(q), reference.explain(q)
        assert (got.outcome, got.optimal, got.alternative and got.alternative.cost) == (
            want.outcome,
            want.optimal,
            want.alternative and want.alternative.cost,
        ), q


def test_a_given_plans_optimum_is_proven_once_and_guides_the_questions(monkeypatch):
    """With a plan given, Π's optimum is unknown: under ``auto`` it is solved once, at the first
    Π_h, and where the closest plan is not proven at once (here never: one conflict), a plan at
    that lower bound is looked for along the current plan, in a program of its own
    (``GroundedProgram.at_lower_bound``). The answers are those of a session without one."""
    from mmapf_ql.engine import strategy
    from mmapf_ql.solver import GroundedProgram
    from mmapf_ql.solver import program as solver_program

    monkeypatch.setattr(solver_program, "CLOSENESS_CONFLICTS", 1)
    found = []
    at_lower_bound = GroundedProgram.at_lower_bound
    monkeypatch.setattr(
        GroundedProgram,
        "at_lower_bound",
        lambda self, *args, **kw: found.append(at_lower_bound(self, *args, **kw)) or found[-1],
    )
    instance = load_instance(example("m2.toml"))
    plan = Session(instance, options=SessionOptions(keep=False)).current_plan()
    assert plan is not None
    engine = Session(instance, plan, SessionOptions(keep=False))
    reference = Session(instance, plan, SessionOptions(keep=False, strategy=Strategy.HORIZON))
    for q in [q for q in query_instances(plan) if q.type in ("QW1", "QP3", "QP4")][:8]:
        got = engine.explain(q)
        calls = len(found)
        want = reference.explain(q)
        assert len(found) == calls  # the reference never has a lower bound
        assert (got.outcome, got.optimal, got.alternative and got.alternative.cost.key(Objective.SOC)) == (
            want.outcome,
            want.optimal,
            want.alternative and want.alternative.cost.key(Objective.SOC),
        ), q  # equally good plans may differ in their makespan
    optimum = strategy.lower_bound(engine.context())
    assert optimum is not None and optimum[0] == plan.cost.sum_of_costs  # proven: the given plan is optimal
    assert any(r is not None for r in found)  # some alternatives cost what Π does: found along the plan
    assert sorted(p.key.guide for p in engine.pool.programs(instance)) == [False, True]  # shared, and the guide


def test_with_a_plan_given_the_whole_time_limit_goes_to_the_proof_of_the_lower_bound(monkeypatch):
    """With a plan given, that plan is the anytime answer, and Π's optimum is of use only proven
    (a lower bound): its search gets the whole limit for the proof, not half of it before
    branch-and-bound. Without a plan, Π's best plan is the answer, so it keeps its anytime search."""
    from mmapf_ql.solver import GroundedProgram

    proofs = []
    solve = GroundedProgram.solve
    monkeypatch.setattr(
        GroundedProgram,
        "solve",
        lambda self, active=(), *args: proofs.append((list(active), args[0].prove)) or solve(self, active, *args),
    )
    instance = load_instance(example("m2.toml"))
    plan = Session(instance, options=SessionOptions(keep=False, time_limit=30)).current_plan()
    assert proofs == [([], False)]
    engine = Session(instance, plan, SessionOptions(keep=False, time_limit=30))
    q = next(q for q in query_instances(plan) if q.type == "QW1")
    proofs.clear()
    engine.explain(q)
    assert ([], True) in proofs, proofs


def test_a_lower_bound_below_the_optimum_is_not_an_answer():
    """A guided search under a lower bound that no plan reaches (it is below the optimum) finds
    nothing and says so: the proof search answers, never its "no plan under this bound"."""
    from mmapf_ql.solver import GroundedProgram, Search

    instance = load_instance(example("m1.toml"))
    program = GroundedProgram(instance, ProgramKey(guide=True))
    optimum = program.solve()
    below = (optimum.cost[0] - 1, *optimum.cost[1:])
    assert program.at_lower_bound([], below, optimum.found_plan) is None
    assert program.at_lower_bound([], optimum.cost, optimum.found_plan).optimal
    got = program.solve(search=Search(near=optimum.found_plan, lower_bound=below))
    assert got.optimal and got.cost[:-1] == optimum.cost[:-1]


def test_bounds_switched_on_per_solve_hold_what_their_windows_hold():
    """A warm program with the horizon's windows takes a plan's bounds as solve-time constraints
    (``limits``): the same answer as the program grounded with those windows, on every question
    that shares it."""
    from mmapf_ql.solver import GroundedProgram

    instance = load_instance(example("m1.toml"))
    plan = Session(instance).current_plan()
    soc = plan.cost.sum_of_costs
    first, *rest = [p.agent for p in plan]
    horizon = GroundedProgram(instance, ProgramKey())
    for cap, bound in ((0, soc), (-1, None), (-1, soc + 2), (0, soc - 1)):
        caps = tuple((a, plan.of(a).length + cap if a == first else instance.horizon) for a in [first, *rest])
        bounds = Bounds(caps, soc=bound)
        windowed = GroundedProgram(instance, ProgramKey(bounds=bounds)).solve()
        switched = horizon.solve(limits(bounds, instance.horizon))
        assert (switched.status, switched.cost) == (windowed.status, windowed.cost), (cap, bound)
    assert horizon.solve().cost == (*plan.cost.key(Objective.SOC), 0)  # and off again


def _no_agent_must_break():
    """A generated floor whose relaxed programs have no agent that must break its own
    constraints, its horizon-program reference session, an engine session, and the questions."""
    instance = generate(FAMILIES["m1"], 4)
    plan = Session(instance).current_plan()
    reference = Session(instance, plan, SessionOptions(keep=False, strategy="horizon"))
    engine = Session(instance, plan, SessionOptions(keep=False))
    return instance, reference, engine, [q for q in query_instances(plan) if q.type in ("QP1", "QP2", "QC1", "QC4")]


def test_a_plan_with_the_fewest_violations_settles_the_relaxed_search():
    """A relaxed horizon program that found a plan but did not prove it hands it on: where it
    breaks as little as anything can, the bounded search starts from the bounds it needs (and no
    higher sum of costs) instead of widening, and proves the horizon program's optimum. (On M1-M3
    every such program is settled by the agents that must break their own constraints, which
    need no plan: this generated floor's "why does not agent 1 have a plan shorter than 23" has
    no such agent.)"""
    instance, reference, engine, questions = _no_agent_must_break()
    settled = 0
    for q in questions:
        active = [part(q)]
        if reference.solve(SolveRequest(parts=tuple(active))).status != "unsatisfiable":
            continue
        best = reference.solve(SolveRequest(q.kind.relevant, tuple(active)))
        if not best.found:  # relaxing these does not help
            continue
        assert best.optimal
        seen = replace(best, status="feasible")  # as if the effort had run out before the proof
        got = bounded_relaxed(engine, q.kind.relevant, active, seen)
        assert got.optimal and got.cost[:3] == best.cost[:3], q
        with_soc = [p for p in engine.pool.programs(instance) if p.key.bounds is not None and p.key.bounds.soc]
        settled += bool(with_soc)
    assert settled, "some relaxed search started from the plan it was given"


def test_an_agent_that_breaks_its_own_constraints_saves_no_more_than_its_breaking_tour():
    """With the goal relaxed, a missed goal alone would allow a plan of no length at all, which
    left every agent the horizon in the bounds for a plan with the fewest violations. An agent
    with waypoints still to visit is no shorter than its breaking tour for what the penalty leaves
    it, and the one that breaks leaves the others none to break: the bounds stay below the
    horizon, hold the horizon program's optimum, and the bounded search proves it."""
    instance, reference, engine, questions = _no_agent_must_break()
    q = next(q for q in questions if q.type == "QP1")  # "shorter than 23": no agent must break
    active = [part(q)]
    assert reference.solve(SolveRequest(parts=tuple(active))).status == "unsatisfiable"
    best = reference.solve(SolveRequest(q.kind.relevant, tuple(active)))
    assert best.optimal and Group.GOAL in q.kind.relevant
    hard.unsatisfiable(engine.context(), active)
    budget = relaxed_search.budget_of(engine.context(), q.kind.relevant, active)
    assert not budget.must and budget.lower == 1
    needed = budget.required(best)
    assert all(needed.cap(a.id) < instance.horizon for a in instance.agents), needed
    own = {c.name for c in broken_alone(q.kind.relevant)}
    breakers = {a for v in best.violations if v.constraint in own for a in v.agents}
    for p in best.plan:  # the optimum lies within: each agent as long as what it breaks allows
        assert p.length <= dict(needed.loose if p.agent in breakers else needed.caps)[p.agent], (p, needed)
    got = bounded_relaxed(engine, q.kind.relevant, active)
    assert got.optimal and got.cost[:3] == best.cost[:3]


def test_a_hard_program_the_horizon_program_proved_empty_is_not_proved_again():
    """Where the horizon program proves that Π_h has no plan, the bounded search of its relaxed
    programs starts from that proof instead of proving it again through widening bounds, and
    still gives the horizon program's answer."""
    instance, reference, engine, questions = _no_agent_must_break()
    checked = 0
    for q in questions:
        active = [part(q)]
        if (
            hard.stuck(engine.context(), active) is not None
            or engine.solve(SolveRequest(parts=tuple(active))).status != "unsatisfiable"
        ):
            continue
        assert hard.proof(engine.context(), active) == HardProof("unsatisfiable", frozenset()), q
        before = {p: p.calls for p in engine.pool.programs(instance)}
        got, best = (
            bounded_relaxed(engine, q.kind.relevant, active),
            reference.solve(SolveRequest(q.kind.relevant, tuple(active))),
        )
        again = [p for p in engine.pool.programs(instance) if p.calls > before.get(p, 0) and not p.key.relaxed]
        assert not again, q
        assert got.optimal and best.optimal and got.cost[:3] == best.cost[:3], q
        checked += 1
    assert checked, "some hard program was proved empty by the horizon program"


def test_the_agents_that_must_break_their_own_constraints_settle_the_relaxed_search():
    """Where Π_h has no plan because an agent cannot keep its query parts even alone, the fewest
    violations there can be are that agent's one own violation and nothing else: the program
    that relaxes only its own constraints (no collisions, every other agent strict) holds every
    such plan, and gives the horizon program's answer, at once."""
    instance = load_instance(example("m1.toml"))
    plan = Session(instance).current_plan()
    reference = Session(instance, plan, SessionOptions(keep=False, strategy="horizon"))
    engine = Session(instance, plan, SessionOptions(keep=False))
    settled, used = 0, defaultdict(set)
    for q in [q for q in query_instances(plan) if q.type in ("QP1", "QP2", "QC1")][:12]:
        active = [part(q)]
        if hard.stuck(engine.context(), active) is None or not relaxed_search.breakers_first(
            engine.context(), q.kind.relevant, active
        ):
            continue
        must = hard.proof(engine.context(), active).must
        before = {p: p.calls for p in engine.pool.programs(instance)}
        got, best = (
            engine.solve(SolveRequest(q.kind.relevant, tuple(active))),
            reference.solve(SolveRequest(q.kind.relevant, tuple(active))),
        )
        if not best.found:  # relaxing these does not help (the agent's start, say)
            assert got.status == best.status == "unsatisfiable", q
            continue
        assert got.optimal and best.optimal, q
        penalty = engine.options.penalty
        assert (penalty(got.violations), got.cost[:3]) == (penalty(best.violations), best.cost[:3]), q
        assert {v.agents for v in got.violations} == {(a,) for a in must}, q
        breakers = [
            p
            for p in engine.pool.programs(instance)
            if p.calls > before.get(p, 0)
            and p.key.bounds is not None
            and p.key.bounds.loose
            and Group.COLLISION not in p.key.relaxed
        ]
        assert {a for p in breakers for a, _ in p.key.bounds.loose} == set(must), q
        used[frozenset(must)].update(breakers)
        settled += 1
    assert settled >= 3
    # one warm program per set of agents that must break: the questions about them share it
    assert all(len(programs) == 1 for programs in used.values()) and len(used) < settled, used


def test_the_breakers_program_holds_what_one_violation_cannot_break(monkeypatch):
    """An agent that must break its own constraints breaks one cheapest violation in a plan with
    the fewest violations, so a group whose one violation leaves it no tour, alone, is held to its
    constraint in a breakers program that the first effort did not prove (the ``hold`` part of
    its one warm grounding; where no group is left, there is no such plan, and the widening
    search answers): the answers are the horizon program's."""
    from mmapf_ql.solver import GroundedProgram

    monkeypatch.setattr(relaxed_search, "BREAKERS_CONFLICTS", 1)  # every first effort falls short

    held: list[frozenset[str]] = []
    solve = GroundedProgram.solve
    monkeypatch.setattr(
        GroundedProgram,
        "solve",
        lambda self, active=(), *args: (
            held.append(frozenset(p.args[0] for p in active if p.part == "hold")) or solve(self, active, *args)
        ),
    )
    instance = generate(FAMILIES["m1"], 1)
    plan = Session(instance).current_plan()
    reference = Session(instance, plan, SessionOptions(keep=False, strategy="horizon"))
    engine = Session(instance, plan, SessionOptions(keep=False))
    pruned = set()
    for q in [q for q in query_instances(plan) if q.type in ("QC4", "QP2")]:
        active = [part(q)]
        if hard.stuck(engine.context(), active) is None or not relaxed_search.breakers_first(
            engine.context(), q.kind.relevant, active
        ):
            continue
        breakable = relaxed_search.budget_of(engine.context(), q.kind.relevant, active).breakable()
        own = {g for g in q.kind.relevant if g != Group.COLLISION}
        if breakable == own:
            continue
        held.clear()
        got = engine.solve(SolveRequest(q.kind.relevant, tuple(active)))
        asked = list(held)
        best = reference.solve(SolveRequest(q.kind.relevant, tuple(active)))
        penalty = engine.options.penalty
        assert got.optimal and best.optimal, q
        assert (penalty(got.violations), got.cost[:3]) == (penalty(best.violations), best.cost[:3]), q
        if any(asked):
            assert breakable and all(h == own - breakable for h in asked if h), (q, asked)
            pruned.add(breakable)
    assert len(pruned) >= 3, pruned  # the battery, the goal, a waypoint, ... alone


def test_a_held_group_is_kept_as_if_it_were_not_relaxed():
    """The ``hold`` part holds a relaxed group to its constraint for one solve: the same optimum
    as the program that does not relax it, and released again at the next solve."""
    from mmapf_ql.constraints import GROUP_OF
    from mmapf_ql.solver import GroundedProgram

    instance = load_instance(example("m1.toml"))
    plan = Session(instance).current_plan()
    own = frozenset(g for g in Group if g != Group.COLLISION)
    program = GroundedProgram(instance, ProgramKey(relaxed=own))
    checked = 0
    for q in [q for q in query_instances(plan) if q.type in ("QP1", "QP2")]:
        active = [part(q)]
        free = program.solve(active)
        for g in sorted({GROUP_OF[v.constraint] for v in free.violations}):
            held = program.solve([*active, QueryPart("hold", (g,))])
            kept = GroundedProgram(instance, ProgramKey(relaxed=own - {g})).solve(active)
            assert (held.status, held.cost) == (kept.status, kept.cost), (q, g)
            assert g not in {GROUP_OF[v.constraint] for v in held.violations}, (q, g)
            assert program.solve(active).cost == free.cost, (q, g)  # released
            checked += 1
        if checked >= 2:
            break
    assert checked >= 2


def test_an_agent_that_one_violation_cannot_free_raises_the_fewest_violations():
    """An agent that must break its own constraints, and whose breaking tour for one cheapest
    violation does not fit the horizon, pays more: the lower bound on the penalty says so (so the
    relaxed search stops at a plan that meets it), and it never exceeds the horizon program's
    fewest violations."""
    instance = generate(FAMILIES["m1"], 3)  # four "visit" questions whose agent pays 2 or 3
    plan = Session(instance).current_plan()
    reference = Session(instance, plan, SessionOptions(keep=False, strategy="horizon"))
    engine = Session(instance, plan, SessionOptions(keep=False))
    raised = 0
    for q in [q for q in query_instances(plan) if q.type in ("QP1", "QP2", "QP4")]:
        active = [part(q)]
        if hard.stuck(engine.context(), active) is None:
            continue
        budget = relaxed_search.budget_of(engine.context(), q.kind.relevant, active)
        if budget.lower <= budget.own_min * len(budget.must):
            continue
        got, best = (
            engine.solve(SolveRequest(q.kind.relevant, tuple(active))),
            reference.solve(SolveRequest(q.kind.relevant, tuple(active))),
        )
        penalty = engine.options.penalty
        assert got.optimal and best.optimal, q
        assert penalty(best.violations) >= (budget.lower,), q  # one priority level
        assert (penalty(got.violations), got.cost[:3]) == (penalty(best.violations), best.cost[:3]), q
        raised += 1
        if raised == 2:
            break
    assert raised >= 1


def test_questions_share_the_warm_program_that_holds_their_plans(monkeypatch):
    """On a real floor every question's hard program was a grounding of its own (its restrictions
    pruned its windows a little, or not at all). The warm program whose windows hold its plans
    answers it now, as a program of its own would; and where the exact search proves its answer,
    no repair of the current plan is searched (with a time limit it was, first)."""
    from mmapf_ql.engine.bounded import programs
    from mmapf_ql.formats.movingai import load_movingai
    from mmapf_ql.formats.plans import load_plan
    from mmapf_ql.solver import GroundedProgram

    floor = load_movingai(
        REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=10, horizon=60
    )
    plan = load_plan(REAL / "plans" / "lacam-random-32-32-10-random-1-N10.txt", floor)
    by_type = defaultdict(list)
    for q in query_instances(plan):
        by_type[q.type].append(q)
    questions = [q for t in ("QW2", "QP2", "QP3", "QP4", "QP5") for q in by_type[t][:2]]
    grounded = []
    ground = GroundedProgram.__init__

    def counted(self, instance, key, threads=1):
        grounded.append(key)
        ground(self, instance, key, threads)

    monkeypatch.setattr(GroundedProgram, "__init__", counted)
    engine = Session(floor, plan, SessionOptions(keep=False, time_limit=60))
    engine.solve(SolveRequest())
    grounded.clear()
    answers = [engine.explain(q) for q in questions]
    assert all(a.optimal for a in answers)
    hard = [k for k in grounded if not k.relaxed]
    assert not any(k.fixed is not None for k in hard)  # no repair
    assert len(hard) <= 2, hard  # each grounded its own before (the questions: 10)
    monkeypatch.setattr(programs, "_holding", lambda ctx, key, parts: (key, parts))
    alone = Session(floor, plan, SessionOptions(keep=False, time_limit=60))
    for q, got in zip(questions, answers, strict=True):
        assert summary(engine, got) == summary(alone, alone.explain(q)), q


def test_the_programs_questions_share_are_remembered_as_the_pool_holds_programs():
    """A daemon answers thousands of questions about one floor: the sets of bounds its sessions
    ran are remembered only as far as the pool holds programs, the most recent kept, and a
    question finds the same answer whether or not an older one was forgotten."""
    from mmapf_ql.solver import ProgramPool

    instance = load_instance(example("scenario1.toml"))
    plan = Session(instance).current_plan()
    questions = list(query_instances(plan))
    remembered, answers = {}, {}
    for capacity in (2, 24):
        pool = ProgramPool(capacity=capacity)
        engine = Session(instance, plan, SessionOptions(keep=False, strategy="bounded"), pool=pool)
        answers[capacity] = [summary(engine, engine.explain(q)) for q in questions]
        remembered[capacity] = list(pool.shared(instance, Shared).unrestricted)
    assert len(remembered[24]) > 2  # the questions ran more sets of bounds than the small pool holds
    assert remembered[2] == remembered[24][-2:]
    assert answers[2] == answers[24]


@settings(
    max_examples=int(os.environ.get("BOUNDED_EXAMPLES", 40)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    spec=small_floors.filter(lambda s: s.agents > 2) | st.builds(FamilySpec, rows=st.just(3), cols=st.integers(4, 6)),
    seed=st.integers(0, 10_000),
    rule=st.sampled_from(["leave", "stay"]),
    pick=st.integers(0, 10_000),
)
def test_what_pairs_of_agents_lose_keeps_the_optimum(spec, seed, rule, pick):
    """With every bound stubborn at once, each bounded hard program starts from what disjoint
    pairs of agents lose alone and caps each agent by the others' losses: the same optima and
    answers as the horizon program."""
    from unittest import mock

    try:
        instance = generate(spec, seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    horizon = Session(instance, options=SessionOptions(keep=False, strategy="horizon"))
    optimum = horizon.solve(SolveRequest())
    assume(optimum.found)
    plan = optimum.plan
    query = list(query_instances(plan))[pick % len(list(query_instances(plan)))]
    with mock.patch.object(hard, "PAIRS_AFTER", 1):
        engine = Session(instance, options=SessionOptions(keep=False, strategy="bounded"))
        got = engine.solve(SolveRequest())
        assert got.status == optimum.status
        assert got.plan.cost.key("soc") == plan.cost.key("soc")
        engine.use_plan(plan)
        answer = summary(engine, engine.explain(query))
    horizon.use_plan(plan)
    assert answer == summary(horizon, horizon.explain(query)), query


def test_pairs_that_lose_steps_raise_the_lower_bound():
    """A generated 3 x 5 floor whose agents 2 and 4 lose two steps between them alone: the sum of
    costs is at least the tours' sum and those two, and the optimum the bounded search proves
    from there is the horizon program's."""
    from unittest import mock

    from mmapf_ql.engine.pairs import losses

    spec = FamilySpec(rows=3, cols=5, agents=4, obstacles=1, stations=0, slow_edges=1, waypoints=0, battery=20, slack=3)
    instance = generate(spec, 10)
    engine = Session(instance, options=SessionOptions(keep=False, strategy="bounded"))
    tours = hard.tours(engine.context(), [])
    lost = losses(instance, engine.options.key(frozenset()), tours, [], Shared(), lambda: False)
    assert lost.pairs == ((2, 4, 2),)
    assert (lost.others(1), lost.others(2)) == (2, 0)
    optimum = Session(instance, options=SessionOptions(keep=False, strategy="horizon")).solve(SolveRequest())
    assert optimum.plan.cost.sum_of_costs >= sum(tours.values()) + lost.total
    with mock.patch.object(hard, "PAIRS_AFTER", 1):
        got = engine.solve(SolveRequest())
    assert got.optimal and got.plan.cost.key("soc") == optimum.plan.cost.key("soc")
    assert engine.shared.losses  # the pairs were asked


def test_a_pair_of_agents_shares_the_floors_distances():
    """The pairs' programs are many and small: their instances reuse the floor's distances
    instead of searching the floor again for each pair."""
    from mmapf_ql.geometry import among

    instance = load_instance(example("m2.toml"))
    floor = geometry(instance)
    floor.graph.distances(instance.agents[0].start)
    pair = among(instance, instance.agents[:2])
    assert pair.agents == instance.agents[:2]
    assert geometry(pair) is floor
    assert geometry(among(instance, instance.agents[:2])) is floor


def test_an_instance_with_other_agents_keys_as_one_built_anew():
    """``with_agents`` keeps the floor's hash, not the instance's: the sub-instance must key the
    pool and the memos exactly as the same instance built from scratch, and apart from the floor's."""
    from dataclasses import replace

    instance = load_instance(example("m2.toml"))
    for agents in (instance.agents[:1], instance.agents[1:3], instance.agents):
        sub = instance.with_agents(agents)
        fresh = replace(instance, agents=agents)
        assert sub == fresh and hash(sub) == hash(fresh)
    assert hash(instance.with_agents(instance.agents[:2])) != hash(instance)
    moved = replace(instance, agents=(replace(instance.agents[0], start=instance.agents[1].start),))
    assert hash(instance.with_agents(moved.agents)) == hash(moved)


def test_closeness_gets_a_tenth_of_its_effort_in_large_programs(monkeypatch):
    """Closeness is a courtesy among equally good plans; in a large program its conflicts are
    slow (4 ms each with 50 agents on random-32-32-10), so there it gets a tenth."""
    from mmapf_ql.solver import GroundedProgram
    from mmapf_ql.solver import program as solver

    program = GroundedProgram(load_instance(example("m2.toml")), ProgramKey())
    assert program._closeness() == solver.CLOSENESS_CONFLICTS
    monkeypatch.setattr(solver, "CLOSENESS_TRIPLES", program.triples - 1)
    assert program._closeness() == solver.CLOSENESS_CONFLICTS // 10
