"""English for violations, in the paper's voice; the checker and the explanations share it."""

from __future__ import annotations

from mmapf_ql.model import Violation

# constraint → (present tense, conditional) templates over agents a/b, time t, location x, y
_PHRASES = {
    "collision": ("agents {a} and {b} collide at {x} at step {t}",
                  "agents {a} and {b} would collide at {x} at step {t}"),
    "swap": ("agents {a} and {b} swap places between {x} and {y} at step {t}",
             "agents {a} and {b} would swap places between {x} and {y} at step {t}"),
    "slow_collision1": ("agents {a} and {b} meet on the slow edge between {x} and {y} at step {t}",
                        "agents {a} and {b} would meet on the slow edge between {x} and {y} at step {t}"),
    "slow_collision2": ("agents {a} and {b} meet on the slow edge between {x} and {y} at step {t}",
                        "agents {a} and {b} would meet on the slow edge between {x} and {y} at step {t}"),
    "goal": ("agent {a} does not reach its goal {x}", "agent {a} would not reach its goal {x}"),
    "waypoint": ("agent {a} does not visit its waypoint {x}", "agent {a} would not visit its waypoint {x}"),
    "obstacle": ("agent {a} runs into the obstacle at {x} at step {t}",
                 "agent {a} would run into the obstacle at {x} at step {t}"),
    "min_battery": ("the battery of agent {a} runs out at step {t} (at {x})",
                    "the battery of agent {a} would run out at step {t} (at {x})"),
    "non_edge": ("agent {a} moves from {x} to {y} at step {t}, which is not an edge of that mode",) * 2,
    "horizon": ("agent {a}'s plan has length {t}, beyond the horizon",) * 2,
    "start": ("agent {a} does not start at its start vertex (it is at {x} at step 0)",) * 2,
    "unknown_vertex": ("agent {a} is at {x} at step {t}, which is not a vertex",) * 2,
    "charge_off_station": ("agent {a} charges at step {t} away from a charging station",) * 2,
    "missing_agent": ("agent {a} has no plan",) * 2,
    "unknown_agent": ("the plan names agent {a}, which the instance does not have",) * 2,
}


def describe_violation(v: Violation, would: bool = False) -> str:
    a = v.agents[0] if v.agents else "?"
    b = v.agents[1] if len(v.agents) > 1 else "?"
    return _PHRASES[v.constraint][1 if would else 0].format(a=a, b=b, t=v.time, x=v.location, y=v.to)


_REPEATABLE = {"collision", "obstacle"}  # phrases that end "at {x} at step {t}" and can share a subject


def describe_violations(violations, would: bool = False) -> str:
    """Violations as one clause list; repeated collisions of one pair (or obstacle hits of one
    agent) share their subject: "agents 1 and 2 would collide at 7 at step 1 and at 6 at step 2"."""
    clauses: list[str] = []
    groups: dict[tuple, int] = {}
    for v in violations:
        key = (v.constraint, v.agents)
        if v.constraint in _REPEATABLE and key in groups:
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
