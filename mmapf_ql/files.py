"""Reading and writing the user's files: one place for the limits and the messages.

Every text surface (instances, plans, scripts) is read here, so an undecodable byte, a file that
is too large, a folder or a device gets the same clear InputError everywhere. Everything written
goes through a temporary file in the same folder, fsynced and renamed over the target: a write
that is killed or runs out of disk leaves the previous file as it was.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from mmapf_ql.errors import InputError

MAX_FILE_BYTES = 64 << 20
"""The largest input file read (a Moving AI map of 1,000 × 1,000 cells is 1 MB)."""


def read_bytes(path: str | Path, what: str = "file", limit: int = MAX_FILE_BYTES) -> bytes:
    path = Path(path)
    try:
        if not path.is_file():
            raise InputError(
                f"{what} not found: {path}" if not path.exists() else f"{what} is not a regular file: {path}",
                file=str(path),
            )
        if path.stat().st_size > limit:
            raise InputError(
                f"{what} is too large ({path.stat().st_size >> 20} MB; the limit is {limit >> 20} MB)", file=str(path)
            )
        with path.open("rb") as stream:
            data = stream.read(limit + 1)
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror or exc}", file=str(path)) from None
    if len(data) > limit:  # it grew while we looked
        raise InputError(f"{what} is too large (the limit is {limit >> 20} MB)", file=str(path))
    return data


def decode(data: bytes, file: str | None = None) -> str:
    """UTF-8 text, or an InputError at the line and column of the first undecodable byte."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line_start = data.rfind(b"\n", 0, exc.start) + 1
        raise InputError(
            f"not UTF-8 text: byte 0x{data[exc.start]:02x} cannot be read",
            file,
            data.count(b"\n", 0, exc.start) + 1,
            exc.start - line_start + 1,
        ) from None


def read_text(path: str | Path, what: str = "file") -> str:
    return decode(read_bytes(path, what), str(path))


def write_atomic(path: str | Path, data: bytes | str) -> None:
    """Replace ``path`` with ``data`` all at once, or leave it untouched (InputError)."""
    path = Path(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"cannot write {path}: the folder {folder} does not exist", file=str(path))
    try:
        descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=folder)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}", file=str(path)) from None
    try:
        with os.fdopen(descriptor, "wb") as stream:
            stream.write(payload)
            stream.flush()
            os.fsync(stream.fileno())
        if path.exists():
            os.chmod(temporary, path.stat().st_mode & 0o7777)
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except OSError as exc:
        Path(temporary).unlink(missing_ok=True)
        raise InputError(f"cannot write {path}: {exc.strerror or exc}", file=str(path)) from None
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
