"""The memory a process may take (``--memory-limit``), and the estimates that keep it there.

Every stage that grows with its input estimates what it will take before it takes it, and is
refused with a message that names the stage and the estimate: parsing an instance file (the
facts it expands to), building the floor (its cells and edges), the geometry (adjacency and
distances) and grounding (``solver.memory``: window triples). The estimate is what the stage adds
to what the process holds already (its resident set), against the limit. Where the estimates are
wrong, the command line's own process also has an address-space limit a little above it
(``guard``): an allocation past it is a MemoryError, which the command line reports with the
stage it happened in, instead of the kernel's OOM killer ending it without a word.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import resource
import threading
from collections.abc import Iterator

from mmapf_ql.errors import InputError

RAM_MB = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 1_000_000
DEFAULT_MEMORY_MB = min(1650, RAM_MB // 2)
"""What a process may take by default (``--memory-limit``, ``set memory-limit``): under the 2 GB
a real floor's answers are promised in, and never over half the machine."""

FACT_BYTES = 150
"""What one fact of an ASP instance file takes while it is read, before the instance is built
(measured: 4 M edge facts, 600 MB)."""
VERTEX_BYTES = 700
"""What one vertex takes in an instance and its floor (the map's cell, the vertex, its
obstacle or station mark), besides its edges (measured on a 1,000 × 1,000 map)."""
EDGE_BYTES = 250
"""What one directed edge takes in an instance (the Edge, its mode, its place in the tuple)."""
ADJACENCY_VERTEX_BYTES = 100
ADJACENCY_EDGE_BYTES = 65
"""The geometry's adjacency lists (forward and backward), per vertex and per edge (measured on a
1,000 × 1,000 map: 345 MB)."""
DISTANCE_BYTES = 80
"""One vertex of one table of distances (a dict entry; measured: 73 MB for a million vertices)."""
ADDRESS_SPACE_MARGIN_MB = 400
"""How far above the limit the address-space guard sits: thread stacks and malloc arenas are
reserved, not resident (a solve's clingo thread reserves 70 MB that it never touches)."""

_limit: dict[str, float | bool] = {"mb": float(DEFAULT_MEMORY_MB), "whole": False}
_stage = threading.local()


def set_limit(megabytes: float | None) -> float:
    """The limit of this whole process from now on (None: the default), the command line's: each
    stage's estimate counts what the process holds already. Until it is set (the servers, whose
    warm groundings have a budget of their own: ProgramPool), a stage's estimate alone must fit."""
    _limit["mb"] = float(megabytes) if megabytes is not None else float(DEFAULT_MEMORY_MB)
    _limit["whole"] = True
    return _limit["mb"]


@contextlib.contextmanager
def limited(megabytes: float | None, address_space: bool = False) -> Iterator[float]:
    """``set_limit`` for the time of one command, then the previous limit again (a test runs many
    commands in one process); ``address_space``: ``guard`` too, which lasts (the command line's
    own process ends with its command)."""
    before = dict(_limit)
    try:
        cap = set_limit(megabytes)
        if address_space:
            guard()
        yield cap
    finally:
        _limit.update(before)


def limit() -> float:
    return float(_limit["mb"])


def resident_mb() -> float:
    """What the process holds now (its resident set), in megabytes."""
    try:
        with open("/proc/self/statm", "rb") as stream:
            pages = int(stream.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 1e6
    except (OSError, ValueError, IndexError):  # not Linux: the peak so far
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3


def require(stage: str, megabytes: float, what: str, file: str | None = None) -> None:
    """Refuse a stage whose estimate, on top of what the process holds (``set_limit``), passes
    the limit."""
    cap = limit()
    held = resident_mb() if _limit["whole"] else 0.0
    if held + megabytes > cap:
        holds = f", and the process holds {held:,.0f} MB already" if held else ""
        raise InputError(
            f"{stage}: {what} would take about {megabytes:,.0f} MB{holds}; the memory limit is {cap:,g} MB "
            "(raise it with --memory-limit)",
            file=file,
        )


@contextlib.contextmanager
def stage(name: str) -> Iterator[None]:
    """Name the stage running in this thread, for the message of a MemoryError within it."""
    before = getattr(_stage, "name", None)
    _stage.name = name
    try:
        yield
    except MemoryError as exc:
        if not hasattr(exc, "stage"):  # the innermost stage is the one that ran out
            with contextlib.suppress(AttributeError):
                exc.stage = name  # type: ignore[attr-defined]
        raise
    finally:
        _stage.name = before


def current_stage() -> str | None:
    return getattr(_stage, "name", None)


def out_of_memory(exc: MemoryError | None = None) -> str:
    """What to tell the user when an allocation failed (the estimates were wrong): the stage it
    failed in, and the limit."""
    where = getattr(exc, "stage", None) or current_stage()
    return (
        f"out of memory{f' while {where}' if where else ''}: the process reached its memory limit of "
        f"{limit():,g} MB (raise it with --memory-limit)"
    )


def guard() -> None:
    """Cap the address space of this process a margin above the limit, so that a wrong estimate
    ends in a MemoryError (and a message) instead of the OOM killer, and keep malloc to two
    arenas, whose reservations would otherwise count against it (64 MB a thread)."""
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None)
        libc.mallopt(-8, 2)  # M_ARENA_MAX
    cap = int((limit() + ADDRESS_SPACE_MARGIN_MB) * 1e6)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    if soft == resource.RLIM_INFINITY or soft > cap:
        with contextlib.suppress(ValueError, OSError):
            resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
