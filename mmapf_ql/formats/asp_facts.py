"""Instances as ASP facts in the paper's vocabulary.

Instance files are data: this reader accepts ground facts of the vocabulary below and the two
constants ``t`` and ``b``, nothing else. It never hands the text to clingo, so ``#script``,
``#include`` and rules are refused with their file, line and column instead of being run.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from mmapf_ql.errors import InputError, caret
from mmapf_ql.files import read_text
from mmapf_ql.formats.definitions import Definitions, InstanceSource, Location
from mmapf_ql.limits import MAX_VERTICES, too_large
from mmapf_ql.model import GOAL_RULES, LEAVE, NORMAL, SLOW, Agent, Edge, Grid, Instance, Name, parse_name

VOCABULARY = {
    "vertex": 1,
    "edge": 2,
    "mode": 3,
    "obstacle": 1,
    "charging": 1,
    "agent": 1,
    "init": 2,
    "goal": 2,
    "waypoint": 2,
    "init_battery": 2,
    "at_goal": 1,
}
CONSTANTS = ("t", "b")
_GRID_NOTE = re.compile(r"%\s*mmapf-ql:\s*grid\s+(\d{1,7})\s+(\d{1,7})\b")

_TOKEN = re.compile(
    r"""
    (?P<space>\s+) | (?P<block>%\*.*?\*%) | (?P<comment>%[^\n]*)
  | (?P<directive>\#[a-z]+) | (?P<range>\.\.) | (?P<number>-?\d+)
  | (?P<ident>[a-z][A-Za-z0-9_']*) | (?P<string>"(?:[^"\\\n]|\\.)*")
  | (?P<punct>[(),.=])
  | (?P<other>:-|:~|[A-Z_][A-Za-z0-9_']*|\S)
""",
    re.VERBOSE | re.DOTALL,
)

MAX_RANGE = MAX_VERTICES
"""The longest range a..b expanded (vertex(1..1000000000) would not fit in memory)."""


@dataclass(frozen=True)
class _Tok:
    kind: str
    text: str
    line: int
    col: int


def _tokens(text: str, file: str) -> list[_Tok]:
    out: list[_Tok] = []
    line, line_start = 1, 0
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup or "other"
        if kind not in ("space", "block", "comment"):
            out.append(_Tok(kind, m.group(), line, m.start() - line_start + 1))
        newlines = m.group().count("\n")
        if newlines:
            line += newlines
            line_start = m.start() + m.group().rfind("\n") + 1
    return out


class FactReader:
    """Ground facts of one vocabulary (predicate → arity) and ``#const`` of the given names."""

    def __init__(
        self, text: str, file: str, vocabulary: dict[str, int] = VOCABULARY, constants: tuple[str, ...] = CONSTANTS
    ):
        self.vocabulary, self.constants = vocabulary, constants
        self.lines, self.file = text.splitlines(), file
        self.toks, self.i = _tokens(text, file), 0

    def fail(self, tok: _Tok | None, message: str) -> InputError:
        if tok is None:
            return InputError(f"{message} at the end of the file", file=self.file)
        return InputError(
            message, self.file, tok.line, tok.col, caret(self.lines[tok.line - 1], tok.col, len(tok.text))
        )

    def peek(self) -> _Tok | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, kind: str, text: str | None = None, what: str = "") -> _Tok:
        tok = self.peek()
        if tok is None or tok.kind != kind or (text is not None and tok.text != text):
            raise self.fail(tok, f"expected {what or text or kind}")
        self.i += 1
        return tok

    def statements(self):
        while (tok := self.peek()) is not None:
            if tok.kind == "directive":
                if tok.text != "#const":
                    raise self.fail(
                        tok,
                        f"{tok.text} is not allowed in an instance file "
                        "(instance files are data: only facts and #const t/b)",
                    )
                self.i += 1
                name = self.take("ident", what="a constant name (t or b)")
                if name.text not in self.constants:
                    allowed = " and ".join(self.constants) or "none"
                    raise self.fail(name, f"unknown constant {name.text!r} (allowed: {allowed})")
                self.take("punct", "=")
                value = self.take("number", what="a number")
                self.take("punct", ".", what="'.' after the constant")
                yield "#const", name.text, [self.number(value)], name
                continue
            pred = self.take("ident", what="a fact such as vertex(1).")
            args: list[list[Name]] = []
            if (nxt := self.peek()) is not None and nxt.text == "(":
                self.i += 1
                while True:
                    args.append(self.term())
                    sep = self.peek()
                    if sep is not None and sep.text == ",":
                        self.i += 1
                        continue
                    self.take("punct", ")", what="',' or ')'")
                    break
            end = self.peek()
            if end is None or end.text != ".":
                raise self.fail(end, "expected '.' (instance files hold facts only, no rules)")
            self.i += 1
            if self.vocabulary.get(pred.text) != len(args):
                known = ", ".join(f"{p}/{n}" for p, n in self.vocabulary.items())
                raise self.fail(pred, f"unknown predicate {pred.text}/{len(args)} (the vocabulary is {known})")
            count = 1
            for choices in args:
                count *= len(choices)
            if count > MAX_RANGE:
                raise self.fail(pred, f"{pred.text}(...) stands for {count:,} facts (at most {MAX_RANGE:,})")
            for combo in _product(args):
                yield "fact", pred.text, combo, pred

    def number(self, tok) -> int:
        """A number clingo can hold (32 bits)."""
        if problem := too_large(tok.text):
            raise self.fail(tok, problem)
        return int(tok.text)

    def term(self) -> list[Name]:
        tok = self.peek()
        if tok is not None and tok.kind == "number":
            self.i += 1
            low = self.number(tok)
            if (nxt := self.peek()) is not None and nxt.kind == "range":
                self.i += 1
                high = self.number(self.take("number", what="the end of the range"))
                if high - low >= MAX_RANGE:
                    raise self.fail(tok, f"the range {low}..{high} is too long (at most {MAX_RANGE:,} values)")
                return list(range(low, high + 1))
            return [low]
        if tok is not None and tok.kind == "ident":
            self.i += 1
            return [tok.text]
        if tok is not None and tok.kind == "string":
            self.i += 1
            try:  # a quoted name is the name itself: "s" is s; nothing else may hide in quotes
                return [parse_name(tok.text[1:-1])]
            except ValueError:
                raise self.fail(tok, f"{tok.text} is not a name (a number or a lower-case constant)") from None
        raise self.fail(tok, "expected a ground term (a number, a range a..b or a constant)")


def load_facts(path: Path) -> Instance:
    return read_facts(path).instance


def read_facts(path: Path) -> InstanceSource:
    """The instance, and the facts that define its agents (agent/1) and places (vertex/1)."""
    return facts_source(read_text(path, "instance file"), str(path), path.stem)


def parse_facts(text: str, file: str = "<facts>", name: str = "") -> Instance:
    return facts_source(text, file, name).instance


def facts_source(text: str, file: str = "<facts>", name: str = "") -> InstanceSource:
    reader = FactReader(text, file)
    consts: dict[str, int] = {}
    facts: dict[str, list[tuple]] = {p: [] for p in VOCABULARY}
    where: dict[tuple, _Tok] = {}
    for kind, pred, args, tok in reader.statements():
        if kind == "#const":
            consts[pred] = args[0]
            continue
        facts[pred].append(args)
        where.setdefault((pred, *args), tok)
    for c in CONSTANTS:
        if c not in consts:
            raise InputError(f"missing #const {c}=... ({'horizon' if c == 't' else 'max battery'})", file=file)

    def bad(pred: str, combo: tuple, message: str) -> InputError:
        return reader.fail(where[(pred, *combo)], message)

    vertices = tuple(dict.fromkeys(v for (v,) in facts["vertex"]))
    vset = set(vertices)
    modes: dict[tuple, str] = {}
    for x, y, m in facts["mode"]:
        if m not in (NORMAL, SLOW):
            raise bad("mode", (x, y, m), f"mode must be n or s, not {m!r}")
        modes[(x, y)] = m
    edges = []
    for x, y in facts["edge"]:
        for v in (x, y):
            if v not in vset:
                raise bad("edge", (x, y), f"edge({x},{y}): {v} is not a vertex")
        edges.append(Edge(x, y, modes.pop((x, y), NORMAL)))
    if modes:
        (x, y), m = next(iter(modes.items()))
        raise bad("mode", (x, y, m), f"mode({x},{y},{m}) names an edge that does not exist")
    singles = {p: {v for (v,) in facts[p]} for p in ("obstacle", "charging")}
    for p, vs in singles.items():
        for v in vs:
            if v not in vset:
                raise bad(p, (v,), f"{p}({v}): {v} is not a vertex")
    pairs: dict[str, dict[Name, Name]] = {p: dict() for p in ("init", "goal", "init_battery")}
    for p in pairs:
        for a, v in facts[p]:
            if a in pairs[p] and pairs[p][a] != v:
                raise bad(p, (a, v), f"agent {a} has two {p} facts")
            pairs[p][a] = v
    batteries: dict[Name, int] = {}
    for a, v in facts["init_battery"]:
        if not isinstance(v, int):
            raise bad("init_battery", (a, v), f"init_battery({a},{v}): the battery is a number")
        batteries[a] = v
    waypoints: dict[Name, list] = {}
    for a, v in facts["waypoint"]:
        waypoints.setdefault(a, []).append(v)
    agents = []
    for (a,) in dict.fromkeys(facts["agent"]):
        for p in ("init", "goal"):
            if a not in pairs[p]:
                raise bad("agent", (a,), f"agent {a} has no {p}/2 fact")
        agents.append(
            Agent(a, pairs["init"][a], pairs["goal"][a], batteries.get(a, consts["b"]), tuple(waypoints.get(a, ())))
        )
    note = _GRID_NOTE.search(text)
    grid = Grid(int(note.group(1)), int(note.group(2))) if note else None
    from mmapf_ql.formats.validate import validate

    instance = validate(
        Instance(
            vertices,
            tuple(edges),
            frozenset(singles["obstacle"]),
            frozenset(singles["charging"]),
            tuple(agents),
            consts["t"],
            consts["b"],
            grid,
            name,
            _goal_rule(facts["at_goal"], bad),
        ),
        file,
    )

    def at(pred: str, value: Name) -> Location:
        tok = where[(pred, value)]
        return Location(file, tok.line, tok.col, tok.col + len(tok.text))

    return InstanceSource(
        instance,
        Definitions({a.id: at("agent", a.id) for a in agents}, {v: at("vertex", v) for v in vertices}, files=(file,)),
    )


def _goal_rule(facts: list[tuple], bad) -> str:
    """``at_goal(stay).`` or ``at_goal(leave).``, at most one of them; leave without any."""
    rules = dict.fromkeys(rule for (rule,) in facts)
    for rule in rules:
        if rule not in GOAL_RULES:
            raise bad("at_goal", (rule,), f"at_goal({rule}): the goal rule is leave or stay")
    if len(rules) > 1:
        raise bad("at_goal", (list(rules)[1],), "the instance has two goal rules (at_goal/1 facts)")
    return next(iter(rules), LEAVE)


def _product(args: list[list]) -> list[tuple]:
    combos: list[tuple] = [()]
    for choices in args:
        combos = [(*c, v) for c in combos for v in choices]
    return combos


def write_facts(instance: Instance) -> str:
    """The instance as facts; ``parse_facts(write_facts(i))`` gives ``i`` back."""
    out = [f"% mMAPF instance {instance.name}".rstrip()]
    if instance.grid:
        out.append(f"% mmapf-ql: grid {instance.grid.rows} {instance.grid.cols}")
    out += [f"#const t={instance.horizon}.", f"#const b={instance.max_battery}."]
    out += [f"vertex({v})." for v in instance.vertices]
    for e in instance.edges:
        out.append(f"edge({e.src},{e.dst}). mode({e.src},{e.dst},{e.mode}).")
    out += [f"obstacle({v})." for v in sorted(instance.obstacles, key=str)]
    out += [f"charging({v})." for v in sorted(instance.charging, key=str)]
    for a in instance.agents:
        out.append(f"agent({a.id}). init({a.id},{a.start}). goal({a.id},{a.goal}). init_battery({a.id},{a.battery}).")
        out += [f"waypoint({a.id},{w})." for w in a.waypoints]
    if instance.at_goal != LEAVE:
        out.append(f"at_goal({instance.at_goal}).")
    return "\n".join(out) + "\n"
