"""One panel of a picture: the floor as the paper draws it (black obstacles, yellow charging
stations, red slow edges, stars for waypoints, numbered robots), a plan over it, and the
violations of a counterfactual where and when they happen."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections import Counter
from itertools import groupby

from mmapf_ql.constraints import CONSTRAINT, Drawing
from mmapf_ql.model import INTRANSIT, AgentPlan, Instance, Name, Plan, Violation
from mmapf_ql.picture.layout import Layout, Point
from mmapf_ql.picture.svg import add, points
from mmapf_ql.wording import describe_violation

CELL = 44  # pixels per cell
TITLE = 24  # pixels above the floor for the panel's caption
AGENT_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f")
OBSTACLE, CHARGING, SLOW, FREE, GRID_LINE = "#222222", "#f5c800", "#e0413a", "#ffffff", "#c8c8c8"
VIOLATION = "#c8007a"  # magenta: apart from every agent colour, the slow red and the charging yellow
CHANGE = "#009e9e"  # teal: a what-if's or a minimal change's change of the floor
FAULTS = {"non_edge": Drawing.EDGE, "start": Drawing.CELL, "charge_off_station": Drawing.CELL}
"""What the plan checker alone finds that has a place on the floor (a foil plan's, a what-if's
current plan's): a step along no edge of that mode, a plan off its start, a charge off a station."""
DRAWN = frozenset(CONSTRAINT) | frozenset(FAULTS)
"""The violations a picture can mark: each constraint's has a place on the floor (the plan
checker's other findings, such as a plan beyond the horizon, have none)."""


def agent_colour(instance: Instance, agent: Name) -> str:
    return AGENT_COLOURS[instance.agent_ids.index(agent) % len(AGENT_COLOURS)]


def _runs(times: list[int]) -> str:
    """[0, 1, 2, 5] -> '0-2,5'."""
    parts = []
    for _, indexed in groupby(enumerate(times), key=lambda it: it[1] - it[0]):
        run = [t for _, t in indexed]
        parts.append(str(run[0]) if len(run) == 1 else f"{run[0]}-{run[-1]}")
    return ",".join(parts)


def _star(x: float, y: float, r: float) -> list[Point]:
    return [
        (
            x + (r if i % 2 == 0 else r * 0.45) * math.sin(i * math.pi / 5),
            y - (r if i % 2 == 0 else r * 0.45) * math.cos(i * math.pi / 5),
        )
        for i in range(10)
    ]


class Panel:
    """A floor drawn at pixel offset (x, y) of a figure; ``centre`` says where a vertex landed."""

    def __init__(self, root: ET.Element, instance: Instance, layout: Layout, x: float, y: float, caption: str):
        self.instance, self.layout, self.x, self.y = instance, layout, x, y
        self.group = add(root, "g", class_="panel", transform=f"translate({x},{y})")
        add(self.group, "text", caption, x=0, y=16, font_size=14, font_weight="bold", fill="#222")
        self.body = add(self.group, "g", transform=f"translate(0,{TITLE})")
        n = len(instance.agents)
        self.offset = {a: (i - (n - 1) / 2) * 3.0 for i, a in enumerate(instance.agent_ids)}

    @staticmethod
    def size(layout: Layout) -> tuple[float, float]:
        return layout.width * CELL, layout.height * CELL + TITLE

    def centre(self, v: Name) -> Point:
        """Where vertex ``v`` is, in the panel's own pixels."""
        x, y = self.layout.points[v]
        return x * CELL + CELL / 2, y * CELL + CELL / 2

    def absolute(self, v: Name) -> Point:
        """Where vertex ``v`` is in the whole figure."""
        x, y = self.centre(v)
        return self.x + x, self.y + TITLE + y

    def position(self, path: tuple, t: int) -> Point:
        """Where an agent is drawn at step t: intransit is halfway along its slow edge."""
        if path[t] == INTRANSIT:
            before, after = path[max(t - 1, 0)], path[min(t + 1, len(path) - 1)]
            (x0, y0), (x1, y1) = self.centre(before), self.centre(after)
            return (x0 + x1) / 2, (y0 + y1) / 2
        return self.centre(path[t])

    # ---- the floor ---------------------------------------------------------------------

    def floor(self) -> None:
        inst, grid = self.instance, self.layout.grid
        g = add(self.body, "g", class_="floor")
        pairs = {frozenset((e.src, e.dst)): e.slow for e in inst.edges if e.src != e.dst}
        if not grid:
            for pair in sorted(pairs, key=lambda p: sorted(map(str, p))):
                (x0, y0), (x1, y1) = (self.centre(v) for v in sorted(pair, key=str))
                add(g, "line", x1=x0, y1=y0, x2=x1, y2=y1, stroke=GRID_LINE, stroke_width=2)
        label: dict[str, object]  # where the vertex's number goes
        for v in inst.vertices:
            kind, fill = (
                ("obstacle", OBSTACLE)
                if v in inst.obstacles
                else ("charging", CHARGING)
                if v in inst.charging
                else ("free", FREE)
            )
            x, y = self.centre(v)
            if grid:
                add(
                    g,
                    "rect",
                    class_=f"cell {kind}",
                    data_vertex=v,
                    x=x - CELL / 2 + 1,
                    y=y - CELL / 2 + 1,
                    width=CELL - 2,
                    height=CELL - 2,
                    fill=fill,
                    stroke=GRID_LINE,
                )
                label = dict(x=x - CELL / 2 + 3, y=y - CELL / 2 + 10)
            else:
                add(
                    g,
                    "circle",
                    class_=f"cell {kind}",
                    data_vertex=v,
                    cx=x,
                    cy=y,
                    r=CELL * 0.3,
                    fill=fill,
                    stroke="#999",
                )
                label = dict(x=x, y=y + CELL * 0.3 + 9, text_anchor="middle")
            add(g, "text", str(v), font_size=8, fill="#aaa" if kind == "obstacle" else "#777", **label)
        for pair, slow in sorted(pairs.items(), key=lambda it: sorted(map(str, it[0]))):
            if slow:
                (x0, y0), (x1, y1) = (self.centre(v) for v in sorted(pair, key=str))
                add(
                    g,
                    "line",
                    class_="slow",
                    x1=x0,
                    y1=y0,
                    x2=x1,
                    y2=y1,
                    stroke=SLOW,
                    stroke_width=8,
                    stroke_opacity=0.55,
                    stroke_linecap="round",
                )

    def agents(self) -> None:
        """Waypoints as stars in the agent's colour, starts as numbered discs, goals as squares."""
        g = add(self.body, "g", class_="agents")
        shared = Counter(w for a in self.instance.agents for w in a.waypoints)
        for a in self.instance.agents:
            colour, dx = agent_colour(self.instance, a.id), self.offset[a.id]
            for w in a.waypoints:
                x, y = self.centre(w)
                x += dx * 2 if shared[w] > 1 else 0
                add(
                    g,
                    "polygon",
                    class_="waypoint",
                    data_agent=a.id,
                    points=points(_star(x, y - 8, 7)),
                    fill=colour,
                    stroke="#222",
                    stroke_width=0.6,
                )
            x, y = self.centre(a.goal)
            add(
                g,
                "rect",
                class_="goal",
                data_agent=a.id,
                x=x - 12,
                y=y - 12,
                width=24,
                height=24,
                fill="none",
                stroke=colour,
                stroke_width=2.5,
                stroke_dasharray="5 2",
            )
            x, y = self.centre(a.start)
            add(
                g,
                "circle",
                class_="start",
                data_agent=a.id,
                cx=x,
                cy=y,
                r=9,
                fill=colour,
                stroke="#fff",
                stroke_width=1.5,
            )
            add(
                g,
                "text",
                str(a.id),
                x=x,
                y=y + 3.5,
                font_size=10,
                font_weight="bold",
                fill="#fff",
                text_anchor="middle",
            )

    # ---- a plan --------------------------------------------------------------------------

    def plan(self, plan: Plan, marks: tuple[tuple[Name, int], ...] = (), highlight: bool = False) -> None:
        """Each agent's path as a line with its time marks, waits ringed, charges as bolts;
        with ``highlight``, the ``marks`` (steps that differ) haloed."""
        marked = set(marks) if highlight else set()
        floor = plan.occupancy(self.instance)
        for p in plan:
            self._agent_plan(p, list(plan.waits(p.agent)), marked)
            if len(floor[p.agent]) > len(p.path):
                self._stays(p, plan.makespan)

    def _stays(self, p: AgentPlan, until: int) -> None:
        """Under ``at_goal = stay``: a filled square where the agent stands after its plan ends."""
        x, y = self.centre(p.path[-1])
        d = self.offset[p.agent]
        mark = add(
            self.body,
            "rect",
            class_="stay",
            data_agent=p.agent,
            x=x + d + 5,
            y=y + d + 5,
            width=7,
            height=7,
            fill=agent_colour(self.instance, p.agent),
            stroke="#fff",
            stroke_width=1,
        )
        add(mark, "title", f"agent {p.agent} stays on {p.path[-1]} from step {p.length + 1} to {until}")

    def _agent_plan(self, p: AgentPlan, waits: list[tuple[int, Name]], marked: set) -> None:
        colour, d = agent_colour(self.instance, p.agent), self.offset[p.agent]
        g = add(self.body, "g", class_="agent-plan", data_agent=p.agent)
        pts = [(x + d, y + d) for x, y in (self.position(p.path, t) for t in range(len(p.path)))]
        add(
            g,
            "polyline",
            class_="agent-path",
            data_agent=p.agent,
            points=points(pts),
            fill="none",
            stroke=colour,
            stroke_width=3,
            stroke_opacity=0.85,
            stroke_linejoin="round",
            stroke_linecap="round",
        )
        for t, (x, y) in enumerate(pts):
            if (p.agent, t) in marked:
                add(
                    g,
                    "circle",
                    class_="difference",
                    data_time=t,
                    cx=x,
                    cy=y,
                    r=8,
                    fill=colour,
                    fill_opacity=0.3,
                    stroke=colour,
                    stroke_width=1.5,
                )
            add(g, "circle", class_="step", data_time=t, cx=x, cy=y, r=2.5, fill=colour)
        by_point: dict[Point, list[int]] = {}
        for t, pt in enumerate(pts):
            by_point.setdefault(pt, []).append(t)
        for (x, y), times in by_point.items():
            add(
                g,
                "text",
                _runs(times),
                class_="time",
                x=x + 4,
                y=y - 4 + d,
                font_size=8,
                fill=colour,
                font_weight="bold",
            )
        for first, last, at in _wait_runs(waits):
            x, y = pts[first]
            ring = add(
                g,
                "circle",
                class_="wait",
                cx=x,
                cy=y,
                r=10,
                fill="none",
                stroke=colour,
                stroke_width=1.5,
                stroke_dasharray="2 2",
            )
            add(ring, "title", f"agent {p.agent} waits at {at} from step {first} to {last + 1}")
        for t in p.charges:
            x, y = pts[t]
            bolt = add(
                g,
                "polygon",
                class_="charge",
                data_time=t,
                fill=CHARGING,
                stroke=colour,
                stroke_width=1.2,
                points=points(
                    [(x + 9, y - 14), (x + 3, y - 4), (x + 8, y - 4), (x + 4, y + 5), (x + 13, y - 7), (x + 8, y - 7)]
                ),
            )
            add(bolt, "title", f"agent {p.agent} charges at {p.path[t]} at step {t}")

    # ---- violations ----------------------------------------------------------------------

    def violations(self, violations: tuple[Violation, ...]) -> None:
        for v in violations:
            if v.constraint not in DRAWN or v.location is None or not self.instance.has_vertex(v.location):
                continue
            if FAULTS.get(v.constraint) == Drawing.EDGE and (v.to is None or not self.instance.has_vertex(v.to)):
                continue
            g = add(
                self.body,
                "g",
                class_="violation",
                data_constraint=v.constraint,
                data_location=v.location,
                data_time=v.time,
            )
            add(g, "title", describe_violation(v, would=True))
            self._violation(g, v)

    def _violation(self, g: ET.Element, v: Violation) -> None:
        # every drawn constraint (DRAWN) has a place among its arguments, and an edge's has its far end
        assert v.location is not None
        ring: dict[str, object] = dict(fill="none", stroke=VIOLATION, stroke_width=3.5)
        step = f"step {v.time}"
        drawing = CONSTRAINT[v.constraint].drawing if v.constraint in CONSTRAINT else FAULTS[v.constraint]
        if drawing == Drawing.CELL:
            x, y = self.centre(v.location)
            add(g, "circle", cx=x, cy=y, r=CELL * 0.5 - 1, **ring)
            label = (x, y - CELL * 0.5 - 3, step)
        elif drawing == Drawing.EDGE:
            assert v.to is not None
            (x0, y0), (x1, y1) = self.centre(v.location), self.centre(v.to)
            x, y = (x0 + x1) / 2, (y0 + y1) / 2
            add(g, "ellipse", cx=x, cy=y, rx=abs(x1 - x0) / 2 + CELL * 0.4, ry=abs(y1 - y0) / 2 + CELL * 0.4, **ring)
            label = (x, y - abs(y1 - y0) / 2 - CELL * 0.4 - 3, step)
        elif drawing == Drawing.REMOVE:
            x, y = self.centre(v.location)
            r = CELL * 0.42
            for sx in (-1, 1):
                add(
                    g,
                    "line",
                    x1=x - r,
                    y1=y - sx * r,
                    x2=x + r,
                    y2=y + sx * r,
                    stroke=VIOLATION,
                    stroke_width=5,
                    stroke_linecap="round",
                )
            label = (x, y - CELL * 0.5 - 3, f"remove (step {v.time})")
        elif drawing == Drawing.BATTERY:
            x, y = self.centre(v.location)
            add(g, "rect", x=x - 11, y=y + 6, width=20, height=10, rx=2, fill="#fff", stroke=VIOLATION, stroke_width=2)
            add(g, "rect", x=x + 9, y=y + 9, width=3, height=4, fill=VIOLATION)
            add(g, "circle", cx=x, cy=y, r=CELL * 0.5 - 1, stroke_dasharray="6 3", **ring)
            label = (x, y - CELL * 0.5 - 3, f"battery empty, step {v.time}")
        else:  # Drawing.MISSED: a place the agent should have reached
            x, y = self.centre(v.location)
            add(g, "circle", cx=x, cy=y, r=CELL * 0.5 - 1, stroke_dasharray="6 3", **ring)
            label = (x, y - CELL * 0.5 - 3, f"{v.constraint} missed")
        x, y, text = label
        add(
            g,
            "text",
            text,
            x=x,
            y=max(y, 9),
            font_size=10,
            font_weight="bold",
            fill=VIOLATION,
            text_anchor="middle",
            stroke="#fff",
            stroke_width=3,
            paint_order="stroke",
        )


def _change_label(change: dict) -> str:
    match change.get("kind"):
        case "block":
            return "blocked"
        case "free":
            return "freed"
        case "add-station":
            return "+ station"
        case "remove-station":
            return "- station"
        case "edge-mode":
            return str(change.get("mode"))
        case "agent":
            return {
                "start": f"agent {change['agent']}'s start",
                "goal": f"agent {change['agent']}'s goal",
                "waypoint": f"+ waypoint of {change['agent']}",
                "no-waypoint": f"- waypoint of {change['agent']}",
            }.get(str(change.get("what")), "")
    return ""


def draw_changes(panel: Panel, changes: list[dict]) -> None:
    """A what-if's or a minimal change's changes, marked on the floor in teal: a dashed square
    round a cell that is blocked, freed, given or rid of a station (or is an agent's new start,
    goal or waypoint), a band along an edge whose mode changes, each with its word."""
    g = add(panel.body, "g", class_="changes")
    for change in changes:
        place, to = change.get("place"), change.get("to")
        label = _change_label(change)
        if place is None or not panel.instance.has_vertex(place) or not label:
            continue
        mark = add(g, "g", class_="change", data_kind=change.get("kind"), data_place=place)
        add(mark, "title", change.get("text", label))
        x, y = panel.centre(place)
        if to is not None and panel.instance.has_vertex(to):
            (x1, y1) = panel.centre(to)
            add(
                mark,
                "line",
                x1=x,
                y1=y,
                x2=x1,
                y2=y1,
                stroke=CHANGE,
                stroke_width=12,
                stroke_opacity=0.6,
                stroke_linecap="round",
            )
            x, y = (x + x1) / 2, (y + y1) / 2
        else:
            add(
                mark,
                "rect",
                x=x - CELL / 2 + 3,
                y=y - CELL / 2 + 3,
                width=CELL - 6,
                height=CELL - 6,
                fill="none",
                stroke=CHANGE,
                stroke_width=3.5,
                stroke_dasharray="5 3",
            )
        add(
            mark,
            "text",
            label,
            x=x,
            y=y + CELL / 2 - 4,
            font_size=9,
            font_weight="bold",
            fill=CHANGE,
            text_anchor="middle",
            stroke="#fff",
            stroke_width=3,
            paint_order="stroke",
        )


def _wait_runs(waits: list[tuple[int, Name]]):
    """(first T, last T, x) for each stretch of consecutive waits at one place."""
    runs: list[list] = []
    for t, x in waits:
        if runs and runs[-1][1] == t - 1 and runs[-1][2] == x:
            runs[-1][1] = t
        else:
            runs.append([t, t, x])
    return [tuple(r) for r in runs]
