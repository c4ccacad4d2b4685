"""msgpack-RPC framing (the spec's three message kinds) and a decoder with hard limits."""

from __future__ import annotations

from typing import Any

import msgpack

REQUEST, RESPONSE, NOTIFICATION = 0, 1, 2
MAX_FRAME_BYTES = 1 << 20  # a script line and its answer fit easily; anything bigger is refused


class FrameError(Exception):
    """A frame that is not msgpack-RPC, or is too large: the connection is closed."""


def unpacker() -> msgpack.Unpacker:
    return msgpack.Unpacker(
        raw=False,
        max_buffer_size=MAX_FRAME_BYTES,
        max_str_len=MAX_FRAME_BYTES,
        max_bin_len=MAX_FRAME_BYTES,
        max_array_len=1 << 12,
        max_map_len=1 << 12,
        max_ext_len=0,
        strict_map_key=True,
    )


def frames(decoder: msgpack.Unpacker, data: bytes) -> list[Any]:
    """Feed bytes, return the complete messages; FrameError for anything unacceptable."""
    try:
        decoder.feed(data)
        return list(decoder)
    except msgpack.exceptions.BufferFull:
        raise FrameError(f"frame larger than {MAX_FRAME_BYTES} bytes") from None
    except Exception as exc:  # msgpack raises several unrelated types for garbage
        raise FrameError(f"malformed msgpack frame: {exc.__class__.__name__}") from None


def request(msgid: int, method: str, params: Any) -> bytes:
    return msgpack.packb([REQUEST, msgid, method, params])


def response(msgid: int, error: Any, result: Any) -> bytes:
    return msgpack.packb([RESPONSE, msgid, error, result])


def notification(method: str, params: Any) -> bytes:
    return msgpack.packb([NOTIFICATION, method, params])


def check_request(message: Any) -> tuple[int, str, Any]:
    if (
        not isinstance(message, list)
        or len(message) != 4
        or message[0] != REQUEST
        or not isinstance(message[1], int)
        or not isinstance(message[2], str)
    ):
        raise FrameError("expected a request [0, msgid, method, params]")
    return message[1], message[2], message[3]
