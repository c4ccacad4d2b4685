"""A script in canonical form: every statement as the printer writes it, everything else kept.

The one formatter behind ``mmapf-ql fmt`` and the language server's textDocument/formatting.
A statement line keeps its indentation and its trailing comment; comment lines, blank lines and
the line ending are left alone, so formatting twice changes nothing the second time.
"""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.errors import InputError
from mmapf_ql.query.parser import QuerySyntaxError, ScriptLine, parse_line, parse_statement, script_too_long
from mmapf_ql.query.printer import print_statement


@dataclass(frozen=True)
class Formatted:
    text: str
    errors: tuple[QuerySyntaxError, ...]  # the lines that do not parse, left as they were

    def changed(self, original: str) -> bool:
        return self.text != original


def format_line(entry: ScriptLine) -> str:
    """One statement line in canonical form (a line with a syntax error as it was). A printed
    form that would not read back as the same statement is not written: formatting never
    changes what a script means."""
    statement, span = entry.statement, entry.statement.span if entry.statement else None
    if statement is None or span is None:
        return entry.text
    printed = print_statement(statement)
    try:
        same = parse_statement(printed) == statement
    except QuerySyntaxError:
        same = False
    if not same:
        return entry.text
    rest = entry.text[span.end_column - 1 :].strip()
    comment = f"  {rest}" if rest else ""
    return entry.text[: span.column - 1] + printed + comment


@dataclass(frozen=True)
class LineChange:
    line: int  # 1-based
    old: str
    new: str


def line_changes(
    text: str, file: str | None = None, lines: range | None = None
) -> tuple[list[LineChange], list[QuerySyntaxError]]:
    """The lines that formatting changes (within ``lines``, 1-based, if given) and the syntax
    errors found there."""
    if problem := script_too_long(text):
        raise InputError(problem, file)
    changes, errors = [], []
    for number, raw in enumerate(text.splitlines(), 1):
        if lines is not None and number not in lines:
            continue
        entry = parse_line(raw, number, file)
        if entry is None:
            continue
        if entry.error is not None:
            errors.append(entry.error)
        new = format_line(entry)
        if new != raw:
            changes.append(LineChange(number, raw, new))
    return changes, errors


def format_script(text: str, file: str | None = None) -> Formatted:
    """The script with each statement printed canonically; ``errors`` lists the lines that did
    not parse (kept verbatim)."""
    changes, errors = line_changes(text, file)
    lines = text.splitlines()
    for change in changes:
        lines[change.line - 1] = change.new
    ending = "\r\n" if "\r\n" in text else "\n"
    out = ending.join(lines) + (ending if text.endswith(("\n", "\r")) else "")
    return Formatted(out, tuple(errors))
