"""Scaling series: agents 2 → 8 on a fixed floor, floor width 10 → 40 with 2 agents. Each point:
the optimal plan and a few explanations, timed; written as a table and an SVG plot."""

from __future__ import annotations

import random
import statistics
import time
from pathlib import Path

from mmapf_ql.engine import Session, SessionOptions, strategy
from mmapf_ql.formats.grid import build_floor
from mmapf_ql.model import Agent, Instance
from mmapf_ql.query.generate import query_instances


def floor_instance(rows: int, cols: int, agents: int, seed: int) -> Instance:
    """An open floor with a pillar every few cells and agents between random free cells."""
    rng = random.Random(seed)
    obstacles = {r * cols + c + 1 for r in range(1, rows - 1, 3) for c in range(2, cols - 2, 4)}
    floor = build_floor(rows, cols, obstacles, set(), set())
    free = [v for v in floor.vertices if v not in obstacles]
    cells = rng.sample(free, 2 * agents)
    team = tuple(Agent(i + 1, cells[2 * i], cells[2 * i + 1], 100) for i in range(agents))
    return Instance(
        floor.vertices,
        floor.edges,
        floor.obstacles,
        floor.charging,
        team,
        rows + cols + 4,
        100,
        floor.grid,
        f"floor{rows}x{cols}-{agents}",
    )


def measure(instance: Instance, queries: int, seed: int) -> tuple[float, float, int]:
    session = Session(instance, options=SessionOptions(keep=False, time_limit=None))
    started = time.perf_counter()
    plan = session.current_plan()
    solve = time.perf_counter() - started
    sample = random.Random(seed).sample(list(query_instances(plan)), queries)
    times = []
    for q in sample:
        started = time.perf_counter()
        session.explain(q)
        times.append(time.perf_counter() - started)
    return solve, statistics.mean(times), strategy.horizon_program(session.context()).size()["atoms"]


def svg_plot(series: dict[str, list[tuple[int, float]]], xlabel: str) -> str:
    """A small line chart, no dependencies: one polyline per series."""
    width, height, pad = 520, 300, 50
    xs = [x for pts in series.values() for x, _ in pts]
    ys = [y for pts in series.values() for _, y in pts] or [1.0]
    x0, x1, y1 = min(xs), max(xs), max(ys) * 1.1 or 1.0

    def px(x, y):
        return (pad + (x - x0) / ((x1 - x0) or 1) * (width - 2 * pad), height - pad - y / y1 * (height - 2 * pad))

    colours = ["#1f77b4", "#d62728", "#2ca02c"]
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" '
        f'font-size="11"><rect width="100%" height="100%" fill="white"/>',
        f'<line x1="{pad}" y1="{height - pad}" x2="{width - pad}" y2="{height - pad}" stroke="black"/>',
        f'<line x1="{pad}" y1="{pad}" x2="{pad}" y2="{height - pad}" stroke="black"/>',
        f'<text x="{width / 2}" y="{height - 15}" text-anchor="middle">{xlabel}</text>',
        f'<text x="12" y="{height / 2}" transform="rotate(-90 12 {height / 2})" text-anchor="middle">seconds</text>',
        f'<text x="{pad - 5}" y="{pad}" text-anchor="end">{y1:.2f}</text>',
        f'<text x="{pad - 5}" y="{height - pad}" text-anchor="end">0</text>',
    ]
    for x in sorted(set(xs)):
        X, _ = px(x, 0)
        out.append(f'<text x="{X}" y="{height - pad + 15}" text-anchor="middle">{x}</text>')
    for i, (name, pts) in enumerate(series.items()):
        colour = colours[i % len(colours)]
        points = " ".join(f"{X:.1f},{Y:.1f}" for X, Y in (px(x, y) for x, y in pts))
        out.append(f'<polyline fill="none" stroke="{colour}" stroke-width="2" points="{points}"/>')
        out.append(f'<text x="{width - pad}" y="{pad + 14 * i}" fill="{colour}" text-anchor="end">{name}</text>')
    out.append("</svg>")
    return "\n".join(out)


def run(results: Path, quick: bool, seed: int = 3) -> None:
    results.mkdir(parents=True, exist_ok=True)
    agent_counts = [2, 4] if quick else [2, 3, 4, 5, 6, 7, 8]
    widths = [10, 20] if quick else [10, 20, 30, 40]
    queries = 3 if quick else 6
    lines = ["series      point  plan s  explain mean s  atoms (hard)"]
    by_agents, by_width = {"optimal plan": [], "explanation (mean)": []}, {"optimal plan": [], "explanation (mean)": []}
    for n in agent_counts:
        solve, explain, atoms = measure(floor_instance(8, 8, n, seed), queries, seed)
        lines.append(f"agents 8x8  {n:>5}  {solve:>6.2f}  {explain:>14.2f}  {atoms:>12}")
        by_agents["optimal plan"].append((n, solve))
        by_agents["explanation (mean)"].append((n, explain))
    for w in widths:
        solve, explain, atoms = measure(floor_instance(3, w, 2, seed), queries, seed)
        lines.append(f"width 3xW   {w:>5}  {solve:>6.2f}  {explain:>14.2f}  {atoms:>12}")
        by_width["optimal plan"].append((w, solve))
        by_width["explanation (mean)"].append((w, explain))
    table = "\n".join(lines)
    print(table + "\n")
    (results / "scaling.txt").write_text(table + "\n")
    (results / "scaling-agents.svg").write_text(svg_plot(by_agents, "agents on an 8 x 8 floor"))
    (results / "scaling-width.svg").write_text(svg_plot(by_width, "floor width (3 rows, 2 agents)"))
    print(f"scaling written to {results}/scaling.txt, scaling-agents.svg, scaling-width.svg\n")
