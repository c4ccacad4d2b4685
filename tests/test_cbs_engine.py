"""The engine with the native core's relaxed programs: a session under ``strategy native``
answers necessary questions (their counterfactuals, Π_w) as one under ``strategy horizon`` does
(``agreement``: the outcome, and per counterfactual program the penalty and the plan's cost),
proven as that one is, and the core is what answered them."""

from __future__ import annotations

import sys

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import ROOT
from mmapf_ql import cbs

pytestmark = pytest.mark.skipif(not cbs.available(), reason="the native core (mmapf_cbs) is not installed")


def _sessions(instance):
    from mmapf_ql.engine import Session, SessionOptions

    return {
        s: Session(instance, options=SessionOptions(keep=False, strategy=s, time_limit=None))
        for s in ("horizon", "native")
    }


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    spec=st.tuples(  # FamilySpec: rows, cols, agents, obstacles, stations, slow edges, waypoints, battery, slack
        st.integers(3, 4),
        st.integers(3, 4),
        st.integers(2, 3),
        st.integers(0, 2),
        st.integers(0, 1),
        st.integers(0, 2),
        st.integers(0, 1),
        st.integers(5, 12),
        st.integers(1, 3),
    ),
    seed=st.integers(0, 10_000),
    rule=st.sampled_from(["leave", "stay"]),
    picks=st.lists(st.integers(0, 10_000), min_size=3, max_size=3),
)
def test_the_native_core_answers_necessary_questions_as_the_horizon_program(spec, seed, rule, picks):
    """The counterfactuals of necessary answers come from the core (its relaxed programs), with
    the horizon program's penalty and plan cost (``agreement``), proven as it is proven."""
    from mmapf_ql.engine import native

    sys.path.insert(0, str(ROOT / "bench"))
    from generate import FamilySpec, generate

    try:
        instance = generate(FamilySpec(*spec), seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    calls = []
    real = native.solve_relaxed
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(native, "solve_relaxed", lambda *a, **k: calls.append(1) or real(*a, **k))
        _compare(instance, picks, calls)


def _compare(instance, picks, calls) -> None:
    from mmapf_ql.engine.answer import agreement
    from mmapf_ql.engine.request import SolveRequest
    from mmapf_ql.query.generate import query_instances

    engines = _sessions(instance)
    optimum = {s: e.solve(SolveRequest()) for s, e in engines.items()}
    assert optimum["horizon"].status == optimum["native"].status
    if not optimum["horizon"].found:
        from mmapf_ql.query import parse_script

        qu = parse_script("why does the instance have no solution")[0].statement
        questions = [qu]
    else:
        plan = optimum["horizon"].plan
        every = list(query_instances(plan))
        questions = [every[p % len(every)] for p in picks]
        for e in engines.values():
            e.use_plan(plan)
    necessary = 0
    for q in questions:
        answers = {}
        for s, e in engines.items():
            answer = e.explain(q)
            answers[s] = (agreement(answer, e.options.objective, e.options.penalty), answer.optimal)
        assert answers["horizon"] == answers["native"], q
        necessary += answers["horizon"][0][0] in ("necessary", "no solution")
    assert not necessary or calls  # the core answered the relaxed programs
