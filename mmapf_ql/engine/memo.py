"""What every session of one instance shares through the pool: a daemon's second client, a
report's forked workers and an editor's documents get what the first one solved."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from mmapf_ql.model import AgentPlan, Name, Plan
from mmapf_ql.solver import ProgramKey, SolveResult
from mmapf_ql.vocabulary import Status

if TYPE_CHECKING:
    from mmapf_ql.engine.answer import Answer


@dataclass(frozen=True)
class HardProof:
    """What solving a hard program proved, for the relaxed programs of the same question."""

    status: Status
    must: frozenset[Name] = frozenset()  # agents that cannot keep their own constraints even alone


@dataclass
class Shared:
    answers: dict[tuple, tuple[Answer, Plan | None]] = field(default_factory=dict)
    """By (query, kept queries, current plan, options): the answer and its alternative."""
    optima: dict[tuple, SolveResult] = field(default_factory=dict)
    """Π's optimum, by (kept parts, options, whether a plan was given)."""
    proofs: dict[tuple, HardProof] = field(default_factory=dict)
    """By (query parts, objective): what solving their hard program proved."""
    losses: dict[tuple, int] = field(default_factory=dict)
    """By (agent, agent, their query parts): the steps the pair loses alone on the floor (pairs.py)."""
    alone: dict[tuple, AgentPlan | None] = field(default_factory=dict)
    """By (agent, its query parts): one shortest plan of the agent alone (pairs.py)."""
    unrestricted: dict[ProgramKey, None] = field(default_factory=dict)
    """The bounded programs without restrictions the sessions ran, the most recent last."""
    changes: dict[tuple, tuple[Answer, Plan | None, Status]] = field(default_factory=dict)
    """What-if answers, by (change, kept steps, current plan, options) on the floor before the
    change: the answer, the plan current after it and how it came about (engine/whatif.py)."""
