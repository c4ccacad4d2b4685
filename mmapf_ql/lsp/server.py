"""The mmapf-ql language server: documents, the solver thread, progress and cancellation.

Features live in their own modules, one per LSP method or two (lsp/app.py lists them), and
register themselves here; a feature's state (pictures, instance-file checks, the idle
preparation) belongs to it, and lsp/sync.py tells the features what the client says.
Solving never runs on the event loop: it runs on a small executor of its own, so the loop (and
the reader thread) stay free to take $/cancelRequest, which stops clingo through
Session.interrupt().
"""

from __future__ import annotations

import asyncio
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, TypeVar
from urllib.parse import unquote, urlparse

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer
from pygls.protocol import LanguageServerProtocol

from mmapf_ql import __version__, interrupt
from mmapf_ql.engine.context import Cancelled
from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.params import CUSTOM_PARAMS, Request
from mmapf_ql.solver import ProgramPool, Progress

LANGUAGE_ID = "mmapf-ql"
EXPLAIN_COMMAND = "mmapf-ql.explain"
SHOW_PLAN_COMMAND = "mmapf-ql.showPlan"
T = TypeVar("T")
YIELD_SECONDS = 0.05  # how often a request waiting for a document looks again (at its cancel, the preparation)
SOLVER_THREADS = 4  # one document at a time each (an abandoned grounding ends on a thread of its own)
VIEW_THREADS = 2  # what needs no solving (lenses, inlay hints, plan hints): never in the requests' way
STOP_SECONDS = 1.0  # how long an ending server (EOF, exit) waits for its interrupted work before it leaves


class Operation:
    """One piece of work that holds a document's lock: a request, or the idle preparation
    (``background``). Cancelling it interrupts the document only while it is the one running."""

    def __init__(self, background: bool = False):
        self.background = background
        self.cancelled = threading.Event()

    def cancel(self, doc: Document) -> None:
        self.cancelled.set()  # first, so that the operation sees it if it starts after the check below
        if doc.operation is self:
            doc.interrupt()

    def enter(self, doc: Document) -> None:
        """Under the document's lock: become its running operation, unless cancelled already."""
        if self.cancelled.is_set():
            raise Cancelled()
        doc.operation = self
        doc.resume()
        if self.cancelled.is_set():  # cancelled between the check and becoming the running one
            doc.interrupt()
            raise Cancelled()

    @staticmethod
    def leave(doc: Document) -> None:
        doc.operation = None


def uri_to_path(uri: str) -> Path | None:
    parsed = urlparse(uri)
    return Path(unquote(parsed.path)) if parsed.scheme == "file" else None


class MmqProtocol(LanguageServerProtocol):
    """pygls answers a failed handler with its traceback in the error's data: the client gets the
    message, the traceback goes to the log (pygls has already logged it)."""

    def get_message_type(self, method: str) -> type | None:  # type: ignore[override]  # pygls caches its own
        """mmapf-ql's own requests have typed params (lsp/params.py) too."""
        params = CUSTOM_PARAMS.get(method)
        return Request[params] if params is not None else super().get_message_type(method)  # type: ignore[valid-type]

    def _send_response(self, msg_id, result=None, error=None):
        if error is not None and error.data is not None:
            message = error.message.partition(": ")[2] if error.code == -32603 else error.message
            error = types.ResponseError(code=error.code, message=message or error.message)
        super()._send_response(msg_id, result, error)


class MmqServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__(
            "mmapf-ql", __version__, text_document_sync_kind=types.TextDocumentSyncKind.Full, protocol_cls=MmqProtocol
        )
        self.pool = ProgramPool()
        self.documents: dict[str, Document] = {}
        self.solver = ThreadPoolExecutor(max_workers=SOLVER_THREADS, thread_name_prefix="solver")
        self.views = ThreadPoolExecutor(max_workers=VIEW_THREADS, thread_name_prefix="views")
        self.on_close: list[Callable[[], None]] = []  # features' clean-ups (a picture folder)
        self.on_request: list[Callable[[], None]] = []  # a request starts: the idle preparation gives way
        self.on_idle: list[Callable[[], None]] = []  # the last request ended
        self.on_cancel: list[Callable[[Document], None]] = []  # a request on this document was cancelled
        self.requests = 0  # requests running or waiting for a document
        self.last_request = 0.0  # when the last one ended (time.monotonic)
        self._activity = threading.Lock()

    # ---- documents -------------------------------------------------------------------------
    def document(self, uri: str) -> Document:
        doc = self.documents.get(uri)
        if doc is None:
            opened = self.workspace.text_documents.get(unquote(uri))
            if opened is None:  # pygls would read it from disk: /dev/zero, a secret, a 5 GB log
                raise JsonRpcInvalidParams(f"the document is not open: {uri}")
            doc = self.documents[uri] = Document(uri, uri_to_path(uri), opened.source, self.pool, opened.version)
        return doc

    def is_script(self, uri: str) -> bool:
        """An open document the server reads as a script (a client may also tell it about the
        instance files it opens, to have them checked when saved)."""
        opened = self.workspace.text_documents.get(unquote(uri))
        return uri.endswith(".mmq") or (opened is not None and opened.language_id == LANGUAGE_ID)

    def answered(self) -> None:
        """A new answer is known: views that show answers without solving (inlay hints, code
        lenses) are asked to refresh, where the client can."""
        caps = self.client_capabilities.workspace
        if caps and caps.inlay_hint and caps.inlay_hint.refresh_support:
            self.workspace_inlay_hint_refresh(None)
        if caps and caps.code_lens and caps.code_lens.refresh_support:
            self.workspace_code_lens_refresh(None)

    def close(self) -> None:
        """The client is gone (EOF, exit, a TCP hang-up): stop every document's work."""
        for close in self.on_close:
            close()
        for doc in list(self.documents.values()):
            doc.interrupt()
        self.solver.shutdown(wait=False, cancel_futures=True)
        self.views.shutdown(wait=False, cancel_futures=True)

    def disconnected(self) -> None:
        """A TCP client hung up: its documents' work stops and they are forgotten (the next
        client opens its own); the warm groundings stay."""
        for doc in list(self.documents.values()):
            doc.interrupt()
        self.documents.clear()

    def wait_stopped(self, seconds: float = STOP_SECONDS) -> bool:
        """Whether every solver thread came back within ``seconds`` of ``close``."""
        deadline = time.monotonic() + seconds
        threads = [*getattr(self.solver, "_threads", ()), *getattr(self.views, "_threads", ())]
        for thread in threads:
            thread.join(max(0.0, deadline - time.monotonic()))
        return not any(t.is_alive() for t in threads)

    def _request_started(self) -> None:
        with self._activity:
            self.requests += 1
        for started in self.on_request:
            started()

    def _request_ended(self) -> None:
        with self._activity:
            self.requests -= 1
            self.last_request = time.monotonic()
            idle = self.requests == 0
        if idle:
            for call in self.on_idle:
                call()

    # ---- running solver work ---------------------------------------------------------------
    async def if_idle(self, doc: Document, work: Callable[[], T], busy: T) -> T:
        """``work`` on a views thread, or ``busy`` at once while the document is solving. For
        views of what is already known (lenses, inlay hints, refactorings, plan hints): they
        neither queue behind a solve nor take a thread a request needs, and the answer that
        solve brings refreshes them (answered)."""

        def unless_locked() -> T:
            if not doc.lock.acquire(blocking=False):
                return busy
            operation = Operation()
            try:
                operation.enter(doc)
                with interrupt.watching(lambda: doc.stopped):
                    return work()
            except Cancelled:
                return busy
            finally:
                Operation.leave(doc)
                doc.lock.release()

        return await asyncio.get_running_loop().run_in_executor(self.views, unless_locked)

    async def in_solver(
        self, doc: Document, work: Callable[[], Any], title: str | None = None, token: types.ProgressToken | None = None
    ) -> Any:
        """Run ``work`` under the document's lock on the solver thread, reporting progress.
        A cancelled request interrupts clingo (or stops waiting for a grounding, or for the
        document) and is answered with RequestCancelled; the idle preparation gives way to it."""
        loop = asyncio.get_running_loop()
        self._request_started()
        operation = Operation()
        try:
            reporter = await self._progress(title, token) if title else None

            def locked() -> Any:
                while not doc.lock.acquire(timeout=YIELD_SECONDS):
                    if operation.cancelled.is_set():
                        raise Cancelled()
                    running = doc.operation
                    if running is not None and running.background:  # a request goes first
                        running.cancel(doc)
                try:
                    operation.enter(doc)
                    doc.progress = reporter.threadsafe(loop) if reporter else None
                    with interrupt.watching(lambda: doc.stopped):
                        return work()
                finally:
                    doc.progress = None
                    Operation.leave(doc)
                    doc.lock.release()

            try:
                return await loop.run_in_executor(self.solver, locked)
            except asyncio.CancelledError:
                operation.cancel(doc)
                for cancelled in self.on_cancel:
                    cancelled(doc)
                raise
            except Cancelled:
                raise asyncio.CancelledError() from None
            finally:
                if reporter:
                    reporter.end()
        finally:
            self._request_ended()

    async def _progress(self, title: str, token: types.ProgressToken | None) -> _Reporter | None:
        caps = self.client_capabilities.window
        if token is None and not (caps and caps.work_done_progress):
            return None
        if token is None:
            token = f"mmapf-ql-{uuid.uuid4()}"
            try:
                await self.work_done_progress.create_async(token)
            except Exception:  # the client refused a token: solve without progress
                return None
        self.work_done_progress.begin(token, types.WorkDoneProgressBegin(title=title, cancellable=True))
        return _Reporter(self, token)


class _Reporter:
    """Work-done progress for one solve: models found and the current cost, a few times a second."""

    def __init__(self, server: MmqServer, token: types.ProgressToken):
        self.server, self.token = server, token
        self._last = 0.0
        self._lock = threading.Lock()

    def threadsafe(self, loop: asyncio.AbstractEventLoop) -> Progress:
        def report(models: int, cost: Sequence[int], elapsed: float) -> None:
            with self._lock:
                now = time.monotonic()
                if now - self._last < 0.2:
                    return
                self._last = now
            message = f"{models} models, cost {list(cost)}, {elapsed:.1f} s"
            loop.call_soon_threadsafe(
                self.server.work_done_progress.report, self.token, types.WorkDoneProgressReport(message=message)
            )

        return report

    def end(self) -> None:
        self.server.work_done_progress.end(self.token, types.WorkDoneProgressEnd(message="done"))
