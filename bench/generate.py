"""Random mMAPF instances: families of floors like the paper's, for measuring levers on more than
one bundled instance.

    python bench/generate.py --seed 3 -o m2-like-3.toml            # an M2-sized instance
    python bench/generate.py --rows 8 --cols 8 --agents 6 --stations 0 --waypoints 0 --seed 1

A floor is a grid with random obstacles (the free cells stay connected), charging stations, slow
edges (both ways) and agents with distinct starts and goals and random waypoints. The horizon is
the longest shortest tour plus ``slack``, and every agent is drawn until it can make its tour
alone (battery and charging included, solved); whether the team can is up to the instance (some
generated instances have no plan, which QU explains).
"""

from __future__ import annotations

import argparse
import random
import sys
from dataclasses import dataclass, replace
from pathlib import Path

from mmapf_ql.formats.grid import build_floor
from mmapf_ql.formats.validate import validate
from mmapf_ql.geometry import UNREACHABLE, tour_lengths
from mmapf_ql.model import SLOW, Agent, Edge, Instance
from mmapf_ql.solver import solve_instance


@dataclass(frozen=True)
class FamilySpec:
    """The knobs of a family; the defaults are M2's sizes (examples/m2.toml)."""

    rows: int = 3
    cols: int = 10
    agents: int = 4
    obstacles: int = 2
    stations: int = 2
    slow_edges: int = 4
    waypoints: int = 3
    battery: int = 10  # the maximum level; initial levels are drawn from battery-2 .. battery
    slack: int = 7  # horizon = longest tour + slack (M2: 16 + 7 = 23)


FAMILIES = {
    "m2": FamilySpec(),
    "m1": FamilySpec(agents=2),
    "open8": FamilySpec(
        rows=8, cols=8, agents=6, obstacles=6, stations=0, slow_edges=0, waypoints=0, battery=100, slack=6
    ),
}


def _connected(free: set[int], rows: int, cols: int) -> bool:
    start = next(iter(free))
    seen, todo = {start}, [start]
    while todo:
        v = todo.pop()
        r, c = divmod(v - 1, cols)
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            nr, nc = r + dr, c + dc
            w = nr * cols + nc + 1
            if 0 <= nr < rows and 0 <= nc < cols and w in free and w not in seen:
                seen.add(w)
                todo.append(w)
    return len(seen) == len(free)


def generate(spec: FamilySpec, seed: int) -> Instance:
    rng = random.Random(seed)
    cells = list(range(1, spec.rows * spec.cols + 1))
    for _ in range(1000):
        obstacles = set(rng.sample(cells, spec.obstacles))
        if _connected(set(cells) - obstacles, spec.rows, spec.cols):
            break
    else:
        raise ValueError("could not place the obstacles without cutting the floor in two")
    free = [c for c in cells if c not in obstacles]
    stations = set(rng.sample(free, spec.stations))
    floor = build_floor(spec.rows, spec.cols, obstacles, stations, set())
    pairs = sorted(
        {tuple(sorted((e.src, e.dst))) for e in floor.edges if e.src not in obstacles and e.dst not in obstacles}
    )
    slow = set(rng.sample(pairs, min(spec.slow_edges, len(pairs))))
    edges = tuple(Edge(e.src, e.dst, SLOW if tuple(sorted((e.src, e.dst))) in slow else e.mode) for e in floor.edges)
    base = Instance(
        floor.vertices,
        edges,
        floor.obstacles,
        floor.charging,
        (),
        0,
        spec.battery,
        floor.grid,
        f"{spec.rows}x{spec.cols}-a{spec.agents}-s{seed}",
    )
    agents: list[Agent] = []
    for number in range(1, spec.agents + 1):
        agents.append(_agent(base, spec, number, agents, rng))
    draft = replace(base, agents=tuple(agents))
    longest = max(tour_lengths(draft, frozenset()).values())
    return validate(draft.with_horizon(longest + spec.slack))


def _agent(base: Instance, spec: FamilySpec, number: int, others: list[Agent], rng: random.Random) -> Agent:
    """An agent that can make its tour alone within its shortest tour plus the slack, its battery
    and charging included: tour lengths alone do not see the battery, so each draw is solved."""
    free = [v for v in base.vertices if v not in base.obstacles]
    for _ in range(200):
        start, goal = rng.sample([v for v in free if all(v not in (o.start, o.goal) for o in others)], 2)
        agent = Agent(
            number,
            start,
            goal,
            rng.randint(max(1, spec.battery - 2), spec.battery),
            tuple(rng.sample([c for c in free if c not in (start, goal)], spec.waypoints)),
        )
        alone = replace(base, agents=(agent,))
        tour = tour_lengths(alone, frozenset())[number]
        if tour < UNREACHABLE and solve_instance(alone.with_horizon(tour + spec.slack), time_limit=10).optimal:
            return agent
    raise ValueError(f"could not place agent {number} so that it can make its tour")


def to_toml(instance: Instance) -> str:
    """The instance in the warehouse TOML format (docs/formats.md), slow edges as [[edge]] tables."""
    grid = instance.grid
    rows = []
    for r in range(1, grid.rows + 1):
        row = []
        for c in range(1, grid.cols + 1):
            v = grid.cell(r, c)
            row.append("#" if v in instance.obstacles else "C" if v in instance.charging else ".")
        rows.append(" ".join(row))
    out = [
        f'name = "{instance.name}"',
        f"horizon = {instance.horizon}",
        f"max_battery = {instance.max_battery}",
        'map = """',
        *rows,
        '"""',
        "",
    ]
    for e in sorted(instance.edges):
        if e.slow and e.src < e.dst:
            out += ["[[edge]]", f"from = {e.src}", f"to = {e.dst}", 'mode = "slow"', ""]
    for a in instance.agents:
        out += [
            "[[agent]]",
            f"id = {a.id}",
            f"start = {a.start}",
            f"goal = {a.goal}",
            f"battery = {a.battery}",
            f"waypoints = [{', '.join(map(str, a.waypoints))}]",
            "",
        ]
    return "\n".join(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--family", choices=sorted(FAMILIES), default="m2", help="the sizes to start from")
    for field, default in vars(FamilySpec()).items():
        parser.add_argument(f"--{field.replace('_', '-')}", type=int, help=f"(m2: {default})")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", "-o", help="the TOML file to write (default: stdout)")
    args = parser.parse_args()
    base = FAMILIES[args.family]
    spec = FamilySpec(**{f: getattr(args, f) if getattr(args, f) is not None else v for f, v in vars(base).items()})
    text = to_toml(generate(spec, args.seed))
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
