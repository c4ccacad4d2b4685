"""A session: the hypothetical-reasoning state the paper's Π^k_h builds up over queries.

It holds the instance, the current plan, the stack of constraints kept from earlier queries and
the options; its grounded programs (one per relaxation set) and answers live in a ProgramPool,
so the second question about a warehouse is answered without grounding again.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from mmapf_ql import interrupt
from mmapf_ql.check import check_plan
from mmapf_ql.engine import foil as foil_plan
from mmapf_ql.engine import minimal, native, strategy, whatif
from mmapf_ql.engine.answer import Answer
from mmapf_ql.engine.context import Cancelled, Context
from mmapf_ql.engine.explain import explain
from mmapf_ql.engine.memo import Shared
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.request import SolveRequest, parts
from mmapf_ql.errors import InputError
from mmapf_ql.model import Instance, Plan
from mmapf_ql.query.ast import Query, SetOption
from mmapf_ql.query.semantic import check_query
from mmapf_ql.solver import ProgramPool, Progress, QueryPart, SolveResult
from mmapf_ql.vocabulary import Group, QueryId, Status, Strategy
from mmapf_ql.wording import describe_violation

__all__ = ["Cancelled", "Session", "Step"]


@dataclass(frozen=True)
class Step:
    """One kept constraint, or one what-if change of the instance, and the plan that was current
    before it (and how that plan came about)."""

    query: Query
    previous: Plan | None
    status: Status | None = None

    @property
    def change(self) -> bool:
        return self.query.kind.change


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
        self.base = instance  # the instance before the kept what-if changes
        self.options = options or SessionOptions()
        self.progress = progress
        self.pool = pool or ProgramPool()
        self.shared = self.pool.shared(instance, Shared)
        self._cancelled = False
        self._deadline: float | None = None  # when the running operation's budget ends
        self._depth = 0  # operations running (a question's current plan is part of the question)
        self._chosen: Strategy | None = None  # strategy.choose's, on first use (a real floor's windows take a second)
        self._loaded = instance  # what it chooses for: the floor asked about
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
    def chosen(self) -> Strategy:
        """The horizon program, or bounded programs (large floors): ``strategy.choose``'s, once."""
        if self._chosen is None:
            self._chosen = strategy.choose(self._loaded)
        return self._chosen

    @property
    def strategy(self) -> Strategy:
        """The programs in effect: the option's (``set strategy``), or under auto ``choose``'s."""
        return self.options.strategy if self.options.strategy != Strategy.AUTO else self.chosen

    @property
    def kept(self) -> tuple[Query, ...]:
        """Every kept step in order: the constraints and the what-if changes."""
        return tuple(step.query for step in self.steps)

    @property
    def constraints(self) -> tuple[Query, ...]:
        """The kept constraints (Π's own), in order."""
        return tuple(step.query for step in self.steps if not step.change)

    @property
    def changes(self) -> tuple[Query, ...]:
        """The kept what-if changes of the instance, in order."""
        return tuple(step.query for step in self.steps if step.change)

    def kept_parts(self) -> list[QueryPart]:
        return [p for q in self.constraints for p in parts(q, self.instance)]

    def use_plan(self, plan: Plan) -> None:
        """Take a given plan as the current one; it must be a valid plan of the instance (as the
        what-if changes left it: the plan is about that floor, which becomes the session's own)."""
        self._valid(plan, "the plan")
        self.given_plan = plan
        self.steps.clear()
        self.base = self.instance
        self._set_current(plan)

    def restore(
        self, given: Plan | None, steps: list[tuple[Query, Plan | None, Status | None]], current: Plan | None
    ) -> None:
        """The state a snapshot saved, trusted no more than user input: every plan must be a valid
        plan of the instance and every kept question must be about it; a what-if change is made
        again."""
        if given is not None:
            self.use_plan(given)
        for query, previous, status in steps:
            check_query(query, self.instance)
            self._valid(previous, "a kept step's plan")
            self.steps.append(Step(query, previous, status))
            if query.kind.change:
                self._floor(whatif.apply(self.instance, query))
        self._valid(current, "the current plan")
        self._set_current(current)

    def _floor(self, instance: Instance) -> None:
        """Ask about this instance from now on (a what-if change, its undo)."""
        self.instance = instance
        self.shared = self.pool.shared(instance, Shared)
        self._chosen, self._loaded = None, instance  # chosen again, on first use

    def _rebuilt(self) -> Instance:
        """The base instance with the kept what-if changes made, in order."""
        instance = self.base
        for query in self.changes:
            instance = whatif.apply(instance, query)
        return instance

    def _valid(self, plan: Plan | None, which: str, instance: Instance | None = None) -> None:
        instance = instance or self.instance
        if plan is not None and (broken := check_plan(instance, plan)):
            listed = "; ".join(describe_violation(v) for v in broken[:5])
            rule = f" under at-goal {instance.at_goal}" if instance is not self.instance else " for this instance"
            raise InputError(f"{which} is not valid{rule}: {listed}")

    def _set_current(self, plan: Plan | None) -> None:
        self._current, self._current_known = plan, True
        self.current_status = Status.GIVEN if plan is not None else Status.UNSATISFIABLE

    @property
    def plan_known(self) -> bool:
        """Whether the current plan is known without solving (given, or solved already)."""
        return self._current_known

    def known_plan(self) -> Plan | None:
        """The current plan where it is known without solving; None otherwise."""
        return self._current if self._current_known else None

    def current_plan(self) -> Plan | None:
        """The plan queries are about: the given plan, else the optimum of Π (computed once per
        kept constraints and options)."""
        if not self._current_known:
            with self.budget():
                result = self._optimum()
            self._set_current(result.plan)
            self.current_status = result.status
        return self._current

    def prepare(self) -> SolveResult:
        """Π's optimum in the current state, solved ahead of the questions: each question's search
        starts from it, and the first one asked otherwise pays its proof. The language server
        calls this while the editor is idle, without a budget: a request interrupts it."""
        with self.budget(unlimited=True):
            self.current_plan()  # without a plan given, that is Π's optimum
            return self._optimum()

    def current_optimal(self) -> bool:
        """Whether the current plan is proven an optimum of Π in the current state: solved so, or
        as good as Π's proven optimum (known from an earlier solve)."""
        plan = self._current if self._current_known else None
        if plan is None:
            return False
        if self.current_status == Status.OPTIMAL:
            return True
        base = self.shared.optima.get((tuple(self.kept_parts()), self.options))
        objective = self.options.objective
        return base is not None and base.optimal and base.found_plan.cost.key(objective) == plan.cost.key(objective)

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
        self.base = self.base.with_at_goal(rule)
        self._floor(instance)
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
        with self.budget():
            current = self.current_plan()
            active = (*self.kept_parts(), *parts(query, self.instance))
            check = self.solve(SolveRequest(parts=active, fixed=current)) if current is not None else None
            if check is not None and not check.found and check.status != Status.UNSATISFIABLE:
                raise InputError(
                    "could not check the current plan against the assumption before the search "
                    f"stopped ({check.status}); nothing was assumed"
                )
            broken = check is not None and not check.found
            result = self.solve(SolveRequest(parts=active)) if broken else None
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
            raise InputError("nothing to undo: no constraint or change is kept")
        step = self.steps.pop()
        if step.change:
            self._floor(self._rebuilt())
        self._set_current(step.previous)
        if step.status is not None:  # a what-if's: how the plan before it came about
            self.current_status = step.status
        return step.query

    def reset(self) -> None:
        self.steps.clear()
        self.last_alternative = None
        if self.instance is not self.base:
            self._floor(self.base)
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
    @contextmanager
    def budget(self, unlimited: bool = False) -> Iterator[None]:
        """One operation's time: a question, an assumption, the current plan. Every search in it
        shares its budget (``set time-limit``; none if ``unlimited``); an operation inside another
        (the current plan a question needs) shares the outer one's."""
        if self._depth == 0:
            seconds = None if unlimited else self.options.time_limit
            self._deadline = None if seconds is None else time.perf_counter() + seconds
        self._depth += 1
        try:
            yield
        finally:
            self._depth -= 1

    def context(self, share: float = 1.0) -> Context:
        """What a solve reads of this session, handed downhill (engine/strategy.py), with
        ``share`` of the operation's time left."""
        deadline = self._deadline
        if deadline is not None and share < 1:
            now = time.perf_counter()
            deadline = now + share * max(0.0, deadline - now)
        return Context(
            self.instance,
            self.options,
            self.pool,
            self.shared,
            self.strategy,
            tuple(self.kept_parts()),
            self.given_plan is not None,
            self.progress,
            self,
            lambda: self._cancelled,
            deadline,
        )

    def solve(self, request: SolveRequest) -> SolveResult:
        with self.budget(), interrupt.watching(self.stopping):  # the geometry between solves stops too
            return strategy.solve(self.context(request.share), request)

    def ground(self, relaxations: list[frozenset[Group]]) -> None:
        """The horizon programs these relaxations need, and the one that searches along a plan,
        grounded ahead of the questions (a report's warm worker)."""
        ctx = self.context()
        for relaxed in relaxations:
            strategy.horizon_program(ctx, relaxed)
        strategy.guide_program(ctx)

    def _optimum(self) -> SolveResult:
        with interrupt.watching(self.stopping):
            return strategy.optimum(self.context())

    def found_optimum(self, result: SolveResult) -> None:
        """Π's optimum in the current state, found by another search than ``optimum`` (a
        what-if's): kept as if ``optimum`` had found it. Anything less proves nothing."""
        if result.optimal and result.plan is not None:
            self.shared.optima.setdefault((tuple(self.kept_parts()), self.options), result)

    def interrupt(self) -> None:
        """Stop the running solve and the rest of the current operation (from another thread)."""
        self._cancelled = True
        native.interrupt(self)
        for program in self.pool.programs(self.instance):
            program.interrupt(self)

    def resume(self) -> None:
        """Clear an interruption before the next operation."""
        self._cancelled = False

    def stopping(self) -> bool:
        """Whether the session was interrupted: its programs' searches poll this."""
        return self._cancelled

    def cached(self, query: Query, foil: Plan | None = None) -> Answer | None:
        """The answer to ``query`` (with QF1's ``foil`` plan) in the current state if it is
        known, without solving."""
        if query.type != QueryId.QU and not self._current_known:
            known = self.shared.optima.get((tuple(self.kept_parts()), self.options))
            if known is None:  # the current plan would need solving
                return None
            self._set_current(known.plan)  # what current_plan() would take, solved already
            self.current_status = known.status
        memo = self.shared.changes if query.kind.change else self.shared.answers
        hit = memo.get(self._answer_key(query, self._current, foil))
        return hit[0] if hit else None

    def _answer_key(self, query: Query, current: Plan | None, foil: Plan | None = None) -> tuple:
        """Where an answer is kept: a foil plan's answer depends on the foil too."""
        if foil is not None:
            return (query, foil, self.kept, current, self.options)
        return (query, self.kept, current, self.options)

    def what_if(self, query: Query) -> Answer:
        """A what-if change (SEMANTICS.md 6): kept like an assumption, so that later questions are
        about the changed floor; the answer says what it does to the current plan, and the new
        optimum (or no plan) becomes current. ``undo`` takes it back."""
        check_query(query, self.instance)
        changed = whatif.apply(self.instance, query)
        with self.budget():
            before = self.current_plan()
            status, optimal = self.current_status, self.current_optimal()
            key = self._answer_key(query, before)
            known = self.shared.changes.get(key)
            instance = self.instance
            self.steps.append(Step(query, before, status))
            self._floor(changed)
            try:
                if known is None:
                    started = time.perf_counter()
                    known = whatif.answer(self, query, before, optimal, instance)
                    known[0].stats.seconds = time.perf_counter() - started
            except BaseException:  # nothing changes unless the change was answered
                self.steps.pop()
                self._floor(instance)
                raise
        self.pool.shared(instance, Shared).changes[key] = known
        answer, plan, now = known
        self._set_current(plan)
        self.current_status = now if plan is not None else (Status.UNSATISFIABLE if now.proven else Status.UNKNOWN)
        return answer

    def explain(self, query: Query, foil: Plan | None = None) -> Answer:
        """Answer a query and, for an alternative, keep its constraint if the options say so. A
        what-if change is kept whatever the answer; a foil plan (QF1, ``foil``) and a minimal
        change (QM) change nothing."""
        if query.kind.change:
            return self.what_if(query)
        if query.type == QueryId.QF1:
            return self._about_foil(query, foil)
        if query.type == QueryId.QM:
            return self._minimal(query)
        current = self.current_plan() if query.type != QueryId.QU else self._current
        key = self._answer_key(query, current)
        answers = self.shared.answers
        if key not in answers:
            with self.budget():
                answers[key] = explain(self, query)
        answer, alternative = answers[key]
        if alternative is not None:
            self.last_alternative = (query, alternative)
            if self.options.keep:
                self.keep(query, alternative)
        return answer

    def _about_foil(self, query: Query, foil: Plan | None) -> Answer:
        if foil is None:
            raise InputError("why not plan: the foil plan was not read (the script runner reads it)")
        key = self._answer_key(query, self.current_plan(), foil)
        answers = self.shared.answers
        if key not in answers:
            with self.budget():
                answers[key] = (foil_plan.explain(self, query, foil), None)
        return answers[key][0]

    def _minimal(self, query: Query) -> Answer:
        key = self._answer_key(query, self.current_plan())
        answers = self.shared.answers
        if key not in answers:
            with self.budget():
                answers[key] = (minimal.explain(self, query), None)
        return answers[key][0]

    def optimum(self) -> SolveResult:
        """Π's optimum in the current state (solved once, shared)."""
        return self._optimum()

    def ground_sizes(self) -> dict[str, dict[str, int]]:
        return {",".join(sorted(p.key.relaxed)) or "hard": p.size() for p in self.pool.programs(self.instance)}
