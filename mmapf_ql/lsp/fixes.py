"""The quick fixes a diagnostic carries in its ``data``: what the parser would have written (a
slip it recognises, a spelled-out number, a capital letter) and the near names an unknown agent
or place has. The code-action feature turns them into edits; the fix is decided once, where the
diagnostic is made."""

from __future__ import annotations

from typing import Any

import attrs
from lsprotocol import converters, types

from mmapf_ql.lsp.ranges import line_range
from mmapf_ql.query.names import NameRef
from mmapf_ql.query.parser import Suggestion

_converter = converters.get_converter()


@attrs.define(frozen=True)
class Fix:
    title: str
    """What the code action says: "Replace 'in' with 'at'"."""
    edit: types.TextEdit
    """The one edit of the script that makes the fix."""


def syntax_fix(line: int, text: str, suggestion: Suggestion) -> Fix:
    old = text[suggestion.column - 1 : suggestion.end_column - 1].strip()
    if not old:
        title = f"Insert '{suggestion.text.strip()}'"
    else:
        title = f"Replace '{old}' with '{suggestion.text}'" if suggestion.text else f"Remove '{old}'"
    return Fix(title, types.TextEdit(line_range(line, suggestion.column, suggestion.end_column), suggestion.text))


def name_fixes(line: int, ref: NameRef, names: tuple[str, ...]) -> list[Fix]:
    rng = line_range(line, ref.column, ref.end_column)
    return [Fix(f"Replace '{ref.value}' with '{name}'", types.TextEdit(rng, name)) for name in names]


def as_data(fixes: list[Fix]) -> dict[str, Any] | None:
    return {"fixes": _converter.unstructure(fixes)} if fixes else None


def from_data(data: Any) -> list[Fix]:
    """The fixes a client sent back with a diagnostic (anything else in ``data`` is ignored)."""
    if not isinstance(data, dict) or not isinstance(data.get("fixes"), list):
        return []
    try:
        return _converter.structure(data["fixes"], list[Fix])
    except Exception:  # a client's garbled data is no fix, not an error
        return []
