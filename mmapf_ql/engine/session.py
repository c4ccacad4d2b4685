"""A session: the hypothetical-reasoning state the paper's Π^k_h builds up over queries.

It holds the instance, the current plan, the stack of constraints kept from earlier queries and
the options; its grounded programs (one per relaxation set) and answers live in a ProgramPool,
so the second question about a warehouse is answered without grounding again.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from mmapf_ql.check import check_plan
from mmapf_ql.engine.answer import Answer
from mmapf_ql.engine.bounded import HORIZON_CONFLICTS, BoundedSearch, choose
from mmapf_ql.engine.explain import explain
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.errors import InputError
from mmapf_ql.model import Instance, Plan
from mmapf_ql.program import TRIPLE_BYTES, grounding_size, triples_within
from mmapf_ql.query.ast import Query, SetOption
from mmapf_ql.query.semantic import check_query
from mmapf_ql.solver import GroundedProgram, ProgramPool, Progress, QueryPart, SolveResult
from mmapf_ql.vocabulary import Group, QueryId, Status, Stop, Strategy
from mmapf_ql.wording import describe_violation


class Cancelled(Exception):
    """The session was interrupted (LSP $/cancelRequest, Ctrl-C) while solving."""


@dataclass(frozen=True)
class Step:
    """One kept constraint and the plan that was current before it."""

    query: Query
    previous: Plan | None


class Session:
    def __init__(
        self,
        instance: Instance,
        plan: Plan | None = None,
        options: SessionOptions | None = None,
        progress: Progress | None = None,
        pool: ProgramPool | None = None,
    ):
        self.instance = instance
        self.options = options or SessionOptions()
        self.progress = progress
        self.pool = pool or ProgramPool()
        # shared through the pool: a second client of a daemon gets the answers the first one got
        self._cache: dict[tuple, tuple[Answer, Plan | None]] = self.pool.memo(instance, "answers")
        self._optimum: dict[tuple, SolveResult] = self.pool.memo(instance, "optima")
        self._cancelled = False
        self.bounded = BoundedSearch(self)
        self.chosen = choose(instance)  # the horizon program, or bounded programs (large floors)
        self.steps: list[Step] = []
        self.last_alternative: tuple[Query, Plan] | None = None
        self.given_plan: Plan | None = None
        self._current: Plan | None = None
        self._current_known = False
        self.current_status = Status.UNKNOWN  # how the current plan came about
        if plan is not None:
            self.use_plan(plan)

    # ---- state ---------------------------------------------------------------------------
    @property
    def strategy(self) -> Strategy:
        """The programs in effect: the option's (``set strategy``), or under auto ``choose``'s."""
        return self.options.strategy if self.options.strategy != Strategy.AUTO else self.chosen

    @property
    def kept(self) -> tuple[Query, ...]:
        return tuple(step.query for step in self.steps)

    def kept_parts(self) -> list[QueryPart]:
        return [QueryPart.of(q) for q in self.kept]

    def use_plan(self, plan: Plan) -> None:
        """Take a given plan as the current one; it must be a valid plan of the instance."""
        self._valid(plan, "the plan")
        self.given_plan = plan
        self.steps.clear()
        self._set_current(plan)

    def restore(self, given: Plan | None, steps: list[tuple[Query, Plan | None]], current: Plan | None) -> None:
        """The state a snapshot saved, trusted no more than user input: every plan must be a valid
        plan of the instance and every kept question must be about it."""
        if given is not None:
            self.use_plan(given)
        for query, previous in steps:
            check_query(query, self.instance)
            self._valid(previous, "a kept step's plan")
            self.steps.append(Step(query, previous))
        self._valid(current, "the current plan")
        self._set_current(current)

    def _valid(self, plan: Plan | None, which: str, instance: Instance | None = None) -> None:
        instance = instance or self.instance
        if plan is not None and (broken := check_plan(instance, plan)):
            listed = "; ".join(describe_violation(v) for v in broken[:5])
            rule = f" under at-goal {instance.at_goal}" if instance is not self.instance else " for this instance"
            raise InputError(f"{which} is not valid{rule}: {listed}")

    def _set_current(self, plan: Plan | None) -> None:
        self._current, self._current_known = plan, True
        self.current_status = Status.GIVEN if plan is not None else Status.UNSATISFIABLE

    def current_plan(self) -> Plan | None:
        """The plan queries are about: the given plan, else the optimum of Π (computed once per
        kept constraints and options)."""
        if not self._current_known:
            result = self._base()
            self._set_current(result.plan)
            self.current_status = result.status
        return self._current

    def prepare(self) -> SolveResult:
        """Π's optimum in the current state, solved ahead of the questions: each question's search
        starts from it, and the first one asked otherwise pays its proof (a generated M2-sized
        floor's 9.4 s of a 9.9 s answer). The language server calls this while the editor is idle."""
        self.current_plan()  # without a plan given, that is Π's optimum
        return self._base()

    def require_plan(self) -> Plan:
        """The current plan, or an error that says why there is none."""
        plan = self.current_plan()
        if plan is not None:
            return plan
        if self.current_status == Status.UNSATISFIABLE:
            raise InputError(
                "there is no current plan: the instance has no solution within the horizon; "
                "ask 'why does the instance have no solution'"
            )
        raise InputError(
            f"no plan was found within the time limit of {self.options.time_limit:g} s; raise it with 'set time-limit'"
        )

    def set_option(self, setting: SetOption) -> None:
        before = self.options
        self.options = self.options.apply(setting)
        if setting.option == "at-goal":
            self._use_goal_rule(str(setting.value))
        elif self.options.objective != before.objective and self.given_plan is None:
            self._current_known = False  # what "optimal" means changed

    def _use_goal_rule(self, rule: str) -> None:
        """``set at-goal``: the instance with that rule. A given plan (and the current plan built on
        it) must still be valid; without one the optimum is solved again. Answers are remembered
        per instance, so each rule has its own."""
        instance = self.instance.with_at_goal(rule)
        if self.given_plan is not None:
            for which, plan in (("given", self.given_plan), ("current", self._current)):
                self._valid(plan, f"the {which} plan", instance)
        self.instance = instance
        self._cache = self.pool.memo(instance, "answers")
        self._optimum = self.pool.memo(instance, "optima")
        if self.given_plan is None:
            self._current_known = False

    # ---- hypothetical steps --------------------------------------------------------------
    def keep(self, query: Query, plan: Plan | None) -> None:
        self.steps.append(Step(query, self._current))
        if plan is not None:
            self._set_current(plan)

    def assume(self, query: Query) -> Plan | None:
        """Keep the query's constraint without asking. If the current plan breaks it, the optimum
        of the new Π becomes the current plan (returned), or there is none when Π has no plan;
        otherwise the plan stays."""
        current = self.current_plan()
        active = [*self.kept_parts(), QueryPart.of(query)]
        check = self.solve(frozenset(), active, fixed=current) if current is not None else None
        if check is not None and not check.found and check.status != Status.UNSATISFIABLE:
            raise InputError(
                "could not check the current plan against the assumption before the search "
                f"stopped ({check.status}); nothing was assumed"
            )
        broken = check is not None and not check.found
        result = self.solve(frozenset(), active) if broken else None
        self.steps.append(Step(query, current))
        if result is not None:
            self._set_current(result.plan)
            if result.plan is None:  # none exists, or none was found in time: not the same thing
                self.current_status = result.status
        elif current is None:
            self._set_current(None)
        return result.plan if result is not None else None

    def accept(self) -> Plan:
        if self.last_alternative is None:
            raise InputError("there is no alternative plan to accept: ask a question first")
        query, plan = self.last_alternative
        if self._current != plan:
            self.keep(query, plan)
        return plan

    def undo(self) -> Query:
        if not self.steps:
            raise InputError("nothing to undo: no constraint is kept")
        step = self.steps.pop()
        self._set_current(step.previous)
        return step.query

    def reset(self) -> None:
        self.steps.clear()
        self.last_alternative = None
        if self.given_plan is not None:
            self._set_current(self.given_plan)
        else:
            self._current_known = False

    def restart(self, options: SessionOptions) -> None:
        """Back to a freshly loaded instance (no given plan, nothing kept), keeping what was
        grounded and answered: replaying a script costs no new solving."""
        self.given_plan = None
        self.options = options
        self.reset()

    # ---- solving -------------------------------------------------------------------------
    def program(self, relaxed: frozenset[Group]) -> GroundedProgram:
        """The horizon program, if it fits the memory limit: a clear refusal beats an OOM kill."""
        key = self.options.key(relaxed)
        size = grounding_size(self.instance, key)
        if size > triples_within(self.options.memory_mb):
            need = size * TRIPLE_BYTES / 1e6
            raise InputError(
                f"this program would take about {need:,.0f} MB to ground, over the memory limit of "
                f"{self.options.memory_limit:,g} MB: raise it (--memory-limit, set memory-limit), "
                "shorten the horizon, or let the bounded programs answer (set strategy auto)"
            )
        return self.pool.get(self.instance, key, self.options.threads)

    def solve(
        self,
        relaxed: frozenset[Group],
        active: list[QueryPart],
        fixed: Plan | None = None,
        ties: int = 1,
        near: Plan | None = None,
        seen: SolveResult | None = None,
        prove: bool = False,
    ) -> SolveResult:
        """``seen``: a plan of this (relaxed) program found already, which a bounded search can
        start from; ``prove``: only a proven optimum is of use (no anytime plan within the limit)."""
        if self._cancelled:
            raise Cancelled()
        strategy = self.strategy
        # auto, small floor: a relaxed program gets a fixed effort in the horizon program; one that
        # does not prove within it goes to the bounded search, which proves it in seconds (at once
        # where the agents that must break their own constraints are known to settle it)
        auto = self.options.strategy == Strategy.AUTO
        capped = auto and bool(relaxed) and fixed is None
        if strategy == Strategy.BOUNDED or (capped and self.bounded.breakers_first(relaxed, active)):
            result = self._solve_bounded(relaxed, active, fixed, ties, near, seen)
        else:
            hard = not relaxed and fixed is None
            question = hard and active != self.kept_parts()
            # a hard Π_h costs at least Π's optimum: once that is known, a plan reaching it is optimal.
            # With a plan given, auto proves Π once here, instead of every Π_h proving it again
            stuck = self.bounded.stuck(active) if hard else None
            floor = self._floor(prove=auto) if question and not stuck else None
            along = (lambda: self._guided(active, near, floor)) if auto and ties == 1 and floor is not None else None
            result = stuck or self._horizon(
                relaxed, active, fixed, ties, near, HORIZON_CONFLICTS if capped else None, floor, along, prove
            )
            if auto and hard and result.status == Status.UNSATISFIABLE:
                self.bounded.unsatisfiable(active)  # what its relaxed programs start from (once)
            if capped and not result.proven and not self._cancelled and result.status != Status.INTERRUPTED:
                result = self._solve_bounded(relaxed, active, fixed, ties, near, _better(result, seen))
        if self._cancelled or result.status == Status.INTERRUPTED:
            raise Cancelled()
        return result

    def _horizon(
        self, relaxed, active, fixed, ties, near, conflicts=None, floor=None, along=None, prove=False
    ) -> SolveResult:
        return self.program(relaxed).solve(
            active,
            fixed=fixed,
            ties=ties,
            time_limit=self.options.time_limit,
            progress=self.progress,
            near=near,
            owner=self,
            conflicts=conflicts,
            floor=floor,
            along=along,
            prove=prove,
        )

    def _guided(self, active, near: Plan | None, floor: tuple[int, ...]) -> SolveResult | None:
        """A Π_h plan at Π's optimum, searched for along the current plan, where there is one."""
        if near is None or self._cancelled:
            return None
        return self.guide_program().at_floor(active, floor, near, self.options.time_limit, self.progress, owner=self)

    def guide_program(self) -> GroundedProgram:
        """A copy of the hard horizon program for the searches along a plan: their heuristic would
        perturb the shared program that every later question asks (a generated floor's 26
        questions 36 -> 62 s when it did)."""
        return self.pool.get(self.instance, replace(self.options.key(), guide=True), self.options.threads)

    def _base(self) -> SolveResult:
        """Π's optimum, solved once per kept constraints and options (and shared through the pool).
        With a plan given, that plan is the anytime answer, and Π's optimum is of use only as a
        proven floor: the whole time limit goes to the proof (a generated floor's Π proves in
        28-35 s; with half the 60 s limit before branch-and-bound, it did or did not by the noise)."""
        key = (self.kept, self.options)
        if key not in self._optimum:
            self._optimum[key] = self.solve(frozenset(), self.kept_parts(), prove=self.given_plan is not None)
        return self._optimum[key]

    def _floor(self, prove: bool = False) -> tuple[int, ...] | None:
        """Π's proven optimal cost vector, a lower bound for every Π_h: where it is known already,
        or (``prove``) solved once."""
        if prove:
            self._base()
        base = self._optimum.get((self.kept, self.options))
        return base.cost if base is not None and base.optimal else None

    def _solve_bounded(self, relaxed, active, fixed, ties, near, seen: SolveResult | None = None) -> SolveResult:
        """A question's Π_h costs at least what Π costs: that optimum (once per session) is
        where the bounded search of every Π_h starts. ``seen``: a plan of the relaxed program found
        already (the horizon program's before its effort ran out, or the caller's)."""
        floor, exact = 0, True
        kept = self.kept_parts()
        if not relaxed and fixed is None and active != kept:
            base = self._base()
            if base.status == Status.UNSATISFIABLE:
                return SolveResult(Status.UNSATISFIABLE)
            floor = base.bound or 0
            # Π_h has Π's plans and fewer: where Π's optimum did not come within the time limit,
            # Π_h's would not either, and the time is better spent on a repair
            exact = base.proven or base.stopped != Stop.TIME
        return self.bounded.solve(relaxed, active, fixed, ties, near, floor, exact, seen)

    def interrupt(self) -> None:
        """Stop the running solve and the rest of the current operation (from another thread)."""
        self._cancelled = True
        for program in self.pool.programs(self.instance):
            program.interrupt(self)

    def resume(self) -> None:
        """Clear an interruption before the next operation."""
        self._cancelled = False

    def cached(self, query: Query) -> Answer | None:
        """The answer to ``query`` in the current state if it is known, without solving."""
        if query.type != QueryId.QU and not self._current_known:
            return None
        hit = self._cache.get((query, self.kept, self._current, self.options))
        return hit[0] if hit else None

    def explain(self, query: Query) -> Answer:
        """Answer a query and, for an alternative, keep its constraint if the options say so."""
        current = self.current_plan() if query.type != QueryId.QU else self._current
        key = (query, self.kept, current, self.options)
        if key not in self._cache:
            self._cache[key] = explain(self, query)
        answer, alternative = self._cache[key]
        if alternative is not None:
            self.last_alternative = (query, alternative)
            if self.options.keep:
                self.keep(query, alternative)
        return answer

    def ground_sizes(self) -> dict[str, dict[str, int]]:
        return {",".join(sorted(p.key.relaxed)) or "hard": p.size() for p in self.pool.programs(self.instance)}


def _better(a: SolveResult | None, b: SolveResult | None) -> SolveResult | None:
    """Of two relaxed programs' plans (either may be missing), the one with the lower cost vector."""
    found = [r for r in (a, b) if r is not None and r.found]
    return min(found, key=lambda r: list(r.cost)) if found else None
