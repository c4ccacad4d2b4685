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
import logging
import os
import socket
import stat
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.engine.session import Session
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.pipe import rpc
from mmapf_ql.picture import answer_svg
from mmapf_ql.query.parser import parse_line
from mmapf_ql.solver import ProgramPool

log = logging.getLogger("mmapf_ql.daemon")
_OPTION_NAMES = {"objective", "time_limit", "ties", "threads", "keep"}


class Client:
    """One connection: its script runner and the sessions it opened."""

    def __init__(self, daemon: "Daemon", send):
        self.daemon, self.send = daemon, send
        self.runner: ScriptRunner | None = None
        self.sessions: list[Session] = []

    def open_session(self, path: Path, options: SessionOptions) -> Session:
        session = Session(load_instance(path), options=options, pool=self.daemon.pool, progress=self.progress)
        self.sessions.append(session)
        return session

    def progress(self, models, cost, elapsed) -> None:
        self.send(rpc.notification("progress", {"models": models, "cost": list(cost), "elapsed": elapsed}))

    def call(self, method: str, params) -> dict:
        if not isinstance(params, dict):
            raise InputError("params must be a map")
        if method == "open":
            options = params.get("options") or {}
            if not isinstance(options, dict) or set(options) - _OPTION_NAMES:
                raise InputError(f"options are a map of {', '.join(sorted(_OPTION_NAMES))}")
            self.runner = ScriptRunner(Path(str(params.get("base", "."))), options=SessionOptions(**options),
                                       file=str(params.get("file", "<daemon>")), open_session=self.open_session)
            return {"ok": True}
        if method == "line":
            if self.runner is None:
                raise InputError("call open first")
            entry = parse_line(str(params.get("text", "")), int(params.get("line", 1)), self.runner.file)
            if entry is None:
                return {"skip": True}
            output = self.runner.run_line(entry)
            if output.error is not None:
                return {"error": str(output.error)}
            result = {"json": output.to_json(), "text": output.render()}
            if params.get("svg") and output.answer is not None:
                result["svg"] = answer_svg(self.runner.session.instance, output.answer).svg
            return result
        raise InputError(f"unknown method {method!r} (open, line)")

    def close(self) -> None:
        for session in self.sessions:
            session.interrupt()


class Daemon:
    def __init__(self, workers: int = 2):
        self.pool = ProgramPool()
        self.executor = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="daemon-solver")

    async def handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        loop = asyncio.get_running_loop()

        def send(data: bytes) -> None:  # callable from solver threads
            loop.call_soon_threadsafe(writer.write, data)

        client = Client(self, send)
        decoder = rpc.unpacker()
        try:
            while data := await reader.read(1 << 16):
                for message in rpc.frames(decoder, data):
                    msgid, method, params = rpc.check_request(message)
                    try:
                        result = await loop.run_in_executor(self.executor, client.call, method, params)
                        writer.write(rpc.response(msgid, None, result))
                    except InputError as exc:
                        writer.write(rpc.response(msgid, {"message": str(exc)}, None))
                    except Exception as exc:  # a failing call answers with an error; the daemon goes on
                        log.exception("call %s failed", method)
                        writer.write(rpc.response(msgid, {"message": f"internal error: {exc}"}, None))
                    await writer.drain()
        except rpc.FrameError as exc:
            log.warning("closing a connection: %s", exc)
            writer.write(rpc.notification("error", {"message": str(exc)}))
        except (ConnectionError, asyncio.IncompleteReadError):
            pass
        finally:
            client.close()
            try:
                await writer.drain()
                writer.close()
            except (ConnectionError, RuntimeError):
                pass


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
    _claim(path)
    daemon = Daemon()
    old = os.umask(0o177)  # the socket is created owner-only
    try:
        server = await asyncio.start_unix_server(daemon.handle, path=str(path), limit=rpc.MAX_FRAME_BYTES)
    finally:
        os.umask(old)
    os.chmod(path, 0o600)
    log.info("listening on %s", path)
    if ready:
        ready()
    async with server:
        await server.serve_forever()
