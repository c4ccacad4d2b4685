"""The report as one self-contained HTML page (inline SVG, a small script, no network): a
summary per event kind and reason, a heat map of where robots wait and why, the solve times, and
a sortable, filterable table of every answer with its picture.

Pictures are gzipped into the page (base64) and unpacked by the browser's DecompressionStream
into images: a real floor's picture is 640 kB of SVG and about 50 kB gzipped, and as images they
are laid out once, not as thousands of elements each."""

from __future__ import annotations

import base64
import gzip
import html
import json
from collections import Counter, defaultdict
from dataclasses import dataclass

from mmapf_ql.constraints import GROUP_OF
from mmapf_ql.model import Instance, Plan
from mmapf_ql.picture.layout import layout_of
from mmapf_ql.picture.page import html_page
from mmapf_ql.report.events import EVENTS, WAIT, Question

REASON_COLOURS = {
    "collision": "#d62728",
    "battery": "#ff7f0e",
    "waypoint": "#9467bd",
    "obstacle": "#444444",
    "goal": "#8c564b",
    "not needed": "#1f77b4",
    "unexplained": "#bbbbbb",
    "error": "#e377c2",
}
EVENT_COLOURS = dict(zip(EVENTS.values(), ("#1f77b4", "#17becf", "#ff7f0e", "#d62728", "#2ca02c"), strict=True))
ASKED_COLOUR = "#7f7f7f"  # a script's question (report --script)
NO_STATE = (
    "Each question is asked of the same plan, with no state carried from one to the next: "
    "an alternative found for one question is not kept for the others (a script chains its "
    "answers; a report does not)."
)


@dataclass(frozen=True)
class Row:
    question: Question
    record: dict
    svg: str | None

    @property
    def outcome(self) -> str:
        if "error" in self.record:
            return "error"
        alternative = self.record.get("alternative")
        return self.record["outcome"] + (f" ({alternative['comparison']})" if alternative else "")

    @property
    def reason(self) -> str:
        """Why the event is needed: the constraint groups its counterfactuals break; "not
        needed" where an alternative exists."""
        if "error" in self.record:
            return "error"
        if self.record.get("alternative") is not None:
            return "not needed"
        groups = sorted(
            {
                GROUP_OF.get(v["constraint"], v["constraint"])
                for c in self.record["counterfactuals"]
                for v in c["violations"]
            }
        )
        return ", ".join(groups) if groups else "unexplained"

    @property
    def seconds(self) -> float:
        return float(self.record.get("stats", {}).get("seconds", 0.0))


def _summary(rows: list[Row]) -> str:
    outcomes = sorted({r.outcome for r in rows})
    reasons = sorted({r.reason for r in rows} - {"not needed"})
    head = "".join(f"<th>{html.escape(h)}</th>" for h in ["event", "questions", *outcomes, *reasons])
    body = []
    for event in dict.fromkeys(
        [*(e for e in EVENTS.values() if any(r.question.event == e for r in rows)), *(r.question.event for r in rows)]
    ):
        mine = [r for r in rows if r.question.event == event]
        by_outcome, by_reason = Counter(r.outcome for r in mine), Counter(r.reason for r in mine)
        cells = [len(mine), *(by_outcome[o] for o in outcomes), *(by_reason[w] for w in reasons)]
        body.append(f"<tr><td>{html.escape(event)}</td>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return (
        f'<table id="summary"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'
        f'<p class="note">Reasons: the constraints a plan without the event would break '
        f'(counterfactuals); "not needed": an alternative plan does without it.</p>'
    )


def _colour(reason: str) -> str:
    return REASON_COLOURS.get(reason.split(", ")[0], REASON_COLOURS["unexplained"])


def _heat_map(instance: Instance, rows: list[Row]) -> str:
    """The floor, each cell where a robot waits marked by how many waits and why. Like an
    answer's picture it shows only the region that holds the waits where that is a small part
    of the floor, with the whole floor as an overview beside it; the floor is a few paths (one
    for the obstacles) whatever its size."""
    layout = layout_of(instance)
    waits: dict = defaultdict(list)
    for r in rows:
        if r.question.query.type == WAIT:
            waits[r.question.query.place].append(r)
    crop = _region(layout, [layout.points[v] for v in waits if v in layout.points])
    x0, y0, cols, rows_ = crop or (0, 0, layout.width, layout.height)
    cell = max(6.0, min(24.0, 640 / max(cols, rows_, 1)))
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" id="heatmap" width="{cols * cell:.0f}" height="{rows_ * cell:.0f}" '
        f'viewBox="0 0 {cols * cell:.0f} {rows_ * cell:.0f}">',
        f'<rect width="{cols * cell:.0f}" height="{rows_ * cell:.0f}" fill="#eeeeee"/>',
        _cells_path(layout, instance.obstacles, cell, crop, "#333"),
        _cells_path(layout, instance.charging, cell, crop, "#fff3b0"),
    ]
    if cell >= 8:  # the cells' borders, where they are large enough to see
        lines = "".join(f"M{c * cell:.1f} 0V{rows_ * cell:.1f}" for c in range(cols + 1))
        lines += "".join(f"M0 {r * cell:.1f}H{cols * cell:.1f}" for r in range(rows_ + 1))
        parts.append(f'<path d="{lines}" stroke="#fafafa" stroke-width="1" fill="none"/>')
    most = max((len(w) for w in waits.values()), default=1)
    for v, here in waits.items():
        x, y = layout.points[v]
        why = Counter(r.reason for r in here).most_common(1)[0][0]
        radius = max(cell * (0.25 + 0.3 * len(here) / most), 4 + 6 * len(here) / most)  # seen on a large floor
        title = f"{v}: " + "; ".join(f"{r.question.text} ({r.reason})" for r in here)
        parts.append(
            f'<circle class="wait" data-place="{html.escape(str(v))}" cx="{(x - x0 + 0.5) * cell - 0.5:.1f}" '
            f'cy="{(y - y0 + 0.5) * cell - 0.5:.1f}" r="{radius:.1f}" fill="{_colour(why)}" fill-opacity="0.85">'
            f"<title>{html.escape(title)}</title></circle>"
        )
    parts.append("</svg>")
    if crop is not None:
        parts.append(_overview(instance, layout, crop))
    seen = sorted({r.reason for here in waits.values() for r in here})
    legend = " ".join(f'<span class="key" style="background:{_colour(w)}"></span>{html.escape(w)}' for w in seen)
    where = " (the part of the floor that holds them; beside it, the whole floor)" if crop is not None else ""
    return (
        '<div id="heat">' + "".join(parts) + f'</div><p class="note">{len(waits)} cells with waits{where}; the larger '
        f"the disc, the more waits there. {legend}</p>"
    )


def _region(layout, points) -> tuple[int, int, int, int] | None:
    """(x0, y0, columns, rows) round the points, 2 cells wider; None where that is most of the floor."""
    if not layout.grid or not points:
        return None
    xs, ys = [int(x) for x, _ in points], [int(y) for _, y in points]
    x0, y0 = max(min(xs) - 2, 0), max(min(ys) - 2, 0)
    x1, y1 = min(max(xs) + 2, layout.width - 1), min(max(ys) + 2, layout.height - 1)
    if (x1 - x0 + 1) * (y1 - y0 + 1) > 0.7 * layout.width * layout.height:
        return None
    return x0, y0, x1 - x0 + 1, y1 - y0 + 1


def _cells_path(layout, cells, cell: float, crop, fill: str) -> str:
    """These cells as one path of row runs (in the crop's coordinates)."""
    x0, y0, cols, rows = crop or (0, 0, layout.width, layout.height)
    inside = (
        v
        for v in cells
        if v in layout.points and x0 <= layout.points[v][0] < x0 + cols and y0 <= layout.points[v][1] < y0 + rows
    )
    d = "".join(
        f"M{(a - x0) * cell:.1f} {(y - y0) * cell:.1f}h{(b - a + 1) * cell - 1:.1f}v{cell - 1:.1f}h{-((b - a + 1) * cell - 1):.1f}z"
        for y, a, b in layout.row_runs(inside)
    )
    return f'<path d="{d}" fill="{fill}"/>' if d else ""


def _overview(instance: Instance, layout, crop) -> str:
    """The whole floor, small, with a frame round the region the heat map shows."""
    x0, y0, cols, rows = crop
    s = min(220 / max(layout.width, layout.height), 8.0)
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" id="heat-overview" width="{layout.width * s:.0f}" '
        f'height="{layout.height * s:.0f}"><rect width="100%" height="100%" fill="#fff" stroke="#ccc"/>'
        + _cells_path(layout, instance.obstacles, s, None, "#999")
        + f'<rect x="{x0 * s:.1f}" y="{y0 * s:.1f}" width="{cols * s:.1f}" height="{rows * s:.1f}" fill="none" '
        'stroke="#111" stroke-dasharray="4 2"/></svg>'
    )


def _times(rows: list[Row]) -> str:
    """One bar per question, in the report's order, as tall as its solve time."""
    width, height, pad = 720, 180, 30
    longest = max((r.seconds for r in rows), default=0.0) or 1.0
    bar = (width - pad) / max(len(rows), 1)
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" id="times" width="{width}" height="{height + 20}">',
        f'<text x="0" y="12" font-size="11">{longest:.2f} s</text>',
        f'<line x1="{pad}" y1="{height}" x2="{width}" y2="{height}" stroke="#888"/>',
    ]
    for i, r in enumerate(rows):
        h = max(1.0, (height - 20) * r.seconds / longest)
        parts.append(
            f'<rect x="{pad + i * bar:.1f}" y="{height - h:.1f}" width="{max(bar - 1, 1):.1f}" '
            f'height="{h:.1f}" fill="{EVENT_COLOURS.get(r.question.event, ASKED_COLOUR)}">'
            f"<title>{html.escape(r.question.text)}: {r.seconds:.3f} s</title></rect>"
        )
    parts.append(f'<text x="{pad}" y="{height + 14}" font-size="11">questions in report order</text></svg>')
    legend = " ".join(
        f'<span class="key" style="background:{c}"></span>{html.escape(e)}'
        for e, c in EVENT_COLOURS.items()
        if any(r.question.event == e for r in rows)
    )
    total = sum(r.seconds for r in rows)
    return "".join(parts) + f'<p class="note">{total:.1f} s of solving in all. {legend}</p>'


def _table(rows: list[Row]) -> str:
    heads = [
        ("#", "number"),
        ("agent", "text"),
        ("event", "text"),
        ("time", "number"),
        ("question", "text"),
        ("outcome", "text"),
        ("reason", "text"),
        ("seconds", "number"),
        ("explanation", "text"),
        ("picture", ""),
    ]
    head = "".join(f'<th data-kind="{kind}">{name}</th>' for name, kind in heads)
    body = []
    for r in rows:
        q = r.question.query
        text = r.record.get("explanation") or r.record.get("error", "")
        packed = base64.b64encode(gzip.compress(r.svg.encode(), mtime=0)).decode() if r.svg else ""
        picture = f'<img alt="{html.escape(r.question.text)}" data-svgz="{packed}">' if r.svg else ""
        cells = [
            r.question.index + 1,
            q.agent,
            r.question.event,
            "" if q.time is None else q.time,
            r.question.text,
            r.outcome,
            r.reason,
            f"{r.seconds:.3f}",
        ]
        body.append(
            f'<tr data-event="{html.escape(r.question.event)}" data-outcome="{html.escape(r.outcome)}">'
            + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells)
            + f'<td class="text">{html.escape(text)}</td><td>{picture}</td></tr>'
        )
    return f'<table id="answers"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def _select(name: str, values) -> str:
    options = "".join(f'<option value="{html.escape(v)}">{html.escape(v)}</option>' for v in values)
    return f'<select id="{name}"><option value="">every {name}</option>{options}</select>'


def _changes(changes: list[dict]) -> str:
    """The what-if changes the report's floor was made with (``report --what-if``), and their answers."""
    if not changes:
        return ""
    items = "".join(
        f"<li><b>{html.escape(c['query'])}</b> ({html.escape(c['outcome'])}): {html.escape(c['explanation'])}</li>"
        for c in changes
    )
    return f'<p class="note" id="whatif">Every question is asked on the floor as these changes leave it:</p><ul>{items}</ul>'


def report_html(instance: Instance, plan: Plan | None, rows: list[Row], changes: list[dict] | None = None) -> str:
    title = f"Report: {instance.name or 'instance'}"
    if plan is None:
        about = f"{len(instance.agents)} agents, no plan"
    else:
        cost = plan.cost
        about = (
            f"{len(instance.agents)} agents, sum of costs {cost.sum_of_costs}, "
            f"makespan {cost.makespan}, {cost.charges} charges"
        )
    body = _BODY.format(
        heading=html.escape(f"{title}: {about}; {len(rows)} events"),
        note=html.escape(NO_STATE),
        changes=_changes(changes or []),
        summary=_summary(rows),
        heatmap=_heat_map(instance, rows),
        times=_times(rows),
        table=_table(rows),
        events=_select("event", dict.fromkeys(r.question.event for r in rows)),
        outcomes=_select("outcome", sorted({r.outcome for r in rows})),
        rows=json.dumps(len(rows)),
    )
    return html_page(title, _STYLE, body)


_STYLE = """  body { margin: 16px; color: #222; }
  table { border-collapse: collapse; margin: 8px 0; }
  th, td { border: 1px solid #ccc; padding: 3px 6px; vertical-align: top; font-size: 13px; }
  #answers th { cursor: pointer; background: #eee; position: sticky; top: 0; }
  #answers td.text { max-width: 420px; }
  #answers img { width: 260px; cursor: zoom-in; }
  #answers img.big { width: auto; max-width: 95vw; cursor: zoom-out; }
  .note { color: #555; font-size: 13px; }
  .key { display: inline-block; width: 10px; height: 10px; margin: 0 3px 0 10px; }
  #filters { display: flex; gap: 10px; align-items: center; margin-top: 12px; }
  #heat { display: flex; gap: 24px; align-items: flex-start; }
  #heatmap { max-width: calc(100vw - 300px); height: auto; }
"""
_BODY = """<h1>{heading}</h1>
<p class="note" id="nostate">{note}</p>
{changes}
<h2>Summary</h2>
{summary}
<h2>Where robots wait, and why</h2>
{heatmap}
<h2>Solve times</h2>
{times}
<h2>Every answer</h2>
<div id="filters">
  <input id="filter" type="search" placeholder="filter: any text of a row" size="40">
  {events} {outcomes} <span id="shown">{rows} of {rows} rows</span>
</div>
{table}
<script>
"use strict";
const table = document.getElementById("answers");
const rows = Array.from(table.tBodies[0].rows);
const inputs = ["filter", "event", "outcome"].map(id => document.getElementById(id));
function filter() {{
  const [text, event, outcome] = inputs.map(e => e.value.toLowerCase());
  let shown = 0;
  for (const row of rows) {{
    const keep = row.textContent.toLowerCase().includes(text)
      && (!event || row.dataset.event.toLowerCase() === event)
      && (!outcome || row.dataset.outcome.toLowerCase() === outcome);
    row.style.display = keep ? "" : "none";
    shown += keep;
  }}
  document.getElementById("shown").textContent = shown + " of " + rows.length + " rows";
}}
for (const input of inputs) input.addEventListener("input", filter);
table.tHead.addEventListener("click", e => {{
  const th = e.target.closest("th");
  if (!th || !th.dataset.kind) return;
  const column = th.cellIndex, number = th.dataset.kind === "number";
  const up = th.dataset.order !== "up";
  for (const other of table.tHead.rows[0].cells) delete other.dataset.order;
  th.dataset.order = up ? "up" : "down";
  const value = r => number ? parseFloat(r.cells[column].textContent) || 0 : r.cells[column].textContent;
  const sorted = rows.slice().sort((a, b) => {{
    const x = value(a), y = value(b);
    return (x < y ? -1 : x > y ? 1 : 0) * (up ? 1 : -1);
  }});
  for (const row of sorted) table.tBodies[0].appendChild(row);
}});
table.addEventListener("click", e => {{ if (e.target.tagName === "IMG") e.target.classList.toggle("big"); }});
async function unpack(img) {{
  const bytes = Uint8Array.from(atob(img.dataset.svgz), c => c.charCodeAt(0));
  const svg = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  img.src = URL.createObjectURL(new Blob([await new Response(svg).arrayBuffer()], {{type: "image/svg+xml"}}));
  await img.decode();
}}
window.pictures = Promise.all(Array.from(document.querySelectorAll("img[data-svgz]"), unpack));
</script>
"""
