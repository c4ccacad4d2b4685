"""Whole pictures: a floor with a plan (``render``), and an answer as panels side by side: the
current plan beside the alternative (differences haloed), or beside each counterfactual with its
violations drawn where and when they happen."""

from __future__ import annotations

from dataclasses import dataclass, field

from mmapf_ql.engine.answer import Answer
from mmapf_ql.engine.narrate import shown_plans
from mmapf_ql.model import STAY, Instance, Name, Plan, Violation
from mmapf_ql.picture.draw import Panel, agent_colour, draw_changes
from mmapf_ql.picture.layout import Layout, Point, layout_of
from mmapf_ql.picture.svg import add, document, to_string

MARGIN, GAP, HEADER, LEGEND = 16, 32, 26, 40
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


def figure(instance: Instance, specs: list[PanelSpec], heading: str = "") -> Figure:
    layout = layout_of(instance)
    floor_w, height = Panel.size(layout)
    width = max(floor_w, max(len(spec.caption) for spec in specs) * CAPTION_CHAR)  # captions fit
    columns = min(len(specs), 2 if width > 700 else 3)
    rows = -(-len(specs) // columns)
    top = MARGIN + (HEADER if heading else 0)
    total_w = max(MARGIN * 2 + columns * width + (columns - 1) * GAP, LEGEND_WIDTH)
    total_h = top + rows * height + (rows - 1) * GAP + LEGEND + MARGIN
    root = document(total_w, total_h)
    add(root, "rect", x=0, y=0, width=total_w, height=total_h, fill="#fafafa")
    if heading:
        add(root, "text", heading, x=MARGIN, y=MARGIN + 14, font_size=15, fill="#222")
    fig = Figure(instance, layout)
    for i, spec in enumerate(specs):
        x = MARGIN + (i % columns) * (width + GAP)
        y = top + (i // columns) * (height + GAP)
        panel = Panel(root, spec.floor or instance, layout, x, y, spec.caption)
        panel.floor()
        draw_changes(panel, list(spec.changes))
        if spec.plan is not None:
            panel.plan(spec.plan, spec.marks, spec.highlight)
        panel.agents()
        panel.violations(spec.violations)
        if spec.note:
            add(panel.group, "text", spec.note, x=0, y=height + 12, font_size=11, fill="#555")
        fig.panels.append(panel)
    _legend(root, instance, MARGIN, total_h - MARGIN - LEGEND + 18)
    fig.svg = to_string(root)
    return fig


def _legend(root, instance: Instance, x: float, y: float) -> None:
    g = add(root, "g", class_="legend", font_size=11, fill="#333")
    stays = " · small square: stays on its goal" if instance.at_goal == STAY else ""
    add(
        g,
        "text",
        "disc: start · dashed square: goal · star: waypoint · dotted ring: wait · bolt: charge · "
        "red band: slow edge" + stays,
        x=x,
        y=y + 16,
        font_size=10,
        fill="#555",
    )
    for a in instance.agents:
        add(g, "circle", cx=x + 6, cy=y - 4, r=6, fill=agent_colour(instance, a.id))
        add(g, "text", f"agent {a.id}", x=x + 16, y=y)
        x += 80


def plan_svg(
    instance: Instance, plan: Plan | None = None, title: str | None = None, violations: tuple[Violation, ...] = ()
) -> Figure:
    """The floor, and a plan over it with whatever it breaks marked."""
    caption = title or (instance.name or "instance") + (
        f": sum of costs {plan.cost.sum_of_costs}, makespan {plan.makespan}" if plan else ""
    )
    return figure(instance, [PanelSpec(caption, plan, violations=violations)])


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
    return figure(instance, specs, heading)


def _changed_floor(instance: Instance, answer: Answer) -> Instance | None:
    """A minimal change's floor: ``instance`` with the answer's changes made (None: no changes)."""
    if not answer.changes:
        return None
    from mmapf_ql.engine.whatif import apply  # the picture draws what the engine changes
    from mmapf_ql.query import parse_query

    for change in answer.changes:
        instance = apply(instance, parse_query(change["text"]))
    return instance
