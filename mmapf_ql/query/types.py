"""The 14 query types: for each, its id, its canonical sentence, its template's arguments,
its family (which decides the constraint groups relevant to it: mmapf_ql.constraints) and the
words its explanations use. Everything else (grammar transformer, printer, engine, explanations)
looks a type up here.
"""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.constraints import relevant
from mmapf_ql.restriction import Restriction
from mmapf_ql.vocabulary import Family, Group, QueryId

ALL_RELEVANT = relevant(Family.UNSAT)
"""Every group: QU's programs relax them all (obstacles apart from the rest)."""


@dataclass(frozen=True)
class QueryType:
    id: QueryId
    family: Family
    fields: tuple[str, ...]  # Query fields, in the order of the template's parameters and of the sentence
    canonical: str  # the printer's sentence; {steps}/{times} agree with the count
    observation: str  # what the engineer saw: "agent {agent} waits at {place}"
    denial: str  # the hard constraint's wording: "agent {agent} does not wait at {place}"
    # what the hard constraint forbids outright: a vertex, an edge, a length, a cell-time, a station,
    # a count of charges
    rules_out: str = ""

    @property
    def template(self) -> str:
        """The encoding's program part (encodings/queries.lp), also the grammar's rule."""
        return self.id.lower()

    @property
    def relevant(self) -> frozenset[Group]:
        """The constraint groups its Π_w relaxes."""
        return relevant(self.family)

    def restriction(self, args: tuple) -> Restriction | None:
        """The constraint as a restriction of its agent's graph (None for the others), so windows
        and plan-length bounds leave out what no plan of the program can use."""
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
    id: QueryId, family: Family, fields: str, canonical: str, observation: str, denial: str, rules_out: str = ""
) -> QueryType:
    return QueryType(id, family, tuple(fields.split()), canonical, observation, denial, rules_out)


QUERY_TYPES: dict[QueryId, QueryType] = {
    t.id: t
    for t in [
        _t(
            QueryId.QW1,
            Family.WAIT,
            "agent place",
            "why does agent {agent} wait at {place}",
            "wait at {place}",
            "not wait at {place}",
        ),
        _t(
            QueryId.QW2,
            Family.WAIT,
            "agent place time",
            "why does agent {agent} wait at {place} at {time}",
            "wait at {place} at step {time}",
            "not wait at {place} at step {time}",
        ),
        _t(
            QueryId.QW3,
            Family.WAIT,
            "agent place time count",
            "why does agent {agent} wait at {place} at {time} for {count} {steps}",
            "wait at {place} at step {time} for {count} {steps}",
            "not wait at {place} at step {time} for {count} {steps}",
        ),
        _t(
            QueryId.QW4,
            Family.WAIT,
            "agent place time count",
            "why does not agent {agent} wait at {place} at {time} for less than {count} {steps}",
            "wait at {place} from step {time} for {count} {steps} or more",
            "wait at {place} at step {time} for less than {count} {steps}",
        ),
        _t(
            QueryId.QC1,
            Family.CHARGE,
            "agent place",
            "why does agent {agent} charge at {place}",
            "charge at {place}",
            "not charge at {place}",
            "station",
        ),
        _t(
            QueryId.QC2,
            Family.CHARGE,
            "agent time",
            "why does agent {agent} charge at time {time}",
            "charge at step {time}",
            "not charge at step {time}",
        ),
        _t(
            QueryId.QC3,
            Family.CHARGE,
            "agent place time",
            "why does agent {agent} charge at {place} at {time}",
            "charge at {place} at step {time}",
            "not charge at {place} at step {time}",
        ),
        _t(
            QueryId.QC4,
            Family.CHARGE,
            "agent count",
            "why does not agent {agent} charge less than {count} {times}",
            "charge {count} {times} or more",
            "charge less than {count} {times}",
            "charges",
        ),
        _t(
            QueryId.QP1,
            Family.PATH,
            "agent count",
            "why does not agent {agent} have a plan shorter than {count}",
            "take a plan of length {count} or more",
            "follow a plan shorter than {count}",
            "length",
        ),
        _t(
            QueryId.QP2,
            Family.PATH,
            "agent place",
            "why does agent {agent} visit {place}",
            "visit {place}",
            "not visit {place}",
            "vertex",
        ),
        _t(
            QueryId.QP3,
            Family.PATH,
            "agent place time",
            "why does agent {agent} visit {place} at {time}",
            "visit {place} at step {time}",
            "not visit {place} at step {time}",
            "cell-time",
        ),
        _t(
            QueryId.QP4,
            Family.PATH,
            "agent place to",
            "why does agent {agent} move from {place} to {to}",
            "move from {place} to {to}",
            "not move from {place} to {to}",
            "edge",
        ),
        _t(
            QueryId.QP5,
            Family.PATH,
            "agent place to time",
            "why does agent {agent} move from {place} to {to} at {time}",
            "move from {place} to {to} at step {time}",
            "not move from {place} to {to} at step {time}",
        ),
        _t(
            QueryId.QU,
            Family.UNSAT,
            "",
            "why does the instance have no solution",
            "have no solution",
            "have a solution",
        ),
    ]
}
BY_TEMPLATE: dict[str, QueryType] = {t.template: t for t in QUERY_TYPES.values()}
"""A query part (solver.QueryPart) or a grammar rule names its type by the template."""
