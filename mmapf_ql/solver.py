"""A grounded mMAPF program that answers many solve calls (multi-shot clingo).

One ``GroundedProgram`` per (instance, ProgramKey). Query constraints are program parts
grounded once per argument tuple and switched with externals; a fixed plan (the paper's Π_c)
and excluded violation sets are assumptions and guarded nogoods. Nothing is re-grounded
between queries.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass, field, replace

import clingo

from mmapf_ql.constraints import BY_ATOM
from mmapf_ql.model import INTRANSIT, AgentPlan, Instance, Name, Plan, Violation
from mmapf_ql.program import POOL_TRIPLES, ProgramKey, default_weights, grounding_size, program_facts
from mmapf_ql.query.ast import Query
from mmapf_ql.resources import encoding
from mmapf_ql.vocabulary import Objective, Status, Stop

clingo_log = logging.getLogger("mmapf_ql.clingo")
"""clingo's own warnings (an undefined atom, an undefined operation), naming file and line: the
encodings produce none, so any one is news."""

CLOSENESS_CONFLICTS = 5_000
"""The effort the closeness preference gets once the objective is proven (under a second on a
real floor; the paper's floors finish long before)."""
CLOSENESS_TRIPLES = 20_000
"""Programs larger than this give the closeness preference a tenth of that effort. With 50 agents
on random-32-32-10 under stay (26,589 triples) a conflict there took 4 ms: a wait question took
44 s against 4 s with a tenth, and the median question 12.9 s against 4.1 s. (The warehouse with
50 agents under leave loses by it: its first search would have proven the closest plan at once,
median 2.0 s against 3.9 s.)"""

FLOOR_CONFLICTS = 500
"""The effort a guided search for a plan at a proven floor gets (``at_floor``): where the floor is
the optimum, such a plan lies a few steps from the current one; where it is not, little is lost."""

Progress = Callable[[int, Sequence[int], float], None]
"""Called on every model: models found so far, the cost vector, seconds elapsed."""


def _clingo_log(code: clingo.MessageCode, message: str) -> None:
    clingo_log.warning("%s", " ".join(message.split()))


def _section(config: clingo.Configuration, name: str) -> clingo.Configuration:
    """A section of clingo's configuration (``solve``, ``solver``): clingo types an attribute as
    a value or a section, so the section is narrowed here."""
    section = getattr(config, name)
    if not isinstance(section, clingo.Configuration):
        raise TypeError(f"clingo's configuration has no section {name!r}")
    return section


def new_control(threads: int = 1, guide: bool = False) -> clingo.Control:
    """A Control with clingo's warnings on, sent to ``clingo_log``. A guide program (``at_floor``)
    uses the domain heuristic: the default's search until its ``follows`` atoms are set."""
    args = ["--opt-mode=opt"]
    if threads > 1:
        args.append(f"--parallel-mode={threads}")
    if guide:
        args.append("--heuristic=Domain")
    return clingo.Control(args, logger=_clingo_log, message_limit=100)


def load_encodings(ctl: clingo.Control, objective: Objective) -> None:
    """The mMAPF encodings, loaded as files so that clingo's messages name them."""
    for name in ("mmapf.lp", f"objective_{objective}.lp", "queries.lp", "closeness.lp"):
        ctl.load(str(encoding(name)))


def to_symbol(name: Name) -> clingo.Symbol:
    if isinstance(name, int):
        return clingo.Number(name)
    return clingo.Function(name)


def from_symbol(symbol: clingo.Symbol) -> Name:
    if symbol.type == clingo.SymbolType.Number:
        return symbol.number
    return symbol.name


@dataclass(frozen=True)
class QueryPart:
    """A query template instance: the encoding's ``#program part(args)``."""

    part: str
    args: tuple[Name, ...]

    @classmethod
    def of(cls, query: Query) -> QueryPart:
        return cls(query.kind.template, query.args)

    @property
    def external(self) -> clingo.Symbol:
        return clingo.Function("query", [clingo.Function(self.part), *map(to_symbol, self.args)])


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


@dataclass
class _Best:
    symbols: Sequence[clingo.Symbol] = ()
    cost: list[int] = field(default_factory=list)
    models: int = 0
    optimal: list[Sequence[clingo.Symbol]] = field(default_factory=list)  # proven-optimal models' symbols (optN)
    floored: bool = False  # a model reached the known lower bound: optimal without a proof search


class GroundedProgram:
    def __init__(self, instance: Instance, key: ProgramKey, threads: int = 1):
        self.instance, self.key = instance, key
        self.ctl = new_control(threads, key.guide)
        load_encodings(self.ctl, key.objective)
        # the facts are generated from a validated Instance (program.py), never read from a file
        self.ctl.add("facts", [], program_facts(instance, key))
        self.ctl.add("base", [], f"#const t={instance.horizon}. #const b={instance.max_battery}.")
        started = time.perf_counter()
        self.ctl.ground([("base", []), ("facts", []), *([("guide", [])] if key.guide else [])])
        self.ground_seconds = time.perf_counter() - started
        self.triples = grounding_size(instance, key)
        self._grounded: set[QueryPart] = set()
        self._was: set[tuple[Name, Name]] = set()  # the was/2 externals currently true
        self._follows: set[tuple[Name, int, Name]] = set()  # the follows/3 externals currently true
        self._active: set[QueryPart] = set()  # the query externals currently true
        self._lock = threading.Lock()  # guards the running handle, for interrupt()
        self._solving = threading.Lock()  # one solve at a time: a Control is not thread-safe
        self._handle: clingo.SolveHandle | None = None
        self._prove = False
        self._owner: object = None
        self.calls = 0

    # ---- query parts -------------------------------------------------------------------
    def ensure(self, parts: Iterable[QueryPart]) -> None:
        missing = [p for p in parts if p not in self._grounded]
        if missing:
            self.ctl.ground([(p.part, [to_symbol(a) for a in p.args]) for p in missing])
            self._grounded.update(missing)

    def size(self) -> dict[str, int]:
        """Grounded program size, from clingo's statistics after the first solve."""
        lp = self.ctl.statistics.get("problem", {}).get("lp", {}) if self.calls else {}
        return {"atoms": int(lp.get("atoms", 0)), "rules": int(lp.get("rules", 0))}

    # ---- solving -----------------------------------------------------------------------
    def solve(
        self,
        active: Iterable[QueryPart] = (),
        fixed: Plan | None = None,
        ties: int = 1,
        time_limit: float | None = None,
        progress: Progress | None = None,
        near: Plan | None = None,
        decide: bool = False,
        prove: bool = False,
        owner: object = None,
        conflicts: int | None = None,
        floor: Sequence[int] | None = None,
        along: Callable[[], SolveResult | None] | None = None,
    ) -> SolveResult:
        """Solve with the given query parts on. ``fixed`` pins a plan (assumptions); ``ties`` > 1
        also collects that many equally good answers with different violations (optN, projected
        on the violate_* atoms); ``near`` is the plan an answer should stay close to; ``decide``
        stops at the first plan (status feasible): is there one at all? ``prove``: search for the
        proof even under a time limit (the caller has its own anytime answer). ``owner``: who may
        interrupt this solve (the session that asked; programs are shared). ``conflicts`` caps the
        search (a count, so the same call stops at the same point on any machine). ``floor``: a
        proven lower bound on the cost vector (a program with more constraints costs at least
        what the one without them does); a plan that reaches it is optimal at once. ``along``: a search
        for a plan at the floor along ``near`` in another program (``at_floor``), tried when the
        closest plan is not proven at once, before the proof search."""
        with self._solving:
            self._prove, self._owner = prove, owner
            try:
                return self._solve(
                    set(active), fixed, ties, time_limit, progress, near, decide, conflicts, floor, along
                )
            finally:
                self._owner = None

    def at_floor(
        self,
        active: Iterable[QueryPart],
        floor: Sequence[int],
        near: Plan,
        time_limit: float | None = None,
        progress: Progress | None = None,
        owner: object = None,
    ) -> SolveResult | None:
        """A plan that costs ``floor`` (a proven lower bound), so optimal without a proof search,
        looked for with the solver trying ``near``'s steps first (encodings/closeness.lp's guide,
        in a program whose key has ``guide``), under the floor's first level: a plan that reaches
        the floor is optimal, and exhausting the search proves the levels below too. None where
        neither happens within FLOOR_CONFLICTS (or no plan reaches the first level: then the
        optimum costs more). Where the optimum is the floor, such a plan is a few steps from
        ``near``: a generated M2-sized floor's "why does agent 4 wait at 18" 0.09 s, against
        13-17 s for branch-and-bound under the same bound without the guide."""
        with self._solving:
            self._owner = owner
            try:
                started = time.perf_counter()
                self._switch(set(active))
                self._near(None)
                self._follow(near)
                bound = _bound(floor[:1], len(floor))
                result = self._search([], 1, time_limit, progress, False, bound, FLOOR_CONFLICTS, floor)
                if not result.optimal:
                    return None
                return replace(self._closest([], result, near, progress), seconds=time.perf_counter() - started)
            finally:
                self._follow(None)
                self._owner = None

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

    def _switch(self, active: set[QueryPart]) -> None:
        """The query parts on (grounded where new), the others off."""
        self.ensure(active)
        self._active = self._flip(self._active, active, lambda part: part.external)

    def _solve(
        self, active, fixed, ties, time_limit, progress, near, decide=False, conflicts=None, floor=None, along=None
    ) -> SolveResult:
        self._switch(active)
        assumptions = self._assumptions(fixed) if fixed is not None else []
        started = time.perf_counter()
        self.calls += 1
        if assumptions is None:  # the fixed plan uses an atom the program cannot derive
            return SolveResult(Status.UNSATISFIABLE, seconds=time.perf_counter() - started)
        result = None
        if near is not None and not decide:  # small programs prove the closest plan at once
            self._near(near)
            result = self._search(assumptions, ties, time_limit, progress, decide, conflicts=self._closeness())
            result = result if result.optimal or result.status == Status.UNSATISFIABLE else None  # both proven
        if result is None and along is not None:
            result = along()
        if result is None:
            self._near(None)
            result = self._search(
                assumptions,
                ties,
                time_limit,
                progress,
                decide,
                conflicts=conflicts,
                floor=floor if ties == 1 and not decide else None,
            )
            if near is not None and result.optimal:
                result = self._closest(assumptions, result, near, progress)
        return replace(result, seconds=time.perf_counter() - started)

    def _closest(self, assumptions: list[int], optimum: SolveResult, near: Plan, progress) -> SolveResult:
        """Among the optimum's equally good plans, the one closest to ``near`` (the preference at
        priority 0, encodings/closeness.lp): a second search bounded by the optimum's costs. It
        is a courtesy, not part of the objective, so its effort is capped (by conflicts, not by
        time: the same question gets the same plan on any machine); the plan it reports is
        optimal either way. (Where the whole search fits that cap it runs as one: ``_solve``.)"""
        self._near(near)
        bound = _bound(optimum.cost[:-1], len(optimum.cost))
        # a plan through no new cell is as close as there is: without this floor, branch-and-bound
        # would go on to prove that no plan beats the optimum's levels above (0.5 s a question)
        nothing_new = (*optimum.cost[:-1], 0)
        closer = self._search(assumptions, 1, None, progress, False, bound, self._closeness(), nothing_new)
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
        assumptions: list[int],
        ties: int,
        time_limit: float | None,
        progress: Progress | None,
        decide: bool,
        opt_mode: str | None = None,
        conflicts: int | None = None,
        floor: Sequence[int] | None = None,
    ) -> SolveResult:
        """One clingo search: the optimum (``ties`` of them with different violations), the first
        model (``decide``), or the best model within ``opt_mode``'s bound and ``conflicts``."""
        started = time.perf_counter()
        enumerate_ties = ties > 1 and not decide
        solve = _section(self.ctl.configuration, "solve")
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
            # the levels the floor leaves out are at least 0 (no weight is negative)
            if floor is not None and best.cost <= (list(floor) + [0] * len(best.cost))[: len(best.cost)]:
                best.floored = True
                return False
            if progress:
                progress(best.models, best.cost, time.perf_counter() - started)
            return True

        deadline = started + time_limit if time_limit else None
        for strategy, share in _phases(bool(opt_mode), bool(time_limit) and not self._prove):
            limit = None if deadline is None else max(0.0, deadline - time.perf_counter()) * share
            finished, result = self._run(strategy, assumptions, on_model, limit)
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
        if best.floored:
            status = Status.OPTIMAL
        plan, violations = self._decode(best.symbols)
        others = tuple(self._decode(symbols) for symbols in best.optimal[1:])
        return SolveResult(status, plan, violations, tuple(best.cost), best.models, seconds, others)

    def _run(
        self, strategy: str, assumptions: list[int], on_model: Callable[[clingo.Model], bool], time_limit: float | None
    ) -> tuple[bool, clingo.SolveResult]:
        """One clingo solve call: whether it finished within ``time_limit``, and its result."""
        _section(self.ctl.configuration, "solver").opt_strategy = strategy
        with self.ctl.solve(assumptions=assumptions, on_model=on_model, async_=True) as handle:
            with self._lock:
                self._handle = handle
            try:
                finished = _wait(handle, time_limit)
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

    # ---- helpers -----------------------------------------------------------------------
    def _literal(self, symbol: clingo.Symbol) -> int | None:
        atom = self.ctl.symbolic_atoms[symbol]
        return None if atom is None else atom.literal

    def _assumptions(self, plan: Plan) -> list[int] | None:
        out: list[int] = []
        for p in plan:
            a = to_symbol(p.agent)
            wanted = [(clingo.Function("planLength", [a, clingo.Number(p.length)]), True)]
            for t, x in enumerate(p.path):
                where = clingo.Function(INTRANSIT) if x == INTRANSIT else to_symbol(x)
                wanted.append((clingo.Function("plan", [a, clingo.Number(t), where]), True))
                if t < p.length and x in self.instance.charging:
                    wanted.append((clingo.Function("charge", [a, clingo.Number(t)]), t in p.charges))
            if any(t >= p.length or p.path[t] not in self.instance.charging for t in p.charges):
                return None
            for symbol, value in wanted:
                literal = self._literal(symbol)
                if literal is None:
                    if value:
                        return None
                    continue
                out.append(literal if value else -literal)
        return out

    def _decode(self, symbols: Sequence[clingo.Symbol]) -> tuple[Plan, tuple[Violation, ...]]:
        steps: dict[Name, dict[int, Name]] = {}
        charges: dict[Name, list[int]] = {}
        violations = []
        for s in symbols:
            args = s.arguments
            if s.name == "plan":
                where = args[2]
                steps.setdefault(from_symbol(args[0]), {})[args[1].number] = (
                    INTRANSIT
                    if where.type == clingo.SymbolType.Function and where.name == INTRANSIT
                    else from_symbol(where)
                )
            elif s.name == "charge":
                charges.setdefault(from_symbol(args[0]), []).append(args[1].number)
            elif s.name in BY_ATOM:
                violations.append(BY_ATOM[s.name].decode([from_symbol(a) for a in args]))
        agents = []
        for agent in self.instance.agent_ids:
            by_time = steps.get(agent, {})
            path = tuple(by_time[t] for t in sorted(by_time))
            agents.append(AgentPlan(agent, path, tuple(sorted(charges.get(agent, [])))))
        return Plan(tuple(agents)), tuple(sorted(violations, key=Violation.sort_key))

    def weights(self) -> dict[str, tuple[int, int]]:
        return {c: (w, p) for c, w, p in (self.key.weights or default_weights())}


PROOF_SHARE = 0.5
"""Under a time limit, the share of it that the proof-oriented search gets before
branch-and-bound spends the rest on the best plan it can find (the anytime answer)."""


def _phases(bounded: bool, anytime: bool) -> tuple[tuple[str, float], ...]:
    """The searches of one solve, each with its share of the time left. Unsatisfiable-core
    optimisation proves optima fastest (2-3x on M2/M3, and 5-20x on generated M2-sized floors'
    relaxed programs); branch-and-bound finds good plans early, which is what an anytime answer
    reports and what a search bounded by costs already known needs."""
    if bounded:
        return (("bb,lin", 1.0),)
    if anytime:
        return (("usc", PROOF_SHARE), ("bb,lin", 1.0))
    return (("usc", 1.0),)


def _bound(levels: Sequence[int], width: int) -> str:
    """clingo's ``opt`` mode with these levels as its initial bound, the rest of ``width`` unbounded."""
    return "opt," + ",".join(str(c) for c in (*levels, *[1 << 30] * (width - len(levels))))


def _wait(handle: clingo.SolveHandle, time_limit: float | None) -> bool:
    """Wait for the search in short slices, so Ctrl-C is noticed; False when the limit ran out."""
    deadline = time.perf_counter() + time_limit if time_limit is not None else None
    while True:
        step = 0.2 if deadline is None else max(0.0, min(0.2, deadline - time.perf_counter()))
        if handle.wait(step):
            return True
        if deadline is not None and time.perf_counter() >= deadline:
            return False


class ProgramPool:
    """Grounded programs shared by every session of a process (the daemons' warm state), the
    least recently used dropped beyond ``capacity`` programs or ``budget`` window triples
    (what clingo's memory grows with: see program.TRIPLE_BYTES)."""

    def __init__(self, capacity: int = 24, budget: int = POOL_TRIPLES):
        self.capacity, self.budget = capacity, budget
        self._programs: dict[tuple, GroundedProgram] = {}
        self._memos: dict[tuple, dict] = {}
        self._grounding: dict[tuple, Future] = {}
        self._lock = threading.Lock()

    def memo(self, instance: Instance, name: str) -> dict:
        """A dictionary shared by every session of ``instance`` (answers, optimal plans)."""
        with self._lock:
            return self._memos.setdefault((instance, name), {})

    def get(self, instance: Instance, key: ProgramKey, threads: int = 1) -> GroundedProgram:
        """The warm program for ``key``, grounded once even when several sessions ask at the same
        time. Grounding happens outside the pool's lock, so that interrupts and other programs'
        lookups never wait for it."""
        pool_key = (instance, key, threads)
        with self._lock:
            program = self._programs.pop(pool_key, None)
            if program is not None:
                self._programs[pool_key] = program
                return program
            pending, mine = self._grounding.get(pool_key), False
            if pending is None:
                pending, mine = self._grounding.setdefault(pool_key, Future()), True
                size = grounding_size(instance, key)
                while self._programs and (
                    len(self._programs) >= self.capacity
                    or sum(p.triples for p in self._programs.values()) + size > self.budget
                ):
                    self._programs.pop(next(iter(self._programs)))
        if not mine:
            return pending.result()  # another thread grounds it (and raises what it raised)
        try:
            program = GroundedProgram(instance, key, threads)
        except BaseException as exc:
            with self._lock:
                del self._grounding[pool_key]
            pending.set_exception(exc)
            raise
        with self._lock:
            self._programs[pool_key] = program
            del self._grounding[pool_key]
        pending.set_result(program)
        return program

    def programs(self, instance: Instance) -> list[GroundedProgram]:
        with self._lock:
            return [p for (i, _, _), p in self._programs.items() if i == instance]


def solve_instance(
    instance: Instance,
    objective: Objective = Objective.SOC,
    time_limit: float | None = None,
    progress: Progress | None = None,
    threads: int = 1,
) -> SolveResult:
    """The optimal plan of an instance, with every constraint hard."""
    return GroundedProgram(instance, ProgramKey(objective=objective), threads).solve(
        time_limit=time_limit, progress=progress
    )
