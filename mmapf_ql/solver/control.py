"""A clingo Control as mmapf-ql configures it: warnings logged, the encodings loaded, and the
shape of one solve call (its optimisation phases, a bound to start from, waiting for it)."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence

import clingo

from mmapf_ql.resources import encoding
from mmapf_ql.vocabulary import Objective

clingo_log = logging.getLogger("mmapf_ql.clingo")
"""clingo's own warnings (an undefined atom, an undefined operation), naming file and line: the
encodings produce none, so any one is news."""

PROOF_SHARE = 0.5
"""Under a time limit, the share of it that the proof-oriented search gets before
branch-and-bound spends the rest on the best plan it can find (the anytime answer)."""


def _clingo_log(code: clingo.MessageCode, message: str) -> None:
    clingo_log.warning("%s", " ".join(message.split()))


def section(config: clingo.Configuration, name: str) -> clingo.Configuration:
    """A section of clingo's configuration (``solve``, ``solver``): clingo types an attribute as
    a value or a section, so the section is narrowed here."""
    found = getattr(config, name)
    if not isinstance(found, clingo.Configuration):
        raise TypeError(f"clingo's configuration has no section {name!r}")
    return found


def new_control(threads: int = 1, guide: bool = False) -> clingo.Control:
    """A Control with clingo's warnings on, sent to ``clingo_log``. A guide program
    (``GroundedProgram.at_lower_bound``) uses the domain heuristic: the default's search until
    its ``follows`` atoms are set."""
    args = ["--opt-mode=opt"]
    if threads > 1:
        args.append(f"--parallel-mode={threads}")
    if guide:
        args.append("--heuristic=Domain")
    return clingo.Control(args, logger=_clingo_log, message_limit=100)


def load_encodings(ctl: clingo.Control, objective: Objective, changes: bool = False) -> None:
    """The mMAPF encodings, loaded as files so that clingo's messages name them (and the
    minimal-change encoding for such a program)."""
    for name in ("mmapf.lp", f"objective_{objective}.lp", "queries.lp", "closeness.lp"):
        ctl.load(str(encoding(name)))
    if changes:
        ctl.load(str(encoding("changes.lp")))


def phases(bounded: bool, anytime: bool) -> tuple[tuple[str, float], ...]:
    """The searches of one solve, each with its share of the time left. Unsatisfiable-core
    optimisation proves optima fastest; branch-and-bound finds good plans early, which is what an
    anytime answer reports and what a search bounded by costs already known needs
    (docs/decisions.md, "Optimisation strategy")."""
    if bounded:
        return (("bb,lin", 1.0),)
    if anytime:
        return (("usc", PROOF_SHARE), ("bb,lin", 1.0))
    return (("usc", 1.0),)


def opt_bound(levels: Sequence[int], width: int) -> str:
    """clingo's ``opt`` mode with these levels as its initial bound, the rest of ``width`` unbounded."""
    return "opt," + ",".join(str(c) for c in (*levels, *[1 << 30] * (width - len(levels))))


SLICE_SECONDS = 0.05
"""How long a wait for the search lasts before it looks at Ctrl-C, the time limit and ``stop``."""


def wait(handle: clingo.SolveHandle, time_limit: float | None, stop: Callable[[], bool] | None = None) -> bool:
    """Wait for the search in short slices, so Ctrl-C and ``stop`` (a cancel that came before the
    search started, or between its phases) are noticed; False when the limit ran out or ``stop``
    said so."""
    deadline = time.perf_counter() + time_limit if time_limit is not None else None
    while True:
        step = SLICE_SECONDS if deadline is None else max(0.0, min(SLICE_SECONDS, deadline - time.perf_counter()))
        if handle.wait(step):
            return True
        if deadline is not None and time.perf_counter() >= deadline:
            return False
        if stop is not None and stop():
            return False
