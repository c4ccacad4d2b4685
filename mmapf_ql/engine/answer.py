"""The answer record of one query (SEMANTICS.md section 5); field names are an interface."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from mmapf_ql.model import LEAVE, Cost, Plan, Violation
from mmapf_ql.vocabulary import Comparison, Objective, Outcome, ProgramKind, QueryId, Stop


@dataclass
class Stats:
    calls: int = 0
    models: int = 0
    seconds: float = 0.0
    optimal: bool = True  # false once a time limit (or the memory budget) cut a search
    stopped: Stop | None = None  # why

    def add(self, result) -> None:
        self.calls += 1
        self.models += result.models
        self.seconds += result.seconds
        if not result.proven:
            self.optimal = False
            self.stopped = self.stopped or result.stopped

    def to_json(self) -> dict:
        return {"calls": self.calls, "models": self.models, "seconds": round(self.seconds, 3)}


def plan_positions(plan: Plan) -> dict[str, list]:
    return {str(p.agent): list(p.path) for p in plan}


@dataclass(frozen=True)
class Gap:
    """What an unproven search proved: the first objective level it searched (the sum of costs or
    the makespan of a plan, or the penalty of a relaxed program's violations) is at least
    ``lower`` for every plan, and ``upper`` for the best plan found (None: none found)."""

    level: str  # "sum_of_costs", "makespan" or "violations"
    lower: int
    upper: int | None = None

    @property
    def percent(self) -> float | None:
        """How far the plan found may be from the best there is, in per cent of the bound."""
        if self.upper is None or self.lower <= 0:
            return None
        return 100.0 * (self.upper - self.lower) / self.lower

    def to_json(self) -> dict:
        return {"lower": self.lower, "upper": self.upper, "level": self.level}


@dataclass(frozen=True)
class Alternative:
    comparison: Comparison
    cost: Cost
    plan: Plan

    def to_json(self) -> dict:
        return {
            "comparison": str(self.comparison),
            "cost": self.cost.to_json(),
            "plan": plan_positions(self.plan),
            "charges": {str(p.agent): list(p.charges) for p in self.plan},
        }


@dataclass(frozen=True)
class Counterfactual:
    program: ProgramKind
    violations: tuple[Violation, ...]
    plan: Plan | None  # None: even the relaxed program has no answer set (or none was found in time)
    proven: bool = True  # False: the search stopped (time limit, memory budget) before it proved this

    def to_json(self) -> dict:
        return {
            "program": str(self.program),
            "violations": [v.to_json() for v in self.violations],
            "plan": plan_positions(self.plan) if self.plan is not None else None,
        }


def agreement(
    answer: Answer, objective: Objective, penalty: Callable[[tuple[Violation, ...]], tuple[int, ...]]
) -> tuple:
    """What two engines (or two versions) must agree on where both proved their answers: the
    outcome, the comparison, the alternative's cost under the objective (the other cost fields are
    not optimised), and per counterfactual program the penalty of its violations and its plan's
    cost. Equally good answers may differ in which plan or which violations, not in these.
    ``penalty``: the options' (``SessionOptions.penalty``)."""
    alt = answer.alternative
    relaxed: dict[ProgramKind, tuple] = {}
    for cf in answer.counterfactuals:
        cost = cf.plan.cost.key(objective) if cf.plan is not None else None
        relaxed.setdefault(cf.program, (penalty(cf.violations), cost))
    return (
        answer.outcome,
        alt.comparison if alt else None,
        alt.cost.key(objective) if alt else None,
        tuple(sorted(relaxed.items())),
    )


@dataclass
class Answer:
    query: str  # the canonical sentence
    type: QueryId | str  # the type's id; a minimal-change question's is "QM-<inner id>"
    outcome: Outcome
    explanation: str = ""
    alternative: Alternative | None = None
    counterfactuals: list[Counterfactual] = field(default_factory=list)
    stats: Stats = field(default_factory=Stats)
    current: Plan | None = None  # the plan the query was asked about (for marking differences)
    solution: Plan | None = None  # QU: the plan that shows the instance is solvable
    at_goal: str = LEAVE  # the instance's goal rule: every plan and cost above is under it
    gap: Gap | None = None  # what the first unproven search proved (None: every search proved its answer)
    comparison_proven: bool = True  # the alternative's comparison holds for the best plan too
    change: dict | None = None  # a what-if's change (SEMANTICS.md 6: WI1-WI8)
    changes: list[dict] | None = None  # a minimal-change question's changes, each as a what-if's (QM)
    foil_optimum: int | None = None  # QF1: the first objective level of Π's optimum (None: not proven)

    @property
    def outcome_proven(self) -> bool:
        return self.outcome != Outcome.UNKNOWN

    @property
    def optimal(self) -> bool:
        return self.stats.optimal

    def to_json(self) -> dict:
        """SEMANTICS.md section 5's record; under the stay rule it also says so (``at_goal``), since
        its plans and costs mean something else then. The values are plain strings (SEMANTICS.md's),
        whatever reads the record."""
        out = {
            "query": self.query,
            "type": str(self.type),
            "outcome": str(self.outcome),
            "alternative": self.alternative.to_json() if self.alternative else None,
            "counterfactuals": [c.to_json() for c in self.counterfactuals],
            "explanation": self.explanation,
            "optimal": self.optimal,
            "stats": self.stats.to_json(),
        }
        if self.change is not None:
            out["change"] = self.change
        if self.changes is not None:
            out["changes"] = self.changes
        if not self.optimal:
            if self.gap is not None:
                out["bounds"] = self.gap.to_json()
            out["proven"] = {
                "outcome": self.outcome_proven,
                "comparison": self.comparison_proven if self.alternative else None,
                "optimal": False,
            }
        if self.at_goal != LEAVE:
            out["at_goal"] = self.at_goal
        return out
