"""Plans, query parts and violations to clingo symbols and back."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import clingo

from mmapf_ql.constraints import BY_ATOM
from mmapf_ql.model import INTRANSIT, AgentPlan, Instance, Name, Plan, Violation


def to_symbol(name: Name) -> clingo.Symbol:
    if isinstance(name, int):
        return clingo.Number(name)
    return clingo.Function(name)


def from_symbol(symbol: clingo.Symbol) -> Name:
    if symbol.type == clingo.SymbolType.Number:
        return symbol.number
    return symbol.name


PACKED = frozenset({"follow"})
"""Templates with any number of arguments (``follow(a,x0,...,xk)``, as the native core takes it):
clingo's program parts have a fixed number of parameters, so the arguments after the agent are
packed into one nested tuple (x0,(x1,(...,(xk,())))) that encodings/queries.lp walks."""


def _packed(names) -> clingo.Symbol:
    packed = clingo.Tuple_([])
    for name in reversed(names):
        packed = clingo.Tuple_([to_symbol(name), packed])
    return packed


@dataclass(frozen=True)
class QueryPart:
    """A constraint template instance: the encoding's ``#program part(args)``, switched on by its
    external ``query(part, args...)``."""

    part: str
    args: tuple[Name, ...]

    @property
    def symbols(self) -> list[clingo.Symbol]:
        """The part's arguments as the encoding's parameters (a packed template's rest in one)."""
        if self.part in PACKED:
            return [to_symbol(self.args[0]), _packed(self.args[1:])]
        return [to_symbol(a) for a in self.args]

    @property
    def external(self) -> clingo.Symbol:
        return clingo.Function("query", [clingo.Function(self.part), *self.symbols])


def decode(symbols: Sequence[clingo.Symbol], agents: Sequence[Name]) -> tuple[Plan, tuple[Violation, ...]]:
    """A model's plan (its agents in ``agents``' order) and its violations, sorted."""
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
    out = []
    for agent in agents:
        by_time = steps.get(agent, {})
        path = tuple(by_time[t] for t in sorted(by_time))
        out.append(AgentPlan(agent, path, tuple(sorted(charges.get(agent, [])))))
    return Plan(tuple(out)), tuple(sorted(violations, key=Violation.sort_key))


def assumptions(ctl: clingo.Control, instance: Instance, plan: Plan) -> list[int] | None:
    """The literals that pin ``plan`` in a grounded program (the paper's Π_c), or None when the
    plan uses an atom the program cannot derive (then no answer set has it)."""
    out: list[int] = []
    for p in plan:
        a = to_symbol(p.agent)
        wanted = [(clingo.Function("planLength", [a, clingo.Number(p.length)]), True)]
        for t, x in enumerate(p.path):
            where = clingo.Function(INTRANSIT) if x == INTRANSIT else to_symbol(x)
            wanted.append((clingo.Function("plan", [a, clingo.Number(t), where]), True))
            if t < p.length and x in instance.charging:
                wanted.append((clingo.Function("charge", [a, clingo.Number(t)]), t in p.charges))
        if any(t >= p.length or p.path[t] not in instance.charging for t in p.charges):
            return None
        for symbol, value in wanted:
            atom = ctl.symbolic_atoms[symbol]
            if atom is None:
                if value:
                    return None
                continue
            out.append(atom.literal if value else -atom.literal)
    return out
