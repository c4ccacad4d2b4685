"""The animated page and the report's heat map with a hundred robots on warehouse-20-40-10-2-1
(321 x 123 cells; the benchmark branch adds the map, its scenario and LaCAM's plan to
bench/real, and these tests skip without them): the page opens and plays in headless Chromium
within a few seconds, the floor stays a handful of elements, and a focus draws its agents at full
strength and its region only. The load time is in docs/decisions.md."""

from __future__ import annotations

import json
import time
import xml.etree.ElementTree as ET

import pytest

from conftest import DATA, ROOT
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.picture import animation_html
from mmapf_ql.picture.focus import focus_on
from mmapf_ql.report.events import questions
from mmapf_ql.report.page import Row, report_html

REAL = ROOT / "bench" / "real"
MAP, SCEN = REAL / "warehouse-20-40-10-2-1.map", REAL / "warehouse-20-40-10-2-1-random-1.scen"
PLAN = REAL / "plans" / "lacam-warehouse-20-40-10-2-1-random-1-N100.txt"
LOAD_SECONDS = 5.0


@pytest.fixture(scope="module")
def hundred():
    if not all(p.is_file() for p in (MAP, SCEN, PLAN)):
        pytest.skip("warehouse-20-40-10-2-1 and LaCAM's 100-robot plan are not in bench/real (the benchmark branch)")
    instance = load_instance(MAP, scen=SCEN, agents=100, horizon=2000)
    return instance, load_plan(PLAN, instance)


def element_count(svg: str) -> int:
    return sum(1 for _ in ET.fromstring(svg).iter())


def _svg(page: str) -> str:
    return page[page.index("<svg") : page.index("</svg>") + len("</svg>")]


def test_a_hundred_robots_animate_with_a_floor_of_a_few_elements(hundred):
    instance, plan = hundred
    page = animation_html(instance, plan)
    # 39,483 cells: as rectangles and numbers they would be 80,000 elements
    assert element_count(_svg(page)) < 12 * len(instance.agents) + 100
    root = ET.fromstring(_svg(page))
    assert sum(1 for e in root.iter() if e.get("class") == "agent") == 100
    focused = animation_html(instance, plan, focus=focus_on(instance, (7, 12)))
    root = ET.fromstring(_svg(focused))
    strong = [e.get("data-agent") for e in root.iter() if e.get("class") == "agent-path"]
    assert sorted(strong) == ["12", "7"]  # the agents in focus at full strength, the others faint
    assert float(root.get("width")) < 321 * 44  # cropped to their paths


def open_timed(chromium, path) -> float:
    started = time.perf_counter()
    chromium.open(path.as_uri())
    wall = time.perf_counter() - started
    timing = json.loads(chromium.evaluate("JSON.stringify(performance.getEntriesByType('navigation')[0])"))
    print(f"{path.name}: load event at {timing['loadEventEnd']:.0f} ms, opened in {wall:.2f} s")
    return timing["loadEventEnd"] / 1000


def test_the_hundred_robot_page_opens_and_plays_in_chromium(hundred, chromium, tmp_path):
    instance, plan = hundred
    page = tmp_path / "hundred.html"
    page.write_text(animation_html(instance, plan))
    assert open_timed(chromium, page) < LOAD_SECONDS
    steps = chromium.evaluate(
        f"(() => {{ const t = performance.now(); for (let i = 0; i <= {plan.makespan}; i++) show(i); "
        "return performance.now() - t; })()"
    )
    assert steps / (plan.makespan + 1) < 20  # milliseconds a step: it plays at 600 ms a step with room to spare
    chromium.evaluate("document.getElementById('slider').value = 0; show(0)")
    chromium.evaluate("document.getElementById('play').click()")
    time.sleep(1.5)
    shown = chromium.evaluate("document.getElementById('step').textContent")
    assert shown in (f"step 2 of {plan.makespan}", f"step 3 of {plan.makespan}"), shown
    before = chromium.evaluate("document.getElementById('agent-1').getAttribute('transform')")
    time.sleep(0.7)
    assert chromium.evaluate("document.getElementById('agent-1').getAttribute('transform')") != before or (
        plan.of(1).length < 4
    )


def test_the_heat_map_of_a_hundred_robots_waits_is_a_few_paths_and_loads(hundred, chromium, tmp_path):
    instance, plan = hundred
    rows = [
        Row(q, {"query": q.text, "outcome": "necessary", "alternative": None, "counterfactuals": []}, None)
        for q in questions(instance, plan, types=("QW2",))
    ]
    assert len(rows) > 100
    page = tmp_path / "report.html"
    page.write_text(report_html(instance, plan, rows))
    text = page.read_text()
    heat = text[text.index('<svg xmlns="http://www.w3.org/2000/svg" id="heatmap"') :]
    heat = heat[: heat.index("</svg>") + 6]
    waits = len({r.question.query.place for r in rows})
    assert element_count(heat) < waits * 2 + 10  # a disc (and its title) per cell with waits, a few paths
    assert open_timed(chromium, page) < LOAD_SECONDS
    assert chromium.evaluate("document.querySelectorAll('#heatmap circle.wait').length") == waits


def test_a_small_report_heat_map_is_the_whole_floor(tmp_path):
    instance = load_instance(DATA / "pocket.toml")
    plan = load_plan(DATA / "pocket-plan.json")
    record = {"outcome": "necessary", "alternative": None, "counterfactuals": []}
    rows = [Row(q, {"query": q.text, **record}, None) for q in questions(instance, plan)]
    text = report_html(instance, plan, rows)
    assert 'id="heat-overview"' not in text  # nothing to crop on a small floor
