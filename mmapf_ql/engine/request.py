"""One solve, as a value: which program (the relaxed groups), what must hold in it (the query
parts, a pinned plan) and how to search (ties, closeness, a plan already seen, proof or not)."""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.model import NORMAL, Instance, Plan
from mmapf_ql.query.ast import Query
from mmapf_ql.solver import QueryPart, SolveResult
from mmapf_ql.vocabulary import Group, QueryId


def parts(query: Query, instance: Instance | None = None) -> tuple[QueryPart, ...]:
    """A question's hard constraint as program parts (query/types.py's ``spec``): a paper type's
    one template with its arguments, a contrastive type's several (QR1: qp2 and visit), QM's its
    event's, none for QU, QF1 and the what-if changes. QR3 on a normal edge (known from the
    instance) is at(a,y,s+1) rather than move_at: the same constraint, which the native core takes."""
    if query.type == QueryId.QM:
        return parts(query.inner, instance) if query.inner is not None else ()
    out = []
    for template, fields in query.kind.spec:
        args: list = []
        for field in fields:
            if field.endswith("*"):
                args += getattr(query, field[:-1])
            elif field.endswith("+1"):
                args.append(getattr(query, field[:-2]) + 1)
            else:
                args.append(getattr(query, field))
        if template == "move_at" and instance is not None and instance.edge_modes.get(tuple(args[1:3])) == NORMAL:
            template, args = "at", [args[0], args[2], args[3] + 1]
        out.append(QueryPart(template, tuple(args)))
    return tuple(out)


def part(query: Query) -> QueryPart:
    """A paper type's hard constraint: its one template, with its arguments."""
    (found,) = parts(query)
    return found


@dataclass(frozen=True)
class SolveRequest:
    relaxed: frozenset[Group] = frozenset()
    """The constraint groups the program relaxes into violate_* atoms (Π_w); none: Π or Π_h."""
    parts: tuple[QueryPart, ...] = ()
    """The kept constraints and the question's own."""
    fixed: Plan | None = None
    """A plan pinned in the program (the paper's Π_c: the current plan revised)."""
    ties: int = 1
    """Up to this many equally good answers with other violations."""
    near: Plan | None = None
    """The plan an answer should stay close to (the current plan)."""
    seen: SolveResult | None = None
    """A plan of this program found already (not proven best) that a search may start from."""
    prove: bool = False
    """Only a proven optimum is of use: no anytime plan within the time limit."""
    share: float = 1.0
    """The share of the question's time left that this solve may take (Algorithm 1's programs
    divide a question's budget between them: engine/explain.py)."""

    @property
    def hard(self) -> bool:
        """Π or Π_h: nothing relaxed, nothing pinned."""
        return not self.relaxed and self.fixed is None
