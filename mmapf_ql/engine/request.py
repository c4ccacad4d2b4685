"""One solve, as a value: which program (the relaxed groups), what must hold in it (the query
parts, a pinned plan) and how to search (ties, closeness, a plan already seen, proof or not)."""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.model import Plan
from mmapf_ql.query.ast import Query
from mmapf_ql.solver import QueryPart, SolveResult
from mmapf_ql.vocabulary import Group


def part(query: Query) -> QueryPart:
    """A question's hard constraint: its type's template, with its arguments."""
    return QueryPart(query.kind.template, query.args)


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
