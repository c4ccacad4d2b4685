"""Checks of a parsed query against a loaded instance: names that exist, times within the horizon."""

from __future__ import annotations

import difflib
from dataclasses import dataclass

from mmapf_ql.errors import InputError
from mmapf_ql.limits import MAX_HORIZON
from mmapf_ql.model import Instance, Name
from mmapf_ql.query.ast import Query
from mmapf_ql.vocabulary import QueryId


class QueryError(InputError):
    """A well-formed query that does not fit the loaded instance."""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a query; an unknown name says which field it is in and the near
    names its message offers (an editor's quick fixes)."""

    message: str
    field: str | None = None  # agent | place | to | foil | path.<i> (query/names.py's fields)
    suggestions: tuple[str, ...] = ()


def _unknown(what: str, field: str, name: Name, known) -> Problem:
    numbers = [k for k in known if isinstance(k, int)]
    if isinstance(name, int) and numbers and len(numbers) == len(known) == max(numbers) - min(numbers) + 1:
        return Problem(f"unknown {what} {name} (they are {min(numbers)}..{max(numbers)})", field)
    close = tuple(difflib.get_close_matches(str(name), [str(k) for k in known], n=3, cutoff=0.4))
    return Problem(f"unknown {what} {name}" + (f"; did you mean {' or '.join(close)}?" if close else ""), field, close)


_EDGES = {  # the edges a question names: (from, to) fields
    QueryId.QP4: (("place", "to"),),
    QueryId.QP5: (("place", "to"),),
    QueryId.QN6: (("place", "to"),),
    QueryId.QR2: (("place", "to"), ("place", "foil")),
    QueryId.QR3: (("place", "foil"),),
    QueryId.WI5: (("place", "to"),),
}
_FOIL_PLACES = frozenset({QueryId.QR1, QueryId.QR2, QueryId.QR3, QueryId.QR4})
"""The types whose foil is a place (QR5's is a time)."""


def problems(query: Query, instance: Instance) -> list[Problem]:
    """What is wrong with the query for this instance (empty when it fits)."""
    if query.type == QueryId.QM and query.inner is not None:
        return problems(query.inner, instance)
    out = []
    if query.agent is not None and query.agent not in instance.agent_ids:
        ids = instance.agent_ids
        out.append(
            Problem(f"unknown agent {query.agent} (agents: {', '.join(map(str, ids))})", "agent")
            if len(ids) <= 10
            else _unknown("agent", "agent", query.agent, ids)
        )
    places = [("place", query.place), ("to", query.to)]
    if query.type in _FOIL_PLACES:
        places.append(("foil", query.foil))
    places += [(f"path.{i}", x) for i, x in enumerate(query.path or ())]
    for field, place in places:
        if place is not None and not instance.has_vertex(place):
            out.append(_unknown("place", field, place, instance.vertices))
    for x, y in _EDGES.get(query.type, ()) if not out else ():
        edge = (getattr(query, x), getattr(query, y))
        if edge not in instance.edge_modes:
            out.append(Problem(f"there is no edge from {edge[0]} to {edge[1]}", y if y == "foil" else None))
    if query.time is not None and query.time > instance.horizon:
        out.append(Problem(f"time {query.time} is beyond the horizon {instance.horizon}"))
    if query.type in (QueryId.QW3, QueryId.QW4) and query.count is not None and query.count < 1:
        out.append(Problem("the number of steps must be at least 1"))
    out += _foil_problems(query, instance)
    out += _change_problems(query, instance)
    return out


def _foil_problems(query: Query, instance: Instance) -> list[Problem]:
    """A foil that is no alternative: the same place, a later arrival, a path past the horizon."""
    out = []
    if query.type in (QueryId.QR1, QueryId.QR4) and query.place == query.foil:
        out.append(Problem(f"the foil is the same place as what it replaces ({query.place})", "foil"))
    if query.type == QueryId.QR2 and query.to == query.foil:
        out.append(Problem(f"the foil is the same edge as what it replaces (to {query.to})", "foil"))
    if (
        query.type == QueryId.QR5
        and isinstance(query.foil, int)
        and query.count is not None
        and query.foil >= query.count
    ):
        out.append(Problem(f"the foil must arrive earlier than {query.count}, not at {query.foil} (k < l)"))
    if query.type == QueryId.QR5 and query.count is not None and query.count > instance.horizon:
        out.append(Problem(f"time {query.count} is beyond the horizon {instance.horizon}"))
    if query.type == QueryId.QF2 and query.path and len(query.path) - 1 > instance.horizon:
        out.append(Problem(f"the path takes {len(query.path) - 1} steps, beyond the horizon {instance.horizon}"))
    return out


def _change_problems(query: Query, instance: Instance) -> list[Problem]:
    """A what-if change that cannot be made: a battery above the maximum, the only agent removed."""
    out = []
    if query.type == QueryId.WI6 and query.what == "battery" and (query.count or 0) > instance.max_battery:
        out.append(Problem(f"a battery holds at most {instance.max_battery}, not {query.count}"))
    if query.type == QueryId.WI7 and len(instance.agents) == 1 and query.agent in instance.agent_ids:
        out.append(Problem(f"agent {query.agent} is the only agent: without it there is no instance", "agent"))
    if query.type == QueryId.WI8 and query.count is not None and query.count > MAX_HORIZON:
        out.append(Problem(f"the horizon is at most {MAX_HORIZON:,}, not {query.count}"))
    return out


def check_query(query: Query, instance: Instance, file: str | None = None) -> None:
    found = problems(query, instance)
    if found:
        span = query.span
        raise QueryError(
            "; ".join(p.message for p in found), file, span.line if span else None, span.column if span else None
        )
