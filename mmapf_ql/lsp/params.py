"""Typed params of mmapf-ql's own requests and commands (docs/protocol.md), as attrs classes that
the protocol's converter structures, so a handler gets checked fields instead of "a dict or an
object", and params that break the schema are answered with InvalidParams by the transport."""

from __future__ import annotations

from typing import Generic, TypeVar

import attrs
from lsprotocol import types

EXPLAIN, SOLVE, STATE = "mmapf/explain", "mmapf/solve", "mmapf/state"

P = TypeVar("P")


@attrs.define
class Request(Generic[P]):
    """A JSON-RPC request whose params are of type P."""

    id: int | str
    method: str
    jsonrpc: str
    params: P


@attrs.define
class Target:
    """What a request is about: an open document, or an instance file (and a plan for it)."""

    uri: str | None = None
    """An open script."""
    instance: str | None = None
    """Or an instance file's path, which gets a scratch document of its own."""
    plan: str | None = None
    """With ``instance``: the path of a plan to use as the current one."""


@attrs.define
class SessionParams(Target):
    """mmapf/solve and mmapf/state."""

    line: int | None = None
    """0-based: the state after the lines above this one (default: the whole document)."""


@attrs.define
class ExplainParams(SessionParams):
    """mmapf/explain: the question on a line, or a question asked after a line."""

    position: types.Position | None = None
    """As in LSP: the line of the question (instead of ``line``)."""
    query: str | None = None
    """A question to ask after ``line`` (default: after the last line)."""

    def at_line(self) -> int | None:
        """The 1-based line named."""
        line = self.position.line if self.position is not None else self.line
        return None if line is None else line + 1


@attrs.define
class ShowPlanArguments:
    """The argument of the mmapf-ql.showPlan command."""

    uri: str
    """The script."""
    line: int | None = None
    """0-based: the question whose answer to show; None for the current plan."""


CUSTOM_PARAMS: dict[str, type] = {EXPLAIN: ExplainParams, SOLVE: SessionParams, STATE: SessionParams}
