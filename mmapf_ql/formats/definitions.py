"""Where an instance's files define its agents and places, for an editor's go-to-definition.

Built by the readers beside the instance they read, and kept apart from it: the domain
dataclasses stay free of file positions, and nothing but the language server asks for them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from mmapf_ql.model import Instance, Name


@dataclass(frozen=True)
class Location:
    file: str
    line: int  # 1-based
    column: int = 1  # 1-based
    end_column: int | None = None  # exclusive; None: to the end of the line


@dataclass(frozen=True)
class MapRow:
    """One row of a character map: cell c of the row is its c-th character from ``start`` (0-based)
    that is not a space (TOML maps may space their cells)."""

    file: str
    line: int
    text: str
    start: int = 0

    def cell(self, col: int) -> Location:
        seen = 0
        for index, char in enumerate(self.text):
            if index >= self.start and not char.isspace():
                seen += 1
                if seen == col:
                    return Location(self.file, self.line, index + 1, index + 2)
        return Location(self.file, self.line)


@dataclass(frozen=True)
class Definitions:
    agents: dict[Name, Location] = field(default_factory=dict)
    places: Mapping[Name, Location] = field(default_factory=dict)  # named vertices (facts)
    rows: tuple[MapRow, ...] = ()  # a grid's map rows, top to bottom
    files: tuple[str, ...] = ()  # every file the instance was read from

    def agent(self, agent: Name) -> Location | None:
        return self.agents.get(agent)

    def place(self, instance: Instance, place: Name) -> Location | None:
        if place in self.places:
            return self.places[place]
        if self.rows and instance.grid is not None and isinstance(place, int) and instance.has_vertex(place):
            row, col = instance.grid.coords(place)
            return self.rows[row - 1].cell(col) if row <= len(self.rows) else None
        return None


@dataclass(frozen=True)
class InstanceSource:
    """An instance and where its files define what it has."""

    instance: Instance
    definitions: Definitions
