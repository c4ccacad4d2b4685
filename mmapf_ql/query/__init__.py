"""The query language: a script's lines parsed by grammar/mmq.lark (parser.py) into a typed AST
(ast.py) whose question types are the catalogue's (types.py), checked against an instance
(semantic.py) and printed in canonical form (printer.py, formatting.py)."""

from mmapf_ql.query.ast import Accept, Assume, Load, Query, Reset, SetOption, Show, Span, Statement, Undo, UsePlan
from mmapf_ql.query.parser import ScriptLine, parse_query, parse_script, parse_statement
from mmapf_ql.query.printer import print_query, print_statement
from mmapf_ql.query.types import QUERY_TYPES, QueryType

__all__ = [
    "QUERY_TYPES",
    "Accept",
    "Assume",
    "Load",
    "Query",
    "QueryType",
    "Reset",
    "ScriptLine",
    "SetOption",
    "Show",
    "Span",
    "Statement",
    "Undo",
    "UsePlan",
    "parse_query",
    "parse_script",
    "parse_statement",
    "print_query",
    "print_statement",
]
