"""asprilo's warehouses (potassco/asprilo at 5978543): domain M and Md instances and their plans.

An instance is ``init(object(TYPE,ID),value(ATTRIBUTE,VALUE))`` facts (``docs/specification.md``
lines 288-300). The floor is its ``node`` objects at ``(X,Y)``, or every cell of a ``grid``'s
``xsize`` × ``ysize`` (lines 311-333); X is the column and Y the row, both from 1 at the top left
(the structured layout puts the picking stations in the top row, y = 1, and parks the robots in
the lowest, lines 135-140 and the example of lines 568-670). Cells of the bounding box that are
not nodes are obstacles, so that a plan standing there is told. ``highway``, ``shelf`` and
``pickingStation`` nodes are free cells: in domain M robots move under shelves and never carry
them (lines 212-225).

Domain M has no goal objects: a robot must end under the shelf that holds a requested product.
The destinations are asprilo's own order → product → shelf chain, as ``misc/augment-m-to-md.lp``
lines 10-12 define it: order D's line ``(A,_)``, product A ``on`` ``(S,_)``, shelf S ``at`` C gives
a destination at C. Domain Md states them as ``destination`` objects (lines 227-246 and
428-437; ``misc/convert-md-to-m.lp`` line 18 also names the type ``dest``). Destinations are
anonymous: a plan solves the instance when every destination holds a robot at its end (line
239). So each robot's goal is the destination its plan ends on; without a plan, the assignment of
robots to destinations with the least sum of distances (``formats/assignment.py``), and a robot
left without one stays where it starts (docs/decisions.md).

A plan is ``occurs(object(robot,R),action(move,(DX,DY)),T)`` facts (lines 442-478): at step T the
robot moves from where it was at T - 1 by (DX, DY), one of (±1,0), (0,±1) (the checker,
``checker/encodings/m/action-move.lp`` lines 5 and 25-26); a robot without an action at T stays.
Its plan ends at its last move: from there it "perma-parks" until the end
(``checker/encodings/m/fulfillment.lp`` lines 6-12), which is mmapf-ql's ``at_goal = stay``.
``pickup``, ``putdown`` and ``deliver`` (domains A to C) are refused.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from mmapf_ql.errors import InputError, caret
from mmapf_ql.files import is_file, read_text
from mmapf_ql.formats.assignment import assign
from mmapf_ql.formats.definitions import Definitions, InstanceSource, Location
from mmapf_ql.formats.grid import build_floor
from mmapf_ql.formats.gridplan import need_grid, plain_paths
from mmapf_ql.formats.validate import validate
from mmapf_ql.limits import MAX_HORIZON, MAX_VERTICES, too_large
from mmapf_ql.model import STAY, Agent, AgentPlan, Grid, Instance, Name, Plan

WHAT = "an asprilo plan"
MOVES = {(1, 0), (-1, 0), (0, 1), (0, -1)}
OBJECTS = ("node", "highway", "robot", "shelf", "pickingStation", "product", "order", "destination", "dest", "grid")
_TOKEN = re.compile(
    r"""(?P<space>\s+) | (?P<block>%\*.*?\*%) | (?P<comment>%[^\n]*) | (?P<directive>\#[a-z]+)
      | (?P<number>-?\d+) | (?P<ident>[a-z][A-Za-z0-9_']*) | (?P<punct>[(),.]) | (?P<other>:-|\S)""",
    re.VERBOSE | re.DOTALL,
)
_SIGNATURE = re.compile(r"\b(init\s*\(\s*object\s*\(|occurs\s*\(\s*object\s*\()")


def looks_like_asprilo(text: str) -> bool:
    """By content: the first fact of the file is ``init(object(...`` (an instance) or
    ``occurs(object(...`` (a plan); the paper's facts are ``init(A,X)``, ``plan(A,T,X)``."""
    for line in text.splitlines():
        stripped = line.split("%", 1)[0].strip()
        if stripped and not stripped.startswith("#program"):
            return _SIGNATURE.match(stripped) is not None
    return False


def is_asprilo_instance(path: Path) -> bool:
    """An ``.lp`` file whose first fact is ``init(object(...``. (Not a regular file: no, and
    the reader says why; a FIFO would block here.)"""
    if not is_file(path):
        return False
    try:
        with path.open(encoding="utf-8", errors="replace") as stream:
            head = stream.read(1 << 16)
    except OSError:
        return False
    return looks_like_asprilo(head) and re.search(r"(?:^|\.)\s*init\s*\(\s*object\s*\(", head, re.M) is not None


def looks_like_asprilo_plan(text: str) -> bool:
    """A file with ``occurs(object(...`` facts (and perhaps its instance's, as asprilo's
    ``examples/dom-a/small/outcome.txt`` has them)."""
    return looks_like_asprilo(text) and re.search(r"(?:^|\.)\s*occurs\s*\(\s*object\s*\(", text, re.M) is not None


# ---- ground terms ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Tok:
    kind: str
    text: str
    line: int
    col: int


@dataclass(frozen=True)
class Term:
    """A ground term: a number, a constant, a function ``name(args)`` or a tuple (name "")."""

    name: str
    tok: _Tok
    args: tuple[Term, ...] = ()
    number: int | None = None

    def __str__(self) -> str:
        if self.number is not None:
            return str(self.number)
        inner = ",".join(map(str, self.args))
        if not self.name:
            return f"({inner}{',' if len(self.args) == 1 else ''})"
        return f"{self.name}({inner})" if self.args else self.name

    def pair(self) -> tuple[int, int] | None:
        if not self.name and len(self.args) == 2 and all(a.number is not None for a in self.args):
            return self.args[0].number, self.args[1].number  # type: ignore[return-value]
        return None


class _Facts:
    """Ground facts, each ``atom.`` (or, as clingo prints a model, atoms separated by spaces)."""

    def __init__(self, text: str, file: str):
        self.lines, self.file = text.splitlines(), file
        self.toks: list[_Tok] = []
        line, start = 1, 0
        for m in _TOKEN.finditer(text):
            kind = m.lastgroup or "other"
            if kind not in ("space", "block", "comment"):
                self.toks.append(_Tok(kind, m.group(), line, m.start() - start + 1))
            if (newlines := m.group().count("\n")) > 0:
                line += newlines
                start = m.start() + m.group().rfind("\n") + 1
        self.i = 0

    def fail(self, tok: _Tok | None, message: str) -> InputError:
        if tok is None:
            return InputError(f"{message} at the end of the file", file=self.file)
        return InputError(
            message, self.file, tok.line, tok.col, caret(self.lines[tok.line - 1], tok.col, len(tok.text))
        )

    def peek(self) -> _Tok | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, text: str) -> _Tok:
        tok = self.peek()
        if tok is None or tok.text != text:
            raise self.fail(tok, f"expected {text!r}")
        self.i += 1
        return tok

    def term(self) -> Term:
        tok = self.peek()
        if tok is None:
            raise self.fail(tok, "expected a term")
        self.i += 1
        if tok.kind == "number":
            if problem := too_large(tok.text.lstrip("-")):
                raise self.fail(tok, problem)
            return Term("", tok, number=int(tok.text))
        if tok.kind == "ident":
            if (nxt := self.peek()) is not None and nxt.text == "(":
                return Term(tok.text, tok, self.arguments())
            return Term(tok.text, tok)
        if tok.text == "(":
            if (nxt := self.peek()) is not None and nxt.text == ")":  # the empty tuple
                self.i += 1
                return Term("", tok)
            self.i -= 1
            args = self.arguments()
            return args[0] if len(args) == 1 else Term("", tok, args)
        raise self.fail(tok, "expected a number, a constant or a term (an instance file holds ground facts only)")

    def arguments(self) -> tuple[Term, ...]:
        self.take("(")
        args = [self.term()]
        while (tok := self.peek()) is not None and tok.text == ",":
            self.i += 1
            args.append(self.term())
        self.take(")")
        return tuple(args)

    def atoms(self) -> Iterator[Term]:
        while (tok := self.peek()) is not None:
            if tok.kind == "directive":
                self.i += 1
                name = self.peek()
                if tok.text != "#program" or name is None or name.text != "base":
                    raise self.fail(tok, f"{tok.text} is not allowed: asprilo files hold facts (and #program base.)")
                self.i += 1
                self.take(".")
                continue
            if tok.kind != "ident":
                raise self.fail(tok, "expected a fact such as init(object(robot,1),value(at,(1,1))).")
            atom = self.term()
            nxt = self.peek()
            if nxt is not None and nxt.text == ".":
                self.i += 1
            elif nxt is not None and nxt.kind != "ident" and nxt.kind != "directive":
                raise self.fail(nxt, "expected '.' after the fact (rules and variables are not data)")
            yield atom


# ---- instances ----------------------------------------------------------------------------------


@dataclass
class Warehouse:
    """What an asprilo instance says, before goals are chosen."""

    grid: Grid
    nodes: set[int]
    robots: dict[Name, tuple[int, Location]]  # robot id → start cell, where it is defined
    destinations: list[int]  # cells, in the order the file defines them
    places: dict[Name, Location]
    file: str


def _cell(facts: _Facts, term: Term, what: str) -> tuple[int, int]:
    xy = term.pair()
    if xy is None or xy[0] < 1 or xy[1] < 1:
        raise facts.fail(term.tok, f"{what}: a place is (X,Y), two numbers from 1")
    if xy[0] * xy[1] > MAX_VERTICES:
        raise facts.fail(term.tok, f"{what}: ({xy[0]},{xy[1]}) is beyond a floor of {MAX_VERTICES:,} cells")
    return xy


def read_warehouse(text: str, file: str) -> Warehouse:
    facts = _Facts(text, file)
    at: dict[str, dict[Name, list[tuple[tuple[int, int], _Tok]]]] = {kind: {} for kind in OBJECTS}
    lines: dict[Name, list[tuple[Name, Term]]] = {}
    on: dict[Name, list[Name]] = {}
    size: dict[str, int] = {}
    for atom in facts.atoms():
        tok = atom.tok
        if atom.name == "occurs" and len(atom.args) == 3:
            continue  # a plan in the same file, as asprilo's visualizer takes them
        if atom.name != "init" or len(atom.args) != 2:
            raise facts.fail(tok, f"{atom.name}/{len(atom.args)} is not asprilo instance data: expected init/2 facts")
        obj, value = atom.args
        if obj.name != "object" or len(obj.args) != 2 or obj.args[0].args or obj.args[0].number is not None:
            raise facts.fail(obj.tok, "expected object(TYPE,ID)")
        if value.name != "value" or len(value.args) != 2 or value.args[0].args:
            raise facts.fail(value.tok, "expected value(ATTRIBUTE,VALUE)")
        kind, ident = obj.args[0].name, _name(facts, obj.args[1])
        attribute, val = value.args[0].name, value.args[1]
        if kind not in OBJECTS:
            raise facts.fail(obj.args[0].tok, f"unknown object type {kind!r} (asprilo's are {', '.join(OBJECTS)})")
        match kind, attribute:
            case "grid", ("xsize" | "ysize"):
                if val.number is None or not 1 <= val.number <= MAX_VERTICES:
                    raise facts.fail(val.tok, f"{attribute} is a number of cells")
                size[attribute] = val.number
            case (("node" | "highway" | "robot" | "shelf" | "pickingStation" | "destination" | "dest"), "at"):
                at[kind].setdefault(ident, []).append((_cell(facts, val, f"{kind} {ident}"), val.tok))
            case "robot", "carries":
                raise facts.fail(
                    value.tok, "a robot carrying a shelf is domain A, B or C: mmapf-ql reads domains M and Md"
                )
            case "product", "on":
                holder = val.args[0] if not val.name and val.args else val
                on.setdefault(ident, []).append(_name(facts, holder))
            case "order", "line":
                wanted = val.args[0] if not val.name and val.args else val
                lines.setdefault(ident, []).append((_name(facts, wanted), val))
            case "order", "pickingStation":
                raise facts.fail(
                    value.tok, "an order for a picking station is domain A, B or C: mmapf-ql reads domains M and Md"
                )
            case _:
                raise facts.fail(value.args[0].tok, f"{kind} has no attribute {attribute!r} in domains M and Md")
    robots_at = at["robot"]
    if not robots_at:
        raise InputError("the instance has no robots (init(object(robot,R),value(at,(X,Y))))", file=file)
    cells = [xy for places in at["node"].values() for xy, _ in places]
    if not size and not cells:
        raise InputError("the instance has no floor: no node objects and no grid xsize/ysize", file=file)
    cols = size.get("xsize") or max(x for x, _ in cells)
    rows = size.get("ysize") or max(y for _, y in cells)
    if rows * cols > MAX_VERTICES:
        raise InputError(f"the floor has {rows * cols:,} cells; the limit is {MAX_VERTICES:,}", file=file)
    grid = Grid(rows, cols)

    def cell_of(xy: tuple[int, int], tok: _Tok, what: str) -> int:
        x, y = xy
        if not (x <= cols and y <= rows):
            raise facts.fail(tok, f"{what} at ({x},{y}) is off the {cols} x {rows} grid")
        return grid.cell(y, x)

    places: dict[Name, Location] = {}
    if size:
        nodes = set(range(1, rows * cols + 1))
    else:
        nodes = set()
        for ident, found in at["node"].items():
            for xy, tok in found:
                cell = cell_of(xy, tok, f"node {ident}")
                nodes.add(cell)
                places.setdefault(cell, Location(file, tok.line, tok.col, tok.col + len(tok.text)))
    robots: dict[Name, tuple[int, Location]] = {}
    for ident, found in sorted(robots_at.items(), key=lambda it: (isinstance(it[0], str), it[0])):
        (xy, tok), *more = found
        if more:
            raise facts.fail(more[0][1], f"robot {ident} is at two places")
        cell = cell_of(xy, tok, f"robot {ident}")
        if cell not in nodes:
            raise facts.fail(tok, f"robot {ident} starts at ({xy[0]},{xy[1]}), which is not a node of the floor")
        robots[ident] = (cell, Location(file, tok.line, tok.col, tok.col + len(tok.text)))
    destinations: list[int] = []
    stated = [(d, xy, tok) for kind in ("destination", "dest") for d, found in at[kind].items() for xy, tok in found]
    if stated:
        chain = [(f"destination {d}", xy, tok) for d, xy, tok in stated]
    else:  # domain M: misc/augment-m-to-md.lp
        chain = []
        for order, asked in lines.items():
            for product, term in asked:
                for shelf in on.get(product, []):
                    for xy, tok in at["shelf"].get(shelf, []):
                        chain.append((f"order {order} (product {product} on shelf {shelf})", xy, tok))
                if not any(at["shelf"].get(s) for s in on.get(product, [])):
                    raise facts.fail(term.tok, f"order {order} asks for product {product}, which is on no shelf")
    for what, xy, tok in chain:
        cell = cell_of(xy, tok, what)
        if cell not in nodes:
            raise facts.fail(tok, f"{what} is at ({xy[0]},{xy[1]}), which is not a node of the floor")
        if cell not in destinations:
            destinations.append(cell)
    if not destinations:
        raise InputError(
            "the instance has no destinations (destination objects, or orders whose products are on shelves)",
            file=file,
        )
    if len(destinations) > len(robots):
        raise InputError(
            f"{len(destinations)} destinations and {len(robots)} robots: no plan puts a robot on every destination",
            file=file,
        )
    return Warehouse(grid, nodes, robots, destinations, places, file)


def _name(facts: _Facts, term: Term) -> Name:
    if term.number is not None and term.number >= 0:
        return term.number
    if term.name and not term.args:
        return term.name
    raise facts.fail(term.tok, "an object id is a number or a constant")


def _instance(house: Warehouse, goals: dict[Name, int], horizon: int, battery: int, charging, at_goal: str) -> Instance:
    grid = house.grid
    obstacles = set(range(1, grid.rows * grid.cols + 1)) - house.nodes
    floor = build_floor(grid.rows, grid.cols, obstacles, set(charging), set())
    agents = tuple(Agent(r, start, goals[r], battery) for r, (start, _) in house.robots.items())
    return Instance(
        floor.vertices,
        floor.edges,
        floor.obstacles,
        floor.charging,
        agents,
        horizon,
        battery,
        grid,
        Path(house.file).stem,
        at_goal,
    )


def assigned_goals(house: Warehouse, instance: Instance, ends: dict[Name, int] | None = None) -> dict[Name, int]:
    """Each robot's destination. With a plan's ``ends``, a robot's goal is the destination it
    ends on; the destinations no robot ends on go to the robots that end elsewhere, by the least
    sum of distances from where they end, and a robot left over keeps where it ends. Without a
    plan, the least sum of distances from the starts, and a robot left over stays at its start."""
    from mmapf_ql.geometry.graph import UNREACHABLE, Graph

    robots = list(house.robots)
    place = dict(ends) if ends is not None else {r: house.robots[r][0] for r in robots}
    goals: dict[Name, int] = {}
    if ends is not None:
        goals = {r: place[r] for r in robots if place[r] in house.destinations}
    free = [r for r in robots if r not in goals]
    open_ = [d for d in house.destinations if d not in goals.values()]
    if open_ and free:
        graph = Graph(instance)
        far = UNREACHABLE // (len(robots) + 1)  # unreachable, yet summable
        cost = [[min(graph.distances(d, reverse=True).get(place[r], far), far) for r in free] for d in open_]
        for d, column in zip(open_, assign(cost), strict=True):
            goals[free[column]] = d
    for r in robots:
        goals.setdefault(r, place[r])
    return goals


def read_asprilo(
    path: Path,
    plan: Path | None = None,
    horizon: int | None = None,
    max_battery: int | None = None,
    charging: tuple[int, ...] = (),
    at_goal: str = STAY,
    flip_up_down: bool = False,
) -> InstanceSource:
    """The instance, its goals from ``plan`` (any plan file: where it leaves each robot) or the
    assignment. Like a Moving AI benchmark it has no batteries, stations or horizon: they are
    options, with the same defaults (docs/formats.md); the horizon also holds the plan."""
    from mmapf_ql.geometry.graph import Graph

    house = read_warehouse(read_text(path, "instance file"), str(path))
    grid = house.grid
    battery = max_battery if max_battery is not None else 2 * (grid.rows + grid.cols)
    starts = {r: start for r, (start, _) in house.robots.items()}
    draft = _instance(house, starts, horizon or MAX_HORIZON, battery, charging, at_goal)
    ends, makespan = None, 0
    if plan is not None:
        from mmapf_ql.formats.plans import load_plan

        given = load_plan(plan, draft, check_goals=False, flip_up_down=flip_up_down)
        unknown = [p.agent for p in given if p.agent not in starts]
        if unknown:
            raise InputError(f"the plan moves robot {unknown[0]}, which the instance does not have", file=str(plan))
        ends = {p.agent: p.path[-1] for p in given if isinstance(p.path[-1], int)}
        ends = {r: ends.get(r, start) for r, start in starts.items()}
        makespan = given.makespan
    goals = assigned_goals(house, draft, ends)
    if horizon is None:
        graph = Graph(draft)
        longest = max(graph.distances(starts[r]).get(goals[r], 0) for r in house.robots)
        horizon = min(max(2 * longest + 2, makespan), MAX_HORIZON)
    agents = tuple(replace(a, goal=goals[a.id]) for a in draft.agents)
    instance = validate(replace(draft, agents=agents, horizon=horizon), str(path))
    agents_at = {r: where for r, (_, where) in house.robots.items()}
    return InstanceSource(instance, Definitions(agents_at, places=house.places, files=(str(path),)))


def instance_to_asprilo(instance: Instance) -> str:
    """An Md instance: a node per free cell, each robot at its start, a destination at each
    agent's goal (numbered as the agent)."""
    _, grid = need_grid(instance, "<instance>", "an asprilo instance")
    out = ["% asprilo domain Md, written by mmapf-ql", "#program base."]
    for v in instance.vertices:
        if v not in instance.obstacles:
            assert isinstance(v, int)  # a grid instance's vertices are its cells
            row, col = grid.coords(v)
            out.append(f"init(object(node,{v}),value(at,({col},{row}))).")
    for a in instance.agents:
        for kind, cell in (("robot", a.start), ("destination", a.goal)):
            assert isinstance(cell, int)
            row, col = grid.coords(cell)
            out.append(f"init(object({kind},{a.id}),value(at,({col},{row}))).")
    return "\n".join(out) + "\n"


# ---- plans --------------------------------------------------------------------------------------


def _moves(text: str, file: str) -> tuple[_Facts, dict[Name, dict[int, tuple[tuple[int, int], _Tok]]]]:
    facts = _Facts(text, file)
    moves: dict[Name, dict[int, tuple[tuple[int, int], _Tok]]] = {}
    for atom in facts.atoms():
        if atom.name == "init" and len(atom.args) == 2:
            continue  # the instance in the same file, as asprilo's example outcome.txt has it
        if atom.name != "occurs" or len(atom.args) != 3:
            raise facts.fail(atom.tok, f"{atom.name}/{len(atom.args)} is not an asprilo plan fact: expected occurs/3")
        obj, action, time = atom.args
        if obj.name != "object" or len(obj.args) != 2 or obj.args[0].name != "robot":
            raise facts.fail(obj.tok, "expected object(robot,R): only robots act in domain M")
        robot = _name(facts, obj.args[1])
        if action.name != "action" or len(action.args) != 2:
            raise facts.fail(action.tok, "expected action(move,(DX,DY))")
        kind = action.args[0].name
        if kind != "move":
            raise facts.fail(
                action.args[0].tok,
                f"{kind} is not a move: mmapf-ql reads domain M plans, whose robots only move "
                "(pickup, putdown and deliver are domains A, B and C)",
            )
        delta = action.args[1].pair()
        if delta not in MOVES:
            raise facts.fail(action.args[1].tok, f"move {action.args[1]}: a move is (1,0), (-1,0), (0,1) or (0,-1)")
        if time.number is None or not 1 <= time.number <= MAX_HORIZON:
            raise facts.fail(time.tok, f"the time of an action is a step from 1 to {MAX_HORIZON:,}")
        if time.number in moves.setdefault(robot, {}):
            raise facts.fail(time.tok, f"robot {robot} has two actions at step {time.number}")
        moves[robot][time.number] = (delta, time.tok)
    return facts, moves


def _paths(text: str, starts: dict[Name, int], grid: Grid, file: str) -> Plan:
    facts, moves = _moves(text, file)
    for robot, by_time in moves.items():
        if robot not in starts:
            _, tok = next(iter(by_time.values()))
            raise facts.fail(tok, f"the instance has no robot {robot}")
    agents = []
    for robot, start in starts.items():
        by_time = moves.get(robot, {})
        row, col = grid.coords(start)
        x, y = col, row
        path = [start]
        for t in range(1, max(by_time, default=0) + 1):
            if t in by_time:
                (dx, dy), tok = by_time[t]
                x, y = x + dx, y + dy
                if not (1 <= x <= grid.cols and 1 <= y <= grid.rows):
                    raise facts.fail(
                        tok, f"robot {robot} leaves the {grid.cols} x {grid.rows} grid at step {t}: ({x},{y})"
                    )
            path.append(grid.cell(y, x))
        agents.append(AgentPlan(robot, tuple(path)))
    return Plan(tuple(agents))


def plan_from_asprilo(text: str, instance: Instance | None, file: str = "<asprilo>") -> Plan:
    """Robot R is the instance's agent R; its path runs to its last move (no charges)."""
    instance, grid = need_grid(instance, file, WHAT)
    starts = {a.id: a.start for a in instance.agents}
    if not all(isinstance(s, int) for s in starts.values()):
        raise InputError("an asprilo plan moves robots on a grid", file=file)
    return _paths(text, starts, grid, file)  # type: ignore[arg-type]


def plan_to_asprilo(plan: Plan, instance: Instance) -> str:
    """One ``occurs`` fact per move, by step then robot; waits are no action. Read back it is the
    same plan, but for waits at a path's end, which asprilo cannot tell from standing still."""
    _, grid = need_grid(instance, "<plan>", WHAT)
    paths = plain_paths(plan, instance, WHAT)
    facts = []
    for index, (agent, path) in enumerate(zip(instance.agents, paths, strict=True)):
        for t in range(1, len(path)):
            a, b = path[t - 1], path[t]
            if a == b:
                continue
            assert isinstance(a, int) and isinstance(b, int)
            (ra, ca), (rb, cb) = grid.coords(a), grid.coords(b)
            if (cb - ca, rb - ra) not in MOVES:
                raise InputError(f"agent {agent.id} jumps from {a} to {b} at step {t}: asprilo moves one cell a step")
            facts.append((t, index, f"occurs(object(robot,{agent.id}),action(move,({cb - ca},{rb - ra})),{t})."))
    return "".join(f + "\n" for _, _, f in sorted(facts))
