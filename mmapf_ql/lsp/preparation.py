"""Idle preparation: once a script's diagnostics are in and it has no error, Π's optimum for its
first open question is solved in the background (``Document.prepare``), so that the question
asked next does not pay for that proof. A request that needs the document stops it and goes
first (``MmqServer.in_solver``). It starts after the diagnostics pass rather than on an edit,
because the pass's plan hints hold the document first and a script with errors has nothing to
prepare."""

from __future__ import annotations

import asyncio
import contextlib
import logging

from lsprotocol import types

from mmapf_ql.engine.context import Cancelled
from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.server import MmqServer

log = logging.getLogger("mmapf_ql.lsp")


class Preparation:
    def __init__(self, server: MmqServer):
        self.server = server
        self._preparing: dict[str, asyncio.Future] = {}  # by document: held, so not collected before it ends

    def prepare(self, doc: Document) -> None:
        """Solve once the work before it on the document is done, and log it. Lenses and inlay
        hints asked for meanwhile were answered as busy (``if_idle``): they are asked to refresh
        after it. One waiting per document: it prepares the text as it is when it runs, and a
        burst of edits must not fill the solver threads with preparations waiting for the same
        document."""
        pending = self._preparing.get(doc.uri)
        if pending is not None and not pending.done() and not doc.preparing:
            return
        loop = asyncio.get_running_loop()

        def tell(message: str) -> None:
            params = types.LogMessageParams(type=types.MessageType.Log, message=f"{message}: {doc.uri}")
            with contextlib.suppress(RuntimeError):  # the server has shut down meanwhile: nobody to tell
                loop.call_soon_threadsafe(self.server.window_log_message, params)

        def preparing() -> None:
            with doc.lock:  # after the work that holds the document
                doc.preparing = True
                tell("preparing")
                try:
                    result = doc.prepare()
                except Cancelled:
                    tell("preparing gave way to a request")
                    return
                finally:
                    doc.preparing = False
            if result is not None:
                tell(f"prepared, Π {result.status} (cost {', '.join(map(str, result.cost)) or 'none'})")

        def done(task: asyncio.Future) -> None:
            if self._preparing.get(doc.uri) is task:
                del self._preparing[doc.uri]
            if task.cancelled():
                return
            if (error := task.exception()) is not None:
                log.error("preparing %s failed", doc.uri, exc_info=error)
            else:  # it held the document: views that asked meanwhile were told "busy"
                self.server.answered()

        task = self._preparing[doc.uri] = asyncio.ensure_future(loop.run_in_executor(self.server.solver, preparing))
        task.add_done_callback(done)
