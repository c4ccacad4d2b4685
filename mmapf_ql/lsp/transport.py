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
import socket
import threading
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

    def _raw(self, n: int) -> bytes:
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
    if "method" in data and not isinstance(data["method"], str):
        return Refused(-32600, "invalid request: the method is not a string"), msg_id
    if "method" not in data and "id" not in data:
        return Refused(-32600, "invalid request: no method"), None
    try:
        return protocol.structure_message(data), msg_id
    except Exception as exc:  # cattrs' validation errors, pygls's JsonRpcInvalidParams
        method = data.get("method", "a response")
        log.warning("invalid params for %s: %s", method, exc)
        return Refused(-32602, f"invalid params for {method}"), msg_id


async def _pump(server, frames: FrameReader) -> None:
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
            if msg_id is not None or message.code != -32602:  # a notification gets no answer
                _send_error(protocol, message, msg_id)
            continue
        try:
            protocol.handle_message(message)
        except Exception:  # a message pygls cannot take must not end the server
            log.exception("could not handle a message")
            _send_error(protocol, Refused(-32600, "invalid request"), msg_id)


def serve_stdio(server, stdin: BinaryIO, stdout: BinaryIO, max_bytes: int = MAX_MESSAGE_BYTES) -> None:
    server.protocol.set_writer(_StreamWriter(stdout))
    try:
        asyncio.run(_pump(server, FrameReader(stdin, max_bytes)))
    except SystemExit as done:  # the client's `exit`: leave now, the reader thread holds stdin
        server.close()
        logging.shutdown()
        os._exit(done.code if isinstance(done.code, int) else 0)
    server.close()


AUTH_SECONDS = 10.0
"""How long a TCP client has to authenticate before it is disconnected (one client at a time:
an idle connection must not lock the editor out)."""


def _initialization_options(message: object) -> InitializationOptions:
    """The options of an ``initialize`` request; none for any other message."""
    params = message.get("params") if isinstance(message, dict) and message.get("method") == "initialize" else None
    return InitializationOptions.structure(params.get("initializationOptions") if isinstance(params, dict) else None)


def _authenticated(frames: FrameReader, conn: socket.socket, token: str) -> bool:
    """The first message must be ``initialize`` with ``initializationOptions.token``. It is put
    back for the server to read; anything else is refused with an error and the connection closed."""
    conn.settimeout(AUTH_SECONDS)
    try:
        body = frames.next()
    except OSError:
        return False
    finally:
        conn.settimeout(None)
    if not isinstance(body, bytes):
        return False
    try:
        message = json.loads(body)
    except (ValueError, RecursionError):
        message = None
    given = _initialization_options(message).token
    if given is None or not hmac.compare_digest(given.encode(), token.encode()):
        refused = Refused(
            -32001, "authentication required: send the server's token as initializationOptions.token in initialize"
        )
        with contextlib.suppress(OSError):
            conn.sendall(_error_frame(refused, _request_id(message)))
        return False
    frames.pending = _frame(body) + frames.pending
    return True


def serve_tcp(server, host: str, port: int, token: str, max_bytes: int = MAX_MESSAGE_BYTES, ready=None) -> None:
    """One client at a time on a loopback address, each authenticated by ``token``."""
    if host not in ("127.0.0.1", "localhost", "::1"):
        raise ValueError(f"the server listens on loopback only, not on {host}")
    if not 0 <= port < 65536:
        raise ValueError(f"a TCP port is a number from 1 to 65535 (0: any free one), not {port}")
    with socket.create_server((host, port)) as listener:
        log.info("listening on %s:%s", host, listener.getsockname()[1])
        if ready:
            ready(listener.getsockname()[1])
        while True:
            conn, peer = listener.accept()
            log.info("client %s connected", peer)
            try:
                frames = FrameReader(conn.makefile("rb"), max_bytes)
                if not _authenticated(frames, conn, token):
                    log.warning("client %s did not authenticate: disconnected", peer)
                    continue
                server.protocol.set_writer(_SocketWriter(conn))
                asyncio.run(_pump(server, frames))
            finally:
                with contextlib.suppress(OSError):  # the reader's file object keeps the socket open past close()
                    conn.shutdown(socket.SHUT_RDWR)
                conn.close()
