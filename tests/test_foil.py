"""A foil plan (SEMANTICS.md 6, QF1): "why not plan FILE" in every plan format formats/plans.py
reads, valid and invalid, through the independent checker, the kept constraints and the objective."""

from __future__ import annotations

import json

import pytest

from conftest import EXAMPLES, ROOT, example, run_cli
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.lacam import plan_to_lacam
from mmapf_ql.formats.movingai import load_movingai
from mmapf_ql.formats.plans import load_plan, plan_table, plan_to_facts, plan_to_json
from mmapf_ql.model import AgentPlan, Plan
from mmapf_ql.query import parse_script

REAL = ROOT / "bench" / "real"
PLAN1 = Plan((AgentPlan(1, (11, 7, 6, 5)), AgentPlan(2, (8, 8, 7, 6, 2))))  # the paper's Plan 1
PLAN2 = Plan((AgentPlan(1, (11, 11, 7, 6, 5)), AgentPlan(2, (8, 7, 6, 2))))  # its Plan 2, as good
SLOWER = Plan((AgentPlan(1, (11, 11, 7, 6, 5)), AgentPlan(2, (8, 7, 3, 3, 2))))  # one wait too many
CRASH = Plan((AgentPlan(1, (11, 7, 6, 5)), AgentPlan(2, (8, 7, 6, 2))))  # both at 7 at step 1

WRITERS = {
    "json": lambda plan: json.dumps(plan_to_json(plan)),
    "lp": plan_to_facts,
    "txt": plan_table,
}


def ask(tmp_path, plan: Plan, suffix: str, session: Session | None = None) -> dict:
    path = tmp_path / f"foil.{suffix}"
    path.write_text(WRITERS[suffix](plan) + "\n")
    session = session or Session(load_instance(example("scenario1.toml")), PLAN1, SessionOptions(keep=False))
    runner = ScriptRunner(tmp_path, session)
    [entry] = parse_script(f'why not plan "{path.name}"')
    out = runner.run_line(entry)
    assert out.error is None, out.error
    return out.answer.to_json()


@pytest.mark.parametrize("suffix", list(WRITERS))
def test_a_valid_foil_as_good_as_the_current_plan(tmp_path, suffix):
    record = ask(tmp_path, PLAN2, suffix)
    assert record["type"] == "QF1" and record["outcome"] == "valid"
    assert record["alternative"]["comparison"] == "same"
    assert record["alternative"]["plan"] == {"1": [11, 11, 7, 6, 5], "2": [8, 7, 6, 2]}
    assert record["counterfactuals"] == [] and record["optimal"] is True
    assert record["explanation"] == (
        f'The plan "foil.{suffix}" is valid, and as good as the current plan. '
        "It is optimal: no plan has a sum of costs below 7."
    )


@pytest.mark.parametrize("suffix", list(WRITERS))
def test_a_valid_foil_worse_than_the_current_plan_says_how_far_from_the_optimum(tmp_path, suffix):
    record = ask(tmp_path, SLOWER, suffix)
    assert record["outcome"] == "valid" and record["alternative"]["comparison"] == "worse"
    assert "worse than the current plan (sum of costs 8 instead of 7)" in record["explanation"]
    assert "It is 1 above the best possible sum of costs (7)." in record["explanation"]


@pytest.mark.parametrize("suffix", list(WRITERS))
def test_an_invalid_foil_lists_every_violation_the_checker_finds(tmp_path, suffix):
    record = ask(tmp_path, CRASH, suffix)
    assert record["type"] == "QF1" and record["outcome"] == "invalid" and record["alternative"] is None
    [cf] = record["counterfactuals"]
    assert cf["program"] == "foil-plan" and cf["plan"] == {"1": [11, 7, 6, 5], "2": [8, 7, 6, 2]}
    assert [(v["constraint"], v["agents"], v["time"], v["location"]) for v in cf["violations"]] == [
        ("collision", [1, 2], 1, 7),
        ("collision", [1, 2], 2, 6),
    ]
    assert record["explanation"].startswith(f'The plan "foil.{suffix}" is not a plan of this instance: agents 1 and 2')


def test_a_foil_that_breaks_a_kept_constraint_says_so(tmp_path):
    session = Session(load_instance(example("scenario1.toml")), PLAN1, SessionOptions(keep=False))
    session.assume(parse_script("why does agent 1 wait at 11")[0].statement)  # kept: agent 1 never waits at 11
    record = ask(tmp_path, PLAN2, "json", session)
    assert record["outcome"] == "invalid"
    assert [v["constraint"] for v in record["counterfactuals"][0]["violations"]] == ["assumption"]
    assert "it breaks the kept 'agent 1 not wait at 11'" in record["explanation"]


def test_lacam_foils_on_a_real_floor(tmp_path):
    instance = load_movingai(REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=5)
    session = Session(instance, options=SessionOptions(keep=False))
    plan = session.current_plan()
    valid = tmp_path / "valid.txt"
    valid.write_text(plan_to_lacam(plan, instance))
    assert load_plan(valid, instance) == plan
    first, *rest = plan.agents
    broken = Plan((AgentPlan(first.agent, first.path[:-2]), *rest))  # it stops two steps short
    invalid = tmp_path / "invalid.txt"
    invalid.write_text(plan_to_lacam(broken, instance))
    runner = ScriptRunner(tmp_path, session)
    lines = parse_script('why not plan "valid.txt"\nwhy not plan "invalid.txt"')
    records = [runner.run_line(e).answer.to_json() for e in lines]
    assert records[0]["outcome"] == "valid" and records[0]["alternative"]["comparison"] == "same"
    assert records[1]["outcome"] == "invalid"
    assert {v["constraint"] for v in records[1]["counterfactuals"][0]["violations"]} >= {"goal"}
    (tmp_path / "swapped.txt").write_text(plan_to_lacam(Plan((AgentPlan(first.agent, rest[0].path), *rest)), instance))
    out = runner.run_line(parse_script('why not plan "swapped.txt"')[0])
    assert out.answer is None and "starts at" in out.error.message  # the reader's own check, with line and column


def test_the_cli_reads_the_foil_relative_to_the_script(tmp_path):
    (tmp_path / "plan2.json").write_text(json.dumps(plan_to_json(PLAN2)))
    script = tmp_path / "s.mmq"
    script.write_text(
        f'load "{example("scenario1.toml")}"\nplan "{example("scenario1-plan1.json")}"\n'
        'why not plan "plan2.json"\nwhy not plan "missing.json"\n'
    )
    done = run_cli("run", str(script), "--json")
    records = [json.loads(line) for line in done.stdout.splitlines()]
    assert records[2]["outcome"] == "valid"
    assert done.returncode == 1 and "missing.json" in done.stderr


def test_answers_after_a_foil_plan_are_known_without_solving(tmp_path):
    """QF1's answers are kept with their foil: the replay that solves nothing looked them up
    without it, missed, and stopped there, so no later line reached lenses or inlay hints."""
    from mmapf_ql.lsp.documents import Document
    from mmapf_ql.solver import ProgramPool

    script = tmp_path / "foil.mmq"
    text = f'load "{EXAMPLES / "m1.toml"}"\nwhy not plan "{EXAMPLES / "m1-plan.json"}"\nwhy does agent 1 wait at 8\n'
    doc = Document(script.as_uri(), script, text, ProgramPool())
    assert doc.known_answers() == {}
    doc.evaluate(3)
    assert sorted(doc.known_answers()) == [2, 3]
