"""Where a line names agents and places: the tokens behind a question's ``agent``, ``place`` and
``to`` fields, with their columns, for go-to-definition and for fixes that replace one name."""

from __future__ import annotations

from dataclasses import dataclass

from lark import Token, Tree
from lark.exceptions import LarkError

from mmapf_ql.model import Name
from mmapf_ql.query.parser import line_parser
from mmapf_ql.query.types import BY_RULE, sentence_order


@dataclass(frozen=True)
class NameRef:
    field: str  # agent | place | to | foil | path.<i> (the Query field the name fills)
    value: Name
    column: int  # 1-based
    end_column: int  # exclusive


def _token(tree: Tree) -> Token | None:
    last = tree.children[-1] if tree.children else None
    return last if isinstance(last, Token) else None


def _place_fields(tree: Tree) -> list[str]:
    """The place fields of the question on the line, in the order its sentence names them."""
    for node in tree.iter_subtrees_topdown():
        event = node.data.startswith("ev_")
        kind = BY_RULE.get(node.data[3:] if event else node.data)
        if kind is not None and (event or node.data != "qm"):
            return [f for f in sentence_order(kind, event) if f in ("place", "to", "foil")] or ["place", "to"]
    return ["place", "to"]


def names_in(text: str) -> list[NameRef]:
    """The agent and place names of the statement on this line, in order (none if it does not parse)."""
    try:
        tree = line_parser().parse(text)
    except LarkError:
        return []
    refs: list[NameRef] = []
    places = iter(_place_fields(tree))
    in_path: dict[int, str] = {}
    for node in tree.iter_subtrees_topdown():
        if node.data == "path":
            steps = [c for c in node.children if isinstance(c, Tree)]
            in_path.update({id(c): f"path.{i}" for i, c in enumerate(steps)})
            continue
        if node.data not in ("agent", "place_name"):
            continue
        tok = _token(node)
        if tok is None or tok.column is None or tok.end_column is None:
            continue
        field = "agent" if node.data == "agent" else in_path.get(id(node)) or next(places, "to")
        refs.append(NameRef(field, int(tok) if tok.type == "INT" else str(tok), tok.column, tok.end_column))
    return refs


def name_at(text: str, column: int) -> NameRef | None:
    """The name under a 1-based column (or just after it, where a cursor ends a word)."""
    return next((r for r in names_in(text) if r.column <= column <= r.end_column), None)
