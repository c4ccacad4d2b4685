"""Checks of a parsed query against a loaded instance: names that exist, times within the horizon."""

from __future__ import annotations

import difflib

from mmapf_ql.errors import InputError
from mmapf_ql.model import Instance, Name
from mmapf_ql.query.ast import Query
from mmapf_ql.vocabulary import QueryId


class QueryError(InputError):
    """A well-formed query that does not fit the loaded instance."""


def _suggest(name: Name, known) -> str:
    numbers = [k for k in known if isinstance(k, int)]
    if isinstance(name, int) and numbers and len(numbers) == len(known) == max(numbers) - min(numbers) + 1:
        return f" (they are {min(numbers)}..{max(numbers)})"
    close = difflib.get_close_matches(str(name), [str(k) for k in known], n=3, cutoff=0.4)
    return f"; did you mean {' or '.join(close)}?" if close else ""


def problems(query: Query, instance: Instance) -> list[str]:
    """What is wrong with the query for this instance, in words (empty when it fits)."""
    out = []
    if query.agent is not None and query.agent not in instance.agent_ids:
        ids = instance.agent_ids
        out.append(f"unknown agent {query.agent} (agents: {', '.join(map(str, ids))})" if len(ids) <= 10
                   else f"unknown agent {query.agent}" + _suggest(query.agent, ids))
    for place in (query.place, query.to):
        if place is not None and not instance.has_vertex(place):
            out.append(f"unknown place {place}" + _suggest(place, instance.vertices))
    if query.type in (QueryId.QP4, QueryId.QP5) and not out and (query.place, query.to) not in instance.edge_modes:
        out.append(f"there is no edge from {query.place} to {query.to}")
    if query.time is not None and query.time > instance.horizon:
        out.append(f"time {query.time} is beyond the horizon {instance.horizon}")
    if query.type in (QueryId.QW3, QueryId.QW4) and query.count is not None and query.count < 1:
        out.append("the number of steps must be at least 1")
    return out


def check_query(query: Query, instance: Instance, file: str | None = None) -> None:
    found = problems(query, instance)
    if found:
        span = query.span
        raise QueryError("; ".join(found), file, span.line if span else None, span.column if span else None)
