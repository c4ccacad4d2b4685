"""Instances as ASP facts in the paper's vocabulary.

Instance files are data: this reader accepts ground facts of the vocabulary below and the two
constants ``t`` and ``b``, nothing else. It never hands the text to clingo, so ``#script``,
``#include`` and rules are refused with their file, line and column instead of being run.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import NamedTuple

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
  | (?P<punct>[(),.=;])
  | (?P<other>:-|:~|[A-Z_][A-Za-z0-9_']*|\S)
""",
    re.VERBOSE | re.DOTALL,
)
_ATOM = r"(?:-?\d+|[a-z][A-Za-z0-9_']*)"
_ARG = rf"(?:{_ATOM}|\({_ATOM}(?:;{_ATOM})*\))"
_SIMPLE = re.compile(rf"([ \t\r\n]*)([a-z][A-Za-z0-9_']*)\(({_ARG}(?:,{_ARG})*)\)\.")
"""A plain fact, such as ``edge(12,13).`` or ``edge(12,(11;13;44)).`` (a pool: one fact per
value), read without tokens (most of a large file is these): anything else goes through the
tokens, which word its errors."""

MAX_RANGE = MAX_VERTICES
"""The longest range a..b expanded (vertex(1..1000000000) would not fit in memory)."""
MAX_FACTS = 5 * MAX_VERTICES
"""The most facts a file may stand for, all its statements together (the largest floor's
vertices and edges); thirty lines of edge(1..2000,1..2000). are 120 million. The memory limit
usually refuses far fewer (memory_limit.FACT_BYTES each)."""


class _Tok(NamedTuple):
    kind: str
    text: str
    line: int
    col: int


Choices = list[Name] | range
"""The values one argument of a statement stands for: one, several (a range), not yet expanded."""


class FactReader:
    """Ground facts of one vocabulary (predicate → arity) and ``#const`` of the given names.

    The statements are read first, with each range kept as a range, and counted: a file that
    stands for more facts than ``MAX_FACTS``, or than the memory limit holds, is refused before
    any of them is expanded (``facts``)."""

    def __init__(
        self, text: str, file: str, vocabulary: dict[str, int] = VOCABULARY, constants: tuple[str, ...] = CONSTANTS
    ):
        self.vocabulary, self.constants = vocabulary, constants
        self.text, self.file = text, file
        self.pos, self.line, self.line_start = 0, 1, 0
        self._ahead: _Tok | None = None
        self._ahead_end = 0

    @property
    def lines(self) -> list[str]:
        return self.text.splitlines()

    def fail(self, tok: _Tok | None, message: str) -> InputError:
        if tok is None:
            return InputError(f"{message} at the end of the file", file=self.file)
        line = self.text.split("\n", tok.line)[tok.line - 1] if tok.line else ""
        return InputError(message, self.file, tok.line, tok.col, caret(line.rstrip("\r"), tok.col, len(tok.text)))

    # ---- tokens (from self.pos; one token of lookahead) ----------------------------------
    def _scan(self) -> tuple[_Tok | None, int]:
        pos, line, line_start = self.pos, self.line, self.line_start
        text = self.text
        while True:
            m = _TOKEN.match(text, pos)
            if m is None:
                return None, pos
            kind = m.lastgroup or "other"
            if kind not in ("space", "block", "comment"):
                self.line, self.line_start = line, line_start
                return _Tok(kind, m.group(), line, m.start() - line_start + 1), m.end()
            newlines = text.count("\n", m.start(), m.end())
            if newlines:
                line += newlines
                line_start = text.rfind("\n", m.start(), m.end()) + 1
            pos = m.end()

    def peek(self) -> _Tok | None:
        if self._ahead is None:
            self._ahead, self._ahead_end = self._scan()
        return self._ahead

    def take(self, kind: str, text: str | None = None, what: str = "") -> _Tok:
        tok = self.peek()
        if tok is None or tok.kind != kind or (text is not None and tok.text != text):
            raise self.fail(tok, f"expected {what or text or kind}")
        self._advance()
        return tok

    def _advance(self) -> None:
        self.peek()
        self.pos, self._ahead = self._ahead_end, None

    # ---- statements ------------------------------------------------------------------------
    def _simple(self):
        """A plain fact at the current position, read by one regular expression, or None."""
        m = _SIMPLE.match(self.text, self.pos)
        if m is None:
            return None
        space, line, line_start = m.group(1), self.line, self.line_start
        if "\n" in space:
            line += space.count("\n")
            line_start = self.pos + space.rfind("\n") + 1
        pred = m.group(2)
        tok = _Tok("ident", pred, line, m.start(2) - line_start + 1)
        pieces = m.group(3).split(",")
        if self.vocabulary.get(pred) != len(pieces):
            return None
        args: list = []
        pooled = False
        for arg in pieces:
            if arg[0] == "(":
                pooled = True
                values = [_atom(a) for a in arg[1:-1].split(";")]
                if None in values:
                    return None
                args.append(list(dict.fromkeys(values)))
            elif (value := _atom(arg)) is None:
                return None  # worded, with its column, by the token reader
            else:
                args.append(value)
        self.pos, self._ahead, self.line, self.line_start = m.end(), None, line, line_start
        if pooled:
            return "fact", pred, [a if isinstance(a, list) else [a] for a in args], tok
        return "one", pred, tuple(args), tok

    def records(self):
        """Each statement, its ranges not expanded: ("#const", name, [value], token), ("one",
        predicate, arguments, token) for a single fact, or ("fact", predicate, the choices of
        each argument, token)."""
        while True:
            if self._ahead is None and (simple := self._simple()) is not None:
                yield simple
                continue
            tok = self.peek()
            if tok is None:
                return
            if tok.kind == "directive":
                if tok.text != "#const":
                    raise self.fail(
                        tok,
                        f"{tok.text} is not allowed in an instance file "
                        "(instance files are data: only facts and #const t/b)",
                    )
                self._advance()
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
            args: list[Choices] = []
            if (nxt := self.peek()) is not None and nxt.text == "(":
                self._advance()
                while True:
                    args.append(self.term())
                    sep = self.peek()
                    if sep is not None and sep.text == ",":
                        self._advance()
                        continue
                    self.take("punct", ")", what="',' or ')'")
                    break
            end = self.peek()
            if end is None or end.text != ".":
                raise self.fail(end, "expected '.' (instance files hold facts only, no rules)")
            self._advance()
            if self.vocabulary.get(pred.text) != len(args):
                known = ", ".join(f"{p}/{n}" for p, n in self.vocabulary.items())
                raise self.fail(pred, f"unknown predicate {pred.text}/{len(args)} (the vocabulary is {known})")
            count = 1
            for choices in args:
                count *= len(choices)
            if count > MAX_RANGE:
                raise self.fail(pred, f"{pred.text}(...) stands for {count:,} facts (at most {MAX_RANGE:,})")
            yield "fact", pred.text, args, pred

    def facts(self, stage: str = "parsing the facts"):
        """The statements with every range expanded: ("#const", name, [value], token) or ("fact",
        predicate, arguments, token). All of them are read and counted first: more facts than
        ``MAX_FACTS``, or than the memory limit holds, are refused before any is expanded."""
        from mmapf_ql import memory_limit

        found: list = list(self.records())
        total = 0
        for kind, _pred, args, tok in found:
            if kind == "one":
                total += 1
            elif kind == "fact":
                count = 1
                for choices in args:
                    count *= len(choices)
                total += count
                if total > MAX_FACTS:
                    raise self.fail(tok, f"the file stands for more than {MAX_FACTS:,} facts (from here on)")
        memory_limit.require(
            stage, total * memory_limit.FACT_BYTES / 1e6, f"the file's {total:,} facts", file=self.file
        )
        for i, (kind, pred, args, tok) in enumerate(found):
            found[i] = None  # each statement's memory goes as its facts come
            if kind != "fact":
                yield "fact" if kind == "one" else kind, pred, args, tok
            elif all(len(choices) == 1 for choices in args):
                yield kind, pred, tuple(choices[0] for choices in args), tok
            else:
                for combo in _product(args):
                    yield kind, pred, combo, tok

    def statements(self):
        """``facts``: what the plan reader reads."""
        return self.facts()

    def number(self, tok) -> int:
        """A number clingo can hold (32 bits)."""
        if problem := too_large(tok.text):
            raise self.fail(tok, problem)
        return int(tok.text)

    def term(self) -> Choices:
        tok = self.peek()
        if tok is not None and tok.kind == "number":
            self._advance()
            low = self.number(tok)
            if (nxt := self.peek()) is not None and nxt.kind == "range":
                self._advance()
                high = self.number(self.take("number", what="the end of the range"))
                if high - low >= MAX_RANGE:
                    raise self.fail(tok, f"the range {low}..{high} is too long (at most {MAX_RANGE:,} values)")
                return range(low, high + 1)
            return [low]
        if tok is not None and tok.kind == "ident":
            self._advance()
            return [tok.text]
        if tok is not None and tok.text == "(":  # a pool, (a;b;c): one fact per value
            self._advance()
            values: list[Name] = []
            while True:
                for value in self.term():
                    values.append(value)
                if len(values) > MAX_RANGE:
                    raise self.fail(tok, f"the pool is too long (at most {MAX_RANGE:,} values)")
                sep = self.peek()
                if sep is not None and sep.text == ";":
                    self._advance()
                    continue
                self.take("punct", ")", what="';' or ')'")
                return list(dict.fromkeys(values))
        if tok is not None and tok.kind == "string":
            self._advance()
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
    where: dict[tuple, _Tok] = {}  # the statement of each fact but the many (edge/2, mode/3)
    for kind, pred, args, tok in reader.facts():
        if kind == "#const":
            consts[pred] = args[0]
            continue
        facts[pred].append(args)
        if pred not in _MANY:
            where.setdefault((pred, *args), tok)
    for c in CONSTANTS:
        if c not in consts:
            raise InputError(f"missing #const {c}=... ({'horizon' if c == 't' else 'max battery'})", file=file)

    def bad(pred: str, combo: tuple, message: str) -> InputError:
        return reader.fail(where.get((pred, *combo)) or _statement_of(text, file, pred, combo), message)

    from mmapf_ql import memory_limit

    memory_limit.require(
        "building the floor",
        (len(facts["vertex"]) * memory_limit.VERTEX_BYTES + len(facts["edge"]) * memory_limit.EDGE_BYTES) / 1e6,
        f"its {len(facts['vertex']):,} vertices and {len(facts['edge']):,} edges",
        file=file,
    )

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

    places = _Places({v: where[("vertex", v)] for v in vertices}, file)
    return InstanceSource(instance, Definitions({a.id: at("agent", a.id) for a in agents}, places, files=(file,)))


class _Places(Mapping[Name, Location]):
    """Where each vertex is defined, its Location made when an editor asks (a million vertices
    need no million Locations)."""

    def __init__(self, tokens: dict[Name, _Tok], file: str):
        self._tokens, self._file = tokens, file

    def __getitem__(self, vertex: Name) -> Location:
        tok = self._tokens[vertex]
        return Location(self._file, tok.line, tok.col, tok.col + len(tok.text))

    def __iter__(self) -> Iterator[Name]:
        return iter(self._tokens)

    def __len__(self) -> int:
        return len(self._tokens)

    def __contains__(self, vertex: object) -> bool:
        return vertex in self._tokens


_MANY = frozenset({"edge", "mode"})
"""The predicates whose facts' statements are not kept (four million edges): an error in one
finds its statement by reading the file again (``_statement_of``)."""


def _atom(text: str) -> Name | None:
    """A number or constant of a plain fact; None for a number clingo cannot hold."""
    if text[0] == "-" or text[0].isdigit():
        return None if len(text) >= 10 and too_large(text) else int(text)
    return text


def _statement_of(text: str, file: str, pred: str, combo: tuple) -> _Tok | None:
    for kind, found, args, tok in FactReader(text, file).records():
        if kind == "one" and found == pred and args == combo:
            return tok
        if kind == "fact" and found == pred and all(v in choices for v, choices in zip(combo, args, strict=True)):
            return tok
    return None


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
    """The instance as facts; ``parse_facts(write_facts(i))`` gives ``i`` back. Compact, so that
    the reader takes what ``convert`` writes (a 1,000 × 1,000 map is 43 MB, under its 64 MB):
    runs of numbered vertices as ranges, a vertex's consecutive edges as one pool
    (``edge(5,(4;6;105)).``), modes only for slow edges (normal is the default)."""
    out = [f"% mMAPF instance {instance.name}".rstrip()]
    if instance.grid:
        out.append(f"% mmapf-ql: grid {instance.grid.rows} {instance.grid.cols}")
    out += [f"#const t={instance.horizon}.", f"#const b={instance.max_battery}."]
    out += [f"vertex({run})." for run in _runs(instance.vertices)]
    out += _pooled("edge", [(e.src, e.dst) for e in instance.edges])
    out += _pooled("mode", [(e.src, e.dst) for e in instance.edges if e.mode != NORMAL], ",s")
    out += [f"obstacle({run})." for run in _runs(_numbered_first(instance.obstacles))]
    out += [f"charging({run})." for run in _runs(_numbered_first(instance.charging))]
    for a in instance.agents:
        out.append(f"agent({a.id}). init({a.id},{a.start}). goal({a.id},{a.goal}). init_battery({a.id},{a.battery}).")
        out += [f"waypoint({a.id},{w})." for w in a.waypoints]
    if instance.at_goal != LEAVE:
        out.append(f"at_goal({instance.at_goal}).")
    return "\n".join(out) + "\n"


def _numbered_first(names) -> list[Name]:
    return sorted(names, key=lambda v: (not isinstance(v, int), v if isinstance(v, int) else 0, str(v)))


def _runs(names) -> list[str]:
    """Names in order, each run of consecutive numbers as a range ``a..b``."""
    out: list[str] = []
    run: list[int] = []

    def close() -> None:
        if run:
            out.append(f"{run[0]}..{run[-1]}" if len(run) > 2 else str(run[0]))
            out.extend(str(v) for v in run[1:] if len(run) == 2)
            run.clear()

    for v in names:
        if isinstance(v, int) and run and v == run[-1] + 1:
            run.append(v)
            continue
        close()
        if isinstance(v, int):
            run.append(v)
        else:
            out.append(str(v))
    close()
    return out


def _pooled(pred: str, pairs: list[tuple[Name, Name]], rest: str = "") -> list[str]:
    """``pred(x,y)`` for each pair in order, consecutive pairs from one x as one pool."""
    out = []
    i = 0
    while i < len(pairs):
        j = i
        while j + 1 < len(pairs) and pairs[j + 1][0] == pairs[i][0]:
            j += 1
        targets = [str(y) for _, y in pairs[i : j + 1]]
        pool = targets[0] if len(targets) == 1 else f"({';'.join(targets)})"
        out.append(f"{pred}({pairs[i][0]},{pool}{rest}).")
        i = j + 1
    return out
