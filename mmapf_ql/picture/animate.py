"""The animated view: one self-contained HTML file (inline SVG, a small script, no network, no
external assets) with a time slider and a play button; agents move step by step, one on a slow
edge is drawn halfway along it, and under ``at_goal = stay`` one whose plan has ended stands on
its goal until the last plan ends.

It has the pictures' focus (picture/focus.py): the agents that matter as numbered discs over
their paths, the others as small grey discs over faint lines, and with a crop only that region.
On a large floor the picture fits the window (a click shows it at full size); the floor is a few
paths whatever its size, and each step moves one element per agent, so a warehouse with a
hundred robots opens and plays at once (docs/decisions.md has the measurement)."""

from __future__ import annotations

import html
import json

from mmapf_ql.model import Instance, Plan
from mmapf_ql.picture.draw import Panel
from mmapf_ql.picture.focus import FAINT, Focus, crop_for, everyone
from mmapf_ql.picture.layout import layout_of
from mmapf_ql.picture.page import html_page
from mmapf_ql.picture.svg import add, document, to_string

MARGIN = 16
SCREEN = 1400  # pixels: a wider picture is shown scaled to fit
PLAIN = 12
"""Above this many agents and without a focus, every path is a thin line without step marks or
labels (a hundred robots' labels would hide the floor)."""
_STYLE = """  body { margin: 12px; }
  #controls { display: flex; gap: 12px; align-items: center; margin-bottom: 8px; }
  #slider { width: 320px; }
  #step { min-width: 6em; font-weight: bold; }
  #title { font-weight: bold; margin-bottom: 6px; }
  #view svg { max-width: 100%; height: auto; cursor: zoom-in; }
  #view.full svg { max-width: none; cursor: zoom-out; }
"""
_BODY = """<div id="title">{title}</div>
<div id="controls">
  <button id="play" type="button">Play</button>
  <input id="slider" type="range" min="0" max="{last}" value="0" step="1" aria-label="time step">
  <span id="step">step 0 of {last}</span>
</div>
<div id="view">
{svg}</div>
<script>
"use strict";
const FRAMES = {frames};
const slider = document.getElementById("slider");
const label = document.getElementById("step");
const play = document.getElementById("play");
const discs = Object.fromEntries(Object.keys(FRAMES).map(a => [a, document.getElementById("agent-" + a)]));
function show(t) {{
  for (const [agent, frames] of Object.entries(FRAMES)) {{
    const at = frames[Math.min(t, frames.length - 1)];
    discs[agent].setAttribute("transform", "translate(" + at[0] + "," + at[1] + ")");
    discs[agent].style.opacity = t < frames.length ? 1 : 0.25;  // an agent that has left the floor, faded
  }}
  label.textContent = "step " + t + " of " + slider.max;
}}
slider.addEventListener("input", () => show(Number(slider.value)));
let timer = null;
play.addEventListener("click", () => {{
  if (timer) {{ clearInterval(timer); timer = null; play.textContent = "Play"; return; }}
  if (Number(slider.value) >= Number(slider.max)) slider.value = 0;
  play.textContent = "Pause";
  timer = setInterval(() => {{
    if (Number(slider.value) >= Number(slider.max)) {{ clearInterval(timer); timer = null; play.textContent = "Play"; return; }}
    slider.value = Number(slider.value) + 1;
    show(Number(slider.value));
  }}, 600);
}});
document.getElementById("view").addEventListener("click", e => e.currentTarget.classList.toggle("full"));
show(0);
</script>
"""


def frames(panel: Panel, plan: Plan) -> dict[str, list[tuple[float, float]]]:
    """Each agent's drawn position (SVG pixels of the panel body) at every step it is on the floor."""
    floor = plan.occupancy(panel.instance)
    return {str(agent): [panel.position(path, t) for t in range(len(path))] for agent, path in floor.items()}


def animation_html(instance: Instance, plan: Plan, title: str | None = None, focus: Focus | None = None) -> str:
    """The plan, step by step; ``focus`` (an answer's, or ``render --focus``): those agents at
    full strength and their region only."""
    layout = layout_of(instance)
    if focus is None:
        focus = everyone(instance) if len(instance.agents) <= PLAIN else Focus((), changed=instance.agent_ids)
    crop = crop_for(layout, instance, [plan], focus) if focus.agents else None
    width, height = Panel.size(layout, crop)
    root = document(width + 2 * MARGIN, height + 2 * MARGIN)
    title = title or f"{instance.name or 'instance'}: a plan, step by step"
    shown = min(1.0, SCREEN / (width + 2 * MARGIN))  # how large the page shows the picture
    panel = Panel(root, instance, layout, MARGIN, MARGIN, title, focus, crop)
    panel.thin = max(1.0, 0.8 / shown)
    panel.floor()
    panel.plan(plan)
    panel.agents()
    panel.asked(plan)
    panel.finish()
    moving = add(panel.body, "g", class_="moving")
    grow = max(1.0, 0.5 / shown)  # discs at least 6 pixels across on the page
    for p in sorted(plan, key=lambda p: focus.strong(p.agent)):  # the agents in focus on top
        disc = add(moving, "g", id=f"agent-{p.agent}", class_="agent", data_agent=p.agent)
        if focus.strong(p.agent) or p.agent in focus.changed:
            add(disc, "circle", r=12 * grow, fill=focus.colour(p.agent), stroke="#111", stroke_width=2 * grow)
            add(disc, "text", str(p.agent), y=4 * grow, font_size=(12 if len(str(p.agent)) < 3 else 9) * grow,
                font_weight="bold", fill="#fff", text_anchor="middle")  # fmt: skip
        else:
            add(disc, "circle", r=7 * grow, fill=FAINT, fill_opacity=0.8, stroke="#fff", stroke_width=grow)
    positions = {a: [(round(x, 1), round(y, 1)) for x, y in pts] for a, pts in frames(panel, plan).items()}
    svg = to_string(root)
    body = _BODY.format(
        title=html.escape(title), last=plan.makespan, svg=svg, frames=json.dumps(positions, separators=(",", ":"))
    )
    return html_page(title, _STYLE, body)
