"""Session options (``set ...`` in scripts): defaults, validation, and the program key they imply."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TypeGuard

from mmapf_ql.constraints import CONSTRAINT
from mmapf_ql.errors import InputError
from mmapf_ql.limits import DEFAULT_BUDGET, MAX_TIME_LIMIT, is_whole
from mmapf_ql.memory_limit import DEFAULT_MEMORY_MB, RAM_MB
from mmapf_ql.model import GOAL_RULES
from mmapf_ql.query.ast import SetOption
from mmapf_ql.solver.key import OBJECTIVES, ProgramKey, default_weights
from mmapf_ql.vocabulary import Group, Objective, Strategy


@dataclass(frozen=True)
class SessionOptions:
    objective: Objective = Objective.SOC
    time_limit: float | None = DEFAULT_BUDGET  # a question's budget in seconds; None: until proven
    weights: tuple[tuple[str, int, int], ...] = field(default_factory=default_weights)
    ties: int = 3  # equally minimal violation sets to report
    threads: int = 1  # more makes clingo a parallel portfolio: faster on hard programs, not deterministic
    keep: bool = True  # an alternative's constraint is kept and it becomes the current plan
    strategy: Strategy = Strategy.AUTO
    memory_limit: float | None = DEFAULT_MEMORY_MB  # megabytes one program may take (estimated before grounding)
    change_budget: int = 3  # the most changes of the floor "what would let ..." looks for (SEMANTICS.md 6)

    def __post_init__(self) -> None:
        """Every way in (``set``, the CLI, a daemon's ``open``, a snapshot) is checked here, so
        that nothing out of range reaches clingo's 32-bit integers or its thread limit."""
        if self.objective not in OBJECTIVES:
            raise InputError(f"the objective is {' or '.join(OBJECTIVES)}, not {self.objective!r}")
        object.__setattr__(self, "objective", Objective(self.objective))  # from JSON or the CLI: a str
        limit = self.time_limit
        if limit is not None and (not _number(limit) or not 0 < limit <= MAX_TIME_LIMIT):
            raise InputError(f"a time limit is a number of seconds up to {MAX_TIME_LIMIT:g}, not {limit!r}")
        if not is_whole(self.ties, 1, MAX_TIES):
            raise InputError(f"ties is a whole number from 1 to {MAX_TIES}, not {self.ties!r}")
        if not is_whole(self.threads, 1, MAX_THREADS):
            raise InputError(f"threads is a whole number from 1 to {MAX_THREADS}, not {self.threads!r}")
        if not isinstance(self.keep, bool):
            raise InputError(f"keep is true or false, not {self.keep!r}")
        if self.memory_limit is None:  # not given: the default
            object.__setattr__(self, "memory_limit", DEFAULT_MEMORY_MB)
        if not _number(self.memory_limit) or not 1 <= self.memory_limit <= RAM_MB:
            raise InputError(
                f"the memory limit is a number of megabytes from 1 to {RAM_MB:,} (this machine's), "
                f"not {self.memory_limit!r}"
            )
        if not is_whole(self.change_budget, 0, MAX_CHANGES):
            raise InputError(f"the change budget is a whole number from 0 to {MAX_CHANGES}, not {self.change_budget!r}")
        if self.strategy not in tuple(Strategy):
            raise InputError(f"the strategy is {', '.join(Strategy)}, not {self.strategy!r}")
        object.__setattr__(self, "strategy", Strategy(self.strategy))
        if not isinstance(self.weights, tuple) or sorted(c for c, _, _ in self.weights) != sorted(CONSTRAINT):
            raise InputError("the weights must name each constraint once")
        for c, w, p in self.weights:
            if not is_whole(w, 1, MAX_WEIGHT):
                raise InputError(f"a weight is a whole number from 1 to {MAX_WEIGHT}, not {w!r} ({c})")
            if not is_whole(p, 3, MAX_WEIGHT):
                raise InputError(
                    f"a priority is a whole number from 3 (above the objective's) to {MAX_WEIGHT}, not {p!r} ({c})"
                )

    def apply(self, setting: SetOption) -> SessionOptions:
        value = setting.value
        match setting.option:
            case "time-limit":  # "none" (or 0) lifts it
                return replace(self, time_limit=(_number(value) and float(value)) or None)
            case "objective":
                return replace(self, objective=Objective(str(value)))
            case "ties":
                return replace(self, ties=int(value))
            case "threads":
                return replace(self, threads=int(value))
            case "keep":
                return replace(self, keep=value == "on")
            case "strategy":
                return replace(self, strategy=Strategy(str(value)))
            case "memory-limit":  # a number from the parser; __post_init__ checks its range
                return replace(self, memory_limit=float(value))
            case "change-budget":
                return replace(self, change_budget=int(value))
            case "at-goal":  # a rule of the instance, not an option: Session.set_option applies it
                if value not in GOAL_RULES:
                    raise InputError(f"set at-goal takes {' or '.join(GOAL_RULES)}, not {value!r}")
                return self
            case "weight" | "priority":
                return replace(
                    self,
                    weights=tuple(
                        (
                            c,
                            int(value) if setting.option == "weight" and c == setting.target else w,
                            int(value) if setting.option == "priority" and c == setting.target else p,
                        )
                        for c, w, p in self.weights
                    ),
                )
        raise InputError(f"unknown option {setting.option}")

    @property
    def memory_mb(self) -> float:
        """The memory limit in force: ``memory_limit``, which __post_init__ sets when it is not given."""
        if self.memory_limit is None:
            raise ValueError("SessionOptions.__post_init__ sets the memory limit")
        return self.memory_limit

    def key(self, relaxed: frozenset[Group] = frozenset(), pruning: bool = True) -> ProgramKey:
        # weights only matter where something is relaxed; sharing the hard program's key saves a grounding
        return ProgramKey(relaxed, self.objective, self.weights if relaxed else (), pruning)

    def penalty(self, violations) -> tuple[int, ...]:
        """The weak constraints' cost of a violation set, highest priority first."""
        table = {c: (w, p) for c, w, p in self.weights}
        by_priority: dict[int, int] = {}
        for v in violations:
            w, p = table[v.constraint]
            by_priority[p] = by_priority.get(p, 0) + w
        return tuple(by_priority.get(p, 0) for p in sorted({p for _, _, p in self.weights}, reverse=True))

    def to_json(self) -> dict:
        """Plain data (``show state`` prints it: a StrEnum's repr would show its class)."""
        return {
            "objective": str(self.objective),
            "time_limit": self.time_limit,
            "ties": self.ties,
            "threads": self.threads,
            "keep": self.keep,
            "strategy": str(self.strategy),
            "memory_limit": self.memory_limit,
            "change_budget": self.change_budget,
            "weights": [list(entry) for entry in self.weights],
        }

    @classmethod
    def from_json(cls, data: dict) -> SessionOptions:
        """Options as ``to_json`` wrote them (a snapshot, a daemon's ``open``): validated, not coerced."""
        if not isinstance(data, dict) or set(data) - set(cls.__dataclass_fields__):
            raise InputError(f"options are a map of {', '.join(cls.__dataclass_fields__)}")
        fields = dict(data)
        if "weights" in fields:
            weights = fields["weights"]
            if not isinstance(weights, (list, tuple)) or not all(
                isinstance(e, (list, tuple)) and len(e) == 3 and isinstance(e[0], str) for e in weights
            ):
                raise InputError("the weights are a list of [constraint, weight, priority]")
            fields["weights"] = tuple(tuple(e) for e in weights)
        return cls(**fields)


MAX_TIES, MAX_THREADS, MAX_WEIGHT, MAX_CHANGES = 1000, 64, 1_000_000, 20


def _number(value: object) -> TypeGuard[float]:
    return (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and value == value
        and abs(value) != float("inf")
    )
