"""Idle preparation: once a script's diagnostics are in and it has no error, Π's optimum for its
first open question is solved in the background (``Document.prepare``), so that the question
asked next does not pay for that proof.

It runs only while the server is idle (no request running, none for ``IDLE_SECONDS``), one
document at a time, on a thread of its own: never on the solver threads the requests need.
Every request makes it give way at once (``Operation.cancel``: its solve is interrupted, a
grounding it waits for is abandoned to finish on its own), and the document waits in line
again. It starts after the diagnostics pass rather than on an edit, because a script with
errors has nothing to prepare; once it has made a current plan known, the diagnostics are
published again with the plan hints that needed it.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import threading
import time
from collections.abc import Callable

from lsprotocol import types

from mmapf_ql import interrupt
from mmapf_ql.engine.context import Cancelled
from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.server import YIELD_SECONDS, MmqServer, Operation

log = logging.getLogger("mmapf_ql.lsp")
IDLE_SECONDS = 0.5
"""The server is idle once no request has run for this long."""


class Preparation:
    def __init__(self, server: MmqServer):
        self.server = server
        self.on_prepared: list[Callable[[str], None]] = []  # a current plan became known (on the loop)
        self._waiting: dict[str, None] = {}  # documents in line, oldest first
        self._forgotten: set[str] = set()  # whose preparation gave way to a request that was cancelled
        self._wake = threading.Condition()
        self._running: tuple[Document, Operation] | None = None
        self._closed = False
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        server.on_request.append(self.give_way)
        server.on_cancel.append(self.forget)
        server.on_idle.append(self._notify)
        server.on_close.append(self.close)

    def prepare(self, doc: Document) -> None:
        """Put the document in line (on the event loop)."""
        self._loop = asyncio.get_running_loop()
        with self._wake:
            self._forgotten.discard(doc.uri)
            self._waiting.pop(doc.uri, None)
            self._waiting[doc.uri] = None
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="preparation", daemon=True)
                self._thread.start()
            self._wake.notify()

    def forget(self, doc: Document) -> None:
        """A request on the document was cancelled: the user stopped its work, so the idle
        preparation leaves it alone until its diagnostics are published again (an edit, a save)."""
        with self._wake:
            self._waiting.pop(doc.uri, None)
            self._forgotten.add(doc.uri)

    def give_way(self) -> None:
        """A request starts: the preparation under way stops (within a solve's slice, 50 ms)."""
        with self._wake:
            running = self._running
        if running is not None:
            running[1].cancel(running[0])

    def close(self) -> None:
        with self._wake:
            self._closed = True
            self._wake.notify()
        self.give_way()

    def _notify(self) -> None:
        with self._wake:
            self._wake.notify()

    def _idle_for(self) -> float:
        """How much longer until the server counts as idle (0: it is)."""
        if self.server.requests:
            return IDLE_SECONDS
        return max(0.0, IDLE_SECONDS - (time.monotonic() - self.server.last_request))

    def _run(self) -> None:
        while True:
            with self._wake:
                while not self._closed and (not self._waiting or self._idle_for() > 0):
                    self._wake.wait(timeout=self._idle_for() or None if self._waiting else None)
                if self._closed:
                    return
                uri = next(iter(self._waiting))
                del self._waiting[uri]
                doc = self.server.documents.get(uri)
                if doc is None:  # closed meanwhile
                    continue
                operation = Operation(background=True)
                self._running = (doc, operation)
            try:
                self._prepare(doc, operation)
            except Exception:
                log.exception("preparing %s failed", uri)
            finally:
                with self._wake:
                    self._running = None

    def _again(self, doc: Document) -> None:
        with self._wake:
            if self.server.documents.get(doc.uri) is doc and doc.uri not in self._forgotten:
                self._waiting.setdefault(doc.uri, None)

    def _tell(self, message: str, uri: str) -> None:
        params = types.LogMessageParams(type=types.MessageType.Log, message=f"{message}: {uri}")
        if self._loop is not None:
            with contextlib.suppress(RuntimeError):  # the server has shut down meanwhile: nobody to tell
                self._loop.call_soon_threadsafe(self.server.window_log_message, params)

    def _prepare(self, doc: Document, operation: Operation) -> None:
        if not doc.lock.acquire(timeout=YIELD_SECONDS):  # a view holds it for a moment: later
            self._again(doc)
            return
        try:
            try:
                operation.enter(doc)
                self._tell("preparing", doc.uri)
                with interrupt.watching(lambda: doc.stopped):
                    prepared = doc.prepare()
            except Cancelled:
                log.debug("preparing %s gave way", doc.uri, exc_info=True)
                self._tell("preparing gave way to a request", doc.uri)
                self._again(doc)
                return
            finally:
                Operation.leave(doc)
        finally:
            doc.lock.release()
        if prepared is None:
            return
        result, newly = prepared
        self._tell(f"prepared, Π {result.status} (cost {', '.join(map(str, result.cost)) or 'none'})", doc.uri)
        loop = self._loop
        if loop is None:
            return
        with contextlib.suppress(RuntimeError):
            loop.call_soon_threadsafe(self.server.answered)  # views that asked meanwhile were told "busy"
            if newly:
                for prepared_callback in self.on_prepared:
                    loop.call_soon_threadsafe(prepared_callback, doc.uri)
