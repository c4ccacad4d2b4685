"""Cost-bounded search for hard programs (after Gómez, Hernández and Baier's sum-of-costs bounds
for ASP path finding).

The optimum of a hard program is found in programs whose windows assume a bound c on the cost:
with the sum of costs at most c, agent a's plan is no longer than floor(a) + c - Σ floor (floor:
its shortest tour, windows.tour_lengths); with the makespan at most c, no plan is longer than c.
Such a program is much smaller than the horizon's, and proving that it has no plan is fast. c
starts at the best lower bound known and grows by one until the program has a plan; the
optimum o found there is exact if o <= c (every plan as good as o lies inside the windows), and
otherwise one more solve with c = o makes it exact. The answer is the same as the horizon
program's: the same optimal cost on every level (plan cost, charges, closeness).
"""

from __future__ import annotations

from dataclasses import replace

from mmapf_ql.solver import GroundedProgram, QueryPart, SolveResult
from mmapf_ql.windows import tour_lengths

WORTH = 0.5
"""A bounded program is used while its windows keep at most this share of the horizon's slack."""


def bounded_optimum(session, active: list[QueryPart], near, lower: int | None) -> SolveResult:
    """The optimum of the hard program with ``active`` on; ``lower`` is a known lower bound on
    its main cost (the optimum of a program with fewer constraints), or None."""
    instance, objective = session.instance, session.options.objective
    memo = session.pool.memo(instance, "floors")
    if "hard" not in memo:
        memo["hard"] = tour_lengths(instance, frozenset())
    floor = memo["hard"]
    if any(length > instance.horizon for length in floor.values()):  # some agent cannot make it
        return session.run(session.program(frozenset()), active, near=near)
    least = sum(floor.values()) if objective == "soc" else max(floor.values())

    def lengths(bound: int) -> dict:
        if objective == "soc":
            return {a: f + bound - least for a, f in floor.items()}
        return {a: bound for a in floor}

    bound = max(least, lower or least)
    runs: list[SolveResult] = []
    while True:
        caps = lengths(bound)
        # a bound that leaves most of the horizon's slack saves little: the horizon's program
        # (warm from earlier queries) is then the faster one, and it is exact
        spare = sum(min(cap, instance.horizon) - floor[a] for a, cap in caps.items())
        unbounded = (all(cap >= instance.horizon for cap in caps.values())
                     or spare > WORTH * sum(instance.horizon - f for f in floor.values()))
        result = session.run(_program(session, () if unbounded else caps), active, near=near)
        runs.append(result)
        if unbounded or (result.found and result.cost[0] <= bound):
            return _combined(result, runs)
        if result.found:  # the optimum lies beyond the bound: once more with the bound it needs
            bound = result.cost[0]
        elif result.status != "unsatisfiable":
            return _combined(result, runs)
        else:
            bound += 1  # steps of one: each program proven empty is small, so this proof is cheap


def _program(session, caps) -> GroundedProgram:
    lengths = tuple(sorted(caps.items(), key=lambda item: str(item[0]))) if caps else ()
    return session.pool.get(session.instance, session.options.key(lengths=lengths), session.options.threads)


def _combined(result: SolveResult, runs: list[SolveResult]) -> SolveResult:
    """One call of the paper's algorithm, however many bounded programs it took."""
    return replace(result, models=sum(r.models for r in runs), seconds=sum(r.seconds for r in runs))
