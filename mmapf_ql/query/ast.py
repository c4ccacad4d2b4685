"""The typed AST of queries and session commands; every node keeps its source span."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import overload

from mmapf_ql.constraints import CONSTRAINTS
from mmapf_ql.model import GOAL_RULES, Name
from mmapf_ql.query.types import QUERY_TYPES, QueryType
from mmapf_ql.vocabulary import Objective, QueryId, Strategy


@dataclass(frozen=True)
class Span:
    line: int  # 1-based
    column: int  # 1-based
    end_line: int
    end_column: int  # exclusive, 1-based


def _span() -> Span | None:
    return field(default=None, compare=False, hash=False, repr=False)


@overload
def given(value: int | None) -> int: ...
@overload
def given(value: Name | None) -> Name: ...
def given(value: Name | None) -> Name:
    """A field that the query's type uses (its ``fields``): the parser always sets it, so it is
    not None; ``given(q.time)`` says so where the type is known (``case QueryId.QW3``)."""
    if value is None:
        raise ValueError("a field that the query's type uses is not set")
    return value


@dataclass(frozen=True)
class Query:
    """One question (or a what-if change); the fields besides ``type`` are those the type uses."""

    type: QueryId
    agent: Name | None = None
    place: Name | None = None  # x (the edge's start for QP4/QP5)
    to: Name | None = None  # y
    time: int | None = None  # s
    count: int | None = None  # n steps, m charges, l length (QR5's arrival), a battery or a horizon (WI)
    span: Span | None = _span()
    foil: Name | None = None  # what "rather than" names: QR1/QR4's y, QR2's z, QR3's y, QR5's k
    path: tuple[Name, ...] | None = None  # QF2's x0 ... xk
    file: str | None = None  # QF1's plan file, as written (relative to the script)
    what: str | None = None  # WI5's mode (slow, normal); WI6's field (start, goal, battery, waypoint, no-waypoint)
    inner: Query | None = None  # QM's event, as the question whose hard constraint it is

    @property
    def type_id(self) -> str:
        """The record's ``type``: the type's id, or ``QM-<inner id>`` (SEMANTICS.md 6)."""
        return f"QM-{self.inner.type}" if self.type == QueryId.QM and self.inner is not None else str(self.type)

    @property
    def kind(self) -> QueryType:
        return QUERY_TYPES[self.type]

    @property
    def args(self) -> tuple[Name, ...]:
        """The template's arguments, in its parameter order."""
        return tuple(getattr(self, f) for f in self.kind.fields)

    def words(self) -> dict[str, object]:
        """Values for the type's sentence templates."""
        from mmapf_ql.query.types import WI6_FIELDS  # the catalogue imports nothing of the AST

        plural = self.count != 1
        words: dict[str, object] = {
            "agent": self.agent,
            "place": self.place,
            "to": self.to,
            "time": self.time,
            "count": self.count,
            "steps": "steps" if plural else "step",
            "times": "times" if plural else "time",
            "foil": self.foil,
            "path": " ".join(map(str, self.path or ())),
            "file": quote(self.file or ""),
            "what": self.what,
        }
        if self.type == QueryId.WI6 and self.what in WI6_FIELDS:
            words["field"] = WI6_FIELDS[self.what].format(**words)
        if self.inner is not None:
            words["event"] = self.inner.event()
        return words

    def event(self) -> str:
        """The hard constraint as "what would let agent a ..." says it."""
        return self.kind.event.format(**self.words())

    def fields_json(self) -> dict[str, object]:
        """The type's fields as plain data (``parse --json``)."""
        out: dict[str, object] = {}
        for name in self.kind.fields:
            value = getattr(self, name)
            if isinstance(value, Query):
                value = {"type": str(value.type), "args": value.fields_json()}
            elif isinstance(value, tuple):
                value = list(value)
            out[name] = value
        return out


def quote(path: str) -> str:
    """A path as the language writes it: in double quotes, backslash and quote escaped."""
    return '"' + path.replace("\\", "\\\\").replace('"', '\\"') + '"'


@dataclass(frozen=True)
class _FileCommand:
    """A command that names a file (relative to the script's folder)."""

    path: str
    span: Span | None = _span()


class Load(_FileCommand):
    """``load "FILE"``: the instance."""


class UsePlan(_FileCommand):
    """``plan "FILE"``: the plan asked about."""


@dataclass(frozen=True)
class Assume:
    query: Query
    span: Span | None = _span()


@dataclass(frozen=True)
class _Bare:
    """A command without arguments."""

    span: Span | None = _span()


@dataclass(frozen=True)
class Accept(_Bare):
    pass


@dataclass(frozen=True)
class Undo(_Bare):
    pass


@dataclass(frozen=True)
class Reset(_Bare):
    pass


@dataclass(frozen=True)
class Show:
    what: str  # plan | assumptions | state
    span: Span | None = _span()


@dataclass(frozen=True)
class SetOption:
    option: str  # a key of OPTIONS
    value: str | int | float
    target: str | None = None  # the constraint, for weight and priority
    span: Span | None = _span()


Statement = Query | Load | UsePlan | Assume | Accept | Undo | Reset | Show | SetOption

OPTIONS = {  # option → (needs a constraint name, value kind, description)
    "time-limit": (False, "seconds", "seconds a question may take (none: until proven); anytime search"),
    "objective": (False, tuple(Objective), "what optimal means: sum of costs or makespan"),
    "weight": (True, "int", "weight of a relaxed constraint's weak constraint"),
    "priority": (True, "int", "priority of a relaxed constraint's weak constraint"),
    "ties": (False, "int", "how many equally minimal violation sets to report"),
    "threads": (False, "int", "clingo solver threads"),
    "keep": (False, ("on", "off"), "keep an alternative's constraint and make it the current plan"),
    "at-goal": (False, GOAL_RULES, "after its plan an agent leaves the floor or stays on its goal"),
    "strategy": (
        False,
        tuple(Strategy),
        "which programs answer: chosen by size, the horizon program, bounded ones, or the native core",
    ),
    "memory-limit": (False, "number", "megabytes one program may take; a larger one is refused before grounding"),
    "change-budget": (False, "int", "the most changes of the floor 'what would let ...' looks for"),
}
CONSTRAINT_NAMES = tuple(c.name for c in CONSTRAINTS)
