"""The mmapf-ql language server: documents, the solver thread, progress and cancellation.

Features live in their own modules (pictures, diagnostics, hover, completion, lenses, requests) and
register themselves here. Solving never runs on the event loop: it runs on a small executor of
its own, so the loop (and the reader thread) stay free to take $/cancelRequest, which stops
clingo through Session.interrupt().
"""

from __future__ import annotations

import asyncio
import logging
import threading
import time
import uuid
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable
from urllib.parse import unquote, urlparse

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer
from pygls.protocol import LanguageServerProtocol

from mmapf_ql import __version__
from mmapf_ql.engine.session import Cancelled
from mmapf_ql.lsp.documents import Document
from mmapf_ql.solver import ProgramPool

log = logging.getLogger("mmapf_ql.lsp")

LANGUAGE_ID = "mmapf-ql"
EXPLAIN_COMMAND = "mmapf-ql.explain"
SOLVER_THREADS = 4  # one document at a time each; a grounding abandoned by a cancel keeps its thread a while


def uri_to_path(uri: str) -> Path | None:
    parsed = urlparse(uri)
    return Path(unquote(parsed.path)) if parsed.scheme == "file" else None


class MmqProtocol(LanguageServerProtocol):
    """pygls answers a failed handler with its traceback in the error's data: the client gets the
    message, the traceback goes to the log (pygls has already logged it)."""

    def _send_response(self, msg_id, result=None, error=None):
        if error is not None and error.data is not None:
            message = error.message.partition(": ")[2] if error.code == -32603 else error.message
            error = types.ResponseError(code=error.code, message=message or error.message)
        super()._send_response(msg_id, result, error)


class MmqServer(LanguageServer):
    def __init__(self):
        super().__init__("mmapf-ql", __version__, text_document_sync_kind=types.TextDocumentSyncKind.Full,
                         protocol_cls=MmqProtocol)
        self.pool = ProgramPool()
        self.documents: dict[str, Document] = {}
        self.solver = ThreadPoolExecutor(max_workers=SOLVER_THREADS, thread_name_prefix="solver")
        self._debounce: dict[str, asyncio.TimerHandle] = {}
        self.pictures = None  # a PictureStore once the client asks for pictures in hovers

    # ---- documents -------------------------------------------------------------------------
    def document(self, uri: str) -> Document:
        doc = self.documents.get(uri)
        if doc is None:
            opened = self.workspace.text_documents.get(unquote(uri))
            if opened is None:  # pygls would read it from disk: /dev/zero, a secret, a 5 GB log
                raise JsonRpcInvalidParams(f"the document is not open: {uri}")
            text = opened.source
            doc = self.documents[uri] = Document(uri, uri_to_path(uri), text, self.pool)
        return doc

    def close(self) -> None:
        for doc in self.documents.values():
            doc.interrupt()
        self.solver.shutdown(wait=False, cancel_futures=True)
        if self.pictures is not None:
            self.pictures.close()

    # ---- running solver work ---------------------------------------------------------------
    async def in_solver(self, doc: Document, work: Callable[[], Any], title: str | None = None,
                        token: types.ProgressToken | None = None) -> Any:
        """Run ``work`` under the document's lock on the solver thread, reporting progress.
        A cancelled request interrupts clingo and is answered with RequestCancelled."""
        loop = asyncio.get_running_loop()
        reporter = await self._progress(title, token) if title else None

        def locked():
            with doc.lock:
                doc.progress = reporter.threadsafe(loop) if reporter else None
                try:
                    return work()
                finally:
                    doc.progress = None

        try:
            return await loop.run_in_executor(self.solver, locked)
        except asyncio.CancelledError:
            doc.interrupt()
            raise
        except Cancelled:
            raise asyncio.CancelledError() from None
        finally:
            if reporter:
                reporter.end()

    async def _progress(self, title: str, token: types.ProgressToken | None) -> "_Reporter | None":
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

    # ---- diagnostics scheduling ------------------------------------------------------------
    def schedule(self, uri: str, delay: float, action: Callable[[], Any]) -> None:
        """Run ``action`` once, ``delay`` seconds after the last call for this document."""
        loop = asyncio.get_running_loop()
        if (pending := self._debounce.pop(uri, None)) is not None:
            pending.cancel()
        self._debounce[uri] = loop.call_later(delay, lambda: asyncio.ensure_future(action()))


class _Reporter:
    """Work-done progress for one solve: models found and the current cost, a few times a second."""

    def __init__(self, server: MmqServer, token: types.ProgressToken):
        self.server, self.token = server, token
        self._last = 0.0
        self._lock = threading.Lock()

    def threadsafe(self, loop: asyncio.AbstractEventLoop):
        def report(models: int, cost, elapsed: float) -> None:
            with self._lock:
                now = time.monotonic()
                if now - self._last < 0.2:
                    return
                self._last = now
            message = f"{models} models, cost {list(cost)}, {elapsed:.1f} s"
            loop.call_soon_threadsafe(self.server.work_done_progress.report, self.token,
                                      types.WorkDoneProgressReport(message=message))
        return report

    def end(self) -> None:
        self.server.work_done_progress.end(self.token, types.WorkDoneProgressEnd(message="done"))


def build_server() -> MmqServer:
    from mmapf_ql.lsp import completion, diagnostics, hover, lenses, pictures, requests
    server = MmqServer()
    for feature in (pictures, diagnostics, hover, completion, lenses, requests):
        feature.register(server)
    return server
