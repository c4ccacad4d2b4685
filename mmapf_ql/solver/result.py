"""What one search of a program found, and what it proved."""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.model import Plan, Violation
from mmapf_ql.vocabulary import Status, Stop


@dataclass
class SolveResult:
    status: Status  # never GIVEN
    plan: Plan | None = None
    violations: tuple[Violation, ...] = ()
    cost: tuple[int, ...] = ()
    models: int = 0
    seconds: float = 0.0
    ties: tuple[tuple[Plan, tuple[Violation, ...]], ...] = ()  # other optimal answers, other violations
    stopped: Stop = Stop.TIME  # what cut a search that is not proven
    bound: int | None = None  # a proven lower bound on the objective's first level, where known

    @property
    def found(self) -> bool:
        return self.plan is not None

    @property
    def found_plan(self) -> Plan:
        """The plan of a result that ``found`` one (an optimal one has)."""
        if self.plan is None:
            raise ValueError(f"a {self.status} result has no plan")
        return self.plan

    @property
    def optimal(self) -> bool:
        return self.status == Status.OPTIMAL

    @property
    def proven(self) -> bool:
        return self.status.proven
