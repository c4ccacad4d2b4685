"""SEMANTICS.md 6's answers on every surface but the editor (test_lsp_contrastive.py): the
`--json` records from the command line, the pictures (the foil beside the current plan, a
what-if's change marked on the changed floor, a minimal change's plan on the floor it needs,
as a renderer paints them) and the fleet report (a script's questions, `--what-if`)."""

from __future__ import annotations

import json

from conftest import example, run_cli
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan, plan_to_json
from mmapf_ql.model import AgentPlan, Plan
from mmapf_ql.picture import answer_svg
from mmapf_ql.picture.draw import CHANGE
from mmapf_ql.query import parse_query, parse_script
from test_pictures import elements, near, rasterise


def caption(panel) -> str:
    return next(e.text for e in panel.group if e.tag.endswith("text"))


def corridor() -> Session:
    return Session(load_instance(example("corridor.toml")), options=SessionOptions(keep=False))


def test_explain_json_records_of_each_kind():
    for question, kind, outcome, fields in [
        ("why does not agent 1 visit 12", "QN1", "necessary", {"counterfactuals"}),
        ("what if 12 were free", "WI2", "replanned", {"change"}),
        ("what would let agent 1 have a plan shorter than 7", "QM-QP1", "changes", {"changes"}),
    ]:
        done = run_cli("explain", str(example("corridor.toml")), "-q", question, "--json")
        assert done.returncode == 0, done.stderr
        record = json.loads(done.stdout)
        assert (record["type"], record["outcome"]) == (kind, outcome)
        assert fields <= set(record) and record["query"] == question


def test_a_what_ifs_picture_marks_the_change_on_the_changed_floor(tmp_path):
    session = corridor()
    answer = session.explain(parse_query("what if 12 were free"))
    fig = answer_svg(session.instance, answer)
    marks = elements(fig.svg, "change")
    assert len(marks) == 2 and {m.get("data-place") for m in marks} == {"12"}  # both panels
    assert [caption(p) for p in fig.panels] == [
        "Current plan",
        "New plan (better)",
    ]
    image = rasterise(fig.svg, tmp_path)
    x, y = fig.where(1, 12)
    assert near(image.getpixel((int(x - 19), int(y))), CHANGE, 60), "the freed cell is not marked"
    assert sum(image.getpixel((int(x + 12), int(y - 12)))) > 600  # and it is free (white) now


def test_a_broken_current_plan_is_drawn_with_what_it_breaks():
    session = corridor()
    answer = session.explain(parse_query("what if the edge from 2 to 3 were slow"))
    fig = answer_svg(session.instance, answer)
    assert caption(fig.panels[0]) == "Current plan, changed floor"
    assert [v.get("data-constraint") for v in elements(fig.svg, "violation")] == ["non_edge"]


def test_a_minimal_changes_plan_is_drawn_on_the_floor_with_the_changes(tmp_path):
    session = corridor()
    answer = session.explain(parse_query("what would let agent 1 have a plan shorter than 7"))
    fig = answer_svg(session.instance, answer)
    assert {m.get("data-place") for m in elements(fig.svg, "change")} == {"6", "11"}
    image = rasterise(fig.svg, tmp_path)
    x, y = fig.where(1, 6)
    assert sum(image.getpixel((int(x + 12), int(y - 12)))) > 600  # no obstacle there in that panel
    x, y = fig.where(0, 6)
    assert sum(image.getpixel((int(x + 12), int(y - 12)))) < 150  # still one on the current floor


def test_the_foil_stands_beside_the_current_plan(tmp_path):
    plan1 = load_plan(example("scenario1-plan1.json"))
    session = Session(load_instance(example("scenario1.toml")), plan1, SessionOptions(keep=False))
    crash = Plan((AgentPlan(1, (11, 7, 6, 5)), AgentPlan(2, (8, 7, 6, 2))))
    (tmp_path / "crash.json").write_text(json.dumps(plan_to_json(crash)))
    answer = ScriptRunner(tmp_path, session).run_line(parse_script('why not plan "crash.json"')[0]).answer
    fig = answer_svg(session.instance, answer)
    captions = [caption(p) for p in fig.panels]
    assert captions == ["Current plan", "Foil plan (invalid)"]
    assert [v.get("data-location") for v in elements(fig.svg, "violation")] == ["7", "6"]


def test_a_report_asks_a_scripts_questions_on_the_floor_a_what_if_leaves(tmp_path):
    session = corridor()
    (tmp_path / "plan.json").write_text(json.dumps(plan_to_json(session.current_plan())))
    (tmp_path / "q.mmq").write_text(
        "why does not agent 1 visit 12\nwhy does agent 2 wait at 19 at 3 rather than move to 18\n"
        "what would let agent 1 have a plan shorter than 7\n"
    )
    page, lines = tmp_path / "r.html", tmp_path / "r.jsonl"
    done = run_cli(
        "report",
        str(example("corridor.toml")),
        "--plan",
        str(tmp_path / "plan.json"),
        "--script",
        str(tmp_path / "q.mmq"),
        "--what-if",
        "12 were free",
        "-o",
        str(page),
        "--workers",
        "1",
    )
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in lines.read_text().splitlines()]
    assert [r["type"] for r in records][-3:] == ["QN1", "QR3", "QM-QP1"]
    assert records[-3]["outcome"] == "alternative"  # on the changed floor 12 is free
    html = page.read_text()
    assert 'id="whatif"' in html and "what if 12 were free" in html and "QM-QP1" in html
    blocked = run_cli(
        "report", str(example("corridor.toml")), "--plan", str(tmp_path / "plan.json"),
        "--what-if", "what if 8 were blocked", "-o", str(tmp_path / "b.html"),
    )  # fmt: skip
    assert blocked.returncode == 0 and "no plan" in blocked.stderr
    assert "removing the obstacle at 8 would allow one" in (tmp_path / "b.html").read_text()
    (tmp_path / "bad.mmq").write_text("what if 3 were blocked\n")
    refused = run_cli(
        "report", str(example("corridor.toml")), "--plan", str(tmp_path / "plan.json"),
        "--script", str(tmp_path / "bad.mmq"), "-o", str(tmp_path / "c.html"),
    )  # fmt: skip
    assert refused.returncode != 0 and "--what-if" in refused.stderr
