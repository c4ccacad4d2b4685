"""Checks of a parsed query against a loaded instance: names that exist, times within the horizon."""

from __future__ import annotations

import difflib
from dataclasses import dataclass

from mmapf_ql.errors import InputError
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
    field: str | None = None  # agent | place | to
    suggestions: tuple[str, ...] = ()


def _unknown(what: str, field: str, name: Name, known) -> Problem:
    numbers = [k for k in known if isinstance(k, int)]
    if isinstance(name, int) and numbers and len(numbers) == len(known) == max(numbers) - min(numbers) + 1:
        return Problem(f"unknown {what} {name} (they are {min(numbers)}..{max(numbers)})", field)
    close = tuple(difflib.get_close_matches(str(name), [str(k) for k in known], n=3, cutoff=0.4))
    return Problem(f"unknown {what} {name}" + (f"; did you mean {' or '.join(close)}?" if close else ""), field, close)


def problems(query: Query, instance: Instance) -> list[Problem]:
    """What is wrong with the query for this instance (empty when it fits)."""
    out = []
    if query.agent is not None and query.agent not in instance.agent_ids:
        ids = instance.agent_ids
        out.append(
            Problem(f"unknown agent {query.agent} (agents: {', '.join(map(str, ids))})", "agent")
            if len(ids) <= 10
            else _unknown("agent", "agent", query.agent, ids)
        )
    for field, place in (("place", query.place), ("to", query.to)):
        if place is not None and not instance.has_vertex(place):
            out.append(_unknown("place", field, place, instance.vertices))
    if query.type in (QueryId.QP4, QueryId.QP5) and not out and (query.place, query.to) not in instance.edge_modes:
        out.append(Problem(f"there is no edge from {query.place} to {query.to}"))
    if query.time is not None and query.time > instance.horizon:
        out.append(Problem(f"time {query.time} is beyond the horizon {instance.horizon}"))
    if query.type in (QueryId.QW3, QueryId.QW4) and query.count is not None and query.count < 1:
        out.append(Problem("the number of steps must be at least 1"))
    return out


def check_query(query: Query, instance: Instance, file: str | None = None) -> None:
    found = problems(query, instance)
    if found:
        span = query.span
        raise QueryError(
            "; ".join(p.message for p in found), file, span.line if span else None, span.column if span else None
        )
