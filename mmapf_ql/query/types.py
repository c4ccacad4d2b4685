"""The query types: the paper's 14 (SEMANTICS.md section 3) and the contrastive, plan-foil,
what-if and minimal-change types beyond it (section 6). For each: its id, its canonical
sentence, its fields, its family (which decides the constraint groups relevant to it:
mmapf_ql.constraints), the words its explanations use, and the program parts its hard
constraint is made of (encodings/queries.lp). Everything else (grammar transformer, printer,
engine, explanations) looks a type up here.
"""

from __future__ import annotations

import string
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

from mmapf_ql.constraints import relevant
from mmapf_ql.restriction import Restriction
from mmapf_ql.vocabulary import Family, Group, QueryId

ALL_RELEVANT = relevant(Family.UNSAT)
"""Every group: QU's programs relax them all (obstacles apart from the rest)."""

PartSpec = tuple[tuple[str, tuple[str, ...]], ...]
"""A hard constraint as program parts: per part its template and the fields that give its
arguments, in order (``foil+1``: the field's value plus one; ``path*``: the path's places)."""


@dataclass(frozen=True)
class QueryType:
    id: QueryId
    family: Family
    fields: tuple[str, ...]  # Query fields, in the order of the template's parameters and of the sentence
    canonical: str  # the printer's sentence; {steps}/{times} agree with the count
    observation: str  # what the engineer saw: "wait at {place}" (agent {agent} ...)
    denial: str  # the hard constraint's wording: "not wait at {place}"
    # what the hard constraint forbids outright: a vertex, an edge, a length, a cell-time, a station,
    # a count of charges (the paper's types; the others' parts say it: TEMPLATES)
    rules_out: str = ""
    parts_spec: PartSpec | None = None  # None: the one part named by the template, with every field
    event: str = ""  # "what would let agent a <event>": the hard constraint as the language says it

    @property
    def rule(self) -> str:
        """The grammar's rule for the type (grammar/mmq.lark)."""
        return self.id.lower()

    @property
    def template(self) -> str:
        """The encoding's program part of a paper type (encodings/queries.lp), also its grammar rule."""
        return self.id.lower()

    @property
    def spec(self) -> PartSpec:
        """The program parts of the hard constraint (none for QU, QF1 and the what-if changes)."""
        if self.parts_spec is not None:
            return self.parts_spec
        return () if self.family in (Family.UNSAT, Family.CHANGE) else ((self.template, self.fields),)

    @property
    def relevant(self) -> frozenset[Group]:
        """The constraint groups its Π_w relaxes."""
        return relevant(self.family)

    @property
    def paper(self) -> bool:
        """One of the paper's 14 types (SEMANTICS.md 3): Π_c revises waits and charges for those."""
        return self.id in PAPER

    @property
    def change(self) -> bool:
        """A what-if change of the instance (WI1-WI8)."""
        return self.family == Family.CHANGE

    def restriction(self, args: tuple) -> Restriction | None:
        """A paper type's constraint as a restriction of its agent's graph (None for the others),
        so windows and plan-length bounds leave out what no plan of the program can use."""
        named = dict(zip(self.fields, args, strict=False))
        match self.rules_out:
            case "vertex":
                return Restriction(vertices=frozenset({named["place"]}))
            case "edge":
                return Restriction(edges=frozenset({(named["place"], named["to"])}))
            case "length":
                return Restriction(longest=named["count"] - 1)
            case "cell-time":
                return Restriction(absent=frozenset({(named["time"], named["place"])}))
            case "station":
                return Restriction(uncharged=frozenset({named["place"]}))
            case "charges":
                return Restriction(charges=named["count"] - 1)
        return None


def _t(
    id: QueryId,
    family: Family,
    fields: str,
    canonical: str,
    observation: str,
    denial: str,
    rules_out: str = "",
    parts: PartSpec | None = None,
    event: str = "",
) -> QueryType:
    return QueryType(id, family, tuple(fields.split()), canonical, observation, denial, rules_out, parts, event)


def _p(*parts: str) -> PartSpec:
    """Parts written as "template field field ...": ``_p("qp2 agent place", "visit agent foil")``."""
    return tuple((p.split()[0], tuple(p.split()[1:])) for p in parts)


W, C, P, U, X = Family.WAIT, Family.CHARGE, Family.PATH, Family.UNSAT, Family.CHANGE
Q = QueryId
# fmt: off
QUERY_TYPES: dict[QueryId, QueryType] = {
    t.id: t
    for t in [
        # ---- the paper's 14 (SEMANTICS.md 3) ----------------------------------------------
        _t(Q.QW1, W, "agent place", "why does agent {agent} wait at {place}", "wait at {place}",
           "not wait at {place}", event="not wait at {place}"),
        _t(Q.QW2, W, "agent place time", "why does agent {agent} wait at {place} at {time}",
           "wait at {place} at step {time}", "not wait at {place} at step {time}",
           event="not wait at {place} at {time}"),
        _t(Q.QW3, W, "agent place time count",
           "why does agent {agent} wait at {place} at {time} for {count} {steps}",
           "wait at {place} at step {time} for {count} {steps}",
           "not wait at {place} at step {time} for {count} {steps}",
           event="not wait at {place} at {time} for {count} {steps}"),
        _t(Q.QW4, W, "agent place time count",
           "why does not agent {agent} wait at {place} at {time} for less than {count} {steps}",
           "wait at {place} from step {time} for {count} {steps} or more",
           "wait at {place} at step {time} for less than {count} {steps}",
           event="wait at {place} at {time} for less than {count} {steps}"),
        _t(Q.QC1, C, "agent place", "why does agent {agent} charge at {place}", "charge at {place}",
           "not charge at {place}", "station", event="not charge at {place}"),
        _t(Q.QC2, C, "agent time", "why does agent {agent} charge at time {time}", "charge at step {time}",
           "not charge at step {time}", event="not charge at time {time}"),
        _t(Q.QC3, C, "agent place time", "why does agent {agent} charge at {place} at {time}",
           "charge at {place} at step {time}", "not charge at {place} at step {time}",
           event="not charge at {place} at {time}"),
        _t(Q.QC4, C, "agent count", "why does not agent {agent} charge less than {count} {times}",
           "charge {count} {times} or more", "charge less than {count} {times}", "charges",
           event="charge less than {count} {times}"),
        _t(Q.QP1, P, "agent count", "why does not agent {agent} have a plan shorter than {count}",
           "take a plan of length {count} or more", "follow a plan shorter than {count}", "length",
           event="have a plan shorter than {count}"),
        _t(Q.QP2, P, "agent place", "why does agent {agent} visit {place}", "visit {place}", "not visit {place}",
           "vertex", event="not visit {place}"),
        _t(Q.QP3, P, "agent place time", "why does agent {agent} visit {place} at {time}",
           "visit {place} at step {time}", "not visit {place} at step {time}", "cell-time",
           event="not visit {place} at {time}"),
        _t(Q.QP4, P, "agent place to", "why does agent {agent} move from {place} to {to}",
           "move from {place} to {to}", "not move from {place} to {to}", "edge",
           event="not move from {place} to {to}"),
        _t(Q.QP5, P, "agent place to time", "why does agent {agent} move from {place} to {to} at {time}",
           "move from {place} to {to} at step {time}", "not move from {place} to {to} at step {time}",
           event="not move from {place} to {to} at {time}"),
        _t(Q.QU, U, "", "why does the instance have no solution", "have no solution", "have a solution"),
        # ---- what did not happen (SEMANTICS.md 6) -----------------------------------------
        _t(Q.QN1, P, "agent place", "why does not agent {agent} visit {place}", "not visit {place}",
           "visit {place}", parts=_p("visit agent place"), event="visit {place}"),
        _t(Q.QN2, P, "agent place time", "why does not agent {agent} visit {place} at {time}",
           "not visit {place} at step {time}", "visit {place} at step {time}",
           parts=_p("at agent place time"), event="visit {place} at {time}"),
        _t(Q.QN3, W, "agent place", "why does not agent {agent} wait at {place}", "not wait at {place}",
           "wait at {place}", parts=_p("wait agent place"), event="wait at {place}"),
        _t(Q.QN4, W, "agent place time", "why does not agent {agent} wait at {place} at {time}",
           "not wait at {place} at step {time}", "wait at {place} at step {time}",
           parts=_p("at agent place time", "at agent place time+1"), event="wait at {place} at {time}"),
        _t(Q.QN5, C, "agent place", "why does not agent {agent} charge at {place}", "not charge at {place}",
           "charge at {place}", parts=_p("charge_at agent place"), event="charge at {place}"),
        _t(Q.QN6, P, "agent place to", "why does not agent {agent} move from {place} to {to}",
           "not move from {place} to {to}", "move from {place} to {to}",
           parts=_p("traverse agent place to"), event="move from {place} to {to}"),
        # ---- rather than, instead of --------------------------------------------------------
        _t(Q.QR1, P, "agent place foil", "why does agent {agent} visit {place} rather than {foil}",
           "visit {place} rather than {foil}", "visit {foil} rather than {place}",
           parts=_p("qp2 agent place", "visit agent foil"), event="visit {foil} rather than {place}"),
        _t(Q.QR2, P, "agent place to foil",
           "why does agent {agent} move from {place} to {to} rather than to {foil}",
           "move from {place} to {to} rather than to {foil}", "move from {place} to {foil} rather than to {to}",
           parts=_p("qp4 agent place to", "traverse agent place foil"),
           event="move from {place} to {foil} rather than to {to}"),
        _t(Q.QR3, P, "agent place time foil",
           "why does agent {agent} wait at {place} at {time} rather than move to {foil}",
           "wait at {place} at step {time} rather than move to {foil}",
           "move from {place} to {foil} at step {time}",
           parts=_p("at agent place time", "move_at agent place foil time"),
           event="move from {place} to {foil} at {time}"),
        _t(Q.QR4, C, "agent place foil", "why does agent {agent} charge at {place} rather than at {foil}",
           "charge at {place} rather than at {foil}", "charge at {foil} rather than at {place}",
           parts=_p("qc1 agent place", "charge_at agent foil"), event="charge at {foil} rather than at {place}"),
        _t(Q.QR5, P, "agent count foil", "why does agent {agent} arrive at {count} rather than at {foil}",
           "arrive at step {count} rather than at step {foil}", "arrive by step {foil}",
           parts=_p("qp1 agent foil+1"), event="arrive at {foil} rather than at {count}"),
        # ---- a foil plan, a foil path -------------------------------------------------------
        _t(Q.QF1, P, "file", "why not plan {file}", "follow the current plan rather than {file}",
           "follow the plan in {file}", parts=()),
        _t(Q.QF2, P, "agent path", "why does not agent {agent} follow {path}", "not follow {path}",
           "follow {path}", parts=_p("follow agent path*"), event="follow {path}"),
        # ---- what if: changes of the instance, kept in the session ---------------------------
        _t(Q.WI1, X, "place", "what if {place} were blocked", "", "{place} is blocked"),
        _t(Q.WI2, X, "place", "what if {place} were free", "", "{place} is free"),
        _t(Q.WI3, X, "place", "what if there were a station at {place}", "", "there is a station at {place}"),
        _t(Q.WI4, X, "place", "what if there were no station at {place}", "", "there is no station at {place}"),
        _t(Q.WI5, X, "place to what", "what if the edge from {place} to {to} were {what}", "",
           "the edge from {place} to {to} is {what}"),
        _t(Q.WI6, X, "agent what place count", "what if agent {agent} {field}", "", "agent {agent} {field}"),
        _t(Q.WI7, X, "agent", "what if agent {agent} were not there", "", "agent {agent} is not there"),
        _t(Q.WI8, X, "count", "what if the horizon were {count}", "", "the horizon is {count}"),
        # ---- the fewest changes that would allow an event -----------------------------------
        _t(Q.QM, P, "agent inner", "what would let agent {agent} {event}", "", "", parts=()),
    ]
}
# fmt: on
PAPER = frozenset(list(QueryId)[:14])
"""The paper's 14 types (SEMANTICS.md section 3)."""
BY_RULE: dict[str, QueryType] = {t.rule: t for t in QUERY_TYPES.values()}
"""A grammar rule names its type."""
BY_TEMPLATE: dict[str, QueryType] = {t.template: t for t in QUERY_TYPES.values() if t.paper}
"""A paper type's query part (solver.QueryPart) names its type by the template."""

WI6_FIELDS = {  # WI6's ``what``: which field of the agent, and its sentence
    "start": "started at {place}",
    "goal": "had its goal at {place}",
    "battery": "had battery {count}",
    "waypoint": "had waypoint {place}",
    "no-waypoint": "had no waypoint {place}",
}
EDGE_MODES = ("slow", "normal")
"""WI5's ``what``."""


TEMPLATES: dict[str, Callable[[tuple], Restriction | None]] = {
    **{t.template: t.restriction for t in QUERY_TYPES.values() if t.paper and t.spec},
    # beyond the paper (SEMANTICS.md 6); visit, at, traverse and follow are the native core's names too
    "visit": lambda args: Restriction(visits=frozenset({args[1]})),  # visit(a,x): a occupies x at some time
    "at": lambda args: Restriction(present=frozenset({(args[2], args[1])})),  # at(a,x,s): a is at x at s
    "traverse": lambda args: Restriction(traverses=frozenset({(args[1], args[2])})),  # a traverses (x,y)
    "follow": lambda args: Restriction(present=frozenset(enumerate(args[1:]))),  # a is at x_i at time i
    "wait": lambda args: Restriction(waits=frozenset({(None, args[1])})),  # wait(a,x): a waits at x
    "charge_at": lambda args: Restriction(visits=frozenset({args[1]})),  # a charges at x at some time
    "move_at": lambda args: Restriction(  # move_at(a,x,y,s): a starts traversing (x,y) at s
        present=frozenset({(args[3], args[1])}), traverses=frozenset({(args[1], args[2])})
    ),
}
"""Every template of encodings/queries.lp, with what its constraint rules out or forces."""


@cache
def sentence_order(kind: QueryType, event: bool = False) -> tuple[str, ...]:
    """The type's fields in the order its canonical sentence (or its event) names them: the
    order in which a sentence's pieces carry them (the parser)."""
    text = kind.event if event else kind.canonical
    names = [name for _, name, _, _ in string.Formatter().parse(text) if name]
    return tuple(dict.fromkeys(n for n in names if n in kind.fields))


def template_restriction(template: str, args: tuple) -> Restriction | None:
    """What a query part rules out or forces for its agent (None: nothing known)."""
    build = TEMPLATES.get(template)
    return build(args) if build is not None else None
