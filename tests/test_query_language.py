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
from mmapf_ql.query.semantic import QueryError, check_query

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
    assert {q.type for _, q in TABLE} == {f"QW{i}" for i in range(1, 5)} | {f"QC{i}" for i in range(1, 5)} | {
        f"QP{i}" for i in range(1, 6)
    } | {"QU"}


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
    ("why is agent 2 wait at 8", "expected 'charging' or 'moving' or 'visiting' or 'waiting'", 16),
    ("why does the robot wait at 8", "expected an agent id after 'robot'", 20),
    ("why does agent 2 wait at 8 please", "unexpected 'please' after a complete question", 28),
    ("why is there no solution now", "unexpected 'now' after a complete question", 26),
    ("why does agent 2 wait at 8 at time", "expected a time after 'at time'", 35),
    ("why does agent 2 wait at Dock", "start with a lower-case letter", 26),
    ("set weight bogus 2", "set weight needs a constraint", 12),
    ("set objective fastest", "set objective takes one of: soc, makespan", 15),
    ("load m1.toml", "expected a quoted path", 6),
    ('plan "m1-plan.json"(', "unexpected '('; expected the end of the line", 20),  # found by test_fuzz
]


@pytest.mark.parametrize("text,message,column", SLIPS, ids=[t for t, *_ in SLIPS])
def test_friendly_errors(text, message, column):
    with pytest.raises(QuerySyntaxError) as err:
        parse_statement(text, line=4, file="s.mmq")
    assert message in err.value.message
    assert (err.value.file, err.value.line, err.value.column) == ("s.mmq", 4, column)
    assert "^" in err.value.context and text in err.value.context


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
