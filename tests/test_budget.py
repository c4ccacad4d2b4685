"""A question's budget (issue 39): every search of a question shares it, the answer always
comes, and its record and words say what is proven. Asserted through proof flags and bounds,
never wall time."""

from __future__ import annotations

import json

import pytest

from conftest import LONG_SOLVE, RECORD_FIELDS, example, run_cli
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.request import SolveRequest
from mmapf_ql.formats import load_instance
from mmapf_ql.limits import DEFAULT_BUDGET, seconds
from mmapf_ql.query import parse_script
from mmapf_ql.query.generate import query_instances


@pytest.fixture(scope="module")
def bottleneck():
    """The floor whose proofs take a minute, and a plan of it found within two seconds."""
    instance = load_instance(LONG_SOLVE)
    found = Session(instance, options=SessionOptions(keep=False, time_limit=2, strategy="horizon")).solve(
        SolveRequest()
    )
    assert found.found and not found.proven
    return instance, found.plan


def test_the_default_budget_is_ten_seconds_a_question():
    assert SessionOptions().time_limit == DEFAULT_BUDGET == 10.0
    assert seconds("none") is None and seconds("0") is None and seconds("2.5") == 2.5
    for bad in ("-1", "soon", "nan", "1e99"):
        with pytest.raises(ValueError, match="a time limit is a number of seconds"):
            seconds(bad)


@pytest.mark.parametrize("strategy", ["horizon", "bounded", "native"])
def test_an_unproven_answer_states_its_bounds(bottleneck, strategy):
    """Within a budget too short for the proof, the answer still comes: its record is not
    optimal, says which parts are proven, and bounds the sum of costs from below by what every
    plan must cost; a plan found bounds it from above, and the words name the gap."""
    instance, plan = bottleneck
    engine = Session(instance, plan, SessionOptions(keep=False, time_limit=2, strategy=strategy))
    question = next(q for q in query_instances(plan) if q.type == "QW2")
    record = engine.explain(question).to_json()
    assert record["optimal"] is False
    assert list(record)[: len(RECORD_FIELDS)] == RECORD_FIELDS
    bounds, proven = record["bounds"], record["proven"]
    assert proven["optimal"] is False
    assert bounds["level"] == "sum_of_costs"
    assert bounds["lower"] >= sum(len(p.path) - 1 for p in plan) - 8 * 12  # a real bound, not 0
    if record["outcome"] == "alternative":
        assert proven["outcome"] is True
        assert bounds["upper"] == record["alternative"]["cost"]["sum_of_costs"] >= bounds["lower"]
        better = record["alternative"]["comparison"] == "better"
        assert proven["comparison"] is (better or bounds["lower"] >= plan.cost.sum_of_costs)
        assert "no plan has one below" in record["explanation"] or "least possible" in record["explanation"]
    else:
        assert record["outcome"] == "unknown" and proven["outcome"] is False


def test_a_proven_answer_has_no_bounds():
    instance = load_instance(example("scenario1.toml"))
    engine = Session(instance, options=SessionOptions(keep=False))
    record = engine.explain(parse_script("why does agent 2 wait at 8")[0].statement).to_json()
    assert record["optimal"] is True and "bounds" not in record and "proven" not in record


def test_a_budget_is_for_the_whole_question(bottleneck, monkeypatch):
    """The programs of one question share its budget: the hard program takes its share, and what
    it leaves is the counterfactuals' (the deadlines each solve gets are all before the
    question's end)."""
    from mmapf_ql.engine import strategy

    instance, plan = bottleneck
    engine = Session(instance, plan, SessionOptions(keep=False, time_limit=3, strategy="horizon"))
    deadlines = []
    solve = strategy.solve
    monkeypatch.setattr(strategy, "solve", lambda ctx, request: deadlines.append(ctx.deadline) or solve(ctx, request))
    question = next(q for q in query_instances(plan) if q.type == "QP2")
    engine.explain(question)
    assert deadlines and all(d is not None for d in deadlines)
    assert max(deadlines) - min(deadlines) <= 3.0  # one budget, not three


@pytest.mark.parametrize("value", ["-1", "soon", "nan"])
def test_a_bad_budget_on_the_command_line_is_refused(value):
    done = run_cli(
        "explain",
        str(example("scenario1.toml")),
        "-q",
        "why does agent 2 wait at 8",
        "--time-limit",
        value,
    )
    assert done.returncode == 2
    assert "a time limit is a number of seconds" in done.stderr and "Traceback" not in done.stderr


def test_a_script_lifts_the_budget_with_none(write):
    script = write(
        "lift.mmq",
        f'load "{example("scenario1.toml")}"\nset time-limit none\nshow state\nset time-limit 2.5\nshow state\n',
    )
    done = run_cli("run", str(script), "--json")
    assert done.returncode == 0, done.stderr
    shown = [r["text"] for r in map(json.loads, done.stdout.splitlines()) if r["command"] == "show state"]
    assert ["'time_limit': None" in shown[0], "'time_limit': 2.5" in shown[1]] == [True, True]


def test_a_bad_budget_in_a_script_is_a_syntax_error(write):
    script = write("bad.mmq", f'load "{example("scenario1.toml")}"\nset time-limit soon\n')
    done = run_cli("run", str(script))
    assert done.returncode == 2
    assert "set time-limit takes a number of seconds, or none" in done.stderr
