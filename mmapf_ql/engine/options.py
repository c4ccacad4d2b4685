"""Session options (``set ...`` in scripts): defaults, validation, and the program key they imply."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from mmapf_ql.errors import InputError
from mmapf_ql.model import GOAL_RULES
from mmapf_ql.program import CONSTRAINTS, DEFAULT_PRIORITY, ProgramKey
from mmapf_ql.query.ast import STRATEGIES, SetOption


@dataclass(frozen=True)
class SessionOptions:
    objective: str = "soc"
    time_limit: float | None = None  # seconds per solver call; None: prove optimality
    weights: tuple[tuple[str, int, int], ...] = field(
        default_factory=lambda: tuple((c, 1, DEFAULT_PRIORITY) for c in CONSTRAINTS))
    ties: int = 3  # equally minimal violation sets to report
    threads: int = 1  # more makes clingo a parallel portfolio: faster on hard programs, not deterministic
    keep: bool = True  # an alternative's constraint is kept and it becomes the current plan
    strategy: str = "auto"  # auto | horizon | bounded: which programs answer (engine/bounded.py)

    def apply(self, setting: SetOption) -> SessionOptions:
        value = setting.value
        match setting.option:
            case "time-limit":
                return replace(self, time_limit=float(value) or None)
            case "objective":
                return replace(self, objective=str(value))
            case "ties":
                return replace(self, ties=max(1, int(value)))
            case "threads":
                return replace(self, threads=max(1, int(value)))
            case "keep":
                return replace(self, keep=value == "on")
            case "strategy":
                return replace(self, strategy=str(value))
            case "at-goal":  # a rule of the instance, not an option: Session.set_option applies it
                if value not in GOAL_RULES:
                    raise InputError(f"set at-goal takes {' or '.join(GOAL_RULES)}, not {value!r}")
                return self
            case "weight" | "priority":
                if setting.option == "priority" and int(value) <= 2:
                    raise InputError("relaxed constraints need a priority above the objective's (3 or more)")
                if setting.option == "weight" and int(value) < 1:
                    raise InputError("a weight must be at least 1")
                return replace(self, weights=tuple(
                    (c, int(value) if setting.option == "weight" and c == setting.target else w,
                     int(value) if setting.option == "priority" and c == setting.target else p)
                    for c, w, p in self.weights))
        raise InputError(f"unknown option {setting.option}")

    def key(self, relaxed: frozenset[str] = frozenset(), pruning: bool = True) -> ProgramKey:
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
        return {"objective": self.objective, "time_limit": self.time_limit, "ties": self.ties,
                "threads": self.threads, "keep": self.keep, "strategy": self.strategy,
                "weights": [list(entry) for entry in self.weights]}

    @classmethod
    def from_json(cls, data: dict) -> SessionOptions:
        weights = tuple((str(c), int(w), int(p)) for c, w, p in data["weights"])
        if {c for c, _, _ in weights} != set(CONSTRAINTS):
            raise ValueError("the weights do not name the constraints")
        objective = str(data["objective"])
        if objective not in ("soc", "makespan"):
            raise ValueError(f"unknown objective {objective!r}")
        limit = data.get("time_limit")
        strategy = str(data.get("strategy", "auto"))
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {strategy!r}")
        return cls(objective, float(limit) if limit else None, weights, int(data["ties"]),
                   int(data["threads"]), bool(data["keep"]), strategy)
