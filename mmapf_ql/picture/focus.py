"""What a picture of an answer is about, so that a real floor stays legible: the agents that
matter (the agent asked about, every agent whose path differs in the alternative, every agent in
a violation) at full strength and the others faint; the place, edge or time asked about; the
region those paths use (the crop); and labels placed where no other label is.

Text boxes are measured with DejaVu Sans Bold's advance widths (the pictures' first font, and
the widest of the three they name), so two labels this module keeps apart never overlap on
screen; tests/test_focus.py computes the same boxes from the SVG and checks them."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from mmapf_ql.model import INTRANSIT, Instance, Name, Plan, Violation

FOCUS_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22")
CHANGED_COLOURS = ("#6b8fb3", "#c49a6c", "#7fa37f", "#a48bb8", "#b07c7c", "#7fb3b3")  # muted: changed, not asked
FAINT = "#9a9a9a"
MOST = 5
"""At most this many agents at full strength: the asked agent, those of the violations, and of
the agents whose path differs those whose changes come nearest the asked agent. The other
changed agents are thin coloured lines (docs/decisions.md)."""
ASKED = "#111111"

# DejaVu Sans Bold advance widths, hundredths of an em, for ASCII 32-126 (from DejaVuSans-Bold.ttf)
_EMS = (
    "35 46 53 84 70 101 88 31 46 46 53 84 38 42 38 37 70 70 70 70 70 70 70 70 70 70 40 40 84 "
    "84 84 59 100 78 77 74 84 69 69 83 84 38 38 78 64 100 84 86 74 86 78 73 69 82 78 111 78 73 "
    "73 46 37 46 84 51 51 68 72 60 72 68 44 72 72 35 35 67 35 105 72 69 72 72 50 60 48 72 66 "
    "93 65 66 59 72 37 72 84 "
)
_WIDTHS = {chr(32 + i): int(w) / 100 for i, w in enumerate(_EMS.split())}

Box = tuple[float, float, float, float]  # left, top, right, bottom


def text_width(text: str, size: float) -> float:
    return sum(_WIDTHS.get(c, 1.11) for c in text) * size


def text_box(x: float, y: float, text: str, size: float, anchor: str = "start", halo: float = 0.0) -> Box:
    """Where ``text`` drawn at (x, y) (its baseline) lies, with its halo (a stroke of that width)."""
    width = text_width(text, size)
    left = x - width / 2 if anchor == "middle" else x - width if anchor == "end" else x
    pad = halo / 2 + 0.5
    return left - pad, y - 0.8 * size - pad, left + width + pad, y + 0.25 * size + pad


def overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


class Placer:
    """Labels that never overlap: each goes to the first free spot around its point, or not at
    all (a step's time is also on its neighbours', so a dropped label loses little)."""

    OFFSETS = ((5, -5), (5, 11), (-5, -5), (-5, 11), (0, -9), (0, 16), (12, 3), (-12, 3))

    def __init__(self) -> None:
        self.boxes: list[Box] = []
        self._grid: dict[tuple[int, int], list[Box]] = {}

    def _cells(self, box: Box) -> Iterable[tuple[int, int]]:
        for gx in range(int(box[0] // 40), int(box[2] // 40) + 1):
            for gy in range(int(box[1] // 40), int(box[3] // 40) + 1):
                yield gx, gy

    def free(self, box: Box) -> bool:
        return not any(overlap(box, other) for cell in self._cells(box) for other in self._grid.get(cell, ()))

    def take(self, box: Box) -> None:
        self.boxes.append(box)
        for cell in self._cells(box):
            self._grid.setdefault(cell, []).append(box)

    CENTRED = ((0, 0), (0, -12), (0, 12), (0, -24), (0, 24))

    def place(
        self, x: float, y: float, text: str, size: float, halo: float, offsets: tuple = OFFSETS
    ) -> tuple[float, float, str] | None:
        """(x, y, anchor) of a free spot near (x, y), taken; None when every spot is taken."""
        for dx, dy in offsets:
            anchor = "start" if dx > 0 else "end" if dx < 0 else "middle"
            box = text_box(x + dx, y + dy, text, size, anchor, halo)
            if self.free(box):
                self.take(box)
                return x + dx, y + dy, anchor
        return None


@dataclass(frozen=True)
class Focus:
    """The agents drawn at full strength, in order (the asked agent first: it gets the first
    colour), and what the question names."""

    agents: tuple[Name, ...]
    asked: Name | None = None
    changed: tuple[Name, ...] = ()  # agents whose path differs too, drawn thin, without labels
    place: Name | None = None
    to: Name | None = None
    time: int | None = None
    steps: frozenset[tuple[Name, int]] = field(default_factory=frozenset)  # differing (agent, T)
    palette: tuple[Name, ...] = ()  # whose index picks an agent's colour (default: ``agents``)

    def strong(self, agent: Name) -> bool:
        return agent in self.agents

    def colour(self, agent: Name) -> str:
        if agent in self.agents:
            order = self.palette or self.agents
            return FOCUS_COLOURS[order.index(agent) % len(FOCUS_COLOURS)]
        if agent in self.changed:
            return CHANGED_COLOURS[self.changed.index(agent) % len(CHANGED_COLOURS)]
        return FAINT

    @property
    def label(self) -> str:
        """What the mark on the floor says: the place (or edge) and the step asked about."""
        where = f"{self.place}→{self.to}" if self.to is not None else "" if self.place is None else str(self.place)
        when = "" if self.time is None else f"step {self.time}"
        return "asked: " + " at ".join(part for part in (where, when) if part) if where or when else ""


def everyone(instance: Instance) -> Focus:
    """No question: every agent at full strength, in the instance's order."""
    return Focus(instance.agent_ids)


def focus_on(instance: Instance, agents: tuple[Name, ...]) -> Focus:
    """These agents at full strength (``render --focus``), the first as the one asked about."""
    return Focus(tuple(dict.fromkeys(agents)), agents[0], palette=_palette(instance))


def _palette(instance: Instance) -> tuple[Name, ...]:
    """Up to as many agents as colours, each keeps its colour from one picture to the next; on a
    larger floor the colours go to the agents in focus, so that no two of them share one."""
    return instance.agent_ids if len(instance.agents) <= len(FOCUS_COLOURS) else ()


def answer_focus(instance: Instance, answer) -> Focus:
    """The asked agent, the agents of every violation, and the agents whose path differs in the
    alternative (or in the plan that shows an instance solvable), those whose changes come
    nearest the asked agent first: the first ``MOST`` at full strength, the others thin."""
    from mmapf_ql.engine.narrate import differences
    from mmapf_ql.query import parse_query

    try:
        query = parse_query(answer.query)
    except Exception:  # a record's sentence is canonical; should it not parse, focus on no question
        query = None
    asked = query.agent if query is not None and query.agent in instance.agent_ids else None
    first: list[Name] = [asked] if asked is not None else []
    for cf in answer.counterfactuals:
        for v in cf.violations:
            first += [a for a in v.agents if a in instance.agent_ids]
    steps: set[tuple[Name, int]] = set()
    changed: dict[Name, float] = {}
    for plan in (answer.alternative.plan if answer.alternative else None, answer.solution):
        if plan is None or answer.current is None:
            continue
        found = differences(plan, answer.current)
        steps.update(found)
        for agent, t in found:
            if agent in instance.agent_ids:
                changed[agent] = min(changed.get(agent, float("inf")), _nearness(instance, plan, agent, t, asked))
    order = list(dict.fromkeys(first))
    rest = sorted((a for a in changed if a not in order), key=lambda a: (changed[a], instance.agent_ids.index(a)))
    room = max(MOST - len(order), 0)
    agents, thin = tuple(order + rest[:room]), tuple(rest[room:])
    if not agents:
        return everyone(instance)
    if query is None:
        return Focus(agents, changed=thin, steps=frozenset(steps), palette=_palette(instance))
    if query.kind.change:  # a what-if's place is marked as its change (draw_changes), not as asked
        return Focus(agents, asked, thin, steps=frozenset(steps), palette=_palette(instance))
    return Focus(agents, asked, thin, query.place, query.to, query.time, frozenset(steps), _palette(instance))


def _nearness(instance: Instance, plan: Plan, agent: Name, t: int, asked: Name | None) -> float:
    """How far from the asked agent an agent's changed step ``t`` is (grid cells apart at that
    step; without a grid or an asked agent, the step itself: early changes first)."""
    if asked is None or instance.grid is None or asked == agent:
        return t if asked != agent else -1
    mine, theirs = plan.of(agent).path, plan.of(asked).path
    here, there = mine[min(t, len(mine) - 1)], theirs[min(t, len(theirs) - 1)]
    if not isinstance(here, int) or not isinstance(there, int):
        return float(t)
    (r0, c0), (r1, c1) = instance.grid.coords(here), instance.grid.coords(there)
    return abs(r0 - r1) + abs(c0 - c1) + t / 10_000


@dataclass(frozen=True)
class Crop:
    """The cells drawn, in cell units of the layout: columns x0 .. x0 + width - 1, rows likewise."""

    x0: int
    y0: int
    width: int
    height: int

    def holds(self, x: float, y: float) -> bool:
        return self.x0 <= x < self.x0 + self.width and self.y0 <= y < self.y0 + self.height


def crop_for(
    layout, instance: Instance, plans: Iterable[Plan], focus: Focus, violations: Iterable[Violation] = (), pad: int = 2
) -> Crop | None:
    """The region the answer is about, ``pad`` cells around it: where the asked agent goes at the
    steps that differ (in every plan shown; without an asked agent, every agent in focus), where
    the violations are and the asked place; where none of these is, the whole paths of the
    agents in focus. Another agent's changes far from there are the solver's choice among equal
    plans, not the answer: its path runs out of the panels and shows on the overview. None where
    the region is most of the floor anyway, or the floor is not a grid."""
    if not layout.grid or (focus.asked is None and focus.place is None and len(focus.agents) == len(instance.agents)):
        return None
    plans = list(plans)
    used: set[Name] = set()
    centre = {focus.asked} if focus.asked is not None else set(focus.agents)  # whose changes the crop holds
    for plan in plans:
        for p in plan:
            if p.agent in centre:
                used.update(p.path[t] for a, t in focus.steps if a == p.agent and 0 <= t < len(p.path))
    for v in violations:
        used.update(x for x in (v.location, v.to) if x is not None)
    used.update(x for x in (focus.place, focus.to) if x is not None)
    if not used - {focus.place, focus.to}:  # nothing differs, nothing breaks: the paths themselves
        for plan in plans:
            used.update(v for p in plan if focus.strong(p.agent) for v in p.path)
        for a in instance.agents:
            if focus.strong(a.id):
                used.update((a.start, a.goal, *a.waypoints))
    points = [layout.points[v] for v in used if v != INTRANSIT and v in layout.points]
    if not points:
        return None
    xs, ys = [int(x) for x, _ in points], [int(y) for _, y in points]
    x0, x1 = max(min(xs) - pad, 0), min(max(xs) + pad, layout.width - 1)
    y0, y1 = max(min(ys) - pad, 0), min(max(ys) + pad, layout.height - 1)
    x0, x1 = _at_least(x0, x1, 10, layout.width)
    y0, y1 = _at_least(y0, y1, 10, layout.height)
    width, height = x1 - x0 + 1, y1 - y0 + 1
    if width * height > 0.7 * layout.width * layout.height:
        return None
    return Crop(x0, y0, width, height)


def _at_least(low: int, high: int, size: int, limit: int) -> tuple[int, int]:
    """Widen [low, high] to ``size`` cells where the floor has them."""
    while high - low + 1 < min(size, limit):
        if low > 0:
            low -= 1
        if high - low + 1 < min(size, limit) and high < limit - 1:
            high += 1
    return low, high
