"""SEMANTICS.md 6's contrastive and foil questions (QN1-QN6, QR1-QR5, QF2): Algorithm 1 with the
family's relevance, hand-made answers in the docs' examples, and on small random floors under
both goal rules the session's answers (every strategy) against the plain encoding with the
foil's constraint written out, not taken from encodings/queries.lp."""

from __future__ import annotations

import os
import sys

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import ROOT, example
from foils import reference, written_out
from mmapf_ql import cbs
from mmapf_ql.check import check_plan
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.answer import agreement
from mmapf_ql.engine.applies import does_not_apply, keeps
from mmapf_ql.engine.request import SolveRequest, parts
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.model import NORMAL
from mmapf_ql.query import Query, parse_query
from mmapf_ql.query.generate import foil_instances
from mmapf_ql.query.semantic import problems
from mmapf_ql.vocabulary import Group, Outcome

sys.path.insert(0, str(ROOT / "bench"))
from family_floors import family_floors
from generate import FamilySpec, generate


def check_against_reference(session: Session, q: Query) -> None:
    answer = session.explain(q)
    assert answer.optimal, q
    objective = session.options.objective
    constraint = written_out(q, session.instance)
    hard = reference(session.instance, constraint, objective)
    assert (answer.outcome == Outcome.ALTERNATIVE) == (hard is not None), (q, answer.outcome)
    if hard is not None:
        assert list(answer.alternative.cost.key(objective)) == hard[:2], q
        assert check_plan(session.instance, answer.alternative.plan) == []
        assert keeps(q, answer.alternative.plan, session.instance)
        return
    relaxed = q.kind.relevant
    soft = reference(session.instance, constraint, objective, relaxed)
    found = [cf for cf in answer.counterfactuals if cf.program == "any-plan"]
    if soft is None:
        assert not found or found[0].plan is None, q
        return
    cf = found[0]
    assert list(session.options.penalty(cf.violations))[:1] == soft[:1], q
    assert list(cf.plan.cost.key(objective)) == soft[1:3], q


small_floors = family_floors()
STRATEGIES = ["auto", "horizon", "bounded"] + (["native"] if cbs.available() else [])


@settings(
    max_examples=int(os.environ.get("FOIL_EXAMPLES", 30)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(
    spec=small_floors,
    seed=st.integers(0, 10_000),
    rule=st.sampled_from(["leave", "stay"]),
    pick=st.integers(0, 10_000),
)
def test_foil_questions_answer_as_the_plain_encoding_with_the_constraint_written_out(spec, seed, rule, pick):
    try:
        instance = generate(spec, seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    first = Session(instance, options=SessionOptions(keep=False, time_limit=None))
    plan = first.current_plan()
    assume(plan is not None)
    questions = [q for q in foil_instances(plan, instance) if not problems(q, instance)]
    assume(questions)
    query = questions[pick % len(questions)]
    answers = {}
    for strategy in STRATEGIES:
        session = Session(instance, plan, SessionOptions(keep=False, time_limit=None, strategy=strategy))
        check_against_reference(session, query)
        answer = session.explain(query)
        answers[strategy] = agreement(answer, session.options.objective, session.options.penalty)
    assert len(set(answers.values())) == 1, (query, answers)


# ---- hand-made answers (the docs' examples) ------------------------------------------------


@pytest.fixture
def scenario1() -> Session:
    return Session(
        load_instance(example("scenario1.toml")),
        load_plan(example("scenario1-plan1.json")),
        SessionOptions(keep=False),
    )


def test_why_does_agent_1_visit_7_rather_than_6_on_scenario_1(scenario1):
    """7 is its waypoint: no plan avoids it; the fewest violations skip the waypoint."""
    record = scenario1.explain(parse_query("why does agent 1 visit 7 rather than 6")).to_json()
    assert record["type"] == "QR1" and record["outcome"] == "necessary"
    [cf] = [c for c in record["counterfactuals"] if c["program"] == "any-plan"][:1]
    assert [(v["constraint"], v["agents"], v["location"]) for v in cf["violations"]] == [("waypoint", [1], 7)]
    assert record["explanation"].startswith("Agent 1 visits 7 rather than 6 because")
    assert "would not visit its waypoint 7" in record["explanation"]


@pytest.mark.parametrize(
    "text,outcome,comparison,cost",
    [
        # Plan 1: agent 1 11 7 6 5, agent 2 8 8 7 6 2; horizon 4, waypoint 7 for both
        ("why does agent 2 wait at 8 at 0 rather than move to 7", "alternative", "same", 7),  # Plan 2
        ("why does not agent 2 visit 3", "alternative", "same", 7),
        ("why does not agent 1 wait at 6", "alternative", "worse", 8),
        ("why does not agent 1 visit 10", "necessary", None, None),  # too far within the horizon
        ("why does not agent 1 visit 11 at 2", "necessary", None, None),
        ("why does not agent 1 wait at 7 at 1", "necessary", None, None),  # agent 2 passes 7 then
        ("why does agent 1 move from 6 to 5 rather than to 2", "necessary", None, None),
        ("why does agent 2 arrive at 4 rather than at 3", "alternative", "same", 7),  # Plan 2
        ("why does agent 1 arrive at 3 rather than at 2", "necessary", None, None),
        ("why does not agent 1 follow 11 10 6 5", "necessary", None, None),  # its waypoint is 7
        ("why does not agent 1 follow 11 11 7 6 5", "alternative", "same", 7),  # Plan 2
        ("why does not agent 2 charge at 5", "necessary", None, None),  # no station anywhere
    ],
)
def test_scenario1_foils(scenario1, text, outcome, comparison, cost):
    record = scenario1.explain(parse_query(text)).to_json()
    assert (record["outcome"], record["optimal"]) == (outcome, True), record["explanation"]
    if outcome == "alternative":
        assert record["alternative"]["comparison"] == comparison
        assert record["alternative"]["cost"]["sum_of_costs"] == cost
    else:
        assert record["alternative"] is None and record["counterfactuals"]


def test_the_words_say_what_the_foil_costs(scenario1):
    answer = scenario1.explain(parse_query("why does not agent 1 wait at 6"))
    assert answer.explanation.startswith(
        "Agent 1 does not wait at 6 because the best plan that does costs 1 more (sum of costs 8 instead of 7)"
    )
    answer = scenario1.explain(parse_query("why does agent 1 visit 7 rather than 10"))
    assert answer.explanation.startswith("Agent 1 visits 7 rather than 10 because no plan can visit 10 rather than 7")
    answer = scenario1.explain(parse_query("why does agent 2 wait at 8 at 0 rather than move to 7"))
    assert "could move from 8 to 7 at step 0 with a plan as good as the current one" in answer.explanation
    m1 = Session(load_instance(example("m1.toml")), load_plan(example("m1-plan.json")), SessionOptions(keep=False))
    answer = m1.explain(parse_query("why does agent 2 move from 30 to 29 rather than to 20"))
    assert answer.explanation.startswith(
        "Agent 2 moves from 30 to 29 rather than to 20 because with the move to 20 the best plan costs 2 more "
        "(sum of costs 33 instead of 31)"
    )
    answer = m1.explain(parse_query("why does not agent 1 charge at 14"))
    assert "the best plan that does costs 1 more charge (charges 3 instead of 2)" in answer.explanation


def test_the_foil_families_relax_as_semantics_section_6_says():
    by_type = {t: parse_query(text).kind.relevant for t, text in FAMILY_SAMPLES.items()}
    wait = {Group.COLLISION, Group.OBSTACLE, Group.WAYPOINT}
    charge = {Group.BATTERY, Group.GOAL, Group.OBSTACLE, Group.WAYPOINT}
    assert by_type["QN3"] == by_type["QN4"] == wait
    assert by_type["QN5"] == by_type["QR4"] == charge
    assert all(by_type[t] == set(Group) for t in ("QN1", "QN2", "QN6", "QR1", "QR2", "QR3", "QR5", "QF2"))


FAMILY_SAMPLES = {
    "QN1": "why does not agent 1 visit 9",
    "QN2": "why does not agent 1 visit 9 at 2",
    "QN3": "why does not agent 1 wait at 9",
    "QN4": "why does not agent 1 wait at 9 at 2",
    "QN5": "why does not agent 1 charge at 9",
    "QN6": "why does not agent 1 move from 9 to 10",
    "QR1": "why does agent 1 visit 9 rather than 10",
    "QR2": "why does agent 1 move from 9 to 10 rather than to 5",
    "QR3": "why does agent 1 wait at 9 at 2 rather than move to 10",
    "QR4": "why does agent 1 charge at 9 rather than at 10",
    "QR5": "why does agent 1 arrive at 9 rather than at 7",
    "QF2": "why does not agent 1 follow 11 7",
}


def test_a_foil_question_that_the_current_plan_answers_is_its_own_alternative(scenario1):
    """Agent 1 does visit 6: the current plan keeps the constraint and is optimal."""
    query = parse_query("why does not agent 1 visit 6")
    assert does_not_apply(query, scenario1.current_plan()) == "agent 1 visits 6 in the current plan"
    scenario1.prepare()  # Π's optimum: the given plan is proven optimal
    answer = scenario1.explain(query)
    assert answer.outcome == "alternative" and answer.alternative.plan == scenario1.current_plan()
    assert answer.stats.calls == 0


def test_qr3_on_a_normal_edge_is_the_native_cores_at(scenario1):
    instance = scenario1.instance
    q = parse_query("why does agent 2 wait at 8 at 0 rather than move to 7")
    assert instance.edge_modes[(8, 7)] == NORMAL
    assert [(p.part, p.args) for p in parts(q, instance)] == [("at", (2, 8, 0)), ("at", (2, 7, 1))]
    slow = load_instance(example("m1.toml"))
    q = parse_query("why does agent 1 wait at 3 at 2 rather than move to 4")
    assert [p.part for p in parts(q, slow)] == ["at", "move_at"]
    assert cbs.supports(instance, [("at", (2, 8, 0)), ("visit", (1, 6)), ("follow", (1, 11, 7))]) == cbs.available()
    assert cbs.supports(instance, [("wait", (1, 6))]) == cbs.available()  # QN3's template (stop 44)
    assert not cbs.supports(instance, [("charge_at", (1, 6))])  # the core has no charge_at template


def test_keeping_a_foil_constraint_builds_on_it():
    """With keep on, an alternative's constraint is kept (Π² = Π¹ + the foil)."""
    session = Session(load_instance(example("scenario1.toml")), load_plan(example("scenario1-plan1.json")))
    answer = session.explain(parse_query("why does not agent 1 wait at 6"))
    assert answer.outcome == "alternative" and (2, 6) in set(session.current_plan().waits(1))
    assert [q.type for q in session.kept] == ["QN3"]
    again = session.explain(parse_query("why does agent 1 wait at 6"))
    assert again.outcome == "necessary"  # the kept foil forces it
    session.undo()
    assert session.kept == () and not list(session.current_plan().waits(1))


def test_the_structural_check_knows_forced_places(scenario1):
    """A foil path off its start, or with a step no edge makes, is proven impossible without a search."""
    for text in ("why does not agent 1 follow 10 6 5", "why does not agent 1 follow 11 5"):
        answer = scenario1.explain(parse_query(text))
        assert answer.outcome == "necessary" and answer.stats.calls >= 1
        hard = scenario1.solve(SolveRequest(parts=parts(parse_query(text), scenario1.instance)))
        assert hard.status == "unsatisfiable" and hard.models == 0


@pytest.mark.parametrize("rule", ["leave", "stay"])
def test_every_foil_type_on_small_floors_against_the_plain_encoding(rule):
    """Every question foil_instances asks on a few small floors, each type at least once."""
    covered = set()
    spec = FamilySpec(rows=3, cols=4, agents=2, obstacles=1, stations=2, slow_edges=2, waypoints=1, battery=4, slack=3)
    for seed in range(4):  # batteries that force charges, so that QN5 and QR4 have stations to name
        try:
            instance = generate(spec, seed).with_at_goal(rule)
        except ValueError:
            continue
        session = Session(instance, options=SessionOptions(keep=False, time_limit=None))
        plan = session.current_plan()
        if plan is None:
            continue
        for query in foil_instances(plan, instance):
            if not problems(query, instance):
                check_against_reference(session, query)
                covered.add(query.type)
    assert covered == set(FAMILY_SAMPLES), covered
