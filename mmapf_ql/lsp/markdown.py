"""Answers as Markdown for hovers: the outcome in bold, the explanation, plans, solver stats."""

from __future__ import annotations

from mmapf_ql.engine.answer import Answer
from mmapf_ql.engine.narrate import plan_blocks
from mmapf_ql.model import Instance


def answer_markdown(answer: Answer) -> str:
    outcome = answer.outcome + (f" ({answer.alternative.comparison})" if answer.alternative else "")
    out = [f"**{outcome}** · `{answer.type}` · {answer.query}", "", answer.explanation]
    if answer.changes:  # a minimal change's changes, each as the what-if it is
        out += ["", "Changes: " + "; ".join(f"`{c['text']}`" for c in answer.changes)]
    for title, table in plan_blocks(answer):
        out += ["", f"*{title}*", "```", table, "```"]
    s = answer.stats
    out += [
        "",
        f"_{s.calls} solver call{'s' if s.calls != 1 else ''}, {s.models} models, {s.seconds:.2f} s"
        + ("" if answer.optimal else ", not proven optimal")
        + "_",
    ]
    return "\n".join(out)


def instance_markdown(instance: Instance) -> str:
    grid = f"{instance.grid.rows} × {instance.grid.cols} grid, " if instance.grid else ""
    agents = "\n".join(
        f"- agent {a.id}: {a.start} → {a.goal}, battery {a.battery}"
        + (f", waypoints {', '.join(map(str, a.waypoints))}" if a.waypoints else "")
        for a in instance.agents
    )
    return (
        f"**{instance.name}**: {grid}{len(instance.vertices)} vertices, {len(instance.obstacles)} obstacles, "
        f"{len(instance.charging)} charging stations; horizon {instance.horizon}, max battery "
        f"{instance.max_battery}\n\n{agents}"
    )
