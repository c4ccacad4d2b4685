"""English for violations, in the paper's voice; the checker and the explanations share it."""

from __future__ import annotations

from mmapf_ql.constraints import CONSTRAINT
from mmapf_ql.model import Violation

_FAULTS = {  # what only the plan checker finds (no program derives it), over agent a, time t, places x, y
    "non_edge": "agent {a} moves from {x} to {y} at step {t}, which is not an edge of that mode",
    "horizon": "agent {a}'s plan has length {t}, beyond the horizon",
    "start": "agent {a} does not start at its start vertex (it is at {x} at step 0)",
    "unknown_vertex": "agent {a} is at {x} at step {t}, which is not a vertex",
    "charge_off_station": "agent {a} charges at step {t} away from a charging station",
    "missing_agent": "agent {a} has no plan",
    "unknown_agent": "the plan names agent {a}, which the instance does not have",
    "assumption": "agent {a}'s plan breaks a constraint the session keeps",
}


def _phrase(constraint: str, would: bool) -> str:
    row = CONSTRAINT.get(constraint)
    if row is None:
        return _FAULTS[constraint]
    return row.would if would else row.present


def describe_violation(v: Violation, would: bool = False) -> str:
    a = v.agents[0] if v.agents else "?"
    b = v.agents[1] if len(v.agents) > 1 else "?"
    return _phrase(v.constraint, would).format(a=a, b=b, t=v.time, x=v.location, y=v.to)


def describe_violations(violations, would: bool = False) -> str:
    """Violations as one clause list; repeated collisions of one pair (or obstacle hits of one
    agent) share their subject: "agents 1 and 2 would collide at 7 at step 1 and at 6 at step 2"."""
    clauses: list[str] = []
    groups: dict[tuple, int] = {}
    for v in violations:
        key = (v.constraint, v.agents)
        row = CONSTRAINT.get(v.constraint)
        if row is not None and row.shares_subject and key in groups:
            clauses[groups[key]] += f" and at {v.location} at step {v.time}"
        else:
            groups[key] = len(clauses)
            clauses.append(describe_violation(v, would))
    return join_clauses(clauses)


def join_clauses(parts: list[str]) -> str:
    """'p', 'p and q', 'p, q and r'."""
    if len(parts) <= 1:
        return "".join(parts)
    return ", ".join(parts[:-1]) + " and " + parts[-1]
