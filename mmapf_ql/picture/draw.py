"""One panel of a picture: the floor as the paper draws it (black obstacles, yellow charging
stations, red slow edges, stars for waypoints, numbered robots), a plan over it, and the
violations of a counterfactual where and when they happen.

A panel has a focus (picture/focus.py): the agents that matter are drawn at full strength with
their time labels, the others as faint grey lines without labels; the place, edge or step asked
about is marked; with a crop, only that region of the floor is drawn. Labels go through one
placer per panel, so none overlaps another."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections import Counter
from itertools import groupby

from mmapf_ql.constraints import CONSTRAINT, Drawing
from mmapf_ql.model import INTRANSIT, AgentPlan, Instance, Name, Plan, Violation
from mmapf_ql.picture.focus import ASKED, FAINT, Crop, Focus, Placer, everyone, text_box
from mmapf_ql.picture.layout import Layout, Point
from mmapf_ql.picture.svg import add, points
from mmapf_ql.wording import describe_violation

CELL = 44  # pixels per cell
TITLE = 24  # pixels above the floor for the panel's caption
OBSTACLE, CHARGING, SLOW, FREE, GRID_LINE = "#222222", "#f5c800", "#e0413a", "#ffffff", "#c8c8c8"
VIOLATION = "#c8007a"  # magenta: apart from every agent colour, the slow red and the charging yellow
CHANGE = "#009e9e"  # teal: a what-if's or a minimal change's change of the floor
FAULTS = {"non_edge": Drawing.EDGE, "start": Drawing.CELL, "charge_off_station": Drawing.CELL}
"""What the plan checker alone finds that has a place on the floor (a foil plan's, a what-if's
current plan's): a step along no edge of that mode, a plan off its start, a charge off a station."""
DRAWN = frozenset(CONSTRAINT) | frozenset(FAULTS)
"""The violations a picture can mark: each constraint's has a place on the floor (the plan
checker's other findings, such as a plan beyond the horizon, have none)."""
COMPACT = 2500
"""Above this many cells a floor is drawn as a few paths (obstacle runs, grid lines) instead of a
rectangle and a number per cell: a warehouse's 40,000 cells would be 80,000 elements."""
HALO = 2.5  # the white outline behind every label
LABEL = 8  # time labels' font size


def agent_colour(instance: Instance, agent: Name, focus: Focus | None = None) -> str:
    return (focus or everyone(instance)).colour(agent)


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

    def __init__(
        self,
        root: ET.Element,
        instance: Instance,
        layout: Layout,
        x: float,
        y: float,
        caption: str,
        focus: Focus | None = None,
        crop: Crop | None = None,
    ):
        self.instance, self.layout, self.x, self.y = instance, layout, x, y
        self.focus, self.crop = focus or everyone(instance), crop
        self.group = add(root, "g", class_="panel", transform=f"translate({x},{y})")
        add(self.group, "text", caption, x=0, y=16, font_size=14, font_weight="bold", fill="#222")
        self.body = add(self.group, "g", transform=f"translate(0,{TITLE})")
        if crop is not None:
            width, height = crop.width * CELL, crop.height * CELL
            clip = f"crop-{id(self)}"
            defs = add(self.body, "defs")
            add(add(defs, "clipPath", id=clip), "rect", x=0, y=0, width=width, height=height)
            self.body = add(self.body, "g", clip_path=f"url(#{clip})")
        strong = [a for a in instance.agent_ids if self.focus.strong(a)]
        spread = min(3.0, 18.0 / max(len(strong), 1))  # paths side by side, at most 9 px off the centre
        self.offset = {a: 0.0 for a in instance.agent_ids}
        self.offset.update({a: (i - (len(strong) - 1) / 2) * spread for i, a in enumerate(strong)})
        self.labels = Placer()
        self.thin = 1.0  # how much wider lines out of focus are drawn (a picture shown much smaller)
        self._top = ET.Element("g", {"class": "labels"})  # every label, drawn last (finish)
        self._wanted: list[tuple] = []

    @staticmethod
    def size(layout: Layout, crop: Crop | None = None) -> tuple[float, float]:
        width, height = (crop.width, crop.height) if crop is not None else (layout.width, layout.height)
        return width * CELL, height * CELL + TITLE

    def centre(self, v: Name) -> Point:
        """Where vertex ``v`` is, in the panel's own pixels."""
        x, y = self.layout.points[v]
        if self.crop is not None:
            x, y = x - self.crop.x0, y - self.crop.y0
        return x * CELL + CELL / 2, y * CELL + CELL / 2

    def visible(self, v: Name) -> bool:
        return self.crop is None or self.crop.holds(*self.layout.points[v])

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

    def label(
        self, x: float, y: float, text: str, fill: str, size: float = LABEL, priority: float = 2, centred=False, **attrs
    ) -> None:
        """A label near (x, y), placed when the panel is finished: the most important first, each
        where no other is, or left out where there is no room."""
        self._wanted.append((priority, len(self._wanted), x, y, text, fill, size, centred, attrs))

    def _place_labels(self) -> None:
        for _, _, x, y, text, fill, size, centred, attrs in sorted(self._wanted, key=lambda w: w[:2]):
            offsets = Placer.CENTRED if centred else Placer.OFFSETS
            spot = self.labels.place(x, y, text, size, HALO, offsets)
            if spot is None:
                continue
            lx, ly, anchor = spot
            add(
                self._top,
                "text",
                text,
                x=lx,
                y=ly,
                font_size=size,
                font_weight="bold",
                fill=fill,
                text_anchor=None if anchor == "start" else anchor,
                stroke="#fff",
                stroke_width=HALO,
                paint_order="stroke",
                **attrs,
            )
        self._wanted.clear()

    def fixed_text(self, parent: ET.Element, text: str, x: float, y: float, size: float, **attrs) -> None:
        """Text at a place of its own (a cell's number, a robot's): other labels keep off it."""
        anchor = str(attrs.get("text_anchor", "start"))
        self.labels.take(text_box(x, y, text, size, anchor, float(str(attrs.get("stroke_width", 0)))))
        add(parent, "text", text, x=x, y=y, font_size=size, **attrs)

    def finish(self) -> None:
        """Place the labels, above everything else."""
        self._place_labels()
        self.body.append(self._top)

    # ---- the floor ---------------------------------------------------------------------

    def floor(self) -> None:
        inst, grid = self.instance, self.layout.grid
        g = add(self.body, "g", class_="floor")
        shown = [v for v in inst.vertices if self.visible(v)]
        if grid and len(shown) > COMPACT:
            self._compact_floor(g, shown)
        else:
            self._cells(g, shown)
        for a, b in sorted({tuple(sorted((e.src, e.dst), key=str)) for e in inst.edges if e.slow and e.src != e.dst}):
            if self.visible(a) or self.visible(b):
                (x0, y0), (x1, y1) = self.centre(a), self.centre(b)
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

    def _cells(self, g: ET.Element, shown: list[Name]) -> None:
        inst, grid = self.instance, self.layout.grid
        if not grid:
            pairs = {frozenset((e.src, e.dst)) for e in inst.edges if e.src != e.dst}
            for pair in sorted(pairs, key=lambda p: sorted(map(str, p))):
                (x0, y0), (x1, y1) = (self.centre(v) for v in sorted(pair, key=str))
                add(g, "line", x1=x0, y1=y0, x2=x1, y2=y1, stroke=GRID_LINE, stroke_width=2)
        for v in shown:
            kind, fill = (
                ("obstacle", OBSTACLE)
                if v in inst.obstacles
                else ("charging", CHARGING)
                if v in inst.charging
                else ("free", FREE)
            )
            x, y = self.centre(v)
            number: dict[str, object]  # where the vertex's number goes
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
                number = dict(x=x - CELL / 2 + 3, y=y - CELL / 2 + 10)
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
                number = dict(x=x, y=y + CELL * 0.3 + 9, text_anchor="middle")
            fill_text = "#aaa" if kind == "obstacle" else "#777"
            self.fixed_text(
                g, str(v), float(str(number.pop("x"))), float(str(number.pop("y"))), 8, fill=fill_text, **number
            )

    def _compact_floor(self, g: ET.Element, shown: list[Name]) -> None:
        """A large grid as one white rectangle, the grid lines as one path, the obstacles as one
        path of row runs and the stations as rectangles."""
        cols, rows = (self.crop.width, self.crop.height) if self.crop else (self.layout.width, self.layout.height)
        add(g, "rect", class_="free", x=0, y=0, width=cols * CELL, height=rows * CELL, fill=FREE)
        lines = [f"M{c * CELL} 0V{rows * CELL}" for c in range(cols + 1)]
        lines += [f"M0 {r * CELL}H{cols * CELL}" for r in range(rows + 1)]
        add(g, "path", class_="grid", d="".join(lines), stroke=GRID_LINE, stroke_width=1, fill="none")
        blocked = sorted((self.centre(v)[1], self.centre(v)[0]) for v in shown if v in self.instance.obstacles)
        runs: list[list[float]] = []  # [y, x first, x last]
        for y, x in blocked:
            if runs and runs[-1][0] == y and runs[-1][2] == x - CELL:
                runs[-1][2] = x
            else:
                runs.append([y, x, x])
        d = "".join(
            f"M{x0 - CELL / 2 + 1:g} {y - CELL / 2 + 1:g}h{x1 - x0 + CELL - 2:g}v{CELL - 2}h{-(x1 - x0 + CELL - 2):g}z"
            for y, x0, x1 in runs
        )
        add(g, "path", class_="obstacles", d=d or "M0 0", fill=OBSTACLE)
        for v in shown:
            if v in self.instance.charging:
                x, y = self.centre(v)
                add(g, "rect", class_="charging", data_vertex=v, x=x - CELL / 2 + 1, y=y - CELL / 2 + 1,
                    width=CELL - 2, height=CELL - 2, fill=CHARGING)  # fmt: skip

    def agents(self) -> None:
        """Waypoints as stars in the agent's colour, starts as numbered discs, goals as squares;
        an agent out of focus only as a small grey disc where it starts."""
        g = add(self.body, "g", class_="agents")
        strong = [a for a in self.instance.agents if self.focus.strong(a.id)]
        shared = Counter(w for a in strong for w in a.waypoints)
        for a in self.instance.agents:
            if not self.focus.strong(a.id) and self.visible(a.start):
                x, y = self.centre(a.start)
                add(g, "circle", class_="start faint", data_agent=a.id, cx=x, cy=y, r=4, fill=FAINT, fill_opacity=0.7)
        for a in strong:
            colour, dx = self.focus.colour(a.id), self.offset[a.id]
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
            size = 10 if len(str(a.id)) < 3 else 7
            self.fixed_text(
                g, str(a.id), x, y + 3.5, size, font_weight="bold", fill="#fff", text_anchor="middle", class_="agent-id"
            )

    # ---- a plan --------------------------------------------------------------------------

    def plan(self, plan: Plan, marks: tuple[tuple[Name, int], ...] = (), highlight: bool = False) -> None:
        """Each agent's path as a line, waits ringed, charges as bolts; the agents in focus with
        their time labels where they say something (the start, the arrival, waits, the asked
        step, the steps that differ), with ``highlight`` the ``marks`` (steps that differ)
        haloed; the others as faint grey lines."""
        marked = set(marks) if highlight else set()
        telling = set(marks) | set(self.focus.steps)
        floor = plan.occupancy(self.instance)
        for p in plan:
            if not self.focus.strong(p.agent):
                self._faint_plan(p)
        asked_last = sorted((p for p in plan if self.focus.strong(p.agent)), key=lambda p: p.agent == self.focus.asked)
        for p in asked_last:  # the asked agent on top
            if self.focus.strong(p.agent):
                self._agent_plan(p, list(plan.waits(p.agent)), marked, telling)
                if len(floor[p.agent]) > len(p.path):
                    self._stays(p, plan.makespan)

    def _faint_plan(self, p: AgentPlan) -> None:
        """An agent out of focus: a grey line; one whose path changed too, a thin line in its colour."""
        changed = p.agent in self.focus.changed
        pts = [self.position(p.path, t) for t in range(len(p.path))]
        add(
            self.body,
            "polyline",
            class_="agent-path changed" if changed else "agent-path faint",
            data_agent=p.agent,
            points=points(pts),
            fill="none",
            stroke=self.focus.colour(p.agent),
            stroke_width=(1.8 if changed else 1.5) * self.thin,
            stroke_opacity=0.7 if changed else 0.4,
            stroke_linejoin="round",
        )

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
            fill=self.focus.colour(p.agent),
            stroke="#fff",
            stroke_width=1,
        )
        add(mark, "title", f"agent {p.agent} stays on {p.path[-1]} from step {p.length + 1} to {until}")

    def _told(self, p: AgentPlan, waits: list[tuple[int, Name]], telling: set) -> set[int]:
        """The steps whose time a label says: the start, the arrival, every wait, the asked
        step, and of the steps that differ the first and last of each run and every fifth."""
        told = {0, p.length}
        for t, _ in waits:
            told.update((t, t + 1))
        if self.focus.time is not None and p.agent == self.focus.asked:
            told.add(self.focus.time)
        differ = sorted(t for a, t in telling if a == p.agent)
        for i, t in enumerate(differ):
            first = i == 0 or differ[i - 1] != t - 1
            last = i == len(differ) - 1 or differ[i + 1] != t + 1
            if first or last or t % 5 == 0:
                told.add(t)
        return {t for t in told if 0 <= t <= p.length}

    def _agent_plan(self, p: AgentPlan, waits: list[tuple[int, Name]], marked: set, telling: set) -> None:
        colour, d = self.focus.colour(p.agent), self.offset[p.agent]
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
            stroke_width=(4.5 if p.agent == self.focus.asked else 3) * self.thin,
            stroke_opacity=1 if p.agent == self.focus.asked else 0.9,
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
        told = self._told(p, waits, telling)
        by_point: dict[Point, list[int]] = {}
        for t, pt in enumerate(pts):
            by_point.setdefault(pt, []).append(t)
        for (x, y), times in sorted(by_point.items(), key=lambda it: it[1][0]):
            if told.intersection(times):
                rank = 2 + self.focus.agents.index(p.agent) / 1000 if p.agent in self.focus.agents else 3
                self.label(x, y, _runs(times), colour, priority=rank, class_="time", data_agent=p.agent)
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

    # ---- what the question asks about ------------------------------------------------------

    def asked(self, plan: Plan | None = None) -> None:
        """The place (a dashed frame on a yellow wash), the edge (an arrow) and the step asked
        about (a ring where the asked agent is then), with one label saying which."""
        f = self.focus
        if f.place is None and f.time is None:
            return
        g = add(self.body, "g", class_="asked", data_place=f.place, data_to=f.to, data_time=f.time)
        anchor: Point | None = None
        if f.place is not None and f.place in self.layout.points:
            x, y = self.centre(f.place)
            add(g, "rect", x=x - CELL / 2 + 2, y=y - CELL / 2 + 2, width=CELL - 4, height=CELL - 4,
                fill="#ffe600", fill_opacity=0.35, stroke=ASKED, stroke_width=2.5, stroke_dasharray="6 3")  # fmt: skip
            anchor = (x, y - CELL / 2)
            if f.to is not None and f.to in self.layout.points:
                (x0, y0), (x1, y1) = (x, y), self.centre(f.to)
                length = math.hypot(x1 - x0, y1 - y0) or 1
                ux, uy = (x1 - x0) / length, (y1 - y0) / length
                tip = (x1 - ux * 12, y1 - uy * 12)
                add(g, "line", x1=x0 + ux * 10, y1=y0 + uy * 10, x2=tip[0], y2=tip[1], stroke=ASKED, stroke_width=3)
                head = [tip, (tip[0] - ux * 9 - uy * 6, tip[1] - uy * 9 + ux * 6),
                        (tip[0] - ux * 9 + uy * 6, tip[1] - uy * 9 - ux * 6)]  # fmt: skip
                add(g, "polygon", points=points(head), fill=ASKED)
        if f.time is not None and plan is not None and f.asked is not None:
            at = next((p for p in plan if p.agent == f.asked), None)
            if at is not None and f.time < len(at.path):
                x, y = self.position(at.path, f.time)
                d = self.offset.get(f.asked, 0.0)
                add(g, "circle", class_="asked-step", cx=x + d, cy=y + d, r=13, fill="none", stroke=ASKED,
                    stroke_width=2, stroke_dasharray="3 2")  # fmt: skip
                anchor = anchor or (x, y - 13)
        if anchor is not None and f.label:
            self.label(
                anchor[0], anchor[1] - 4, f.label, ASKED, size=10, priority=0, centred=True, class_="asked-label"
            )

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
        self.label(
            x, max(y, 9), text, VIOLATION, size=10, priority=1, centred=True,
            class_="violation-label", data_constraint=v.constraint,
        )  # fmt: skip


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
