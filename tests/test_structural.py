"""Structural answers (docs/decisions.md, "Answers before any search"): questions whose answer
follows from the floor and the agent alone. Each row of the table is one test here: the hard
program Π_h is proven to have no plan (or the current plan is its optimum) without solving it."""

from __future__ import annotations

import pytest

from conftest import example
from mmapf_ql.engine import Session, SessionOptions, native
from mmapf_ql.engine.bounded import hard
from mmapf_ql.engine.request import part
from mmapf_ql.formats import load_instance
from mmapf_ql.query import parse_script
from mmapf_ql.solver import GroundedProgram


@pytest.fixture
def hard_solves(monkeypatch):
    """The hard programs solved during a test (clingo's and the native core's)."""
    solved: list[str] = []
    solve = GroundedProgram.solve

    def counted(self, parts=(), *args):
        if not self.key.relaxed and self.key.fixed is None:
            solved.append("clingo")
        return solve(self, parts, *args)

    monkeypatch.setattr(GroundedProgram, "solve", counted)
    native_solve = native.solve
    monkeypatch.setattr(native, "solve", lambda *a, **k: solved.append("native") or native_solve(*a, **k))
    return solved


def ask(instance_file: str, text: str, strategy: str = "auto"):
    instance = load_instance(example(instance_file))
    plan = Session(instance).current_plan()  # the optimum: Π is solved here, before the question
    engine = Session(instance, plan, SessionOptions(keep=False, strategy=strategy))
    query = parse_script(text)[0].statement
    return engine, query


ROWS = [
    ("scenario1.toml", "why does agent 1 visit 11", "its start: every plan starts there"),
    ("scenario1.toml", "why does agent 1 visit 11 at 0", "its start at time 0"),
    ("scenario1.toml", "why does agent 1 visit 5", "its goal: every plan ends there"),
    ("scenario1.toml", "why does agent 2 visit 7", "its waypoint"),
    ("scenario1.toml", "why does not agent 1 have a plan shorter than 3", "shorter than its shortest tour (3)"),
    ("m1.toml", "why does not agent 1 charge less than 1 time", "its battery forces a charge on every tour"),
    ("m1.toml", "why does agent 1 charge at 17", "the one station its battery can reach in time"),
]


@pytest.mark.parametrize("instance_file, text, why", ROWS, ids=[r[2] for r in ROWS])
@pytest.mark.parametrize("strategy", ["horizon", "native"])
def test_a_question_whose_answer_is_structural_solves_no_hard_program(instance_file, text, why, strategy, hard_solves):
    engine, query = ask(instance_file, text, strategy)
    hard_solves.clear()
    assert hard.stuck(engine.context(), [*engine.kept_parts(), part(query)]) is not None, why
    answer = engine.explain(query)
    assert answer.outcome == "necessary" and answer.optimal, why
    assert hard_solves == [], why


@pytest.mark.parametrize("strategy", ["horizon", "native"])
def test_a_question_the_optimal_current_plan_answers_is_answered_by_it(strategy, hard_solves):
    """ "Why does agent 2 wait at 7" about an optimal plan in which it never waits at 7: the
    current plan keeps the question's constraint and nothing is cheaper, so it is the
    alternative, as good, proven, without a search."""
    engine = Session(load_instance(example("scenario1.toml")), options=SessionOptions(keep=False, strategy=strategy))
    engine.current_plan()  # Π's proven optimum
    query = parse_script("why does agent 2 wait at 7")[0].statement
    hard_solves.clear()
    assert engine.current_optimal()
    answer = engine.explain(query)
    assert (answer.outcome, answer.alternative.comparison, answer.optimal) == ("alternative", "same", True)
    assert answer.alternative.plan == engine.current_plan() and answer.stats.calls == 0
    assert "the current plan is the alternative" in answer.explanation
    assert hard_solves == []


def test_a_given_plan_that_is_not_known_optimal_is_searched(hard_solves):
    """The same question about a plan not known to be optimal is answered by a search: a better
    plan might keep the constraint."""
    instance = load_instance(example("scenario1.toml"))
    from mmapf_ql.formats.plans import load_plan

    plan = load_plan(example("scenario1-plan1.json"), instance)
    engine = Session(instance, plan, SessionOptions(keep=False, strategy="horizon"))
    assert not engine.current_optimal()
    answer = engine.explain(parse_script("why does agent 1 wait at 7")[0].statement)
    assert answer.outcome == "alternative" and hard_solves
