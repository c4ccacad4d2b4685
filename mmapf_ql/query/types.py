"""The 14 query types: for each, its id, its canonical sentence, its template's arguments,
the constraint groups relevant to it, and the words its explanations use. Everything else
(grammar transformer, printer, engine, explanations) looks a type up here.
"""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.windows import Restriction

WAIT_RELEVANT = frozenset({"collision", "obstacle", "waypoint"})
CHARGE_RELEVANT = frozenset({"battery", "goal", "obstacle", "waypoint"})
ALL_RELEVANT = frozenset({"collision", "goal", "waypoint", "obstacle", "battery"})


@dataclass(frozen=True)
class QueryType:
    id: str
    family: str  # wait | charge | path | unsat
    fields: tuple[str, ...]  # Query fields, in the order of the template's parameters
    canonical: str  # the printer's sentence; {steps}/{times} agree with the count
    observation: str  # what the engineer saw: "agent {agent} waits at {place}"
    denial: str  # the hard constraint's wording: "agent {agent} does not wait at {place}"
    relevant: frozenset[str]
    rules_out: str = ""  # what the hard constraint forbids outright: a vertex, an edge, a length, a cell-time

    @property
    def template(self) -> str:
        """The encoding's program part (encodings/queries.lp)."""
        return self.id.lower()

    def restriction(self, args: tuple) -> Restriction | None:
        """The constraint as a restriction of its agent's graph (None for the others), so windows
        and plan-length bounds leave out what no plan of the program can use."""
        named = dict(zip(self.fields, args))
        match self.rules_out:
            case "vertex":
                return Restriction(vertices=frozenset({named["place"]}))
            case "edge":
                return Restriction(edges=frozenset({(named["place"], named["to"])}))
            case "length":
                return Restriction(longest=named["count"] - 1)
            case "cell-time":
                return Restriction(absent=frozenset({(named["time"], named["place"])}))
        return None


def _t(id, family, fields, canonical, observation, denial, relevant, rules_out=""):
    return QueryType(id, family, tuple(fields.split()), canonical, observation, denial, relevant, rules_out)


QUERY_TYPES: dict[str, QueryType] = {t.id: t for t in [
    _t("QW1", "wait", "agent place", "why does agent {agent} wait at {place}",
       "wait at {place}", "not wait at {place}", WAIT_RELEVANT),
    _t("QW2", "wait", "agent place time", "why does agent {agent} wait at {place} at {time}",
       "wait at {place} at step {time}", "not wait at {place} at step {time}", WAIT_RELEVANT),
    _t("QW3", "wait", "agent place time count",
       "why does agent {agent} wait at {place} at {time} for {count} {steps}",
       "wait at {place} at step {time} for {count} {steps}",
       "not wait at {place} at step {time} for {count} {steps}", WAIT_RELEVANT),
    _t("QW4", "wait", "agent place time count",
       "why does not agent {agent} wait at {place} at {time} for less than {count} {steps}",
       "wait at {place} from step {time} for {count} {steps} or more",
       "wait at {place} at step {time} for less than {count} {steps}", WAIT_RELEVANT),
    _t("QC1", "charge", "agent place", "why does agent {agent} charge at {place}",
       "charge at {place}", "not charge at {place}", CHARGE_RELEVANT),
    _t("QC2", "charge", "agent time", "why does agent {agent} charge at time {time}",
       "charge at step {time}", "not charge at step {time}", CHARGE_RELEVANT),
    _t("QC3", "charge", "agent place time", "why does agent {agent} charge at {place} at {time}",
       "charge at {place} at step {time}", "not charge at {place} at step {time}", CHARGE_RELEVANT),
    _t("QC4", "charge", "agent count",
       "why does not agent {agent} charge less than {count} {times}",
       "charge {count} {times} or more", "charge less than {count} {times}", CHARGE_RELEVANT),
    _t("QP1", "path", "agent count", "why does not agent {agent} have a plan shorter than {count}",
       "take a plan of length {count} or more", "follow a plan shorter than {count}", ALL_RELEVANT, "length"),
    _t("QP2", "path", "agent place", "why does agent {agent} visit {place}",
       "visit {place}", "not visit {place}", ALL_RELEVANT, "vertex"),
    _t("QP3", "path", "agent place time", "why does agent {agent} visit {place} at {time}",
       "visit {place} at step {time}", "not visit {place} at step {time}", ALL_RELEVANT, "cell-time"),
    _t("QP4", "path", "agent place to", "why does agent {agent} move from {place} to {to}",
       "move from {place} to {to}", "not move from {place} to {to}", ALL_RELEVANT, "edge"),
    _t("QP5", "path", "agent place to time",
       "why does agent {agent} move from {place} to {to} at {time}",
       "move from {place} to {to} at step {time}", "not move from {place} to {to} at step {time}",
       ALL_RELEVANT),
    _t("QU", "unsat", "", "why does the instance have no solution",
       "have no solution", "have a solution", ALL_RELEVANT),
]}
