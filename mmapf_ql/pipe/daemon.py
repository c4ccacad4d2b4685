"""``mmapf-ql daemon --socket PATH``: every client gets its own session; all share the warm
groundings and answers of the process, so a second run of a script does not ground again.

Methods: ``open {base, file, options}`` starts a client's script, ``line {line, text}`` runs one
line and returns what ``mmapf-ql run`` would print (with ``svg: true``, also the answer's
picture as SVG text). During solves the daemon sends
``[2, "progress", {models, cost, elapsed}]``. A malformed or oversized frame closes that
connection after a ``[2, "error", {message}]``; the daemon and its other clients go on.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import select
import signal
import socket
import stat
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from mmapf_ql import interrupt
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.engine.session import Session
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.interrupt import Cancelled
from mmapf_ql.picture import answer_svg
from mmapf_ql.pipe import rpc
from mmapf_ql.query.parser import parse_line
from mmapf_ql.solver import ProgramPool

log = logging.getLogger("mmapf_ql.daemon")
MAX_SOCKET_PATH = 107  # sun_path holds 108 bytes with the final NUL
MAX_QUEUED = 64
"""Requests read ahead of the one running, per client: past them, the daemon stops reading the
client (it waits for its replies to be read), so a client that floods and never reads holds a
bounded amount of the daemon's memory (it grew from 37 to 370 MB)."""
MAX_BUFFERED = 1 << 20
"""Bytes of replies and notifications waiting for a client to read them: progress notifications
past this are dropped (the replies wait: ``drain``)."""
STOP_SECONDS = 1.0
"""How long a daemon told to stop (SIGTERM, SIGINT) waits for its interrupted solves."""


class Client:
    """One connection: its script runner and the sessions it opened."""

    def __init__(self, daemon: Daemon, send):
        self.daemon, self.send = daemon, send
        self.runner: ScriptRunner | None = None
        self.sessions: list[Session] = []
        self.gone = False  # hung up: its work stops (interrupt.watching, Session.interrupt)

    def open_session(self, path: Path, options: SessionOptions) -> Session:
        session = Session(load_instance(path), options=options, pool=self.daemon.pool, progress=self.progress)
        self.sessions.append(session)
        if self.gone:  # it hung up while the instance was read
            session.interrupt()
        return session

    def progress(self, models, cost, elapsed) -> None:
        self.send(rpc.notification("progress", {"models": models, "cost": list(cost), "elapsed": elapsed}))

    def call(self, method: str, params) -> dict:
        with interrupt.watching(lambda: self.gone):
            return self._call(method, params)

    def _call(self, method: str, params) -> dict:
        if not isinstance(params, dict):
            raise InputError("params must be a map")
        if method == "open":
            options = SessionOptions.from_json(params.get("options") or {})
            self.runner = ScriptRunner(
                Path(str(params.get("base", "."))),
                options=options,
                file=str(params.get("file", "<daemon>")),
                open_session=self.open_session,
            )
            return {"ok": True}
        if method == "line":
            if self.runner is None:
                raise InputError("call open first")
            entry = parse_line(str(params.get("text", "")), int(params.get("line", 1)), self.runner.file)
            if entry is None:
                return {"skip": True}
            output = self.runner.run_line(entry)
            if output.error is not None:
                return {"error": _said(output.error, self.runner.file)}
            result = {"json": output.to_json(), "text": output.render()}
            if params.get("svg") and output.answer is not None:
                assert self.runner.session is not None  # an answer comes from the loaded session
                result["svg"] = answer_svg(self.runner.session.instance, output.answer).svg
            return result
        raise InputError(f"unknown method {method!r} (open, line)")

    def close(self) -> None:
        self.gone = True
        for session in list(self.sessions):
            session.interrupt()


class Daemon:
    def __init__(self, workers: int = 4):
        self.pool = ProgramPool()
        self.executor = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="daemon-solver")
        self.clients: set[Client] = set()

    async def handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        """Frames are read ahead while a call runs, so a client that hangs up is noticed at once
        and its solve stopped; a client that only half-closes still gets its answers."""
        loop = asyncio.get_running_loop()

        def notify(data: bytes) -> None:
            if writer.transport.get_write_buffer_size() < MAX_BUFFERED:  # else the client is not reading
                writer.write(data)

        def send(data: bytes) -> None:  # callable from solver threads: progress notifications
            loop.call_soon_threadsafe(notify, data)

        client = Client(self, send)
        self.clients.add(client)
        decoder = rpc.unpacker()
        inbox: asyncio.Queue = asyncio.Queue()
        gone = asyncio.Event()

        def hang_up() -> None:
            gone.set()
            client.close()  # interrupts this client's solves, and no one else's

        async def read() -> None:
            try:
                while data := await reader.read(1 << 16):
                    for message in rpc.frames(decoder, data):
                        while inbox.qsize() >= MAX_QUEUED:  # it does not read its replies: stop reading it
                            await asyncio.sleep(0.1)
                            if _hung_up(writer):
                                hang_up()
                                inbox.put_nowait(None)
                                return
                        inbox.put_nowait(message)
            except rpc.FrameError as exc:
                inbox.put_nowait(exc)
            except (ConnectionError, asyncio.IncompleteReadError):
                pass
            if _hung_up(writer):
                hang_up()
            inbox.put_nowait(None)

        reading = asyncio.ensure_future(read())
        try:
            while (message := await inbox.get()) is not None and not gone.is_set():
                if isinstance(message, rpc.FrameError):
                    raise message
                msgid, method, params = rpc.check_request(message)
                reply = await self._answer(client, method, params)
                if not gone.is_set():
                    writer.write(rpc.response(msgid, *reply))
                    await writer.drain()
        except rpc.FrameError as exc:
            log.warning("closing a connection: %s", exc)
            writer.write(rpc.notification("error", {"message": str(exc)}))
        except ConnectionError:
            pass
        finally:
            reading.cancel()
            client.close()
            self.clients.discard(client)
            try:
                await writer.drain()
                writer.close()
            except (ConnectionError, RuntimeError):
                pass

    async def _answer(self, client: Client, method: str, params) -> tuple[dict | None, dict | None]:
        """(error, result): a failing call answers with an error; the daemon goes on."""
        try:
            if method == "open":  # cheap, and never queued behind other clients' solves
                return None, client.call(method, params)
            return None, await asyncio.get_running_loop().run_in_executor(self.executor, client.call, method, params)
        except InputError as exc:
            return {"message": _said(exc, client.runner.file if client.runner else None)}, None
        except Cancelled:  # the client hung up, or the daemon is stopping: nobody to tell
            return {"message": "cancelled: the daemon is stopping, or the client hung up"}, None
        except Exception as exc:
            log.exception("call %s failed", method)
            return {"message": f"internal error: {exc.__class__.__name__}: {exc}"}, None

    def close(self) -> None:
        """Stop every client's work (SIGTERM, SIGINT): their solves are interrupted."""
        for client in list(self.clients):
            client.close()
        self.executor.shutdown(wait=False, cancel_futures=True)

    def wait_stopped(self, seconds: float = STOP_SECONDS) -> bool:
        """Whether the solver threads came back within ``seconds`` of ``close``."""
        deadline = time.monotonic() + seconds
        threads = list(getattr(self.executor, "_threads", ()))
        for thread in threads:
            thread.join(max(0.0, deadline - time.monotonic()))
        return not any(t.is_alive() for t in threads)


def _said(error: InputError, script: str | None) -> str:
    """An error as the client sees it: lines of files other than its script are not quoted."""
    return str(error) if error.file == script else error.brief()


def _hung_up(writer: asyncio.StreamWriter) -> bool:
    """Whether the peer closed its end for good (POLLHUP), not just its writing half."""
    sock = writer.get_extra_info("socket")
    if sock is None:
        return True
    try:
        poller = select.poll()
        poller.register(sock.fileno(), select.POLLHUP)
        return any(events & (select.POLLHUP | select.POLLERR) for _, events in poller.poll(0))
    except (OSError, ValueError):
        return True


def _claim(path: Path) -> None:
    """Remove a stale socket file; refuse to take over a live daemon's or a non-socket."""
    if not path.exists():
        return
    if not stat.S_ISSOCK(path.stat().st_mode):
        raise InputError(f"{path} exists and is not a socket")
    probe = socket.socket(socket.AF_UNIX)
    try:
        probe.connect(str(path))
    except OSError:
        path.unlink()
        return
    finally:
        probe.close()
    raise InputError(f"a daemon is already listening on {path}")


async def serve(path: Path, ready=None) -> None:
    """Serve until SIGTERM or SIGINT; then remove the socket, if it is still the one made here."""
    if len(os.fsencode(path)) > MAX_SOCKET_PATH:
        raise InputError(
            f"the socket path is {len(os.fsencode(path))} bytes; Unix sockets take at most "
            f"{MAX_SOCKET_PATH} (use a shorter folder, such as $XDG_RUNTIME_DIR)",
            file=str(path),
        )
    if not path.parent.is_dir():
        raise InputError(f"the folder {path.parent} does not exist", file=str(path))
    _claim(path)
    daemon = Daemon()
    old = os.umask(0o177)  # the socket is created owner-only
    try:
        server = await asyncio.start_unix_server(daemon.handle, path=str(path), limit=rpc.MAX_FRAME_BYTES)
    finally:
        os.umask(old)
    made = path.stat().st_ino
    os.chmod(path, 0o600)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for signum in (signal.SIGTERM, signal.SIGINT):
        with contextlib.suppress(RuntimeError, ValueError):  # not the main thread (tests serve from one)
            loop.add_signal_handler(signum, stop.set)
    log.info("listening on %s", path)
    if ready:
        ready()
    try:
        async with server:
            await stop.wait()
    finally:
        daemon.close()
        stopped = daemon.wait_stopped()
        try:
            if path.stat().st_ino == made:  # a daemon started after us may own the path now
                path.unlink()
        except OSError:
            pass
        if not stopped:  # a grounding that clingo cannot stop: it goes with the process
            log.warning("solves still running after %g s: leaving without them", STOP_SECONDS)
            logging.shutdown()
            os._exit(0)
