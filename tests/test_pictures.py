"""Pictures, looked at as a person would: the SVG carries one path per agent and one mark per
violation, a real renderer (rsvg-convert) paints obstacles dark, charging stations yellow and
the collision ring where the counterfactual says, and the animated page, in headless Chromium,
shows the agents at a later step after the slider moves."""

from __future__ import annotations

import io
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from PIL import Image

from conftest import example, run_cli
from mmapf_ql.engine import Session
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.asp_facts import load_facts
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.model import INTRANSIT
from mmapf_ql.picture import answer_svg, plan_svg
from mmapf_ql.picture.animate import frames
from mmapf_ql.picture.draw import VIOLATION
from mmapf_ql.picture.layout import layout_of
from mmapf_ql.query import parse_query

SVG = "{http://www.w3.org/2000/svg}"


def elements(svg: str, cls: str) -> list[ET.Element]:
    return [e for e in ET.fromstring(svg).iter() if cls in e.get("class", "").split()]


def scenario2():
    """The paper's Scenario 2: robot 1 must wait, else robots 1 and 2 collide at 7 and at 6."""
    instance = load_instance(example("scenario1.toml"))
    session = Session(instance, load_plan(example("scenario1-plan1.json")))
    session.explain(parse_query("why does robot 2 wait at cell 8"))
    return instance, session.explain(parse_query("why does robot 1 wait at cell 11"))


def rasterise(svg: str, tmp_path: Path):
    rsvg = shutil.which("rsvg-convert")
    if rsvg is None:
        pytest.skip("rsvg-convert is not installed (Debian: librsvg2-bin; `make system-deps` installs it)")
    source, png = tmp_path / "picture.svg", tmp_path / "picture.png"
    source.write_text(svg, encoding="utf-8")
    subprocess.run([rsvg, source, "-o", png], check=True, timeout=60)
    return Image.open(png).convert("RGB")


def hex_rgb(colour: str) -> tuple[int, int, int]:
    return tuple(int(colour[i : i + 2], 16) for i in (1, 3, 5))


def near(pixel, colour: str, tolerance: int = 40) -> bool:
    return all(abs(a - b) <= tolerance for a, b in zip(pixel, hex_rgb(colour), strict=False))


# ---- what the SVG carries -----------------------------------------------------------------


def test_plan_picture_has_the_floor_one_path_per_agent_and_the_marks():
    instance, plan = load_instance(example("m1.toml")), load_plan(example("m1-plan.json"))
    svg = plan_svg(instance, plan).svg
    assert ET.fromstring(svg).tag == f"{SVG}svg"
    assert len(elements(svg, "cell")) == len(instance.vertices)
    assert {e.get("data-vertex") for e in elements(svg, "obstacle")} == {str(v) for v in instance.obstacles}
    assert {e.get("data-vertex") for e in elements(svg, "charging")} == {str(v) for v in instance.charging}
    assert [e.get("data-agent") for e in elements(svg, "agent-path")] == ["1", "2"]
    assert len(elements(svg, "waypoint")) == sum(len(a.waypoints) for a in instance.agents)
    assert len(elements(svg, "slow")) == 4  # the four slow edges of M1, each drawn once
    assert len(elements(svg, "charge")) == plan.cost.charges
    texts = {e.text for e in ET.fromstring(svg).iter(f"{SVG}text")}
    assert {"1", "15", "30"} <= texts  # cell ids in small type


def test_counterfactual_picture_marks_each_violation():
    instance, answer = scenario2()
    fig = answer_svg(instance, answer)
    marks = elements(fig.svg, "violation")
    expected = [v for cf in answer.counterfactuals for v in cf.violations]
    assert len(marks) == len(expected) == 5
    first = marks[:2]
    assert [(m.get("data-constraint"), m.get("data-location"), m.get("data-time")) for m in first] == [
        ("collision", "7", "1"),
        ("collision", "6", "2"),
    ]
    assert "agents 1 and 2 would collide at 7 at step 1" in first[0].find(f"{SVG}title").text
    captions = [p.find(f"{SVG}text").text for p in elements(fig.svg, "panel")]
    assert captions[:2] == ["Current plan", "Counterfactual (current-plan)"]


def test_alternative_picture_halos_what_differs_from_the_current_plan():
    instance = load_instance(example("scenario1.toml"))
    answer = Session(instance, load_plan(example("scenario1-plan1.json"))).explain(
        parse_query("why does robot 2 wait at cell 8")
    )
    fig = answer_svg(instance, answer)
    current, alternative = elements(fig.svg, "panel")
    assert not elements(ET.tostring(current, encoding="unicode"), "difference")
    haloed = elements(ET.tostring(alternative, encoding="unicode"), "difference")
    # Plan 2 moves robot 1 at steps 1-4 and robot 2 at 1-3 (it arrives a step earlier), the
    # seven steps the text table stars
    assert sorted(h.get("data-time") for h in haloed) == ["1", "1", "2", "2", "3", "3", "4"]


def test_graph_without_coordinates_gets_a_layered_layout(tmp_path):
    facts = tmp_path / "dock.lp"
    facts.write_text(
        "vertex(dock). vertex(hall). vertex(aisle). vertex(shelf). vertex(side).\n"
        "edge(dock,hall). edge(hall,dock). edge(hall,aisle). edge(aisle,hall).\n"
        "mode(hall,aisle,s). mode(aisle,hall,s).\n"
        "edge(aisle,shelf). edge(shelf,aisle). edge(hall,side). edge(side,hall).\n"
        "agent(r1). init(r1,dock). goal(r1,shelf). init_battery(r1,9).\n#const t=8.\n#const b=9.\n"
    )
    instance = load_facts(facts)
    layout = layout_of(instance)
    assert not layout.grid and set(layout.points) == set(instance.vertices)
    assert len(set(layout.points.values())) == len(instance.vertices)  # no two vertices on one spot
    xs = {v: layout.points[v][0] for v in instance.vertices}
    assert xs["dock"] < xs["hall"] < xs["aisle"] < xs["shelf"]  # the corridor reads left to right
    svg = plan_svg(instance).svg
    assert {e.get("data-vertex") for e in elements(svg, "cell")} == {"dock", "hall", "aisle", "shelf", "side"}


def test_intransit_is_drawn_halfway_along_the_slow_edge():
    instance, plan = load_instance(example("m1.toml")), load_plan(example("m1-plan.json"))
    fig = plan_svg(instance, plan)
    positions = frames(fig.panels[0], plan)
    for p in plan:
        for t, x in enumerate(p.path):
            if x == INTRANSIT:
                (ax, ay), (bx, by) = (fig.panels[0].centre(p.path[t + s]) for s in (-1, 1))
                assert positions[str(p.agent)][t] == ((ax + bx) / 2, (ay + by) / 2)
                break
        else:
            continue
        break
    else:
        pytest.fail("the M1 plan crosses no slow edge")


# ---- what a renderer paints ---------------------------------------------------------------


def test_rendered_floor_is_dark_on_obstacles_and_yellow_on_charging_stations(tmp_path):
    instance, plan = load_instance(example("m1.toml")), load_plan(example("m1-plan.json"))
    fig = plan_svg(instance, plan)
    image = rasterise(fig.svg, tmp_path)
    for cell in instance.obstacles:
        x, y = fig.where(0, cell)
        assert sum(image.getpixel((int(x + 12), int(y + 12)))) < 150, f"obstacle {cell} is not dark"
    for cell in instance.charging:
        x, y = fig.where(0, cell)
        assert near(image.getpixel((int(x - 12), int(y + 14))), "#f5c800"), f"charging station {cell} is not yellow"
    free = next(v for v in instance.vertices if v not in instance.obstacles | instance.charging)
    x, y = fig.where(0, 21)
    assert free and sum(image.getpixel((int(x - 12), int(y + 14)))) > 700  # cell 21 is free and white


def test_rendered_counterfactual_circles_the_collision_cell_at_its_step(tmp_path):
    instance, answer = scenario2()
    fig = answer_svg(instance, answer)
    image = rasterise(fig.svg, tmp_path)
    x, y = fig.where(1, 7)  # panel 1: the current-plan counterfactual; the collision at 7
    radius = 22 - 1
    assert near(image.getpixel((int(x - radius), int(y))), VIOLATION, 60)
    x9, y9 = fig.where(1, 9)  # no collision at 9: no ring there
    assert not near(image.getpixel((int(x9 - radius), int(y9))), VIOLATION, 60)
    x, y = fig.where(0, 7)  # the current plan itself breaks nothing
    assert not near(image.getpixel((int(x - radius), int(y))), VIOLATION, 60)


# ---- the command line ---------------------------------------------------------------------


def test_render_writes_svg_and_animated_html(tmp_path):
    out = tmp_path / "m1.svg"
    done = run_cli("render", str(example("m1.toml")), "--plan", str(example("m1-plan.json")), "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert len(elements(out.read_text(), "agent-path")) == 2
    page = tmp_path / "m1.html"
    done = run_cli(
        "render", str(example("m1.toml")), "--plan", str(example("m1-plan.json")), "--animate", "-o", str(page)
    )
    assert done.returncode == 0, done.stderr
    html = page.read_text()
    assert 'type="range"' in html and "<svg" in html
    assert "http://" not in html.replace('xmlns="http://www.w3.org/2000/svg"', "")  # no external assets
    assert "https://" not in html and "src=" not in html


def test_render_marks_what_a_broken_plan_breaks_and_refuses_unknown_places(write):
    instance = example("scenario1.toml")
    broken = write("broken.json", '{"plan": {"1": [11, 7, 6, 5], "2": [8, 7, 6, 2]}}')
    out = broken.with_suffix(".svg")
    done = run_cli("render", str(instance), "--plan", str(broken), "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert "collide at 7 at step 1" in done.stderr
    assert [m.get("data-constraint") for m in elements(out.read_text(), "violation")][:2] == ["collision", "collision"]
    bad = write("bad.json", '{"plan": {"1": [11, 99], "2": [8]}}')
    done = run_cli("render", str(instance), "--plan", str(bad))
    assert done.returncode == 2 and "cannot draw the plan" in done.stderr and "99" in done.stderr
    assert "Traceback" not in done.stderr


def test_run_and_explain_write_a_picture_per_answer(tmp_path, daemon):
    pictures = tmp_path / "pictures"
    done = run_cli("run", str(example("scenarios.mmq")), "--svg", str(pictures))
    assert done.returncode == 0, done.stderr
    written = sorted(p.name for p in pictures.iterdir())
    assert written and all(name.startswith("line") and name.endswith(".svg") for name in written)
    assert done.stderr.count("picture: ") == len(written) == done.stdout.count("\n? ") + done.stdout.startswith("? ")
    connected = tmp_path / "connected"
    done = run_cli("run", "--connect", str(daemon), str(example("scenarios.mmq")), "--svg", str(connected))
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in connected.iterdir()) == written
    explained = tmp_path / "explained"
    done = run_cli(
        "explain",
        str(example("scenario1.toml")),
        "--plan",
        str(example("scenario1-plan1.json")),
        "-q",
        "why does robot 2 wait at cell 8",
        "--svg",
        str(explained),
        "--json",
    )
    assert done.returncode == 0, done.stderr
    (picture,) = explained.iterdir()
    assert picture.name == "query1-qw1.svg" and len(elements(picture.read_text(), "panel")) == 2
    done = run_cli("run", str(example("scenarios.mmq")), "--svg", str(example("scenario1.toml")))
    assert done.returncode == 2 and "cannot use" in done.stderr


# ---- the animated view in a real browser ---------------------------------------------------


def test_animation_moves_the_agents_when_the_slider_moves(tmp_path, chromium):
    instance, plan = load_instance(example("m1.toml")), load_plan(example("m1-plan.json"))
    page = tmp_path / "m1.html"
    assert (
        run_cli(
            "render", str(example("m1.toml")), "--plan", str(example("m1-plan.json")), "--animate", "-o", str(page)
        ).returncode
        == 0
    )
    chromium.open(page.as_uri())
    body = chromium.evaluate(
        "(() => { const m = document.querySelector('.moving').getScreenCTM(); return [m.e, m.f]; })()"
    )
    step = 3
    positions = frames(plan_svg(instance, plan).panels[0], plan)

    def ring(agent: str, t: int, image) -> tuple[int, int, int]:
        x, y = positions[agent][t]
        return image.getpixel((round(body[0] + x), round(body[1] + y - 12)))  # the disc's dark rim

    before = Image.open(io.BytesIO(chromium.screenshot())).convert("RGB")
    chromium.evaluate("document.getElementById('slider').focus()")
    for _ in range(step):
        chromium.press("ArrowRight", 39)
    assert chromium.evaluate("document.getElementById('step').textContent") == f"step {step} of {plan.makespan}"
    after = Image.open(io.BytesIO(chromium.screenshot())).convert("RGB")
    for agent in ("1", "2"):
        assert positions[agent][0] != positions[agent][step]
        assert sum(ring(agent, 0, before)) < 200 and sum(ring(agent, step, after)) < 200
        assert sum(ring(agent, 0, after)) > 200, f"agent {agent} is still drawn at its start"
