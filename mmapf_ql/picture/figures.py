"""Whole pictures: a floor with a plan (``render``), and an answer as panels side by side: the
current plan beside the alternative (differences haloed), or beside each counterfactual with its
violations drawn where and when they happen. An answer's picture is focused (picture/focus.py):
the agents that matter at full strength, the asked place marked, and on a large floor only the
region their paths use, with the whole floor as a small overview beside it."""

from __future__ import annotations

from dataclasses import dataclass, field

from mmapf_ql.engine.answer import Answer
from mmapf_ql.engine.narrate import shown_plans
from mmapf_ql.model import STAY, Instance, Name, Plan, Violation
from mmapf_ql.picture.draw import OBSTACLE, Panel, draw_changes
from mmapf_ql.picture.focus import ASKED, FAINT, Crop, Focus, answer_focus, crop_for, everyone, text_width
from mmapf_ql.picture.layout import Layout, Point, layout_of
from mmapf_ql.picture.svg import add, document, to_string

MARGIN, GAP, HEADER, LEGEND = 16, 32, 26, 40
OVERVIEW = 220  # the overview's longest side, pixels
CAPTION_CHAR, LEGEND_WIDTH = 8.6, 640  # pixels per caption character (bold 14 px), the legend's width


@dataclass(frozen=True)
class PanelSpec:
    caption: str
    plan: Plan | None = None
    marks: tuple[tuple[Name, int], ...] = ()
    highlight: bool = False  # halo the marks (differences from the current plan)
    violations: tuple[Violation, ...] = ()
    note: str = ""  # said under the caption when there is no plan to draw
    floor: Instance | None = None  # the floor this panel shows, if not the figure's (a minimal change's)
    changes: tuple[dict, ...] = ()  # changes of the floor to mark (a what-if's, a minimal change's)


@dataclass
class Figure:
    instance: Instance
    layout: Layout
    panels: list[Panel] = field(default_factory=list)
    svg: str = ""

    def where(self, panel: int, vertex: Name) -> Point:
        """The pixel centre of ``vertex`` in panel number ``panel`` (tests look there)."""
        return self.panels[panel].absolute(vertex)


def figure(instance: Instance, specs: list[PanelSpec], heading: str = "", focus: Focus | None = None) -> Figure:
    layout = layout_of(instance)
    focus = focus or everyone(instance)
    crop = crop_for(
        layout,
        instance,
        [spec.plan for spec in specs if spec.plan is not None],
        focus,
        [v for spec in specs for v in spec.violations],
    )
    floor_w, height = Panel.size(layout, crop)
    width = max(floor_w, max(len(spec.caption) for spec in specs) * CAPTION_CHAR)  # captions fit
    columns = min(len(specs), 2 if width > 700 else 3)
    rows = -(-len(specs) // columns)
    top = MARGIN + (HEADER if heading else 0)
    scale = min(OVERVIEW / max(layout.width, layout.height), 8.0)
    overview_w = layout.width * scale + GAP if crop is not None else 0
    panels_h = rows * height + (rows - 1) * GAP
    legend_w = text_width(_key(instance, focus), 10) + 2 * MARGIN
    total_w = max(MARGIN * 2 + columns * width + (columns - 1) * GAP + overview_w, LEGEND_WIDTH, legend_w)
    total_h = top + max(panels_h, layout.height * scale + 40 if crop is not None else 0) + LEGEND + MARGIN
    root = document(total_w, total_h)
    add(root, "rect", x=0, y=0, width=total_w, height=total_h, fill="#fafafa")
    if heading:
        add(root, "text", heading, x=MARGIN, y=MARGIN + 14, font_size=15, fill="#222")
    fig = Figure(instance, layout)
    for i, spec in enumerate(specs):
        x = MARGIN + (i % columns) * (width + GAP)
        y = top + (i // columns) * (height + GAP)
        panel = Panel(root, spec.floor or instance, layout, x, y, spec.caption, focus, crop)
        panel.floor()
        draw_changes(panel, list(spec.changes))
        if spec.plan is not None:
            panel.plan(spec.plan, spec.marks, spec.highlight)
        panel.agents()
        panel.asked(spec.plan)
        panel.violations(spec.violations)
        if spec.note:
            add(panel.group, "text", spec.note, x=0, y=height + 12, font_size=11, fill="#555")
        panel.finish()
        fig.panels.append(panel)
    if crop is not None:
        shown = next((spec.plan for spec in reversed(specs) if spec.plan is not None), None)
        at = MARGIN + columns * width + (columns - 1) * GAP + GAP
        _overview(root, instance, layout, focus, crop, shown, (at, top), scale)
    _legend(root, instance, focus, MARGIN, total_h - MARGIN - LEGEND + 18)
    fig.svg = to_string(root)
    return fig


def _overview(
    root, instance: Instance, layout: Layout, focus: Focus, crop: Crop, plan: Plan | None, at: Point, s: float
) -> None:
    """The whole floor, small: its obstacles, the paths in focus, and a frame round the part the
    panels draw."""
    g = add(root, "g", class_="overview", transform=f"translate({at[0]:.1f},{at[1]:.1f})")
    add(g, "text", "The whole floor", x=0, y=16, font_size=12, font_weight="bold", fill="#555")
    body = add(g, "g", transform="translate(0,24)")
    add(body, "rect", x=0, y=0, width=layout.width * s, height=layout.height * s, fill="#fff", stroke="#ccc")
    d = "".join(
        f"M{a * s:.1f} {cy * s:.1f}h{(b - a + 1) * s:.1f}v{s:.1f}h{-(b - a + 1) * s:.1f}z"
        for cy, a, b in layout.row_runs(instance.obstacles)
    )
    add(body, "path", d=d or "M0 0", fill=OBSTACLE, fill_opacity=0.45)
    for p in plan or ():
        if focus.strong(p.agent):
            pts = [layout.points[v] for v in p.path if v in layout.points]
            line = " ".join(f"{(px + 0.5) * s:.1f},{(py + 0.5) * s:.1f}" for px, py in pts)
            add(body, "polyline", points=line, fill="none", stroke=focus.colour(p.agent), stroke_width=1.5)
    add(
        body,
        "rect",
        class_="crop",
        x=crop.x0 * s,
        y=crop.y0 * s,
        width=crop.width * s,
        height=crop.height * s,
        fill="none",
        stroke=ASKED,
        stroke_width=1.5,
        stroke_dasharray="4 2",
    )


def _key(instance: Instance, focus: Focus) -> str:
    stays = " · small square: stays on its goal" if instance.at_goal == STAY else ""
    asked = " · yellow frame: what the question names" if focus.label else ""
    return (
        "disc: start · dashed square: goal · star: waypoint · dotted ring: wait · bolt: charge · "
        "red band: slow edge" + stays + asked
    )


def _legend(root, instance: Instance, focus: Focus, x: float, y: float) -> None:
    g = add(root, "g", class_="legend", font_size=11, fill="#333")
    add(g, "text", _key(instance, focus), x=x, y=y + 16, font_size=10, fill="#555")
    for agent in focus.agents:
        add(g, "circle", cx=x + 6, cy=y - 4, r=6, fill=focus.colour(agent))
        add(g, "text", f"agent {agent}", x=x + 16, y=y)
        x += 80
    if focus.changed:
        add(g, "line", x1=x, y1=y - 4, x2=x + 14, y2=y - 4, stroke=focus.colour(focus.changed[0]), stroke_width=2)
        text = f"{len(focus.changed)} more agent{'s' if len(focus.changed) > 1 else ''} whose path changes"
        add(g, "text", text, x=x + 20, y=y, fill="#555")
        x += 20 + text_width(text, 11) + 16
    others = len(instance.agents) - len(focus.agents) - len(focus.changed)
    if others:
        add(g, "line", x1=x, y1=y - 4, x2=x + 14, y2=y - 4, stroke=FAINT, stroke_width=2)
        add(g, "text", f"{others} other agent{'s' if others > 1 else ''}, out of focus", x=x + 20, y=y, fill="#777")


def plan_svg(
    instance: Instance,
    plan: Plan | None = None,
    title: str | None = None,
    violations: tuple[Violation, ...] = (),
    focus: Focus | None = None,
) -> Figure:
    """The floor, and a plan over it with whatever it breaks marked (``focus``: only those
    agents at full strength, and on a large floor only their region)."""
    caption = title or (instance.name or "instance") + (
        f": sum of costs {plan.cost.sum_of_costs}, makespan {plan.makespan}" if plan else ""
    )
    return figure(instance, [PanelSpec(caption, plan, violations=violations)], focus=focus)


def answer_svg(instance: Instance, answer: Answer) -> Figure:
    """The current plan first (when there is one), then every plan the answer shows. A what-if's
    panels show the changed floor (``instance``, the session's after it) with the change marked,
    the current plan there with what it breaks; a minimal change's plan is drawn on the floor
    with its changes made and marked; a foil plan stands beside the current one."""
    specs = []
    marked = (answer.change,) if answer.change is not None else ()
    broken = answer.change is not None and any(
        c.program == "current-plan" and c.violations for c in answer.counterfactuals
    )
    if answer.current is not None and not broken:  # a what-if's broken current plan is drawn with what it breaks
        specs.append(PanelSpec("Current plan", answer.current, changes=marked))
    changed = _changed_floor(instance, answer)
    plans = shown_plans(answer)
    if answer.change is not None:  # a what-if: the current plan on the changed floor first, then the new one
        plans.sort(key=lambda s: s.plan is (answer.alternative.plan if answer.alternative else None))
    for shown in plans:
        alternative = answer.alternative is not None and shown.plan is answer.alternative.plan
        specs.append(
            PanelSpec(
                shown.caption,
                shown.plan,
                shown.marks,
                highlight=not shown.violations,
                violations=shown.violations,
                floor=changed if alternative and changed is not None else None,
                changes=marked + (tuple(answer.changes or ()) if alternative else ()),
            )
        )
    for cf in answer.counterfactuals:
        if cf.plan is None:
            specs.append(
                PanelSpec(f"Counterfactual ({cf.program})", note="no plan, even with these constraints relaxed")
            )
    if not specs:
        specs.append(PanelSpec("The floor", changes=marked))
    heading = f"{answer.query}: {answer.outcome}" + (
        f" ({answer.alternative.comparison})" if answer.alternative else ""
    )
    return figure(instance, specs, heading, answer_focus(instance, answer))


def _changed_floor(instance: Instance, answer: Answer) -> Instance | None:
    """A minimal change's floor: ``instance`` with the answer's changes made (None: no changes)."""
    if not answer.changes:
        return None
    from mmapf_ql.engine.whatif import apply  # the picture draws what the engine changes
    from mmapf_ql.query import parse_query

    for change in answer.changes:
        instance = apply(instance, parse_query(change["text"]))
    return instance
