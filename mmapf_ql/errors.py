"""The one error type users see: what went wrong, and where (file, line, column)."""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass
class InputError(Exception):
    message: str
    file: str | None = None
    line: int | None = None  # 1-based
    column: int | None = None  # 1-based
    context: str | None = None  # the offending line with a caret under the column

    def __str__(self) -> str:
        where = ":".join(str(p) for p in (self.file, self.line, self.column) if p is not None)
        text = f"{where}: {self.message}" if where else self.message
        return f"{text}\n{self.context}" if self.context else text

    def brief(self) -> str:
        """The message without the quoted line: what a server tells a client about a file the
        client did not open (the client may not be allowed to read it)."""
        return str(replace(self, context=None))


def caret(line_text: str, column: int, width: int = 1) -> str:
    """The line with a caret under ``column`` (1-based), as compilers show it."""
    return f"  {line_text}\n  {' ' * (column - 1)}{'^' * max(1, width)}"
