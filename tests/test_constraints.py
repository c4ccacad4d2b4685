"""One vocabulary: the constraint table (mmapf_ql/constraints.py) and the query catalogue
(mmapf_ql/query/types.py) agree with the encodings and the grammar they describe, read with
clingo's and lark's own parsers; clingo's warnings stay on and reach the log."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import pytest
from clingo.ast import ASTType, Transformer, parse_files

from conftest import example
from mmapf_ql.constraints import CONSTRAINTS, GROUPS
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.request import part, parts
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.query import parse_query
from mmapf_ql.query.parser import line_parser
from mmapf_ql.query.types import QUERY_TYPES, TEMPLATES
from mmapf_ql.resources import encoding
from mmapf_ql.solver import GroundedProgram, ProgramKey, Search
from mmapf_ql.solver.codec import PACKED
from mmapf_ql.vocabulary import Family, Group, Outcome, Strategy

ENCODINGS = ("mmapf.lp", "queries.lp", "closeness.lp", "objective_soc.lp", "objective_makespan.lp")
CLINGO = "mmapf_ql.clingo"


def statements(*names: str) -> list:
    found: list = []
    parse_files([str(encoding(n)) for n in names], found.append)
    return [unpooled for s in found for unpooled in (s.unpool() if s.ast_type == ASTType.Rule else [s])]


class _Atoms(Transformer):
    """Every atom of a statement, head and body, as (name, argument texts)."""

    def __init__(self) -> None:
        self.found: list[tuple[str, list[str]]] = []

    def visit_SymbolicAtom(self, atom):
        if atom.symbol.ast_type == ASTType.Function:
            self.found.append((atom.symbol.name, [str(a) for a in atom.symbol.arguments]))
        return atom


def atoms(statement) -> list[tuple[str, list[str]]]:
    collector = _Atoms()
    collector(statement)
    return collector.found


def heads(stms) -> set[tuple[str, int]]:
    return {(name, len(args)) for s in stms if s.ast_type == ASTType.Rule for name, args in atoms(s.head)}


TABLE = {(c.atom, c.arity) for c in CONSTRAINTS}


def test_every_violation_the_encodings_derive_has_a_row_and_vice_versa():
    derived = {h for h in heads(statements(*ENCODINGS)) if h[0].startswith("violate_")}
    assert derived == TABLE


def test_every_violation_is_shown_projected_and_weighed_under_its_own_name():
    stms = statements("mmapf.lp")
    for kind in (ASTType.ShowSignature, ASTType.ProjectSignature):
        assert {(s.name, s.arity) for s in stms if s.ast_type == kind and s.name.startswith("violate_")} == TABLE
    weighed = set()
    for s in stms:
        if s.ast_type == ASTType.Minimize:
            found = dict((name, args) for name, args in atoms(s))
            violated = [name for name in found if name.startswith("violate_")]
            weighed.add((violated[0], found["weight"][0]))
    assert weighed == {(c.atom, c.name) for c in CONSTRAINTS}


def test_the_groups_are_the_ones_the_encoding_relaxes_and_agents_break_alone():
    stms = statements("mmapf.lp")
    everything = [a for s in stms if s.ast_type == ASTType.Rule for a in atoms(s)]
    relaxed = {args[0] for name, args in everything if name == "relax" and args[0].islower()}
    own = {args[0] for s in stms if s.ast_type == ASTType.Rule for name, args in atoms(s.head) if name == "own"}
    assert own == {g.group for g in GROUPS if g.own}
    assert relaxed | own == {g.group for g in GROUPS} == set(Group)


def test_the_relevant_groups_are_semantics_section_4s():
    by_family = {f: {g.group for g in GROUPS if f in g.relevant} for f in Family}
    assert by_family[Family.WAIT] == {Group.COLLISION, Group.OBSTACLE, Group.WAYPOINT}
    assert by_family[Family.CHARGE] == {Group.BATTERY, Group.GOAL, Group.OBSTACLE, Group.WAYPOINT}
    assert by_family[Family.PATH] == by_family[Family.UNSAT] == set(Group)


def _arity(template: str, fields: tuple[str, ...]) -> int:
    """A part's parameters: its fields, or the agent and the packed rest (solver/codec.py)."""
    return 2 if template in PACKED else len(fields)


def test_every_query_type_has_its_template_part_and_grammar_rule():
    parts = {
        (s.name, len(s.parameters))
        for s in statements("queries.lp")
        if s.ast_type == ASTType.Program and s.name != "base"
    }
    used = {(template, _arity(template, fields)) for t in QUERY_TYPES.values() for template, fields in t.spec}
    assert parts == used | {("move_at", 4)}  # QR3 on a slow edge (on a normal one: at)
    assert {name for name, _ in parts} == set(TEMPLATES)
    assert all(t.spec == ((t.template, t.fields),) for t in QUERY_TYPES.values() if t.paper and t.id != "QU")
    rules = set()
    for r in line_parser().rules:
        if r.origin.name in ("question", "why_question"):
            rules |= {str(r.expansion[0].name)} - {"why_question"}
    assert rules == {t.rule for t in QUERY_TYPES.values()}
    events = {str(r.origin.name)[3:] for r in line_parser().rules if str(r.origin.name).startswith("ev_")}
    assert events == {t.rule for t in QUERY_TYPES.values() if t.event}


SPECIAL = {"QF1", "QF2", "WI6", "QM"}  # a file, a path, a field of the agent, an inner question


@pytest.mark.parametrize("kind", [t for t in QUERY_TYPES.values() if t.id not in SPECIAL], ids=lambda t: t.id)
def test_the_parser_fills_each_types_fields_from_its_sentence(kind):
    values = {"agent": 3, "place": "dock_a", "to": 14, "time": 5, "count": 6, "foil": 2, "what": "slow"}
    values["foil"] = "aisle" if kind.id in ("QR1", "QR2", "QR3", "QR4") else 2
    text = kind.canonical.format(**values, steps="steps", times="times", path="", file="")
    query = parse_query(text)
    assert query.type == kind.id and query.args == tuple(values[f] for f in kind.fields)


@pytest.mark.parametrize(
    "text,args",
    [
        ('why not plan "a b.json"', ("a b.json",)),
        ("why does not agent 3 follow dock_a 14 14", (3, ("dock_a", 14, 14))),
        ("what if agent 3 had battery 4", (3, "battery", None, 4)),
        ("what if agent 3 had no waypoint dock_a", (3, "no-waypoint", "dock_a", None)),
    ],
)
def test_the_parser_fills_the_special_fields(text, args):
    assert parse_query(text).args == args
    assert parse_query(text).kind.canonical.split()[0] in ("why", "what")


@pytest.mark.parametrize("kind", [t for t in QUERY_TYPES.values() if t.event], ids=lambda t: t.id)
def test_every_event_of_what_would_let_is_its_types_hard_constraint(kind):
    values = {"agent": 3, "place": "dock_a", "to": 14, "time": 5, "count": 6, "foil": 2, "path": "dock_a 14"}
    values["foil"] = "aisle" if kind.id in ("QR1", "QR2", "QR3", "QR4") else 2
    text = "what would let agent 3 " + kind.event.format(**values, steps="steps", times="times")
    query = parse_query(text)
    assert query.type == "QM" and query.inner.type == kind.id and query.type_id == f"QM-{kind.id}"
    assert parts(query) == parts(query.inner)


def test_records_write_plain_strings():
    session = Session(load_instance(example("scenario1.toml")), load_plan(example("scenario1-plan1.json")))
    first = session.explain(parse_query("why does agent 2 wait at 8")).to_json()  # the README's tour
    answer = session.explain(parse_query("why does agent 1 wait at 11"))
    record = answer.to_json()
    assert answer.outcome == Outcome.NECESSARY
    values = [
        first["type"],
        first["outcome"],
        first["alternative"]["comparison"],
        record["type"],
        record["outcome"],
        *(c["program"] for c in record["counterfactuals"]),
    ]
    assert values == [
        "QW1",
        "alternative",
        "same",
        "QW1",
        "necessary",
        "current-plan",
        *["any-plan"] * (len(values) - 6),
    ]
    assert all(type(v) is str for v in values)
    assert json.loads(json.dumps(record)) == record


# ---- clingo's warnings ----------------------------------------------------------------------


def clingo_warnings(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == CLINGO and r.levelno >= logging.WARNING]


@pytest.mark.parametrize("spelling,warned", [("obstacel", True), ("obstacle", False)])
def test_a_misspelt_predicate_is_logged_with_its_file_and_line(spelling, warned, tmp_path: Path, caplog):
    program = GroundedProgram(load_instance(example("m1.toml")), ProgramKey())
    extra = tmp_path / "extra.lp"
    extra.write_text(f"#program extra.\n:- plan(A,T,X), {spelling}(X).\n")
    with caplog.at_level(logging.WARNING, logger=CLINGO):
        program.ctl.load(str(extra))
        program.ctl.ground([("extra", [])])
    found = [m for m in clingo_warnings(caplog) if f"{extra}:2:" in m and "obstacel(X)" in m]
    assert bool(found) == warned, clingo_warnings(caplog)


QUESTIONS = [
    "why does agent 1 wait at 5",
    "why does agent 1 charge at time 2",
    "why does agent 1 visit 2 at 3",
    "why does agent 1 move from 1 to 2 at 0",
    "why doesn't agent 1 charge less than 1 time",
    "why doesn't agent 1 have a plan shorter than 3",
    "why does agent 1 wait at 5 at 2 for 1 step",
]


@pytest.mark.parametrize("name", ["m1.toml", "m2.toml", "m3.toml"])
def test_the_shipped_encodings_warn_about_nothing(name, caplog):
    instance = load_instance(example(name))
    with caplog.at_level(logging.WARNING, logger=CLINGO):
        hard = GroundedProgram(instance, ProgramKey())
        assert hard.solve().optimal
        hard.ensure([part(parse_query(q)) for q in QUESTIONS])
        relaxed = GroundedProgram(instance, ProgramKey(frozenset(Group)))
        relaxed.ensure([part(parse_query(QUESTIONS[0]))])
        assert relaxed.solve((), Search(conflicts=20_000)).optimal
        GroundedProgram(instance.with_at_goal("stay"), ProgramKey(frozenset({Group.COLLISION})))
    assert clingo_warnings(caplog) == []


def test_bounded_programs_warn_about_nothing(caplog):
    """Cost bounds and strict agents: the facts only bounded programs get."""
    session = Session(
        load_instance(example("m1.toml")), load_plan(example("m1-plan.json")), SessionOptions(strategy=Strategy.BOUNDED)
    )
    with caplog.at_level(logging.WARNING, logger=CLINGO):
        answer = session.explain(parse_query("why doesn't robot 2 charge less than 1 time"))
    assert answer.outcome == Outcome.NECESSARY and answer.counterfactuals
    assert clingo_warnings(caplog) == []
