"""Parse scripts line by line into the AST, with errors that say what was expected, in words.

The LALR parser is built once per process. A bad line becomes a QuerySyntaxError (line,
column, the line with a caret) and the lines after it are still parsed. Each query type's grammar
rule is named by its template (query/types.py), and its pieces give the type's fields in order.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from functools import cache, lru_cache
from typing import Any

from lark import Lark, Token, Transformer, Tree, v_args
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedInput, UnexpectedToken, VisitError
from lark.tree import Meta

from mmapf_ql.errors import InputError, caret
from mmapf_ql.limits import too_large
from mmapf_ql.model import Name
from mmapf_ql.query.ast import (
    CONSTRAINT_NAMES,
    OPTIONS,
    Accept,
    Assume,
    Load,
    Query,
    Reset,
    SetOption,
    Show,
    Span,
    Statement,
    Undo,
    UsePlan,
)
from mmapf_ql.query.types import BY_RULE, QueryType, sentence_order
from mmapf_ql.resources import grammar
from mmapf_ql.vocabulary import QueryId


@dataclass(frozen=True)
class Suggestion:
    """What the parser would write instead: ``text`` in place of columns ``column`` to
    ``end_column`` (1-based, exclusive), for an editor's quick fix."""

    column: int
    end_column: int
    text: str


@dataclass
class QuerySyntaxError(InputError):
    """A line that is not a statement of the language."""

    suggestion: Suggestion | None = None


MAX_SCRIPT_LINES = 100_000
"""The most lines a script may have: a hundred thousand questions take hours to answer, and a
longer script is refused before parsing (a million lines would take a minute to parse)."""


@cache
def line_parser() -> Lark:
    """The parser with positions in its trees: for error messages, completion and the
    expected-word lists (``parse_interactive``)."""
    return Lark(
        grammar("mmq.lark").read_text(encoding="utf-8"),
        parser="lalr",
        propagate_positions=True,
        maybe_placeholders=False,
    )


@cache
def _fast_parser() -> Lark:
    """The same grammar, building the AST as it parses (no tree, no positions): two and a half
    times faster than parse, tree and transform. Spans come from the line itself (``_placed``),
    since a statement takes the whole line but its comment."""
    return Lark(
        grammar("mmq.lark").read_text(encoding="utf-8"),
        parser="lalr",
        propagate_positions=False,
        maybe_placeholders=False,
        transformer=_inline_ast(),
    )


# ---- tree → AST ----------------------------------------------------------------------------


def _int(tok: Token) -> int:
    """A number as clingo holds it (32 bits), or an error at the token."""
    if problem := too_large(str(tok)):
        raise _BadToken(problem, tok)
    return int(tok)


def _name(tok: Token) -> Name:
    return _int(tok) if tok.type == "INT" else str(tok)


def _span(meta, line: int) -> Span | None:
    """None where the parser keeps no positions (``_fast_parser``: spans come from the line)."""
    return None if meta.empty else Span(line, meta.column, line, meta.end_column)


@dataclass(frozen=True)
class _Value:
    """A piece of a question that carries one of its type's fields (an agent, a place, a time, a
    count); the pieces come in the order of ``QueryType.fields``, except those that name their
    field (the foil, a path, a plan file, a what-if's mode or field)."""

    value: Any
    field: str | None = None


def _values(children) -> list[_Value]:
    """The pieces among a rule's children, those of its sub-rules (lists) flattened in."""
    out: list[_Value] = []
    for c in children:
        if isinstance(c, _Value):
            out.append(c)
        elif isinstance(c, list):
            out += _values(c)
        elif isinstance(c, Token) and c.type == "STRING":
            out.append(_Value(_string(c), "file"))
    return out


def _fields(kind: QueryType, children, event: bool = False) -> dict[str, Any]:
    """A type's fields from the pieces of its sentence: named ones by name, the rest in the order
    the sentence names them (its canonical sentence, or its event's)."""
    pieces = _values(children)
    named = {p.field: p.value for p in pieces if p.field is not None}
    ordered = [f for f in sentence_order(kind, event) if f not in named]
    return {**dict(zip(ordered, (p.value for p in pieces if p.field is None), strict=False)), **named}


class _ToAst(Transformer):
    def __init__(self, line: int):
        super().__init__()
        self.line = line

    def agent(self, children) -> _Value:
        return _Value(_name(children[-1]))

    def place_name(self, children) -> _Value:
        return _Value(_name(children[-1]))

    def place(self, children) -> _Value:
        return children[-1]

    def at_time(self, children) -> _Value:
        return _Value(_int(children[-1]))

    at_step = at_time

    def count(self, children) -> _Value:
        return _Value(_int(children[0]))

    def length_bound(self, children) -> _Value:
        return children[-1]

    def path(self, children) -> _Value:
        return _Value(tuple(c.value for c in children if isinstance(c, _Value)), "path")

    def edge_mode(self, children) -> _Value:
        return _Value(str(children[0]).lower(), "what")

    def _agent_change(what: str):  # type: ignore[misc]  # WI6's pieces: which field, and its new value
        def piece(self, children) -> list[_Value]:
            values = [c for c in children if isinstance(c, _Value)]
            return [_Value(what, "what"), *(_Value(v.value, "count" if what == "battery" else "place") for v in values)]

        return piece

    new_start = _agent_change("start")
    new_goal = _agent_change("goal")
    new_battery = _agent_change("battery")
    new_waypoint = _agent_change("waypoint")
    no_waypoint = _agent_change("no-waypoint")

    @v_args(meta=True)
    def qm(self, meta, children):
        agent = next(c.value for c in children if isinstance(c, _Value))
        inner = next(c for c in children if isinstance(c, Query))
        return Query(QueryId.QM, agent=agent, inner=replace(inner, agent=agent), span=_span(meta, self.line))

    def __default__(self, data, children, meta):
        """A query type's rule (named by the type): its pieces' values are its fields; an event of
        "what would let ..." (``ev_`` and the type's rule) is the question whose constraint it is."""
        event = data.startswith("ev_")
        kind = BY_RULE.get(data[3:] if event else data)
        if kind is None:  # words that carry nothing (negation, time_word, any_time)
            return super().__default__(data, children, meta)
        fields = _fields(kind, children, event)
        return Query(kind.id, span=None if event else _span(meta, self.line), **fields)

    @v_args(meta=True)
    def query(self, meta, children):
        return replace(children[0], span=_span(meta, self.line))

    @v_args(meta=True)
    def load(self, meta, children):
        return Load(_string(children[-1]), span=_span(meta, self.line))

    @v_args(meta=True)
    def plan_file(self, meta, children):
        return UsePlan(_string(children[-1]), span=_span(meta, self.line))

    kept_query = query

    @v_args(meta=True)
    def assume(self, meta, children):
        return Assume(children[-1], span=_span(meta, self.line))

    @v_args(meta=True)
    def accept(self, meta, children):
        return Accept(span=_span(meta, self.line))

    @v_args(meta=True)
    def undo(self, meta, children):
        return Undo(span=_span(meta, self.line))

    @v_args(meta=True)
    def reset(self, meta, children):
        return Reset(span=_span(meta, self.line))

    @v_args(meta=True)
    def show(self, meta, children):
        return Show(str(children[-1]).lower(), span=_span(meta, self.line))

    @v_args(meta=True)
    def set(self, meta, children):
        return _set_option(children[1], children[2:], _span(meta, self.line))


def _inline_ast() -> Transformer:
    """``_ToAst`` for lark's inline transformer (``_fast_parser``), which passes its callbacks no
    positions: each callback that takes them gets an empty one (no span: spans come from the
    line, ``_placed``), and each question's rule calls ``__default__`` with its name, which an
    inline transformer never does."""

    def question(name: str):
        return lambda self, children: _ToAst.__default__(self, name, children, Meta())

    def without_positions(base):
        return lambda self, children: base(self, Meta(), children)

    callbacks: dict[str, Any] = {"start": lambda self, children: None}  # a blank or comment line
    for rule in BY_RULE:
        callbacks[rule] = question(rule)
        callbacks[f"ev_{rule}"] = question(f"ev_{rule}")
    for name, found in _ToAst.__dict__.items():  # a rule of its own (qm) before __default__, as lark does
        if not name.startswith("_"):
            base = getattr(found, "base_func", None)  # v_args(meta=True)
            callbacks[name] = without_positions(base) if base is not None else found
    return type("_InlineAst", (_ToAst,), callbacks)(0)


def _string(tok: Token) -> str:
    return re.sub(r"\\(.)", r"\1", tok[1:-1])


class _BadToken(Exception):
    def __init__(self, message: str, tok: Token):
        super().__init__(message)
        self.message, self.tok = message, tok


def _set_option(option_tok: Token, values: list[Token], span: Span | None) -> SetOption:
    option = str(option_tok).lower()
    if option not in OPTIONS:
        raise _BadToken(f"unknown option {option!r} (options: {', '.join(OPTIONS)})", option_tok)
    needs_target, kind, _ = OPTIONS[option]
    target = None
    if needs_target:
        if not values or str(values[0]) not in CONSTRAINT_NAMES:
            raise _BadToken(
                f"set {option} needs a constraint: {', '.join(CONSTRAINT_NAMES)}", values[0] if values else option_tok
            )
        target, values = str(values[0]), values[1:]
    if len(values) != 1:
        raise _BadToken(f"set {option} takes one value", values[1] if len(values) > 1 else option_tok)
    raw = values[0]
    if kind == "seconds" and str(raw).lower() == "none":
        value: str | int | float = "none"
    elif kind in ("number", "seconds"):
        if raw.type not in ("INT", "DECIMAL"):
            raise _BadToken(f"set {option} takes a number{' of seconds, or none' if kind == 'seconds' else ''}", raw)
        if len(raw) > 12:
            raise _BadToken(f"set {option}: {str(raw)[:12]}... is too large", raw)
        value = float(raw)
    elif kind == "int":
        if raw.type != "INT":
            raise _BadToken(f"set {option} takes a whole number", raw)
        value = _int(raw)
    else:
        if str(raw).lower() not in kind:
            raise _BadToken(f"set {option} takes one of: {', '.join(kind)}", raw)
        value = str(raw).lower()
    return SetOption(option, value, target, span=span)


# ---- friendly errors -----------------------------------------------------------------------

_SLIPS = {
    "missing-agent": [
        "why does agent wait at 8",
        "why does robot charge at 3",
        "why does agent visit 5",
        "why does agent move from 4 to 5",
        "why doesn't agent charge less than 2 times",
        "why doesn't robot have a plan shorter than 5",
        "why does the robot wait at 8",
        "why is agent waiting at 8",
        "what if agent were not there",
        "what if robot started at 5",
        "what if agent had battery 5",
        "what would let agent visit 9",
        "why doesn't agent visit 9",
    ],
    "trailing-word": [
        "why does agent 2 wait at 8 please",
        "why is there no solution now",
        "why does agent 1 visit 5 at 3 now",
        "why does agent 1 move from 4 to 5 at 3 now",
        "why does agent 2 wait at 8 at 3 for 2 steps now",
        "why does the instance have no solution now",
        "why does agent a wait at b now",
        "why does agent a visit b now",
        "what if 9 were blocked now",
        "why does agent 2 visit 7 rather than 9 now",
        "what if agent 2 were not there now",
        'why not plan "a.json" now',
    ],
}

NUMBER_WORDS = {
    word: n
    for n, word in enumerate(
        [
            "zero",
            "one",
            "two",
            "three",
            "four",
            "five",
            "six",
            "seven",
            "eight",
            "nine",
            "ten",
            "eleven",
            "twelve",
            "thirteen",
            "fourteen",
            "fifteen",
            "sixteen",
            "seventeen",
            "eighteen",
            "nineteen",
            "twenty",
        ]
    )
}
"""Spelled-out numbers a quick fix can replace with digits where only a number fits."""

# The words a pattern terminal stands for, the canonical spelling first (completion offers them;
# an error names the first): the other spellings parse too.
PATTERN_WORDS = {
    "AGENT_WORD": ("agent", "robot"),
    "PLACE_WORD": ("cell", "location", "vertex", "station"),
    "STEP_WORD": ("steps", "step"),
    "TIMES_WORD": ("times", "time"),
    "DOES": ("does",),  # "did" parses too
    "DOESNT": ("doesn't",),
    "WAIT": ("wait",),  # "stay"
    "VISIT": ("visit",),  # "pass through"
    "MOVE": ("move",),  # "go", "travel"
    "IS": ("is",),  # "was"
    "WAITING": ("waiting",),  # "staying"
    "VISITING": ("visiting",),  # "passing through"
    "MOVING": ("moving",),  # "going", "travelling"
    "CHARGER": ("station", "charger", "charging station"),
}
_WORDS = {  # terminal → how the error message names it, where that is not a word of it
    "INT": "a number",
    "CONST": "a name",
    "STRING": 'a quoted path ("...")',
    "OPTION": "an option",
    "DECIMAL": "a number",
    "$END": "the end of the line",
    "<END-OF-FILE>": "the end of the line",  # the same end, as lark's contextual lexer names it
    "QMARK": "'?'",
}


def _describe(terminal: str) -> str:
    if terminal in _WORDS:
        return _WORDS[terminal]
    if terminal in PATTERN_WORDS:
        return f"'{PATTERN_WORDS[terminal][0]}'"
    pattern = line_parser().get_terminal(terminal).pattern
    return f"'{pattern.value}'" if pattern.type == "str" else terminal.lower()


def expected_words(terminals) -> list[str]:
    return sorted(
        {_describe(t) for t in terminals if not t.startswith("__ANON")}
        | {"'?'" for t in terminals if t.startswith("__ANON")}
    )


def expected_after(prefix: str) -> set[str]:
    """The terminals the parser accepts after ``prefix`` (for errors and completion)."""
    interactive = line_parser().parse_interactive(prefix)
    try:
        interactive.exhaust_lexer()
    except UnexpectedInput:
        return set()
    return {t for t in interactive.accepts() if t != "$END"} | ({"$END"} if "$END" in interactive.accepts() else set())


@cache
def _slip_errors() -> tuple[tuple[str, UnexpectedInput], ...]:
    """Each of ``_SLIPS``'s examples and the error it raises, computed once: lark's
    ``match_examples`` parses every example again for every bad line (70 % of a bad line's time)."""
    found = []
    for label, examples in _SLIPS.items():
        for example in examples:
            try:
                line_parser().parse(example)
            except UnexpectedInput as exc:
                found.append((label, exc))
    return tuple(found)


def _slip(exc: UnexpectedToken) -> str | None:
    """The label of the slip that fails as ``exc`` does: lark's ``match_examples`` (with
    ``use_accepts``) against the errors ``_slip_errors`` keeps."""
    candidate = None
    try:
        for label, seen in _slip_errors():
            if seen.state != exc.state:
                continue
            if isinstance(seen, UnexpectedToken) and seen.accepts != exc.accepts:
                continue
            if isinstance(seen, UnexpectedToken) and seen.token == exc.token:
                return label
            candidate = candidate or label
    except (LarkError, TypeError):  # the label is a nicety
        return None
    return candidate


def _friendly(exc: UnexpectedInput, text: str, line: int, file: str | None) -> QuerySyntaxError:
    column = getattr(exc, "column", 1)
    at_end = isinstance(exc, UnexpectedToken) and exc.token.type == "$END"
    if column in (None, -1) or at_end:
        column = len(text.rstrip()) + 1
    before = text[: column - 1].split()
    last = before[-1].lower() if before else ""
    word = text[column - 1 :].split()[0] if text[column - 1 :].split() else ""
    label = _slip(exc) if isinstance(exc, UnexpectedToken) else None
    if isinstance(exc, UnexpectedToken):
        expected = expected_words(exc.expected)
    else:  # the lexer's "allowed" set is too wide: ask the parser what fits here
        expected = expected_words(expected_after(text[: column - 1]))
    end = column + len(word)
    fix = None
    if label == "missing-agent" and last in ("agent", "robot"):
        message = f"expected an agent id after '{before[-1]}' (a number or a name)"
    elif last == "rather" and word.lower() == "then" and "'than'" in expected:
        message = "say 'rather than', not 'rather then'"
        fix = Suggestion(column, end, "than")
    elif last in ("rather", "instead") and word and (missing := {"rather": "than", "instead": "of"}[last]):
        message = f"expected '{missing}' after '{before[-1]}'"
        fix = Suggestion(column, column, f"{missing} ")
    elif word.lower() in ("blocked", "free") and "'were'" in expected:
        message = f"say 'were {word}' (what if ... were {word.lower()})"
        fix = Suggestion(column, column, "were ")
    elif [w.lower() for w in before] == ["assume"] and word.lower() == "what":
        message = "assume keeps a why question's constraint; a what-if change is kept by itself"
    elif word.lower() in ("in", "on") and "'at'" in expected:
        message = f"say 'at', not '{word}'"
        fix = Suggestion(column, end, "at")
    elif word.lower() in NUMBER_WORDS and "a number" in expected and "a name" not in expected:
        message = f"write numbers as digits: '{word}' should be {NUMBER_WORDS[word.lower()]}"
        fix = Suggestion(column, end, str(NUMBER_WORDS[word.lower()]))
    elif label == "trailing-word" and word:
        message = f"unexpected '{word}' after a complete question"
        fix = Suggestion(len(text[: column - 1].rstrip()) + 1, end, "")
    elif word[:1].isupper() and "a name" in expected:
        message = (
            f"names are numbers or ASP constants, which start with a lower-case letter: "
            f"'{word}' should be '{word[0].lower() + word[1:]}'"
        )
        fix = Suggestion(column, end, word[0].lower() + word[1:])
    elif isinstance(exc, UnexpectedCharacters):
        message = f"unexpected character {text[column - 1]!r}" + (
            f"; expected {' or '.join(expected)}" if expected else ""
        )
    elif word == "" and expected:
        noun = "a time" if last in ("time", "step", "at") and "a number" in expected else " or ".join(expected)
        message = f"expected {noun} after '{' '.join(before[-2:])}'"
    elif expected:
        message = f"unexpected '{word}'; expected {' or '.join(expected)}"
    else:
        message = f"unexpected '{word}'"
    return QuerySyntaxError(message, file, line, column, caret(text, column, max(1, len(word))), fix)


# ---- entry points --------------------------------------------------------------------------


_BLANK = " \t\f\r"  # the grammar's WS


_NUMBER = re.compile(r"(?<![\w.\-])\d{1,9}(?![\w.\-])")
"""A number standing alone (not part of a name, a decimal or an option), short enough that no
range check can refuse it: a line's shape has each of them as a placeholder."""
_LONG = re.compile(r"\d{10}")
_MARK = 1_000_000_000
"""The placeholders' values: the k-th number of a shape is parsed as _MARK + k."""


def _parsed(text: str) -> Statement | None:
    """The statement of a line that parses, without spans; it raises for any other line (whose
    error ``_parse_with_positions`` words). Scripts repeat a few shapes of lines that differ in
    their numbers ("why does agent 3 wait at 552 at 13"): each shape is parsed once, with
    placeholders for its numbers, and its statement filled in with a line's own numbers."""
    if '"' in text or _LONG.search(text):  # a path, or a number a range check may refuse
        return _exact(text)
    numbers = _NUMBER.findall(text)
    if not numbers:
        return _exact(text)
    template = _shape(_NUMBER.sub("0", text))
    if template is None:
        return None
    return _fill(template, {_MARK + k: int(n) for k, n in enumerate(numbers)})


@lru_cache(maxsize=1 << 12)
def _exact(text: str) -> Statement | None:
    return _fast_parser().parse(text)  # type: ignore[return-value]  # the inline transformer's AST


@lru_cache(maxsize=1 << 12)
def _shape(shape: str) -> Statement | None:
    marks = iter(range(_MARK, _MARK + len(shape)))
    return _fast_parser().parse(_NUMBER.sub(lambda _: str(next(marks)), shape))  # type: ignore[return-value]


def _fill_query(query: Query, values: dict[int, int]) -> Query:
    changed = {f: _filled(v, values) for f in _NUMBERED if (v := getattr(query, f)) is not None}
    return replace(query, **{f: v for f, v in changed.items() if v != getattr(query, f)})


_NUMBERED = ("agent", "place", "to", "time", "count", "foil", "path", "inner")
"""The fields of a query that may hold a line's numbers: a foil may be an edge, a path places, a
minimal change's event a query of its own."""


def _filled(value: Any, values: dict[int, int]) -> Any:
    if isinstance(value, Query):
        return _fill_query(value, values)
    if isinstance(value, tuple):
        return tuple(_filled(v, values) for v in value)
    if isinstance(value, int) and not isinstance(value, bool):
        return values.get(value, value)
    return value


def _fill(statement: Statement, values: dict[int, int]) -> Statement:
    """A shape's statement with the placeholders replaced by the line's numbers."""
    if isinstance(statement, Query):
        return _fill_query(statement, values)
    if isinstance(statement, Assume):
        return replace(statement, query=_fill_query(statement.query, values))
    if isinstance(statement, SetOption) and isinstance(statement.value, (int, float)):
        value = statement.value
        if int(value) in values:
            number = values[int(value)]
            return replace(statement, value=float(number) if isinstance(value, float) else number)
    return statement


def _placed(statement: Statement, text: str, line: int) -> Statement:
    """The statement with its span on ``line``: from its first character to its last, the
    comment after it left out (a ``#`` outside a quoted path starts one)."""
    column = len(text) - len(text.lstrip(_BLANK)) + 1
    end = len(text)
    if "#" in text:
        quoted, i = False, column - 1
        while i < len(text):
            char = text[i]
            if quoted and char == "\\":
                i += 1
            elif char == '"':
                quoted = not quoted
            elif char == "#" and not quoted:
                end = i
                break
            i += 1
    end = len(text[:end].rstrip(_BLANK)) + 1
    if isinstance(statement, Assume):
        after = column - 1 + len("assume")
        inner = len(text) - len(text[after:].lstrip(_BLANK)) + 1
        return replace(
            statement,
            query=replace(statement.query, span=Span(line, inner, line, end)),
            span=Span(line, column, line, end),
        )
    return replace(statement, span=Span(line, column, line, end))


def parse_statement(text: str, line: int = 1, file: str | None = None) -> Statement | None:
    """One line: a statement, or None for a blank or comment line."""
    try:
        statement = _parsed(text)
    except Exception:  # a syntax error, or a number out of range: worded by the full parser
        return _parse_with_positions(text, line, file)
    return None if statement is None else _placed(statement, text, line)


def _parse_with_positions(text: str, line: int, file: str | None) -> Statement | None:
    """The parse tree with positions, for a line the fast parser refused: its error in words."""
    try:
        tree = line_parser().parse(text)
    except UnexpectedInput as exc:
        raise _friendly(exc, text, line, file) from None
    except LarkError as exc:  # anything else the parser may raise is still a syntax error
        raise QuerySyntaxError(
            f"cannot parse this line ({exc.__class__.__name__})", file, line, 1, caret(text, 1)
        ) from None
    if isinstance(tree, Tree) and tree.data == "start" and not tree.children:
        return None
    try:
        return _ToAst(line).transform(tree)
    except VisitError as exc:
        bad = exc.orig_exc
        if isinstance(bad, _BadToken):
            col = bad.tok.column or 1
            raise QuerySyntaxError(bad.message, file, line, col, caret(text, col, len(bad.tok))) from None
        raise


def parse_query(text: str, line: int = 1, file: str | None = None) -> Query:
    statement = parse_statement(text, line, file)
    if not isinstance(statement, Query):
        raise QuerySyntaxError(
            "expected a question such as 'why does agent 2 wait at 8'",
            file,
            line,
            1,
            caret(text, 1, len(text.strip()) or 1),
        )
    return statement


@dataclass(frozen=True)
class ScriptLine:
    line: int
    text: str
    statement: Statement | None = None
    error: QuerySyntaxError | None = None


def parse_line(raw: str, number: int, file: str | None = None) -> ScriptLine | None:
    """One script line; None for a blank or comment line."""
    try:
        statement = parse_statement(raw, number, file)
    except QuerySyntaxError as exc:
        return ScriptLine(number, raw, error=exc)
    return ScriptLine(number, raw, statement) if statement is not None else None


def script_too_long(text: str) -> str | None:
    """Why a script is refused before parsing (more than ``MAX_SCRIPT_LINES`` lines), or None."""
    count = text.count("\n") + (not text.endswith("\n"))
    if count > MAX_SCRIPT_LINES:
        return (
            f"the script has {count:,} lines; mmapf-ql reads scripts of up to {MAX_SCRIPT_LINES:,} "
            "(split it into several)"
        )
    return None


def parse_script(text: str, file: str | None = None) -> list[ScriptLine]:
    """Every statement line, parsed on its own: a bad line never hides the ones after it. A
    script longer than ``MAX_SCRIPT_LINES`` is an InputError, before any line is parsed."""
    if problem := script_too_long(text):
        raise InputError(problem, file)
    lines = (parse_line(raw, number, file) for number, raw in enumerate(text.splitlines(), 1))
    return [entry for entry in lines if entry is not None]
