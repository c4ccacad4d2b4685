"""The typed domain: instances, agents, plans and costs (SEMANTICS.md sections 1-2).

Vertices and agent ids are ints (grid cells, numbered row-major from 1) or ASP constants
(``dock_a``); both print and parse the same way everywhere.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, replace
from functools import cached_property

from mmapf_ql.limits import MAX_HORIZON, in_range, too_large
from mmapf_ql.vocabulary import Objective

Name = int | str
"""A vertex or an agent id: a number or an ASP constant."""

INTRANSIT = "intransit"
Position = Name  # a vertex, or INTRANSIT in the middle of a slow edge

_CONSTANT = re.compile(r"[a-z][A-Za-z0-9_']*\Z")
NORMAL, SLOW = "n", "s"
LEAVE, STAY = "leave", "stay"
GOAL_RULES = (LEAVE, STAY)
"""What an agent does after its plan ends (SEMANTICS.md 2): leaves the floor, or stays on its goal
until the longest plan of the instance ends (the MAPF benchmarks' rule)."""


def is_constant(text: str) -> bool:
    return bool(_CONSTANT.match(text)) and text != INTRANSIT


def parse_name(text: str) -> Name:
    """A vertex or agent id as written by a person: digits are a number, else an ASP constant."""
    text = text.strip()
    if text.isascii() and text.isdigit():
        if problem := too_large(text):
            raise ValueError(problem)
        return int(text)
    if is_constant(text):
        return text
    raise ValueError(f"{text!r} is neither a number nor an ASP constant (lower-case identifier)")


@dataclass(frozen=True, order=True)
class Edge:
    src: Name
    dst: Name
    mode: str = NORMAL  # NORMAL (one step) or SLOW (two steps, intransit in between)

    @property
    def slow(self) -> bool:
        return self.mode == SLOW


@dataclass(frozen=True)
class Agent:
    id: Name
    start: Name
    goal: Name
    battery: int
    waypoints: tuple[Name, ...] = ()


@dataclass(frozen=True)
class Grid:
    """Where a grid instance's cells are, for drawing tables and pictures."""

    rows: int
    cols: int

    def cell(self, row: int, col: int) -> int:
        """1-based row and column to the row-major cell id."""
        return (row - 1) * self.cols + col

    def coords(self, cell: int) -> tuple[int, int]:
        return (cell - 1) // self.cols + 1, (cell - 1) % self.cols + 1


@dataclass(frozen=True)
class Instance:
    vertices: tuple[Name, ...]
    edges: tuple[Edge, ...]
    obstacles: frozenset[Name]
    charging: frozenset[Name]
    agents: tuple[Agent, ...]
    horizon: int
    max_battery: int
    grid: Grid | None = None
    name: str = ""
    at_goal: str = LEAVE  # LEAVE or STAY

    def __hash__(self) -> int:
        return self._hash

    @cached_property
    def _hash(self) -> int:
        """Instances key every grounding and memo; a real floor has tens of thousands of edges,
        so the hash is computed once."""
        return hash((self._floor_hash, self.agents, self.horizon, self.at_goal))

    @cached_property
    def _floor_hash(self) -> int:
        return hash((self.vertices, self.edges, self.obstacles, self.charging, self.max_battery, self.grid, self.name))

    def with_agents(self, agents: tuple[Agent, ...]) -> Instance:
        """The same floor with only these agents. It keeps the floor's hash: the warehouse's
        edges take 14 ms to hash, once per pair of agents asked (engine/pairs.py)."""
        sub = replace(self, agents=agents)
        sub.__dict__["_floor_hash"] = self._floor_hash
        return sub

    @cached_property
    def edge_modes(self) -> dict[tuple[Name, Name], str]:
        return {(e.src, e.dst): e.mode for e in self.edges}

    @cached_property
    def successors(self) -> dict[Name, tuple[Edge, ...]]:
        out: dict[Name, list[Edge]] = {v: [] for v in self.vertices}
        for e in self.edges:
            out[e.src].append(e)
        return {v: tuple(es) for v, es in out.items()}

    @cached_property
    def agent_ids(self) -> tuple[Name, ...]:
        return tuple(a.id for a in self.agents)

    def agent(self, agent_id: Name) -> Agent:
        for a in self.agents:
            if a.id == agent_id:
                return a
        raise KeyError(agent_id)

    def has_vertex(self, v: Name) -> bool:
        return v in self._vertex_set

    @cached_property
    def _vertex_set(self) -> frozenset[Name]:
        return frozenset(self.vertices)

    def with_horizon(self, horizon: int) -> Instance:
        return replace(self, horizon=in_range(horizon, "the horizon", high=MAX_HORIZON))

    def with_at_goal(self, rule: str) -> Instance:
        if rule not in GOAL_RULES:
            raise ValueError(f"the goal rule is {' or '.join(GOAL_RULES)}, not {rule!r}")
        return replace(self, at_goal=rule)


@dataclass(frozen=True)
class Cost:
    sum_of_costs: int
    makespan: int
    charges: int

    def key(self, objective: Objective) -> tuple[int, int]:
        """The lexicographic value the objective minimises."""
        first = self.sum_of_costs if objective == Objective.SOC else self.makespan
        return first, self.charges

    def to_json(self) -> dict[str, int]:
        return {"sum_of_costs": self.sum_of_costs, "makespan": self.makespan, "charges": self.charges}


@dataclass(frozen=True)
class AgentPlan:
    agent: Name
    path: tuple[Position, ...]  # positions at times 0..L
    charges: tuple[int, ...] = ()  # the times T at which the agent charges (level(T+1) = b)

    @property
    def length(self) -> int:
        return len(self.path) - 1

    def at(self, time: int) -> Position | None:
        """Where the agent is at ``time``; None once it has left the floor."""
        return self.path[time] if 0 <= time < len(self.path) else None


@dataclass(frozen=True)
class Plan:
    agents: tuple[AgentPlan, ...] = field(default=())

    def __iter__(self) -> Iterator[AgentPlan]:
        return iter(self.agents)

    def of(self, agent_id: Name) -> AgentPlan:
        for p in self.agents:
            if p.agent == agent_id:
                return p
        raise KeyError(agent_id)

    def replace(self, revised: AgentPlan) -> Plan:
        return Plan(tuple(revised if p.agent == revised.agent else p for p in self.agents))

    @property
    def makespan(self) -> int:
        return max((p.length for p in self.agents), default=0)

    def occupancy(self, instance: Instance) -> dict[Name, tuple[Position, ...]]:
        """Each agent's positions at times 0, 1, ... while it is on the floor: its path, and under
        the instance's STAY rule, when the path ends on the agent's goal, the goal again at every
        step until the makespan (an agent that ends elsewhere breaks the goal rule, and stays not)."""
        goals = {a.id: a.goal for a in instance.agents} if instance.at_goal == STAY else {}
        return {
            p.agent: p.path + (p.path[-1],) * (self.makespan - p.length) if goals.get(p.agent) == p.path[-1] else p.path
            for p in self.agents
        }

    @property
    def cost(self) -> Cost:
        return Cost(sum(p.length for p in self.agents), self.makespan, sum(len(p.charges) for p in self.agents))

    def waits(self, agent_id: Name) -> Iterable[tuple[int, Name]]:
        """(T, x) for every step at which the agent waits at x from T to T+1."""
        path = self.of(agent_id).path
        for t in range(len(path) - 1):
            if path[t] == path[t + 1] and path[t] != INTRANSIT:
                yield t, path[t]

    def moves(self, agent_id: Name) -> Iterable[tuple[int, Name, Name]]:
        """(T, x, y) for every edge traversal started at T (normal or slow)."""
        path = self.of(agent_id).path
        t = 0
        while t < len(path) - 1:
            if path[t + 1] == INTRANSIT and t + 2 < len(path):
                yield t, path[t], path[t + 2]
                t += 2
            else:
                if path[t + 1] != path[t]:
                    yield t, path[t], path[t + 1]
                t += 1


@dataclass(frozen=True)
class Violation:
    """One broken mMAPF constraint: ``constraint`` is the violate_* suffix (``collision``, ...)."""

    constraint: str
    agents: tuple[Name, ...]
    time: int | None = None
    location: Position | None = None
    to: Name | None = None  # the far end of an edge, for swaps and slow-edge conflicts

    def to_json(self) -> dict:
        out: dict = {
            "constraint": self.constraint,
            "agents": list(self.agents),
            "time": self.time,
            "location": self.location,
        }
        if self.to is not None:
            out["to"] = self.to
        return out

    def sort_key(self) -> tuple:
        return (self.time if self.time is not None else -1, str(self.agents), self.constraint, str(self.location))
