"""Cost-bounded programs (engine/bounded.py) give the horizon program's optima, level by level."""

from __future__ import annotations

from dataclasses import replace

import pytest

from conftest import example
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.session import part
from mmapf_ql.formats import load_instance
from mmapf_ql.query import parse_script


class HorizonOnly(Session):
    bounded = False


@pytest.fixture(scope="module")
def roomy():
    """M1 with a generous horizon: the case bounded programs are for."""
    return replace(load_instance(example("m1.toml")), horizon=25)


@pytest.mark.parametrize("objective", ["soc", "makespan"])
def test_same_optimum_as_the_horizon_program(roomy, objective):
    options = SessionOptions(objective=objective, keep=False)
    fast, plain = Session(roomy, options=options), HorizonOnly(roomy, options=options)
    # every optimised level agrees; a level the objective leaves free (soc under makespan) may not
    assert fast.current_plan().cost.key(objective) == plain.current_plan().cost.key(objective)
    for text in ["why does agent 1 move from 25 to 26", "why does agent 2 visit 7",
                 "why does agent 1 visit 5 at 4"]:
        query = parse_script(text)[0].statement
        a, b = (s.solve(frozenset(), [part(query)]) for s in (fast, plain))
        assert (a.status, a.cost) == (b.status, b.cost), text


def test_a_worse_alternative_climbs_the_bound(roomy):
    session = Session(roomy, options=SessionOptions(keep=False))
    session.current_plan()
    answer = session.explain(parse_script("why does agent 1 move from 25 to 26")[0].statement)
    assert answer.outcome == "alternative" and answer.alternative.comparison == "worse"
    bounded = [p for p in session.pool.programs(roomy) if p.key.lengths]
    assert len(bounded) >= 2  # the bound climbed: a program proven empty, then a larger one
