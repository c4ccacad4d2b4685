"""The TCP server's authentication: the token a client sends as ``initializationOptions.token``."""

from __future__ import annotations

import os
from pathlib import Path

from mmapf_ql.errors import InputError
from mmapf_ql.files import read_text


def tcp_token(path: str | None) -> tuple[str, str]:
    """The TCP server's token and where a client finds it: $MMAPF_QL_TOKEN, else the file
    (made owner-only, with a new token, when it does not exist yet)."""
    import secrets

    if os.environ.get("MMAPF_QL_TOKEN"):
        return os.environ["MMAPF_QL_TOKEN"], "in $MMAPF_QL_TOKEN"
    file = (
        Path(path)
        if path
        else Path(os.environ.get("XDG_RUNTIME_DIR") or Path.home() / ".cache") / "mmapf-ql" / "lsp-token"
    )
    if file.is_file():
        if file.stat().st_mode & 0o077:
            raise InputError(f"the token file {file} is readable by others: chmod 600 it, or remove it")
        token = read_text(file, "token file").strip()
        if token:
            return token, f"in {file}"
    file.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    token = secrets.token_urlsafe(32)
    descriptor = os.open(file, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(descriptor, "w") as stream:
        stream.write(token + "\n")
    os.chmod(file, 0o600)
    return token, f"in {file}"
