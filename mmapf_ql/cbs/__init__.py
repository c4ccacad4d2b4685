"""The native exact search core: conflict-based search in Rust (``native/cbs``), for the mMAPF
model and the query constraints the engine adds (SEMANTICS.md sections 1-3).

``available()`` says whether the native module is installed (``make`` builds it where cargo is
there; elsewhere the clingo engine answers alone). ``supports()`` says whether the core can answer
a program; ``solve()`` answers it.
"""

from __future__ import annotations

from mmapf_ql.cbs.adapter import TEMPLATES, CbsResult, available, cancel_token, solve, supports

__all__ = ["TEMPLATES", "CbsResult", "available", "cancel_token", "solve", "supports"]
