"""Minimal changes (SEMANTICS.md 6, "what would let agent a <event>", QM-<id>): the fewest
changes among removing an obstacle, making a slow edge normal and adding a station, under the
change budget; hand-made cases, and on small random floors against every single change tried
one by one on the plain encoding."""

from __future__ import annotations

import os
import sys

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import ROOT, example
from foils import reference, written_out
from mmapf_ql.check import check_plan
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.applies import keeps
from mmapf_ql.engine.whatif import apply
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.query import Query, parse_query, parse_statement, print_statement
from mmapf_ql.query.generate import foil_instances, query_instances
from mmapf_ql.query.semantic import problems
from mmapf_ql.vocabulary import QueryId

sys.path.insert(0, str(ROOT / "bench"))
from family_floors import family_floors
from generate import generate


def changed_floor(instance, record: dict):
    """The floor with the record's changes made, by the what-if changes they are."""
    for change in record["changes"]:
        instance = apply(instance, parse_query(change["text"]))
    return instance


def test_two_obstacles_to_remove_for_a_shortcut_through_the_wall():
    session = Session(load_instance(example("corridor.toml")), options=SessionOptions(keep=False))
    question = parse_query("what would let agent 1 have a plan shorter than 7")  # 7: through the corridor
    record = session.explain(question).to_json()
    assert record["type"] == "QM-QP1" and record["outcome"] == "changes" and record["optimal"]
    assert record["changes"] == [
        {"type": "WI2", "kind": "free", "text": "what if 6 were free", "place": 6},
        {"type": "WI2", "kind": "free", "text": "what if 11 were free", "place": 11},
    ]  # through 6 and 11 (sum of costs 10) rather than 7 and 12 (12): as few changes, a better plan
    assert record["alternative"]["comparison"] == "better" and record["alternative"]["cost"]["sum_of_costs"] == 10
    plan = session.explain(question).alternative.plan
    assert check_plan(changed_floor(session.instance, record), plan) == [] and plan.of(1).length < 7
    assert record["explanation"].startswith(
        "Agent 1 could have a plan shorter than 7 if the obstacle at 6 were removed and the obstacle at 11 were "
        "removed: 2 changes"
    )
    assert session.kept == () and session.instance is session.base  # it changes nothing
    record = session.explain(parse_query("what would let agent 2 have a plan shorter than 11")).to_json()
    assert record["outcome"] == "none-needed"  # agent 1 waits instead, at the same cost


def test_none_needed_and_none_found():
    session = Session(
        load_instance(example("scenario1.toml")), load_plan(example("scenario1-plan1.json")), SessionOptions(keep=False)
    )
    record = session.explain(parse_query("what would let agent 2 not wait at 8")).to_json()
    assert record["type"] == "QM-QW1" and record["outcome"] == "none-needed"
    assert record["changes"] == [] and record["alternative"]["comparison"] == "same"  # the paper's Plan 2
    assert record["explanation"].startswith("Nothing needs to change: the floor as it is lets agent 2 not wait at 8")
    record = session.explain(parse_query("what would let agent 1 visit 6")).to_json()  # it does
    assert record["outcome"] == "none-needed" and record["alternative"]["plan"]["1"] == [11, 7, 6, 5]
    record = session.explain(parse_query("what would let agent 1 visit 6 rather than 7")).to_json()
    assert record["outcome"] == "none-found" and record["alternative"] is None  # 7 is its waypoint
    assert "(the change budget is 3: 'set change-budget' raises it)" in record["explanation"]


def test_the_change_budget_bounds_the_search():
    assert print_statement(parse_statement("set change-budget 1")) == "set change-budget 1"
    floor = load_instance(example("corridor.toml"))
    question = parse_query("what would let agent 1 have a plan shorter than 7")  # two obstacles
    for budget, outcome, n in ((1, "none-found", 0), (2, "changes", 2)):
        session = Session(floor, options=SessionOptions(keep=False, change_budget=budget))
        record = session.explain(question).to_json()
        assert (record["outcome"], len(record["changes"])) == (outcome, n)
    assert (
        "No 1 change or fewer" in Session(floor, options=SessionOptions(change_budget=1)).explain(question).explanation
    )


def test_a_slow_edge_made_normal_and_a_station_added():
    m1 = load_instance(example("m1.toml"))
    session = Session(m1, load_plan(example("m1-plan.json")), SessionOptions(keep=False))
    now = session.current_plan().of(1).length
    record = session.explain(parse_query(f"what would let agent 1 have a plan shorter than {now}")).to_json()
    assert record["outcome"] == "changes", record["explanation"]
    kinds = {c["kind"] for c in record["changes"]}
    assert kinds <= {"free", "edge-mode", "add-station"}
    plan = session.explain(parse_query(f"what would let agent 1 have a plan shorter than {now}")).alternative.plan
    floor = changed_floor(m1, record)
    assert check_plan(floor, plan) == [] and plan.of(1).length < now
    assert plan.cost.key("soc") <= session.current_plan().cost.key("soc")
    assert any(c["kind"] == "edge-mode" and c["mode"] == "normal" for c in record["changes"]) or kinds - {"edge-mode"}


# ---- against every single change, tried one by one ------------------------------------------


def _single_changes(instance) -> list[Query]:
    out = [Query(QueryId.WI2, place=x) for x in sorted(instance.obstacles, key=str)]
    seen = set()
    for e in instance.edges:
        if e.slow and frozenset((e.src, e.dst)) not in seen:
            seen.add(frozenset((e.src, e.dst)))
            out.append(Query(QueryId.WI5, place=e.src, to=e.dst, what="normal"))
    if any(a.battery <= instance.horizon for a in instance.agents):
        out += [
            Query(QueryId.WI3, place=x)
            for x in instance.vertices
            if x not in instance.obstacles and x not in instance.charging
        ]
    return out


def _no_costlier(extra: str, current) -> str:
    key = current.cost.key("soc")
    return (
        extra + f" :- #sum {{ L,A : planLength(A,L) }} > {key[0]}."
        f" :- #sum {{ L,A : planLength(A,L) }} = {key[0]}, #count {{ A,T : charge(A,T) }} > {key[1]}."
    )


@settings(
    max_examples=int(os.environ.get("MINIMAL_EXAMPLES", 15)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    spec=family_floors(cols=(3, 4), obstacles=(1, 3), battery=(8, 14)),
    seed=st.integers(0, 10_000),
    rule=st.sampled_from(["leave", "stay"]),
    pick=st.integers(0, 10_000),
)
def test_the_fewest_changes_are_the_plain_encodings_on_every_single_change(spec, seed, rule, pick):
    try:
        instance = generate(spec, seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    session = Session(instance, options=SessionOptions(keep=False, time_limit=None, change_budget=1))
    current = session.current_plan()
    assume(current is not None)
    events = [q for q in [*query_instances(current), *foil_instances(current, instance)] if q.kind.event]
    events = [q for q in events if not problems(q, instance) and q.type not in ("QC4", "QW4")]
    assume(events)
    inner = events[pick % len(events)]
    record = session.explain(Query(QueryId.QM, inner.agent, inner=inner)).to_json()
    assert record["optimal"], record["explanation"]
    constraint = _no_costlier(written_out(inner, instance), current)
    if reference(instance, constraint, "soc") is not None:
        assert record["outcome"] == "none-needed", (inner, record["explanation"])
        return
    costs = []
    for change in _single_changes(instance):
        changed = apply(instance, change)
        found = reference(changed, constraint, "soc")
        if found is not None:
            costs.append(found)
    if not costs:
        assert record["outcome"] == "none-found", (inner, record["explanation"])
        return
    assert record["outcome"] == "changes" and len(record["changes"]) == 1, (inner, record)
    cost = record["alternative"]["cost"]
    assert [cost["sum_of_costs"], cost["charges"]] == min(costs), inner
    plan = session.explain(Query(QueryId.QM, inner.agent, inner=inner)).alternative.plan
    floor = changed_floor(instance, record)
    assert check_plan(floor, plan) == [] and keeps(inner, plan, floor)
