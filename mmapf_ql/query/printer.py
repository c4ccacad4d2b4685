"""The canonical printer: lower case, ``agent``, no optional words; parse(print(q)) == q."""

from __future__ import annotations

from mmapf_ql.query.ast import Accept, Assume, Load, Query, Reset, SetOption, Show, Statement, Undo, UsePlan, quote

__all__ = ["print_query", "print_statement", "quote"]


def print_query(query: Query) -> str:
    return query.kind.canonical.format(**query.words())


def print_statement(statement: Statement) -> str:
    match statement:
        case Query():
            return print_query(statement)
        case Load(path=path):
            return f"load {quote(path)}"
        case UsePlan(path=path):
            return f"plan {quote(path)}"
        case Assume(query=query):
            return f"assume {print_query(query)}"
        case Accept():
            return "accept"
        case Undo():
            return "undo"
        case Reset():
            return "reset"
        case Show(what=what):
            return f"show {what}"
        case SetOption(option=option, value=value, target=target):
            shown = f"{value:g}" if isinstance(value, float) else str(value)
            return " ".join(p for p in ("set", option, target, shown) if p)
    raise TypeError(f"not a statement: {statement!r}")
