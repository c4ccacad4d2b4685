"""Reading and writing the user's files: one place for the limits and the messages.

Every text surface (instances, plans, scripts) is read here, so an undecodable byte, a file that
is too large, a folder or a device gets the same clear InputError everywhere. Everything written
goes through a temporary file in the same folder, fsynced and renamed over the target: a write
that is killed or runs out of disk leaves the previous file as it was.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from mmapf_ql.errors import InputError

MAX_FILE_BYTES = 64 << 20
"""The largest input file read (a Moving AI map of 1,000 × 1,000 cells is 1 MB)."""
MAX_NAME_BYTES = 255
"""The longest file name (one path component) Linux file systems take."""
MAX_PATH_BYTES = 4095


def checked_path(path: str | Path, what: str = "file") -> Path:
    """A path the system can take: no NUL byte, no name over 255 bytes, no path over 4,095 (else
    an InputError that says so, where the system would raise ValueError or ENAMETOOLONG)."""
    text = os.fspath(path)
    shown = text if len(text) <= 80 else text[:40] + "..." + text[-20:]
    if "\0" in text:
        raise InputError(f"{what}: the path {shown!r} contains a NUL byte")
    try:
        encoded = os.fsencode(text)
    except UnicodeEncodeError:
        raise InputError(f"{what}: the path {shown!r} is not a file name (it holds a lone surrogate)") from None
    longest = max((len(part) for part in encoded.split(b"/")), default=0)
    if longest > MAX_NAME_BYTES or len(encoded) > MAX_PATH_BYTES:
        raise InputError(
            f"{what}: the path {shown} is too long (a name takes at most {MAX_NAME_BYTES} bytes, "
            f"a path {MAX_PATH_BYTES:,}; this one has a name of {longest} bytes in {len(encoded):,})"
        )
    return Path(text)


def require_file(path: str | Path, what: str = "file") -> os.stat_result:
    """The status of a regular file to read, or an InputError: not found, not a regular file (a
    folder, a FIFO, /dev/zero), a path the system cannot take, or unreadable."""
    path = checked_path(path, what)
    try:
        found = path.stat()
    except (FileNotFoundError, NotADirectoryError):
        raise InputError(f"{what} not found: {path}", file=str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror or exc}", file=str(path)) from None
    if not stat.S_ISREG(found.st_mode):
        raise InputError(f"{what} is not a regular file: {path}", file=str(path))
    return found


def is_file(path: str | Path) -> bool:
    """Whether ``path`` is a regular file; False for any path the system cannot take."""
    try:
        return stat.S_ISREG(checked_path(path).stat().st_mode)
    except (InputError, OSError):
        return False


def read_bytes(path: str | Path, what: str = "file", limit: int = MAX_FILE_BYTES) -> bytes:
    path = Path(path)
    size = require_file(path, what).st_size
    if size > limit:
        raise InputError(f"{what} is too large ({size >> 20} MB; the limit is {limit >> 20} MB)", file=str(path))
    try:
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


_KINDS = {
    stat.S_IFLNK: "a symbolic link",
    stat.S_IFIFO: "a FIFO",
    stat.S_IFCHR: "a device",
    stat.S_IFBLK: "a device",
    stat.S_IFSOCK: "a socket",
    stat.S_IFDIR: "a folder",
}


def writable(path: str | Path) -> Path:
    """A path an output may replace: a regular file, or nothing yet. A symbolic link, a FIFO, a
    device or a folder is refused (InputError): replacing it with a regular file would break
    what it is, and opening it could block forever or write where the user did not say."""
    path = checked_path(path, "output")
    try:
        mode = path.lstat().st_mode
    except FileNotFoundError:
        return path
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}", file=str(path)) from None
    if not stat.S_ISREG(mode):
        kind = _KINDS.get(stat.S_IFMT(mode), "not a regular file")
        raise InputError(f"cannot write {path}: it is {kind}; mmapf-ql writes regular files only (give another path)")
    return path


def open_append(path: str | Path, append: bool = True):
    """A text stream that appends to (or truncates) a regular file, created if need be; never
    follows a symbolic link nor blocks on a FIFO (InputError, as ``writable``)."""
    path = writable(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | (os.O_APPEND if append else os.O_TRUNC)
    try:
        descriptor = os.open(path, flags, 0o666)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}", file=str(path)) from None
    if not stat.S_ISREG(os.fstat(descriptor).st_mode):  # it changed since writable() looked
        os.close(descriptor)
        raise InputError(f"cannot write {path}: not a regular file", file=str(path))
    os.set_blocking(descriptor, True)
    return os.fdopen(descriptor, "a" if append else "w", encoding="utf-8")


def write_atomic(path: str | Path, data: bytes | str) -> None:
    """Replace ``path`` with ``data`` all at once, or leave it untouched (InputError). Only a
    regular file is replaced (``writable``)."""
    path = writable(path)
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
