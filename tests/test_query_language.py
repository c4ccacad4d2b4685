"""The query language: every type and variation, round trips, friendly errors, junk."""

from __future__ import annotations

import contextlib
import json
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.lark import from_lark

from conftest import example, run_cli
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.query import (
    Accept,
    Assume,
    Load,
    Query,
    SetOption,
    Show,
    Undo,
    UsePlan,
    parse_query,
    parse_script,
    parse_statement,
    print_query,
    print_statement,
)
from mmapf_ql.query.parser import QuerySyntaxError, line_parser
from mmapf_ql.query.semantic import QueryError, check_query, problems
from mmapf_ql.query.types import QUERY_TYPES

Q = Query
TABLE = [
    # one sentence per type and per variation the issue names
    ("why does agent 2 wait at 8 at 3", Q("QW2", 2, 8, time=3)),
    ("why does robot 2 wait at cell 8?", Q("QW1", 2, 8)),
    ("why does agent 2 wait at 8 at time 3 for 2 steps", Q("QW3", 2, 8, time=3, count=2)),
    ("why does not agent 2 wait at 8 at 3 for less than 2 steps", Q("QW4", 2, 8, time=3, count=2)),
    ("why doesn't agent 2 wait at 8 at 3 for less than 2 steps", Q("QW4", 2, 8, time=3, count=2)),
    ("why does agent 1 charge at 14", Q("QC1", 1, 14)),
    ("why does agent 1 charge at time 5", Q("QC2", 1, time=5)),
    ("why does agent 1 charge at 14 at 5", Q("QC3", 1, 14, time=5)),
    ("why doesn't agent 2 charge less than 2 times", Q("QC4", 2, count=2)),
    ("why doesn't agent 1 have a plan shorter than 22", Q("QP1", 1, count=22)),
    ("why doesn't agent 1 have a plan whose length is less than 22", Q("QP1", 1, count=22)),
    ("why does not robot 1 follow a shorter plan whose length is smaller than 22", Q("QP1", 1, count=22)),
    ("why does agent 1 visit 55", Q("QP2", 1, 55)),
    ("why does agent 1 visit 55 at 7", Q("QP3", 1, 55, time=7)),
    ("why does agent 1 move from 4 to 14", Q("QP4", 1, 4, 14)),
    ("why does agent 1 move from 4 to 14 at 5", Q("QP5", 1, 4, 14, time=5)),
    ("why does the instance have no solution", Q("QU")),
    ("why is there no solution", Q("QU")),
    ("why doesn't the instance have a solution", Q("QU")),
    ("why does not the instance have a solution?", Q("QU")),
    # variations: case, ?, robot, cell/location/vertex, at/at time/at step/at time step, 1 step/time
    ("WHY DOES ROBOT 2 WAIT AT 8 AT 3?", Q("QW2", 2, 8, time=3)),
    ("Why does Agent 2 wait at location 8 at step 3", Q("QW2", 2, 8, time=3)),
    ("why does agent 2 wait at vertex 8 at time step 3 for 1 step", Q("QW3", 2, 8, time=3, count=1)),
    ("why doesn’t agent 2 charge less than 1 time", Q("QC4", 2, count=1)),
    ("why does agent 1 charge at cell 14 at time 5", Q("QC3", 1, 14, time=5)),
    ("why does agent 1 charge at step 5", Q("QC2", 1, time=5)),
    ("why does robot 1 move from cell 4 to location 14 at time step 5", Q("QP5", 1, 4, 14, time=5)),
    ("why does agent 1 visit vertex 55 at step 7 ?", Q("QP3", 1, 55, time=7)),
    # the negation after the agent, "fewer", a station, "plan" for "solution"
    ("why does agent 2 not wait at 8 at 3 for fewer than 2 steps", Q("QW4", 2, 8, time=3, count=2)),
    ("why does robot 2 not charge fewer than 2 times?", Q("QC4", 2, count=2)),
    ("why does agent 1 not have a plan shorter than 22", Q("QP1", 1, count=22)),
    ("why does agent 1 not follow a plan whose length is less than 22", Q("QP1", 1, count=22)),
    ("why does agent 1 charge at station 14 at time 5", Q("QC3", 1, 14, time=5)),
    ("why does the instance not have a solution", Q("QU")),
    ("why is there no plan", Q("QU")),
    ("why did robot 2 wait at cell 8?", Q("QW1", 2, 8)),
    ("why didn't agent 2 charge less than 2 times", Q("QC4", 2, count=2)),
    ("why did agent 1 not have a plan shorter than 22", Q("QP1", 1, count=22)),
    ("why does agent 2 wait at 8 at timestep 3 for 2 time steps", Q("QW3", 2, 8, time=3, count=2)),
    ("why does the instance have no plan?", Q("QU")),
    # verbs: "have to", "need to", "stay", "go", "travel", "pass through", "go through"
    ("why does robot 2 have to wait at cell 8?", Q("QW1", 2, 8)),
    ("why did agent 2 stay at 8 at 3 for 2 steps", Q("QW3", 2, 8, time=3, count=2)),
    ("why does agent 1 need to charge at 14 at 5", Q("QC3", 1, 14, time=5)),
    ("why does agent 1 go from 4 to 14", Q("QP4", 1, 4, 14)),
    ("why does robot 1 have to travel from 4 to 14 at time 5", Q("QP5", 1, 4, 14, time=5)),
    ("why does agent 1 pass through cell 55", Q("QP2", 1, 55)),
    ("why does agent 1 go through 55 at step 7", Q("QP3", 1, 55, time=7)),
    # "must", "the robot", "why is agent 2 waiting" (and "charging", "visiting", "moving", "was")
    ("why must robot 2 wait at cell 8?", Q("QW1", 2, 8)),
    ("why does the robot 2 wait at 8 at 3", Q("QW2", 2, 8, time=3)),
    ("why doesn't the agent 2 charge less than 2 times", Q("QC4", 2, count=2)),
    ("why is robot 2 waiting at 8 at 3 for 2 steps", Q("QW3", 2, 8, time=3, count=2)),
    ("why was agent 2 staying at cell 8", Q("QW1", 2, 8)),
    ("why is agent 1 charging at time 5", Q("QC2", 1, time=5)),
    ("why must the agent 1 charge at 14 at 5", Q("QC3", 1, 14, time=5)),
    ("why is agent 1 passing through 55 at step 7", Q("QP3", 1, 55, time=7)),
    ("why is agent 1 visiting 55", Q("QP2", 1, 55)),
    ("why was robot 1 going from 4 to 14", Q("QP4", 1, 4, 14)),
    ("why is agent 1 travelling from cell 4 to cell 14 at time 5", Q("QP5", 1, 4, 14, time=5)),
    ("why was there no solution", Q("QU")),
    # the paper's own phrasing
    ("Why does Robot 2 wait at Cell 8 (at any time)?", Q("QW1", 2, 8)),
    ("why does robot 1 move from cell 4 to cell 14 at any time", Q("QP4", 1, 4, 14)),
    ("Why does Agent 1 charge at location 14 (at any time)?", Q("QC1", 1, 14)),
    # names: numbers or ASP constants
    ("why does agent r1 visit dock_a", Q("QP2", "r1", "dock_a")),
    ("why does robot picker2 move from dock_a to aisle_3", Q("QP4", "picker2", "dock_a", "aisle_3")),
    # ---- SEMANTICS.md 6: what did not happen (QN1-QN6) ------------------------------------
    ("why does not agent 1 visit 9", Q("QN1", 1, 9)),
    ("why doesn't robot 1 visit 9", Q("QN1", 1, 9)),
    ("why didn't agent 1 visit cell 9?", Q("QN1", 1, 9)),
    ("why does agent 1 not pass through 9", Q("QN1", 1, 9)),
    ("why did the robot 1 not visit 9 at any time", Q("QN1", 1, 9)),
    ("why does not agent 1 visit 9 at 4", Q("QN2", 1, 9, time=4)),
    ("why doesn't robot 1 visit location 9 at time step 4", Q("QN2", 1, 9, time=4)),
    ("why does not agent 2 wait at 8", Q("QN3", 2, 8)),
    ("why didn't robot 2 stay at cell 8?", Q("QN3", 2, 8)),
    ("why does not agent 2 wait at 8 at 3", Q("QN4", 2, 8, time=3)),
    ("why does agent 2 not wait at 8 at time 3", Q("QN4", 2, 8, time=3)),
    ("why does not agent 1 charge at 14", Q("QN5", 1, 14)),
    ("why doesn't robot 1 charge at station 14", Q("QN5", 1, 14)),
    ("why does not agent 1 move from 4 to 14", Q("QN6", 1, 4, 14)),
    ("why didn't robot 1 go from cell 4 to cell 14", Q("QN6", 1, 4, 14)),
    # ---- rather than, instead of (QR1-QR5) ------------------------------------------------
    ("why does agent 2 visit 7 rather than 9", Q("QR1", 2, 7, foil=9)),
    ("why does robot 2 visit cell 7 instead of cell 9?", Q("QR1", 2, 7, foil=9)),
    ("why did agent 2 pass through 7 rather than visit 9", Q("QR1", 2, 7, foil=9)),
    ("why is agent 2 visiting 7 instead of 9", Q("QR1", 2, 7, foil=9)),
    ("why does agent 1 move from 4 to 5 rather than to 6", Q("QR2", 1, 4, 5, foil=6)),
    ("why does robot 1 go from 4 to 5 instead of 6", Q("QR2", 1, 4, 5, foil=6)),
    ("why does agent 2 wait at 8 at 3 rather than move to 9", Q("QR3", 2, 8, time=3, foil=9)),
    ("why did robot 2 stay at cell 8 at time 3 instead of moving to 9", Q("QR3", 2, 8, time=3, foil=9)),
    ("why does agent 1 charge at 14 rather than at 9", Q("QR4", 1, 14, foil=9)),
    ("why does robot 1 charge at station 14 instead of 9", Q("QR4", 1, 14, foil=9)),
    ("why does agent 1 arrive at 12 rather than at 10", Q("QR5", 1, count=12, foil=10)),
    ("why did robot 1 arrive at time 12 instead of at time 10?", Q("QR5", 1, count=12, foil=10)),
    ("why is agent 1 arriving at step 12 rather than 10", Q("QR5", 1, count=12, foil=10)),
    # ---- a foil plan, a foil path (QF1, QF2) ----------------------------------------------
    ('why not plan "mine.json"', Q("QF1", file="mine.json")),
    ('Why not the plan "plans/a b.txt"?', Q("QF1", file="plans/a b.txt")),
    ("why does not agent 1 follow 11 7 6", Q("QF2", 1, path=(11, 7, 6))),
    ("why doesn't robot 1 follow 11, 7, cell 6", Q("QF2", 1, path=(11, 7, 6))),
    ("why did agent r1 not follow dock_a aisle", Q("QF2", "r1", path=("dock_a", "aisle"))),
    # ---- what if (WI1-WI8) ----------------------------------------------------------------
    ("what if 9 were blocked", Q("WI1", place=9)),
    ("what if cell 9 were blocked?", Q("WI1", place=9)),
    ("What would happen if cell 9 was blocked", Q("WI1", place=9)),
    ("what if the cell 9 is an obstacle", Q("WI1", place=9)),
    ("what if 9 were free", Q("WI2", place=9)),
    ("what would happen if location 9 was free?", Q("WI2", place=9)),
    ("what if there were a station at 5", Q("WI3", place=5)),
    ("what if there was a charger at cell 5", Q("WI3", place=5)),
    ("what if 5 were a charging station", Q("WI3", place=5)),
    ("what if there were no station at 5", Q("WI4", place=5)),
    ("what would happen if there was no charger at 5", Q("WI4", place=5)),
    ("what if the edge from 4 to 5 were slow", Q("WI5", place=4, to=5, what="slow")),
    ("what if the edge from cell 4 to cell 5 was normal", Q("WI5", place=4, to=5, what="normal")),
    ("what if agent 2 started at 5", Q("WI6", 2, 5, what="start")),
    ("what if robot 2 had its goal at 5", Q("WI6", 2, 5, what="goal")),
    ("what if agent 2 had battery 5", Q("WI6", 2, count=5, what="battery")),
    ("what if agent 2 had a battery of 5", Q("WI6", 2, count=5, what="battery")),
    ("what if agent 2 had waypoint 5", Q("WI6", 2, 5, what="waypoint")),
    ("what if agent 2 had a waypoint at cell 5", Q("WI6", 2, 5, what="waypoint")),
    ("what if agent 2 had no waypoint 5", Q("WI6", 2, 5, what="no-waypoint")),
    ("what if agent 2 were not there", Q("WI7", 2)),
    ("what would happen if robot 2 was not there?", Q("WI7", 2)),
    ("what if the horizon were 20", Q("WI8", count=20)),
    ("what if the horizon was 20", Q("WI8", count=20)),
    # ---- the fewest changes (QM-<inner>) --------------------------------------------------
    ("what would let agent 2 not wait at 8", Q("QM", 2, inner=Q("QW1", 2, 8))),
    ("what would let robot 2 not stay at cell 8 at 3", Q("QM", 2, inner=Q("QW2", 2, 8, time=3))),
    ("what would let agent 1 visit 9", Q("QM", 1, inner=Q("QN1", 1, 9))),
    ("what would let agent 1 not visit 9 at 4", Q("QM", 1, inner=Q("QP3", 1, 9, time=4))),
    ("what would let agent 1 have a plan shorter than 12", Q("QM", 1, inner=Q("QP1", 1, count=12))),
    ("what would let agent 1 not charge at time 5", Q("QM", 1, inner=Q("QC2", 1, time=5))),
    ("what would let agent 1 charge less than 2 times", Q("QM", 1, inner=Q("QC4", 1, count=2))),
    ("what would let agent 1 visit 9 rather than 7", Q("QM", 1, inner=Q("QR1", 1, 7, foil=9))),
    ("what would let agent 1 visit 9 instead of 7", Q("QM", 1, inner=Q("QR1", 1, 7, foil=9))),
    ("what would let agent 1 move from 4 to 5 at 3", Q("QM", 1, inner=Q("QR3", 1, 4, time=3, foil=5))),
    ("what would let agent 1 arrive at 10 rather than at 12", Q("QM", 1, inner=Q("QR5", 1, count=12, foil=10))),
    ("what would let agent 1 follow 11 7 6", Q("QM", 1, inner=Q("QF2", 1, path=(11, 7, 6)))),
]


@pytest.mark.parametrize("text,expected", TABLE, ids=[t for t, _ in TABLE])
def test_sentence_parses_to_ast(text, expected):
    assert parse_query(text) == expected


@pytest.mark.parametrize("text,expected", TABLE, ids=[t for t, _ in TABLE])
def test_canonical_round_trip(text, expected):
    canonical = print_query(parse_query(text))
    assert parse_query(canonical) == expected
    assert print_query(parse_query(canonical)) == canonical
    assert canonical == canonical.lower() and "robot" not in canonical and "cell" not in canonical


def test_every_type_is_covered():
    assert {q.type for _, q in TABLE} == set(QUERY_TYPES)
    assert {q.inner.type for _, q in TABLE if q.inner} >= {"QW1", "QN1", "QR1", "QR5", "QF2"}


def test_spans():
    q = parse_query("  why does agent 2 wait at 8 ?", line=7)
    assert (q.span.line, q.span.column, q.span.end_column) == (7, 3, 31)


COMMANDS = [
    ('load "warehouses/m1.toml"', Load("warehouses/m1.toml")),
    ('plan "plan1.json"', UsePlan("plan1.json")),
    ("assume why does agent 2 wait at 8", Assume(Q("QW1", 2, 8))),
    ("accept", Accept()),
    ("UNDO", Undo()),
    ("show plan", Show("plan")),
    ("show assumptions", Show("assumptions")),
    ("set time-limit 10", SetOption("time-limit", 10.0)),
    ("set objective makespan", SetOption("objective", "makespan")),
    ("set weight collision 2", SetOption("weight", 2, "collision")),
    ("set ties 5", SetOption("ties", 5)),
]


@pytest.mark.parametrize("text,expected", COMMANDS, ids=[t for t, _ in COMMANDS])
def test_commands(text, expected):
    assert parse_statement(text) == expected
    assert parse_statement(print_statement(expected)) == expected


SLIPS = [  # text, message fragment, column
    ("why does agent wait at 8", "expected an agent id after 'agent'", 16),
    ("why does robot charge at 3", "expected an agent id after 'robot'", 16),
    ("why does agent 2 wait in 8", "say 'at', not 'in'", 23),
    ("why does agent 2 wait at 8 at 3 for two steps", "write numbers as digits: 'two'", 37),
    ("why doesn't agent 2 charge less than two times", "write numbers as digits: 'two'", 38),
    ("why does agent 2 wait at 8 at time three", "'three' should be 3", 36),
    ("why is agent 2 waiting in 8", "say 'at', not 'in'", 24),
    ("why does agent 2 have to wait on 8", "say 'at', not 'on'", 31),
    ("why is agent 2 wait at 8", "expected 'arriving' or 'charging' or 'moving' or 'visiting' or 'waiting'", 16),
    ("why does the robot wait at 8", "expected an agent id after 'robot'", 20),
    ("why does agent 2 wait at 8 please", "unexpected 'please' after a complete question", 28),
    ("why is there no solution now", "unexpected 'now' after a complete question", 26),
    ("why does agent 2 wait at 8 at time", "expected a time after 'at time'", 35),
    ("why does agent 2 wait at Dock", "start with a lower-case letter", 26),
    ("set weight bogus 2", "set weight needs a constraint", 12),
    ("set objective fastest", "set objective takes one of: soc, makespan", 15),
    ("load m1.toml", "expected a quoted path", 6),
    ('plan "m1-plan.json"(', "unexpected '('; expected the end of the line", 20),  # found by test_fuzz
    # SEMANTICS.md 6's phrasings
    ("why does agent 2 visit 7 rather then 9", "say 'rather than', not 'rather then'", 33),
    ("why does agent 2 visit 7 rather 9", "expected 'than' after 'rather'", 33),
    ("why does agent 2 visit 7 instead 9", "expected 'of' after 'instead'", 34),
    ("what if 9 blocked", "say 'were blocked'", 11),
    ("what if robot were not there", "expected an agent id after 'robot'", 15),
    ("what if 9 were blocked now", "unexpected 'now' after a complete question", 24),
    ("assume what if 9 were blocked", "a what-if change is kept by itself", 8),
    ("why not plan mine.json", "expected a quoted path", 14),
    ("what if the edge from 4 to 5 were fast", "unexpected 'fast'; expected", 35),
]


@pytest.mark.parametrize("text,message,column", SLIPS, ids=[t for t, *_ in SLIPS])
def test_friendly_errors(text, message, column):
    with pytest.raises(QuerySyntaxError) as err:
        parse_statement(text, line=4, file="s.mmq")
    assert message in err.value.message
    assert (err.value.file, err.value.line, err.value.column) == ("s.mmq", 4, column)
    assert "^" in err.value.context and text in err.value.context


FIXES = [  # a slip, and the line its quick fix makes
    ("why does agent 2 visit 7 rather then 9", "why does agent 2 visit 7 rather than 9"),
    ("why does agent 2 visit 7 rather 9", "why does agent 2 visit 7 rather than 9"),
    ("why does agent 2 visit 7 instead 9", "why does agent 2 visit 7 instead of 9"),
    ("what if 9 blocked", "what if 9 were blocked"),
    ("what if cell 9 free", "what if cell 9 were free"),
    ("why does agent 2 visit 7 rather than Dock", "why does agent 2 visit 7 rather than dock"),
]


@pytest.mark.parametrize("text,fixed", FIXES, ids=[t for t, _ in FIXES])
def test_the_new_slips_have_quick_fixes_that_parse(text, fixed):
    with pytest.raises(QuerySyntaxError) as err:
        parse_statement(text)
    fix = err.value.suggestion
    assert fix is not None
    assert text[: fix.column - 1] + fix.text + text[fix.end_column - 1 :] == fixed
    parse_statement(fixed)


def test_script_goes_on_after_a_bad_line():
    lines = parse_script('load "m1.toml"\n# comment\n\nwhy does agent wait at 8\nwhy does agent 2 visit 5\n')
    assert [(e.line, e.error is None) for e in lines] == [(1, True), (4, False), (5, True)]
    assert lines[2].statement == Q("QP2", 2, 5)


def test_semantic_errors_suggest_names():
    inst = load_instance(example("m1.toml"))
    check_query(parse_query("why does agent 2 visit 5"), inst)
    with pytest.raises(QueryError, match=r"unknown agent 3 \(agents: 1, 2\)"):
        check_query(parse_query("why does agent 3 visit 5"), inst)
    with pytest.raises(QueryError, match=r"unknown place 31 \(they are 1..30\)"):
        check_query(parse_query("why does agent 2 visit 31"), inst)
    with pytest.raises(QueryError, match="unknown place dock_b; did you mean dock_a"):
        check_query(parse_query("why does agent 2 visit dock_b"), _named())
    with pytest.raises(QueryError, match="no edge from 4 to 15"):
        check_query(parse_query("why does agent 2 move from 4 to 15"), inst)
    with pytest.raises(QueryError, match="beyond the horizon 18"):
        check_query(parse_query("why does agent 2 visit 5 at 40"), inst)
    assert issubclass(QueryError, InputError)


FOIL_PROBLEMS = [  # on m1.toml (5 x 6 cells, agents 1 and 2, horizon 18)
    ("why does agent 3 visit 5 rather than 6", "unknown agent 3", "agent"),
    ("why does agent 2 visit 5 rather than 31", "unknown place 31", "foil"),
    ("why does agent 2 move from 4 to 5 rather than to 16", "there is no edge from 4 to 16", "foil"),
    ("why does agent 2 move from 4 to 15 rather than to 5", "there is no edge from 4 to 15", None),
    ("why does agent 2 wait at 4 at 3 rather than move to 16", "there is no edge from 4 to 16", "foil"),
    ("why does agent 2 arrive at 10 rather than at 10", "must arrive earlier than 10, not at 10 (k < l)", None),
    ("why does agent 2 arrive at 10 rather than at 12", "must arrive earlier than 10, not at 12", None),
    ("why does agent 2 visit 5 rather than 5", "the foil is the same place", "foil"),
    ("why does not agent 2 move from 4 to 15", "there is no edge from 4 to 15", None),
    ("why does not agent 2 follow 1 2 99", "unknown place 99", "path.2"),
    ("what if 31 were blocked", "unknown place 31", "place"),
    ("what if the edge from 4 to 15 were slow", "there is no edge from 4 to 15", None),
    ("what if agent 2 had battery 99", "a battery holds at most", None),
    ("what if agent 7 were not there", "unknown agent 7", "agent"),
    ("what would let agent 2 visit 31", "unknown place 31", "place"),
    ("what would let agent 2 visit 5 rather than 31", "unknown place 31", "place"),
]


@pytest.mark.parametrize("text,message,field", FOIL_PROBLEMS, ids=[t for t, *_ in FOIL_PROBLEMS])
def test_foils_and_changes_are_checked_against_the_instance(text, message, field):
    inst = load_instance(example("m1.toml"))
    found = problems(parse_query(text), inst)
    assert any(message in p.message and p.field == field for p in found), found


def test_a_what_if_may_not_remove_the_only_agent():
    found = problems(parse_query("what if agent 2 were not there"), _named())
    assert [p.message for p in found] == ["agent 2 is the only agent: without it there is no instance"]


# ---- generated sentences -------------------------------------------------------------------


def _explicit():
    """Every terminal with a space after it (the generator may otherwise glue tokens together),
    keywords in random case, names from a small pool (CONST's keyword guard is a lookahead)."""
    out = {"WS": st.just(" "), "COMMENT": st.just(" ")}
    for term in line_parser().terminals:
        if term.name in ("WS", "COMMENT"):
            continue
        if term.name == "CONST":
            base = st.sampled_from(["dock_a", "r1", "aisle_3", "x"])
        elif term.name == "INT":
            base = st.integers(0, 500).map(str)
        elif term.pattern.type == "str":
            word = term.pattern.value
            base = st.sampled_from([word, word.upper(), word.capitalize()])
        else:
            base = st.from_regex(term.pattern.to_regexp(), fullmatch=True).filter(lambda s: "\n" not in s)
        out[term.name] = base.map(lambda s: s + " ")
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(from_lark(line_parser(), start="start", explicit=_explicit()))
def test_generated_statements_round_trip(sentence):
    try:
        first = parse_statement(sentence)
    except QuerySyntaxError as exc:  # generated `set` lines may name unknown options: refused in words
        assert sentence.lower().startswith("set ") and exc.column > 1
        return
    if first is None:
        assert not sentence.strip()
        return
    canonical = print_statement(first)
    assert parse_statement(canonical) == first
    assert print_statement(parse_statement(canonical)) == canonical


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=60))
def test_junk_raises_only_our_syntax_error(text):
    line = text.splitlines()[0] if text.splitlines() else text
    with contextlib.suppress(QuerySyntaxError):
        parse_statement(line)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.sampled_from(
            [
                "why",
                "does",
                "agent",
                "2",
                "wait",
                "at",
                "8",
                "not",
                "for",
                "less",
                "than",
                "steps",
                "time",
                "visit",
                "move",
                "from",
                "to",
                "charge",
                "?",
            ]
        ),
        max_size=14,
    )
)
def test_word_salad_raises_only_our_syntax_error(words):
    try:
        parse_statement(" ".join(words))
    except QuerySyntaxError as exc:
        assert exc.line == 1 and exc.column >= 1


# ---- the CLI -------------------------------------------------------------------------------


def test_cli_parse(write):
    script = write("s.mmq", 'load "m1.toml"\nWhy does Robot 2 wait at cell 8?\nwhy does agent wait at 8\n')
    done = run_cli("parse", str(script))
    assert done.returncode == 1
    assert done.stdout.splitlines() == ['load "m1.toml"', "why does agent 2 wait at 8"]
    assert re.search(r"s\.mmq:3:16: expected an agent id", done.stderr)
    done = run_cli("parse", "--json", "-", stdin="why does agent 1 move from 4 to 14 at 5\n")
    assert done.returncode == 0
    record = json.loads(done.stdout)
    assert record["type"] == "QP5" and record["args"] == {"agent": 1, "place": 4, "to": 14, "time": 5}
    assert record["span"] == {"line": 1, "column": 1, "end_column": 40}


def _named():
    from mmapf_ql.formats.asp_facts import parse_facts

    return parse_facts(
        "#const t=3. #const b=5. vertex(dock_a;aisle). edge(dock_a,aisle). agent(2). "
        "init(2,dock_a). goal(2,aisle).".replace("vertex(dock_a;aisle).", "vertex(dock_a). vertex(aisle).")
    )
