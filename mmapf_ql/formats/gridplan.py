"""What the planners' grid plan formats share (EECBS's paths, MAPF Tracker strings, asprilo's
moves): a file read against the grid instance it was planned for, one agent of the instance per
path in order, and refusals that name the file, line and column."""

from __future__ import annotations

from mmapf_ql.errors import InputError, caret
from mmapf_ql.model import INTRANSIT, Grid, Instance, Name, Plan


def need_grid(instance: Instance | None, file: str, what: str) -> tuple[Instance, Grid]:
    """The instance and its grid, or the refusal every grid format gives without one."""
    if instance is None or instance.grid is None:
        raise InputError(
            f"{what} names cells by their place on a grid: read it with the grid instance it was "
            "planned for (a Moving AI .map, an asprilo instance or a TOML floor)",
            file=file,
        )
    return instance, instance.grid


class Lines:
    """A file's lines, for refusals with a caret under the column."""

    def __init__(self, text: str, file: str):
        self.lines, self.file = text.splitlines(), file

    def fail(self, number: int, column: int, message: str, width: int = 1) -> InputError:
        context = caret(self.lines[number - 1], column, width) if 0 < number <= len(self.lines) else None
        return InputError(message, self.file, number, column, context)


def jump(instance: Instance, before: Name, after: Name) -> bool:
    """A step that neither waits nor moves along an edge of the instance."""
    return before != after and (before, after) not in instance.edge_modes


def count_message(found: int, instance: Instance) -> str:
    wanted = len(instance.agents)
    return (
        f"the plan has paths for {found} agents, the instance has {wanted} "
        f"(a Moving AI instance takes --agents {found})"
    )


def plain_paths(plan: Plan, instance: Instance, what: str) -> list[tuple[Name, ...]]:
    """The instance's agents' paths in order, for a format that has no slow edges and no charges."""
    if any(INTRANSIT in p.path or p.charges for p in plan):
        raise InputError(f"{what} has no slow edges (intransit) and no charges")
    try:
        return [plan.of(a.id).path for a in instance.agents]
    except KeyError as missing:
        raise InputError(f"the plan has no path for agent {missing.args[0]}") from None
