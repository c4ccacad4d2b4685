"""The animated view: one self-contained HTML file (inline SVG, a small script, no network, no
external assets) with a time slider and a play button; agents move step by step, one on a slow
edge is drawn halfway along it, and under ``at_goal = stay`` one whose plan has ended stands on
its goal until the last plan ends."""

from __future__ import annotations

import json

from mmapf_ql.model import Instance, Plan
from mmapf_ql.picture.draw import Panel, agent_colour
from mmapf_ql.picture.layout import layout_of
from mmapf_ql.picture.page import html_page
from mmapf_ql.picture.svg import add, document, to_string

MARGIN = 16
_STYLE = """  body { margin: 12px; }
  #controls { display: flex; gap: 12px; align-items: center; margin-bottom: 8px; }
  #slider { width: 320px; }
  #step { min-width: 6em; font-weight: bold; }
"""
_BODY = """<div id="controls">
  <button id="play" type="button">Play</button>
  <input id="slider" type="range" min="0" max="{last}" value="0" step="1" aria-label="time step">
  <span id="step">step 0 of {last}</span>
</div>
{svg}
<script>
"use strict";
const FRAMES = {frames};
const slider = document.getElementById("slider");
const label = document.getElementById("step");
const play = document.getElementById("play");
function show(t) {{
  for (const [agent, frames] of Object.entries(FRAMES)) {{
    const disc = document.getElementById("agent-" + agent);
    const at = frames[Math.min(t, frames.length - 1)];
    disc.setAttribute("transform", "translate(" + at[0] + "," + at[1] + ")");
    disc.style.opacity = t < frames.length ? 1 : 0.25;  // an agent that has left the floor, faded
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
show(0);
</script>
"""


def frames(panel: Panel, plan: Plan) -> dict[str, list[tuple[float, float]]]:
    """Each agent's drawn position (SVG pixels of the panel body) at every step it is on the floor."""
    floor = plan.occupancy(panel.instance)
    return {str(agent): [panel.position(path, t) for t in range(len(path))] for agent, path in floor.items()}


def animation_html(instance: Instance, plan: Plan, title: str | None = None) -> str:
    layout = layout_of(instance)
    width, height = Panel.size(layout)
    root = document(width + 2 * MARGIN, height + 2 * MARGIN)
    title = title or f"{instance.name or 'instance'}: a plan, step by step"
    panel = Panel(root, instance, layout, MARGIN, MARGIN, title)
    panel.floor()
    panel.plan(plan)
    panel.agents()
    moving = add(panel.body, "g", class_="moving")
    for p in plan:
        disc = add(moving, "g", id=f"agent-{p.agent}", class_="agent", data_agent=p.agent)
        add(disc, "circle", r=12, fill=agent_colour(instance, p.agent), stroke="#111", stroke_width=2)
        add(disc, "text", str(p.agent), y=4, font_size=12, font_weight="bold", fill="#fff", text_anchor="middle")
    positions = {a: [(round(x, 1), round(y, 1)) for x, y in pts] for a, pts in frames(panel, plan).items()}
    svg = to_string(root)
    body = _BODY.format(last=plan.makespan, svg=svg, frames=json.dumps(positions, separators=(",", ":")))
    return html_page(title, _STYLE, body)
