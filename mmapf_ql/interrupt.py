"""Stopping work from another thread: the exception a stopped operation ends with, and a check
that long computations below the engine make between their steps (the geometry, the windows).

The engine's searches stop through the session (``Session.interrupt``: clingo's handle, and
``Context.check`` between solves); what runs before any session exists, or inside a shared
computation, asks the check of the operation running on its thread (``watching``: the
language server's document, the daemon's client)."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator


class Cancelled(Exception):
    """The session was interrupted (LSP $/cancelRequest, Ctrl-C, a client that hung up) while solving."""


_watched = threading.local()


@contextlib.contextmanager
def watching(cancelled: Callable[[], bool]) -> Iterator[None]:
    """Let ``check`` on this thread stop (Cancelled) once ``cancelled`` says so."""
    before = getattr(_watched, "cancelled", None)
    _watched.cancelled = cancelled
    try:
        yield
    finally:
        _watched.cancelled = before


def check() -> None:
    """Stop here (Cancelled) if the operation this thread runs for was interrupted. Called
    before a computation whose result is cached, never in the middle of filling a cache."""
    cancelled = getattr(_watched, "cancelled", None)
    if cancelled is not None and cancelled():
        raise Cancelled()
