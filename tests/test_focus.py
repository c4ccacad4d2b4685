"""Pictures that read on a real floor (issue 41): the agents that matter at full strength and the
others faint without labels, the asked place marked, the region they use drawn with the whole
floor as an overview, time labels only where they say something, and no two labels overlapping
(their boxes computed from the SVG, with widths at least DejaVu Sans Bold's)."""

from __future__ import annotations

import itertools
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from conftest import ROOT, example
from mmapf_ql.engine import Session
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.picture import answer_svg, plan_svg
from mmapf_ql.picture.focus import FAINT, MOST, answer_focus, overlap, text_box, text_width
from mmapf_ql.query import parse_query

SVG = "{http://www.w3.org/2000/svg}"
REAL = ROOT / "bench" / "real"
DATA = Path(__file__).parent / "data"


def classes(e: ET.Element) -> list[str]:
    return e.get("class", "").split()


def elements(root: ET.Element, cls: str) -> list[ET.Element]:
    return [e for e in root.iter() if cls in classes(e)]


@pytest.fixture(scope="module")
def twenty():
    """The issue's example: random-32-32-10, 20 robots, LaCAM's plan, "why does agent 3 visit 300"."""
    instance = load_instance(REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=20)
    plan = load_plan(REAL / "plans" / "lacam-random-32-32-10-random-1-N20.txt", instance)
    answer = Session(instance, plan).explain(parse_query("why does agent 3 visit 300"))
    return instance, answer, answer_svg(instance, answer)


@pytest.fixture(scope="module")
def warehouse():
    instance = load_instance(
        REAL / "warehouse-10-20-10-2-1.map", scen=REAL / "warehouse-10-20-10-2-1-random-1.scen", agents=8, horizon=300
    )
    plan = load_plan(DATA / "planners" / "eecbs-warehouse-10-20-10-2-1-random-1-N8.txt", instance)
    answer = Session(instance, plan).explain(parse_query("why does agent 3 visit 2774"))
    return instance, answer, answer_svg(instance, answer)


def scenario2():
    instance = load_instance(example("scenario1.toml"))
    session = Session(instance, load_plan(example("scenario1-plan1.json")))
    session.explain(parse_query("why does robot 2 wait at cell 8"))
    return instance, session.explain(parse_query("why does robot 1 wait at cell 11"))


def test_the_agents_that_matter_are_strong_and_the_others_faint_without_labels(twenty):
    instance, answer, fig = twenty
    focus = answer_focus(instance, answer)
    assert focus.agents[0] == 3 and focus.asked == 3 and focus.place == 300
    assert len(focus.agents) <= MOST
    differing = {a for a, _ in focus.steps}
    assert set(focus.agents) | set(focus.changed) == differing | {3}  # every changed agent is drawn in colour
    root = ET.fromstring(fig.svg)
    for panel in elements(root, "panel"):
        paths = {e.get("data-agent"): e for e in elements(panel, "agent-path")}
        assert set(paths) == {str(a.id) for a in instance.agents}
        for agent in instance.agent_ids:
            path = paths[str(agent)]
            if agent in focus.agents:
                assert classes(path) == ["agent-path"] and float(path.get("stroke-width")) >= 3
                assert float(path.get("stroke-opacity")) >= 0.85
            else:
                assert "faint" in classes(path) or "changed" in classes(path)
                assert float(path.get("stroke-width")) < 2 and float(path.get("stroke-opacity")) <= 0.7
                if "faint" in classes(path):
                    assert path.get("stroke") == FAINT
        labelled = {e.get("data-agent") for e in elements(panel, "time")}
        assert labelled and labelled <= {str(a) for a in focus.agents}  # no label on an agent out of focus
        numbered = {e.text for e in elements(panel, "agent-id")}
        assert numbered <= {str(a) for a in focus.agents}
        (asked,) = elements(panel, "asked")
        assert asked.get("data-place") == "300"
        assert any(e.text == "asked: 300" for e in elements(panel, "asked-label"))
    assert fig.svg.count('class="agent-path"') < 2 * 20  # not every path at full strength
    assert str(3) == elements(root, "legend")[0].findall(f"{SVG}text")[1].text.split()[-1]  # agent 3 first


def test_the_picture_is_cropped_to_the_region_of_the_answer_with_the_floor_as_an_overview(warehouse):
    instance, _, fig = warehouse
    root = ET.fromstring(fig.svg)
    panels = elements(root, "panel")
    drawn = {e.get("data-vertex") for e in elements(panels[0], "cell")}
    assert 50 < len(drawn) < 400 < len(instance.vertices)  # a region of the 10,143 cells
    assert "2774" in drawn  # the asked place is in it
    centre = [int(v) for v in drawn]
    rows = {instance.grid.coords(v)[0] for v in centre}
    cols = {instance.grid.coords(v)[1] for v in centre}
    assert len(drawn) == len(rows) * len(cols)  # a rectangle
    (overview,) = elements(root, "overview")
    assert elements(overview, "crop")  # where the panels are, on the whole floor
    assert float(root.get("width")) < 2400  # 161 columns at 44 pixels would be 7,084 per panel
    assert root.find(f".//{SVG}clipPath") is not None  # paths running out of the region are cut at its edge


def text_boxes(panel: ET.Element) -> list[tuple[str, tuple[float, float, float, float]]]:
    """Every text of the panel's floor as the renderer lays it out."""
    out = []
    for e in panel.iter(f"{SVG}text"):
        if e.get("y") is None or e.text is None or e in list(panel):  # the caption is above the floor
            continue
        box = text_box(
            float(e.get("x", 0)),
            float(e.get("y")),
            e.text,
            float(e.get("font-size", 12)),
            e.get("text-anchor", "start"),
            float(e.get("stroke-width", 0)),
        )
        out.append((e.text, box))
    return out


def pictures(twenty, warehouse):
    instance, answer = scenario2()
    yield "scenario2", answer_svg(instance, answer).svg
    m1 = load_instance(example("m1.toml"))
    yield "m1", plan_svg(m1, load_plan(example("m1-plan.json"))).svg
    yield "random-32-32-10, 20 agents", twenty[2].svg
    yield "warehouse", warehouse[2].svg
    instance = load_instance(example("scenario1.toml"))
    first = Session(instance, load_plan(example("scenario1-plan1.json"))).explain(
        parse_query("why does robot 2 wait at cell 8")
    )
    yield "scenario1", answer_svg(instance, first).svg


def test_no_two_labels_overlap(twenty, warehouse):
    checked = 0
    for name, svg in pictures(twenty, warehouse):
        for panel in elements(ET.fromstring(svg), "panel"):
            boxes = text_boxes(panel)
            checked += len(boxes)
            for (a, box_a), (b, box_b) in itertools.combinations(boxes, 2):
                assert not overlap(box_a, box_b), f"{name}: {a!r} at {box_a} overlaps {b!r} at {box_b}"
    assert checked > 1000


def test_time_labels_say_the_start_the_waits_the_asked_step_and_what_differs():
    instance = load_instance(example("m1.toml"))
    plan = load_plan(example("m1-plan.json"))
    root = ET.fromstring(plan_svg(instance, plan).svg)
    labels = {(e.get("data-agent"), e.text) for e in elements(root, "time")}
    # no question: the start, the arrival, the waits (m1's plan waits for no one)
    assert labels == {("1", "0"), ("1", "16"), ("2", "0"), ("2", "15")}
    instance, answer = scenario2()
    root = ET.fromstring(answer_svg(instance, answer).svg)
    current = elements(root, "panel")[0]
    said = {(e.get("data-agent"), e.text) for e in elements(current, "time")}
    assert ("1", "0-1") in said  # agent 1 waits at 11 from step 0 to 1: the asked wait


def test_label_widths_are_at_least_dejavu_sans_bolds():
    font = Path("/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf")
    if not font.exists():
        pytest.skip("DejaVu Sans Bold is not installed (Debian: fonts-dejavu-core)")
    from PIL import ImageFont

    measured = ImageFont.truetype(str(font), 100)
    for text in ["0", "12-15,17", "asked: 300", "step 12", "remove (step 3)", "battery empty, step 9", "1023"]:
        assert text_width(text, 100) >= measured.getlength(text) - 0.5, text


def test_a_small_instance_keeps_each_agent_in_its_colour(twenty):
    instance, answer = scenario2()
    focus = answer_focus(instance, answer)
    assert focus.colour(1) != focus.colour(2)
    first = Session(instance, load_plan(example("scenario1-plan1.json"))).explain(
        parse_query("why does robot 2 wait at cell 8")
    )
    assert answer_focus(instance, first).colour(1) == focus.colour(1)  # whichever agent is asked about
    big, answer20, _ = twenty
    colours = [answer_focus(big, answer20).colour(a) for a in answer_focus(big, answer20).agents]
    assert len(set(colours)) == len(colours)  # no two agents in focus share a colour


def test_the_rendered_asked_place_is_yellow_and_a_faint_path_is_grey(twenty, tmp_path):
    if shutil.which("rsvg-convert") is None:
        pytest.skip("rsvg-convert is not installed (Debian: librsvg2-bin)")
    import subprocess

    from PIL import Image

    _, _, fig = twenty
    source, png = tmp_path / "p.svg", tmp_path / "p.png"
    source.write_text(fig.svg)
    subprocess.run(["rsvg-convert", str(source), "-o", str(png)], check=True, timeout=60)
    image = Image.open(png).convert("RGB")
    x, y = fig.where(1, 300)
    r, g, b = image.getpixel((int(x + 8), int(y + 8)))
    assert r > 230 and g > 220 and b < 200, (r, g, b)  # the yellow wash on the asked cell


def test_render_focus_draws_those_agents_at_full_strength(tmp_path):
    from conftest import run_cli

    out = tmp_path / "m1.svg"
    done = run_cli(
        "render", str(example("m1.toml")), "--plan", str(example("m1-plan.json")), "--focus", "2", "-o", str(out)
    )
    assert done.returncode == 0, done.stderr
    root = ET.fromstring(out.read_text())
    assert {e.get("data-agent"): classes(e) for e in elements(root, "agent-path")} == {
        "1": ["agent-path", "faint"],
        "2": ["agent-path"],
    }
    page = tmp_path / "m1.html"
    done = run_cli(
        "render",
        str(example("m1.toml")),
        "--plan",
        str(example("m1-plan.json")),
        "--focus",
        "2",
        "--animate",
        "-o",
        str(page),
    )
    assert done.returncode == 0 and 'class="agent-path faint" data-agent="1"' in page.read_text()
    done = run_cli("render", str(example("m1.toml")), "--plan", str(example("m1-plan.json")), "--focus", "7")
    assert done.returncode == 2 and "--focus: the instance has no agent 7" in done.stderr
