"""The LSP message loop, with limits pygls's own loop does not have.

pygls reads any Content-Length it is given. This loop refuses a message larger than
``max_bytes`` without reading it into memory (it is skipped in chunks, and the stream is
resynchronised at the next header), answers malformed JSON with a JSON-RPC parse error, and
reads on a thread of its own, so a server busy solving still reads $/cancelRequest.
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import json
import logging
import os
import queue
import socket
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import BinaryIO

from mmapf_ql.lsp.options import InitializationOptions

log = logging.getLogger("mmapf_ql.lsp.transport")

MAX_MESSAGE_BYTES = 8 << 20
MAX_HEADER_BYTES = 8192
_CHUNK = 1 << 16
_HEADER = b"content-length:"


@dataclass(frozen=True)
class Refused:
    """A message the loop would not read: answered with an error, then skipped."""

    code: int
    message: str


class FrameReader:
    """Reads LSP frames (headers + body) from a blocking byte stream, within limits."""

    def __init__(self, stream: BinaryIO, max_bytes: int = MAX_MESSAGE_BYTES):
        self.stream, self.max_bytes = stream, max_bytes
        self.pending = b""
        self.before_read: Callable[[], None] | None = None  # called before each read (a deadline)

    def _raw(self, n: int) -> bytes:
        if self.before_read is not None:
            self.before_read()
        return self.stream.read1(n) if hasattr(self.stream, "read1") else self.stream.read(n)

    def _read(self, n: int) -> bytes:
        if self.pending:
            out, self.pending = self.pending[:n], self.pending[n:]
            return out
        return self._raw(n)

    def _readline(self) -> bytes | None:
        """One header line (b"" at the end), or None for a line longer than any header."""
        while b"\n" not in self.pending:
            if len(self.pending) > MAX_HEADER_BYTES:
                self.pending = b""
                self._resync(1 << 62)
                return None
            chunk = self._raw(_CHUNK)
            if not chunk:
                line, self.pending = self.pending, b""
                return line
            self.pending += chunk
        cut = self.pending.index(b"\n") + 1
        line, self.pending = self.pending[:cut], self.pending[cut:]
        return line

    def _read_exactly(self, n: int) -> bytes:
        parts, got = [], 0
        while got < n:
            chunk = self._read(min(_CHUNK, n - got))
            if not chunk:
                break
            parts.append(chunk)
            got += len(chunk)
        return b"".join(parts)

    def _resync(self, n: int) -> None:
        """Skip up to n bytes, stopping early where the next header starts."""
        skipped, carry = 0, b""
        while skipped < n:
            chunk = self._read(min(_CHUNK, n - skipped))
            if not chunk:
                return
            window = carry + chunk
            found = window.lower().find(_HEADER)
            if found >= 0:
                self.pending = window[found:] + self.pending
                return
            skipped += len(chunk)
            carry = window[-len(_HEADER) :]

    def next(self) -> bytes | Refused | None:
        """The next body, a Refused for a message that will not be read, or None at the end."""
        length: int | None = None
        while True:
            line = self._readline()
            if line is None:
                return Refused(-32600, f"header line longer than {MAX_HEADER_BYTES} bytes")
            if not line:
                return None
            if not line.strip():
                break
            name, _, value = line.decode("ascii", "replace").partition(":")
            if name.strip().lower() == "content-length":
                try:
                    length = int(value.strip())
                except ValueError:
                    length = -1
        if length is None or length < 0:
            return Refused(-32600, "missing or invalid Content-Length header")
        if length > self.max_bytes:
            self._resync(length)
            return Refused(-32600, f"message of {length} bytes refused (the limit is {self.max_bytes})")
        return self._read_exactly(length)


class _SocketWriter:
    def __init__(self, sock: socket.socket):
        self.sock = sock

    def write(self, data: bytes) -> None:
        self.sock.sendall(data)

    def close(self) -> None:
        self.sock.close()


class _StreamWriter:
    def __init__(self, stream: BinaryIO):
        self.stream = stream
        self._lock = threading.Lock()

    def write(self, data: bytes) -> None:
        with self._lock:
            self.stream.write(data)
            self.stream.flush()

    def close(self) -> None:
        self.stream.close()


def _frame(body: bytes) -> bytes:
    return b"Content-Length: %d\r\n\r\n" % len(body) + body


def _error_frame(refused: Refused, msg_id=None) -> bytes:
    """A JSON-RPC error, also with "id": null (pygls would drop the null id)."""
    return _frame(
        json.dumps(
            {"jsonrpc": "2.0", "id": msg_id, "error": {"code": refused.code, "message": refused.message}}
        ).encode()
    )


def _send_error(protocol, refused: Refused, msg_id=None) -> None:
    protocol.writer.write(_error_frame(refused, msg_id))


def _request_id(data) -> int | str | None:
    """The id to answer a message with: a request's, or None for a notification or junk."""
    if (
        isinstance(data, dict)
        and "method" in data
        and isinstance(data.get("id"), (int, str))
        and not isinstance(data.get("id"), bool)
    ):
        return data["id"]
    return None


def _structure(protocol, body: bytes):
    """The message pygls's handlers take, or the Refused (and the id to answer) when it is not one.
    Structuring happens here and not in ``json.loads``'s hook, so that a schema error in the
    params is an answer to that request and not an exception out of the loop."""
    try:
        data = json.loads(body)
    except (ValueError, RecursionError) as exc:
        return Refused(-32700, f"parse error: {exc}"), None
    msg_id = _request_id(data)
    if not isinstance(data, dict) or data.get("jsonrpc") != "2.0":
        return Refused(-32600, "invalid request: not a JSON-RPC 2.0 object"), msg_id
    if data.get("id") is not None and msg_id is None and "method" in data:  # an object, an array, a bool
        return Refused(-32600, "invalid request: the id must be a number or a string"), None
    if "method" in data and not isinstance(data["method"], str):
        return Refused(-32600, "invalid request: the method is not a string"), msg_id
    if "method" not in data and "id" not in data:
        return Refused(-32600, "invalid request: no method"), None
    if protocol._shutdown and data.get("method", EXIT) != EXIT:  # pygls would answer nothing
        return SHUTDOWN_REFUSED, msg_id
    try:
        return protocol.structure_message(data), msg_id
    except Exception as exc:  # cattrs' validation errors, pygls's JsonRpcInvalidParams
        method = data.get("method", "a response")
        log.warning("invalid params for %s: %s", method, exc)
        return Refused(-32602, f"invalid params for {method}"), msg_id


EXIT = "exit"
SHUTDOWN_REFUSED = Refused(-32600, "invalid request: the server is shutting down (only exit is accepted)")


async def _pump(server, frames: FrameReader) -> int | None:
    """Hand the client's messages to pygls until EOF (None) or ``exit`` (the exit code: 0 after
    shutdown, else 1, as LSP says). ``exit`` is taken here, not by pygls, whose SystemExit from
    inside the event loop logged a traceback for every pending callback (18,915 of them)."""
    protocol = server.protocol
    loop = asyncio.get_running_loop()
    queue: asyncio.Queue = asyncio.Queue()

    def read() -> None:
        try:
            while True:
                item = frames.next()
                loop.call_soon_threadsafe(queue.put_nowait, item)
                if item is None:
                    return
        except Exception:  # a broken stream ends the connection like EOF
            log.exception("reading from the client failed")
            loop.call_soon_threadsafe(queue.put_nowait, None)

    threading.Thread(target=read, name="lsp-reader", daemon=True).start()
    while (item := await queue.get()) is not None:
        if isinstance(item, Refused):
            log.warning("refused a message: %s", item.message)
            _send_error(protocol, item)
            continue
        message, msg_id = _structure(protocol, item)
        if isinstance(message, Refused):
            log.warning("refused a message: %s", message.message)
            if msg_id is not None or not (
                message.code == -32602 or message is SHUTDOWN_REFUSED
            ):  # a notification gets none
                _send_error(protocol, message, msg_id)
            continue
        method = getattr(message, "method", None)
        if method == EXIT:
            return 0 if protocol._shutdown else 1
        try:
            protocol.handle_message(message)
        except Exception:  # a message pygls cannot take must not end the server
            log.exception("could not handle a message")
            _send_error(protocol, Refused(-32600, "invalid request"), msg_id)
    return None


def serve_stdio(server, stdin: BinaryIO, stdout: BinaryIO, max_bytes: int = MAX_MESSAGE_BYTES) -> None:
    """Serve until ``exit`` or EOF; then stop every document's work and leave within
    ``STOP_SECONDS`` (a solve that does not stop in time, an abandoned grounding, goes with the
    process: the client that wanted it is gone)."""
    server.protocol.set_writer(_StreamWriter(stdout))
    try:
        code = asyncio.run(_pump(server, FrameReader(stdin, max_bytes)))
    except SystemExit as done:  # pygls's own exit, should it come another way
        code = done.code if isinstance(done.code, int) else 0
    leave(server, code or 0)


def leave(server, code: int) -> None:
    """End the process: the server's work interrupted, a moment to stop, the logs flushed."""
    server.close()
    server.wait_stopped()
    logging.shutdown()
    with contextlib.suppress(Exception):
        sys.stdout.flush()
        sys.stderr.flush()
    os._exit(code)  # the reader thread holds stdin; threads still solving go with the process


AUTH_SECONDS = 10.0
"""How long a TCP client has to authenticate, in all (not per read: a client sending a byte every
few seconds is cut off too), before it is refused (-32001) and disconnected."""
MAX_AUTHENTICATING = 8
"""Connections authenticating at once; each on a thread of its own, so an idle one never keeps a
real editor waiting. Past this many, a new connection is refused at once."""


def _initialization_options(message: object) -> InitializationOptions:
    """The options of an ``initialize`` request; none for any other message."""
    params = message.get("params") if isinstance(message, dict) and message.get("method") == "initialize" else None
    return InitializationOptions.structure(params.get("initializationOptions") if isinstance(params, dict) else None)


def _same_token(given: str | None, token: str) -> bool:
    """Whether the client's token is the server's, compared in constant time. A token that is no
    UTF-8 text (a lone surrogate, "\\ud800", which the JSON reader lets through) is no token."""
    if given is None:
        return False
    try:
        return hmac.compare_digest(given.encode("utf-8"), token.encode("utf-8"))
    except UnicodeEncodeError:
        return False


AUTH_REFUSED = Refused(
    -32001, "authentication required: send the server's token as initializationOptions.token in initialize"
)


def _refuse(conn: socket.socket, refused: Refused, msg_id=None) -> None:
    with contextlib.suppress(OSError):
        conn.settimeout(1.0)
        conn.sendall(_error_frame(refused, msg_id))


def _authenticated(frames: FrameReader, conn: socket.socket, token: str, seconds: float = AUTH_SECONDS) -> bool:
    """The first message must be ``initialize`` with ``initializationOptions.token``, within
    ``seconds`` in all. It is put back for the server to read; anything else, or nothing in time,
    is refused with -32001 and the connection closed. Nothing a client sends raises out of here."""
    deadline = time.monotonic() + seconds

    def in_time() -> None:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError("the client did not authenticate in time")
        conn.settimeout(left)

    frames.before_read = in_time
    try:
        body = frames.next()
    except (OSError, ValueError):  # the deadline, a reset, a broken stream
        _refuse(conn, Refused(-32001, f"{AUTH_REFUSED.message}, within {seconds:g} s"))
        return False
    finally:
        frames.before_read = None
        with contextlib.suppress(OSError):
            conn.settimeout(None)
    if not isinstance(body, bytes):
        _refuse(conn, AUTH_REFUSED)
        return False
    try:
        message = json.loads(body)
    except (ValueError, RecursionError):
        message = None
    try:
        given = _initialization_options(message).token
    except Exception:  # options no client should send: no token
        given = None
    if not _same_token(given, token):
        _refuse(conn, AUTH_REFUSED, _request_id(message))
        return False
    frames.pending = _frame(body) + frames.pending
    return True


def serve_tcp(server, host: str, port: int, token: str, max_bytes: int = MAX_MESSAGE_BYTES, ready=None) -> None:
    """One client at a time on a loopback address, each authenticated by ``token``. Connections
    are accepted and authenticated on threads of their own (``MAX_AUTHENTICATING`` at once), so
    idle or slow ones never hold the slot; authenticated clients are served in turn."""
    if host not in ("127.0.0.1", "localhost", "::1"):
        raise ValueError(f"the server listens on loopback only, not on {host}")
    if not 0 <= port < 65536:
        raise ValueError(f"a TCP port is a number from 1 to 65535 (0: any free one), not {port}")
    with socket.create_server((host, port)) as listener:
        log.info("listening on %s:%s", host, listener.getsockname()[1])
        if ready:
            ready(listener.getsockname()[1])
        clients: queue.Queue[tuple[socket.socket, FrameReader, object]] = queue.Queue()
        slots = threading.BoundedSemaphore(MAX_AUTHENTICATING)

        def authenticate(conn: socket.socket, peer) -> None:
            try:
                frames = FrameReader(conn.makefile("rb"), max_bytes)
                if _authenticated(frames, conn, token):
                    clients.put((conn, frames, peer))
                    return
                log.warning("client %s did not authenticate: disconnected", peer)
            except Exception:  # nothing a client sends may end the server
                log.exception("authenticating client %s failed", peer)
            finally:
                slots.release()
            _close(conn)

        def accept() -> None:
            while True:
                try:
                    conn, peer = listener.accept()
                except OSError:
                    return
                log.info("client %s connected", peer)
                if not slots.acquire(blocking=False):
                    _refuse(conn, Refused(-32001, "too many connections are authenticating: try again"))
                    _close(conn)
                    continue
                threading.Thread(target=authenticate, args=(conn, peer), name="lsp-auth", daemon=True).start()

        threading.Thread(target=accept, name="lsp-accept", daemon=True).start()
        while True:
            conn, frames, peer = clients.get()
            code = None
            try:
                server.protocol.set_writer(_SocketWriter(conn))
                code = asyncio.run(_pump(server, frames))
            except SystemExit as done:
                code = done.code if isinstance(done.code, int) else 0
            finally:
                _close(conn)
                server.disconnected()  # its documents' work stops; the warm groundings stay
                log.info("client %s disconnected", peer)
            if code is not None:  # the client's exit ends the server, as LSP says
                leave(server, code)


def _close(conn: socket.socket) -> None:
    with contextlib.suppress(OSError):  # the reader's file object keeps the socket open past close()
        conn.shutdown(socket.SHUT_RDWR)
    with contextlib.suppress(OSError):
        conn.close()
