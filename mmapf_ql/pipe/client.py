"""``mmapf-ql run --connect PATH SCRIPT``: send a script line by line to a daemon and print the
answers as they arrive, exactly as ``mmapf-ql run`` prints them in-process."""

from __future__ import annotations

import socket
from collections.abc import Callable, Iterator
from pathlib import Path

from mmapf_ql.errors import InputError
from mmapf_ql.pipe import rpc


class DaemonClient:
    def __init__(self, path: str | Path, on_progress: Callable | None = None):
        self.sock = socket.socket(socket.AF_UNIX)
        try:
            self.sock.connect(str(path))
        except OSError as exc:
            raise InputError(f"cannot connect to the daemon at {path}: {exc.strerror}") from None
        self.decoder = rpc.unpacker()
        self.on_progress = on_progress
        self._next = 0
        self._queued: list = []

    def _messages(self) -> Iterator:
        while True:
            while self._queued:
                yield self._queued.pop(0)
            data = self.sock.recv(1 << 16)
            if not data:
                raise InputError("the daemon closed the connection")
            self._queued += rpc.frames(self.decoder, data)

    def call(self, method: str, params: dict):
        self._next += 1
        self.sock.sendall(rpc.request(self._next, method, params))
        for message in self._messages():
            if message[0] == rpc.NOTIFICATION:
                if message[1] == "progress" and self.on_progress:
                    p = message[2]
                    self.on_progress(p["models"], p["cost"], p["elapsed"])
                elif message[1] == "error":
                    raise InputError(f"the daemon refused the connection: {message[2]['message']}")
                continue
            if message[0] == rpc.RESPONSE and message[1] == self._next:
                if message[2] is not None:
                    raise InputError(message[2]["message"])
                return message[3]

    def close(self) -> None:
        self.sock.close()
