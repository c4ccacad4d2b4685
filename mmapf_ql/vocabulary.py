"""The engine's words: each value that an answer record, an encoding or an editor spells the same
way is a member of a StrEnum here, so code compares members, never bare strings.

A StrEnum member is a ``str``: JSON, msgpack and f-strings write its value, which is the string of
SEMANTICS.md (section 5 for the record) or the ASP name of the encodings. The tables built on these
words are ``mmapf_ql.constraints`` (the constraint groups and their violations) and
``mmapf_ql.query.types`` (the query catalogue).
"""

from __future__ import annotations

from enum import StrEnum


class QueryId(StrEnum):
    """The paper's 14 query types (SEMANTICS.md section 3) and the contrastive, plan-foil,
    what-if and minimal-change types beyond it (section 6)."""

    QW1 = "QW1"
    QW2 = "QW2"
    QW3 = "QW3"
    QW4 = "QW4"
    QC1 = "QC1"
    QC2 = "QC2"
    QC3 = "QC3"
    QC4 = "QC4"
    QP1 = "QP1"
    QP2 = "QP2"
    QP3 = "QP3"
    QP4 = "QP4"
    QP5 = "QP5"
    QU = "QU"
    # why did something not happen
    QN1 = "QN1"
    QN2 = "QN2"
    QN3 = "QN3"
    QN4 = "QN4"
    QN5 = "QN5"
    QN6 = "QN6"
    # "rather than", "instead of"
    QR1 = "QR1"
    QR2 = "QR2"
    QR3 = "QR3"
    QR4 = "QR4"
    QR5 = "QR5"
    # a foil plan, a foil path
    QF1 = "QF1"
    QF2 = "QF2"
    # what-if changes to the instance (kept in the session)
    WI1 = "WI1"
    WI2 = "WI2"
    WI3 = "WI3"
    WI4 = "WI4"
    WI5 = "WI5"
    WI6 = "WI6"
    WI7 = "WI7"
    WI8 = "WI8"
    # the fewest infrastructure changes that would allow an event (its record's type: QM-<inner id>)
    QM = "QM"


class Family(StrEnum):
    """What a query type asks about; the family decides the relevant constraints and whether the
    current plan is revised (Π_c: waits and charges only)."""

    WAIT = "wait"
    CHARGE = "charge"
    PATH = "path"
    UNSAT = "unsat"
    CHANGE = "change"  # a what-if: it changes the instance, not the plan (SEMANTICS.md 6)


class Group(StrEnum):
    """The constraint groups a program relaxes (``relax/1`` in encodings/mmapf.lp)."""

    COLLISION = "collision"
    GOAL = "goal"
    WAYPOINT = "waypoint"
    OBSTACLE = "obstacle"
    BATTERY = "battery"


class Status(StrEnum):
    """How a search ended (``SolveResult.status``), and how the current plan came about
    (``Session.current_status``, the LSP's ``mmapf/solve`` record)."""

    OPTIMAL = "optimal"
    FEASIBLE = "feasible"  # a plan, not proven optimal: a time limit or a conflict cap cut the search
    UNSATISFIABLE = "unsatisfiable"
    UNKNOWN = "unknown"  # neither a plan nor a proof that there is none
    INTERRUPTED = "interrupted"  # cancelled from outside (LSP $/cancelRequest, Ctrl-C)
    GIVEN = "given"  # the current plan was given, not solved

    @property
    def proven(self) -> bool:
        """Whether this is the program's answer: its optimum, or that it has none."""
        return self in (Status.OPTIMAL, Status.UNSATISFIABLE)


class Stop(StrEnum):
    """What cut a search that is not proven."""

    TIME = "time"
    MEMORY = "memory"


class Outcome(StrEnum):
    """An answer's outcome (SEMANTICS.md sections 4-5)."""

    ALTERNATIVE = "alternative"
    NECESSARY = "necessary"
    NO_SOLUTION = "no-solution"
    SOLVABLE = "solvable"
    UNKNOWN = "unknown"
    # SEMANTICS.md 6: a foil plan (QF1), a what-if change (WI), a minimal change (QM)
    VALID = "valid"
    INVALID = "invalid"
    UNCHANGED = "unchanged"
    REPLANNED = "replanned"
    NONE_NEEDED = "none-needed"
    CHANGES = "changes"
    NONE_FOUND = "none-found"


class Comparison(StrEnum):
    """An alternative plan's cost against the current plan's."""

    BETTER = "better"
    SAME = "same"
    WORSE = "worse"


class ProgramKind(StrEnum):
    """The program a counterfactual comes from: Π_c (the current plan revised), Π_w (any plan),
    and QU's Π_w1 (obstacles kept hard) and Π_w2 (only obstacles relaxed)."""

    CURRENT_PLAN = "current-plan"
    ANY_PLAN = "any-plan"
    OBSTACLES_HARD = "obstacles-hard"
    OBSTACLES_ONLY = "obstacles-only"
    FOIL_PLAN = "foil-plan"  # QF1: what the independent checker finds in the foil plan


class Objective(StrEnum):
    """What optimal means (encodings/objective_<name>.lp), before the number of charges."""

    SOC = "soc"  # the sum of plan lengths
    MAKESPAN = "makespan"  # the longest plan


class Strategy(StrEnum):
    """Which programs answer (engine/strategy.py): chosen by the floor's size, or forced."""

    AUTO = "auto"
    HORIZON = "horizon"  # one program per relaxation, every agent wherever the horizon lets it be
    BOUNDED = "bounded"  # cost-bounded programs, proven exact
    NATIVE = "native"  # the native search core for hard programs, cost-bounded programs for the rest

    @property
    def large(self) -> bool:
        """A large floor's strategy: programs grounded per question, bounded by cost."""
        return self in (Strategy.BOUNDED, Strategy.NATIVE)
