"""A grounded mMAPF program that answers many solve calls (multi-shot clingo).

One ``GroundedProgram`` per (instance, ProgramKey). Query constraints are program parts
grounded once per argument tuple and switched with externals; a fixed plan (the paper's Π_c)
is a set of assumptions. Nothing is re-grounded between queries.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace

import clingo

from mmapf_ql import memory_limit
from mmapf_ql.model import INTRANSIT, Instance, Name, Plan
from mmapf_ql.solver.codec import QueryPart, assumptions, decode, to_symbol
from mmapf_ql.solver.control import load_encodings, new_control, opt_bound, phases, section, wait
from mmapf_ql.solver.estimate import note_grounding
from mmapf_ql.solver.facts import grounding_size, program_facts
from mmapf_ql.solver.key import ProgramKey
from mmapf_ql.solver.result import SolveResult
from mmapf_ql.vocabulary import Objective, Status

CLOSENESS_CONFLICTS = 5_000
"""The effort the closeness preference gets once the objective is proven (under a second on a
real floor; the paper's floors finish long before)."""
CLOSENESS_TRIPLES = 20_000
"""Programs larger than this give the closeness preference a tenth of that effort: a conflict
there is slow (docs/decisions.md, "Closeness")."""
LOWER_BOUND_CONFLICTS = 500
"""The effort a guided search for a plan at a proven lower bound gets (``at_lower_bound``): where
the bound is the optimum, such a plan lies a few steps from the current one; where it is not,
little is lost."""

Progress = Callable[[int, Sequence[int], float], None]
"""Called on every model: models found so far, the cost vector, seconds elapsed."""


@dataclass(frozen=True)
class Search:
    """How one solve call searches: ``fixed`` pins a plan (assumptions); ``ties`` > 1 also
    collects that many equally good answers with other violations (optN, projected on the
    violate_* atoms); ``near``: the plan an answer should stay close to; ``decide`` stops at the
    first plan (is there one at all?); ``prove`` searches for the proof even under a time limit
    (the caller has its own anytime answer); ``conflicts`` caps the search by a count, so that the
    same call stops at the same point on any machine; ``lower_bound``: a proven lower bound on the
    cost vector (a program with more constraints costs at least what the one without them does),
    so a plan that reaches it is optimal at once."""

    fixed: Plan | None = None
    ties: int = 1
    near: Plan | None = None
    decide: bool = False
    prove: bool = False
    conflicts: int | None = None
    lower_bound: Sequence[int] | None = None
    time_limit: float | None = None


@dataclass
class _Best:
    symbols: Sequence[clingo.Symbol] = ()
    cost: list[int] = field(default_factory=list)
    models: int = 0
    optimal: list[Sequence[clingo.Symbol]] = field(default_factory=list)  # proven-optimal models' symbols (optN)
    reached: bool = False  # a model reached the known lower bound: optimal without a proof search


class GroundedProgram:
    def __init__(self, instance: Instance, key: ProgramKey, threads: int = 1):
        self.instance, self.key = instance, key
        began = time.perf_counter()
        self.ctl = new_control(threads, key.guide)
        load_encodings(self.ctl, key.objective, key.changes is not None)
        # the facts are generated from a validated Instance (facts.py), never read from a file
        self.ctl.add("facts", [], program_facts(instance, key))
        self.ctl.add("base", [], f"#const t={instance.horizon}. #const b={instance.max_battery}.")
        started = time.perf_counter()
        with memory_limit.stage("grounding"):
            self.ctl.ground([("base", []), ("facts", []), *([("guide", [])] if key.guide else [])])
        self.ground_seconds = time.perf_counter() - started
        self.triples = grounding_size(instance, key)
        note_grounding(self.triples, time.perf_counter() - began)
        self._grounded: set[QueryPart] = set()
        self._was: set[tuple[Name, Name]] = set()  # the was/2 externals currently true
        self._follows: set[tuple[Name, int, Name]] = set()  # the follows/3 externals currently true
        self._active: set[QueryPart] = set()  # the query externals currently true
        self._lock = threading.Lock()  # guards the running handle, for interrupt()
        self._solving = threading.Lock()  # one solve at a time: a Control is not thread-safe
        self._handle: clingo.SolveHandle | None = None
        self._prove = False
        self._owner: object = None
        self._stop: Callable[[], bool] | None = None  # the owner's ``stopping``, while it solves
        self.calls = 0

    # ---- query parts -------------------------------------------------------------------
    def ensure(self, parts: Iterable[QueryPart]) -> None:
        missing = [p for p in parts if p not in self._grounded]
        if missing:
            self.ctl.ground([(p.part, p.symbols) for p in missing])
            self._grounded.update(missing)

    def size(self) -> dict[str, int]:
        """Grounded program size, from clingo's statistics after the first solve."""
        lp = self.ctl.statistics.get("problem", {}).get("lp", {}) if self.calls else {}
        return {"atoms": int(lp.get("atoms", 0)), "rules": int(lp.get("rules", 0))}

    # ---- solving -----------------------------------------------------------------------
    def solve(
        self,
        parts: Iterable[QueryPart] = (),
        search: Search = Search(),
        progress: Progress | None = None,
        owner: object = None,
        along: Callable[[], SolveResult | None] | None = None,
    ) -> SolveResult:
        """Solve with the given query parts on. ``owner``: who may interrupt this solve (the
        session that asked; programs are shared); where it has ``stopping()``, the search stops
        as soon as that says so, even when the interrupt came before the search began. ``along``: a search for a plan at the lower
        bound along ``search.near`` in another program (``at_lower_bound``), tried when the
        closest plan is not proven at once, before the proof search."""
        with self._solving:
            self._prove, self._owner, self._stop = search.prove, owner, getattr(owner, "stopping", None)
            try:
                return self._solve(set(parts), search, progress, along)
            finally:
                self._owner, self._stop = None, None

    def at_lower_bound(
        self,
        parts: Iterable[QueryPart],
        lower_bound: Sequence[int],
        near: Plan,
        time_limit: float | None = None,
        progress: Progress | None = None,
        owner: object = None,
    ) -> SolveResult | None:
        """A plan that costs ``lower_bound`` (a proven one), so optimal without a proof search,
        looked for with the solver trying ``near``'s steps first (encodings/closeness.lp's guide,
        in a program whose key has ``guide``), under the bound's first level: a plan that reaches
        it is optimal, and exhausting the search proves the levels below too. None where neither
        happens within LOWER_BOUND_CONFLICTS (or no plan reaches the first level: then the
        optimum costs more). Where the optimum is the bound, such a plan is a few steps from
        ``near`` (docs/decisions.md, "A plan at the lower bound, along the current one")."""
        with self._solving:
            self._owner, self._stop = owner, getattr(owner, "stopping", None)
            try:
                started = time.perf_counter()
                self._switch(set(parts))
                self._near(None)
                self._follow(near)
                bound = opt_bound(lower_bound[:1], len(lower_bound))
                result = self._search([], 1, time_limit, progress, False, bound, LOWER_BOUND_CONFLICTS, lower_bound)
                if not result.optimal:
                    return None
                return replace(self._closest([], result, near, progress), seconds=time.perf_counter() - started)
            finally:
                self._follow(None)
                self._owner, self._stop = None, None

    def _flip(self, now: set, wanted: set, symbol: Callable) -> set:
        """Externals ``now`` true become ``wanted``: only the changes are assigned (all start false)."""
        for item in now ^ wanted:
            self.ctl.assign_external(symbol(item), item in wanted)
        return wanted

    def _follow(self, plan: Plan | None) -> None:
        steps = {(p.agent, t, x) for p in plan for t, x in enumerate(p.path) if x != INTRANSIT} if plan else set()
        self._follows = self._flip(
            self._follows,
            steps,
            lambda s: clingo.Function("follows", [to_symbol(s[0]), clingo.Number(s[1]), to_symbol(s[2])]),
        )

    def _switch(self, parts: set[QueryPart]) -> None:
        """The query parts on (grounded where new), the others off."""
        self.ensure(parts)
        self._active = self._flip(self._active, parts, lambda part: part.external)

    def _solve(self, parts: set[QueryPart], search: Search, progress, along) -> SolveResult:
        self._switch(parts)
        pinned = assumptions(self.ctl, self.instance, search.fixed) if search.fixed is not None else []
        started = time.perf_counter()
        self.calls += 1
        if pinned is None:  # the fixed plan uses an atom the program cannot derive
            return SolveResult(Status.UNSATISFIABLE, seconds=time.perf_counter() - started)
        ties, limit, near, decide = search.ties, search.time_limit, search.near, search.decide
        result = None
        if near is not None and not decide:  # small programs prove the closest plan at once
            self._near(near)
            result = self._search(pinned, ties, limit, progress, decide, conflicts=self._closeness())
            result = result if result.optimal or result.status == Status.UNSATISFIABLE else None  # both proven
        if result is None and along is not None:
            result = along()
        if result is None:
            self._near(None)
            lower_bound = search.lower_bound if ties == 1 and not decide else None
            result = self._search(pinned, ties, limit, progress, decide, None, search.conflicts, lower_bound)
            if near is not None and result.optimal:
                result = self._closest(pinned, result, near, progress)
        return replace(result, seconds=time.perf_counter() - started)

    def _closest(self, pinned: list[int], optimum: SolveResult, near: Plan, progress) -> SolveResult:
        """Among the optimum's equally good plans, the one closest to ``near`` (the preference at
        priority 0, encodings/closeness.lp): a second search bounded by the optimum's costs. It
        is a courtesy, not part of the objective, so its effort is capped (by conflicts, not by
        time: the same question gets the same plan on any machine); the plan it reports is
        optimal either way. (Where the whole search fits that cap it runs as one: ``_solve``.)"""
        self._near(near)
        bound = opt_bound(optimum.cost[:-1], len(optimum.cost))
        # a plan through no new cell is as close as there is: without this bound, branch-and-bound
        # would go on to prove that no plan beats the optimum's levels above (0.5 s a question)
        nothing_new = (*optimum.cost[:-1], 0)
        closer = self._search(pinned, 1, None, progress, False, bound, self._closeness(), nothing_new)
        self._near(None)
        if not closer.found:
            return optimum
        return replace(closer, status=Status.OPTIMAL, models=optimum.models + closer.models)

    def _closeness(self) -> int:
        return CLOSENESS_CONFLICTS if self.triples <= CLOSENESS_TRIPLES else max(1, CLOSENESS_CONFLICTS // 10)

    def _near(self, near: Plan | None) -> None:
        visited = {(p.agent, x) for p in near for x in p.path if x != INTRANSIT} if near is not None else set()
        self.ctl.assign_external(clingo.Function("near"), near is not None)
        self._was = self._flip(self._was, visited, lambda v: clingo.Function("was", [to_symbol(v[0]), to_symbol(v[1])]))

    def _search(
        self,
        pinned: list[int],
        ties: int,
        time_limit: float | None,
        progress: Progress | None,
        decide: bool,
        opt_mode: str | None = None,
        conflicts: int | None = None,
        lower_bound: Sequence[int] | None = None,
    ) -> SolveResult:
        """One clingo search: the optimum (``ties`` of them with different violations), the first
        model (``decide``), or the best model within ``opt_mode``'s bound and ``conflicts``."""
        started = time.perf_counter()
        enumerate_ties = ties > 1 and not decide
        solve = section(self.ctl.configuration, "solve")
        solve.opt_mode = opt_mode or "ignore" if decide else "optN" if enumerate_ties else opt_mode or "opt"
        solve.project = "project" if enumerate_ties else "no"
        solve.models = 1 if decide else 0  # 0: on to the optimum (with optN, past it)
        solve.solve_limit = str(conflicts) if conflicts else "umax"
        best = _Best()

        def on_model(model: clingo.Model) -> bool:
            best.models += 1
            if model.optimality_proven:
                best.optimal.append(model.symbols(shown=True))
                if len(best.optimal) == 1:  # the first proven optimum represents the answer
                    best.symbols, best.cost = best.optimal[0], list(model.cost)
                return len(best.optimal) < ties
            if best.symbols and list(model.cost) >= best.cost:  # a later phase's first plans
                return True
            best.symbols, best.cost = model.symbols(shown=True), list(model.cost)
            # the levels the bound leaves out are at least 0 (no weight is negative)
            if lower_bound is not None and best.cost <= (list(lower_bound) + [0] * len(best.cost))[: len(best.cost)]:
                best.reached = True
                return False
            if progress:
                progress(best.models, best.cost, time.perf_counter() - started)
            return True

        deadline = started + time_limit if time_limit else None
        for strategy, share in phases(bool(opt_mode), bool(time_limit) and not self._prove):
            limit = None if deadline is None else max(0.0, deadline - time.perf_counter()) * share
            finished, result = self._run(strategy, pinned, on_model, limit)
            if finished:
                break
        seconds = time.perf_counter() - started
        if best.models == 0:
            if result.unsatisfiable:
                status = Status.UNSATISFIABLE
            else:
                status = Status.INTERRUPTED if finished and not conflicts else Status.UNKNOWN
            return SolveResult(status, seconds=seconds)
        stopped_early = enumerate_ties and len(best.optimal) >= ties  # enough ties: stopped on purpose
        status = (
            Status.FEASIBLE if decide or not finished or (result.interrupted and not stopped_early) else Status.OPTIMAL
        )
        if conflicts and not result.exhausted:
            status = Status.FEASIBLE
        if best.reached:
            status = Status.OPTIMAL
        agents = self.instance.agent_ids
        plan, violations = decode(best.symbols, agents)
        others = tuple(decode(symbols, agents) for symbols in best.optimal[1:])
        return SolveResult(status, plan, violations, tuple(best.cost), best.models, seconds, others)

    def _run(
        self, strategy: str, pinned: list[int], on_model: Callable[[clingo.Model], bool], time_limit: float | None
    ) -> tuple[bool, clingo.SolveResult]:
        """One clingo solve call: whether it finished within ``time_limit``, and its result."""
        section(self.ctl.configuration, "solver").opt_strategy = strategy
        with self.ctl.solve(assumptions=pinned, on_model=on_model, async_=True) as handle:
            with self._lock:
                self._handle = handle
            try:
                finished = wait(handle, time_limit, self._stop)
                if not finished:
                    handle.cancel()
                return finished, handle.get()
            except KeyboardInterrupt:  # Ctrl-C: stop clingo too, then let the caller report it
                handle.cancel()
                raise
            finally:
                with self._lock:
                    self._handle = None

    def interrupt(self, owner: object = None) -> None:
        """Stop the running solve from another thread (LSP $/cancelRequest), only if ``owner``
        started it (None: whoever did)."""
        with self._lock:
            if self._handle is not None and (owner is None or owner is self._owner):
                self._handle.cancel()


def solve_instance(
    instance: Instance,
    objective: Objective = Objective.SOC,
    time_limit: float | None = None,
    progress: Progress | None = None,
    threads: int = 1,
) -> SolveResult:
    """The optimal plan of an instance, with every constraint hard."""
    program = GroundedProgram(instance, ProgramKey(objective=objective), threads)
    return program.solve((), Search(time_limit=time_limit), progress)
