"""The LSP message loop, with limits pygls's own loop does not have.

pygls reads any Content-Length it is given. This loop refuses a message larger than
``max_bytes`` without reading it into memory (it is skipped in chunks, and the stream is
resynchronised at the next header), answers malformed JSON with a JSON-RPC parse error, and
reads on a thread of its own, so a server busy solving still reads $/cancelRequest.
"""

from __future__ import annotations

import asyncio
import json
import logging
import os
import socket
import threading
from dataclasses import dataclass
from typing import BinaryIO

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
            carry = window[-len(_HEADER):]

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


def _send_error(protocol, refused: Refused) -> None:
    """A JSON-RPC error with "id": null (pygls would drop the null id)."""
    body = json.dumps({"jsonrpc": "2.0", "id": None,
                       "error": {"code": refused.code, "message": refused.message}}).encode()
    protocol.writer.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)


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
        try:
            message = json.loads(item, object_hook=protocol.structure_message)
        except ValueError as exc:
            log.warning("malformed JSON from the client: %s", exc)
            _send_error(protocol, Refused(-32700, f"parse error: {exc}"))
            continue
        try:
            protocol.handle_message(message)
        except Exception:  # a message pygls cannot take must not end the server
            log.exception("could not handle a message")
            _send_error(protocol, Refused(-32600, "invalid request"))


def serve_stdio(server, stdin: BinaryIO, stdout: BinaryIO, max_bytes: int = MAX_MESSAGE_BYTES) -> None:
    server.protocol.set_writer(_StreamWriter(stdout))
    try:
        asyncio.run(_pump(server, FrameReader(stdin, max_bytes)))
    except SystemExit as done:  # the client's `exit`: leave now, the reader thread holds stdin
        server.close()
        logging.shutdown()
        os._exit(done.code if isinstance(done.code, int) else 0)
    server.close()


def serve_tcp(server, host: str, port: int, max_bytes: int = MAX_MESSAGE_BYTES) -> None:
    """One client at a time on a loopback address."""
    if host not in ("127.0.0.1", "localhost", "::1"):
        raise ValueError(f"the server listens on loopback only, not on {host}")
    with socket.create_server((host, port)) as listener:
        log.info("listening on %s:%s", host, port)
        while True:
            conn, peer = listener.accept()
            log.info("client %s connected", peer)
            server.protocol.set_writer(_SocketWriter(conn))
            try:
                asyncio.run(_pump(server, FrameReader(conn.makefile("rb"), max_bytes)))
            finally:
                conn.close()
