"""The ``initializationOptions`` a client sends in ``initialize`` (docs/protocol.md), typed once
where they arrive, so the rest of the server reads fields and not a dict of anything."""

from __future__ import annotations

import attrs


@attrs.frozen
class InitializationOptions:
    pictures: bool = False
    """Hovers end with the answer's picture (for a client that renders ``file:`` images)."""
    token: str | None = None
    """The TCP server's token, checked by the transport before the server reads the message."""

    @classmethod
    def structure(cls, raw: object) -> InitializationOptions:
        """The options in ``raw``, a field of the wrong type taken as not given: options are hints
        a client may get wrong, and a wrong one must not stop the editor from starting. So
        ``{"pictures": "yes"}`` shows no pictures, and a token that is not a string is no token."""
        given = raw if isinstance(raw, dict) else {}
        pictures, token = given.get("pictures"), given.get("token")
        return cls(pictures=pictures is True, token=token if isinstance(token, str) else None)
