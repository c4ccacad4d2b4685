"""A plan written in every planner's format reads back as the same plan, under both goal rules;
`convert --plan P --to FMT` writes it, and `explain --plan-format FMT` gives each alternative in
the planner's format (docs/decisions.md: in the record, as alternative.formatted)."""

from __future__ import annotations

import json

import pytest

from conftest import DATA, ROOT, example, run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.eecbs import plan_from_eecbs
from mmapf_ql.formats.plans import load_plan, planner_format
from mmapf_ql.formats.writers import PLAN_FORMATS, plan_text
from mmapf_ql.model import LEAVE, STAY, AgentPlan, Plan

REAL = ROOT / "bench" / "real"
RANDOM = [str(REAL / "random-32-32-10.map"), "--scen", str(REAL / "random-32-32-10-random-1.scen")]
DETECTED = {"lacam": "lacam", "eecbs": "eecbs", "tracker": "tracker", "asprilo": "asprilo", "json": None}


def cases():
    scenario1 = load_instance(example("scenario1.toml"))
    random10 = load_instance(
        REAL / "random-32-32-10.map", scen=REAL / "random-32-32-10-random-1.scen", agents=10, horizon=60
    )
    eecbs = plan_from_eecbs((DATA / "planners" / "eecbs-random-32-32-10-random-1-N10.txt").read_text(), random10)
    lacam = load_plan(REAL / "plans" / "lacam-random-32-32-10-random-1-N10.txt", random10)
    m = load_instance(DATA / "asprilo-m-9x6.lp")
    m_plan = Plan(  # an optimal plan for it (mmapf-ql solve), robots to (8,3), (2,3), (3,4)
        (
            AgentPlan(1, (46, 37, 38, 39, 40, 31, 32, 33, 34, 35, 26)),
            AgentPlan(2, (47, 38, 29, 20)),
            AgentPlan(3, (48, 39, 30)),
        )
    )
    return [
        ("scenario1", scenario1, load_plan(example("scenario1-plan1.json"))),
        ("random10-eecbs", random10, eecbs),
        ("random10-lacam", random10, lacam),
        ("asprilo-m", m, m_plan),
    ]


CASES = cases()


@pytest.mark.parametrize("rule", [LEAVE, STAY])
@pytest.mark.parametrize("fmt", PLAN_FORMATS)
@pytest.mark.parametrize("name,instance,plan", CASES, ids=[c[0] for c in CASES])
def test_every_format_reads_back_the_same_plan_under_both_goal_rules(tmp_path, name, instance, plan, fmt, rule):
    instance = instance.with_at_goal(rule)
    assert check_plan(instance, plan) == [] or rule == LEAVE  # the planners' plans assume stay
    text = plan_text(plan, instance, fmt)
    assert planner_format(text) == DETECTED[fmt]
    path = tmp_path / ("plan.json" if fmt == "json" else "plan.txt")
    path.write_text(text)
    assert load_plan(path, instance) == plan
    assert check_plan(instance, load_plan(path, instance)) == check_plan(instance, plan)


def test_what_a_format_cannot_carry():
    """LaCAM and asprilo cannot tell waits at a path's end from standing there after it (LaCAM's
    plans end at the last arrival, asprilo's at the last move); EECBS, the tracker and JSON keep
    them. No planner format has slow edges or charges."""
    instance = load_instance(example("scenario1.toml"))
    waits = Plan((AgentPlan(1, (11, 7, 6, 5, 5)), AgentPlan(2, (8, 7, 6, 2))))
    for fmt in ("eecbs", "tracker", "json"):
        assert _back(waits, instance, fmt) == waits
    trimmed = Plan((AgentPlan(1, (11, 7, 6, 5)), AgentPlan(2, (8, 7, 6, 2))))
    for fmt in ("lacam", "asprilo"):
        assert _back(waits, instance, fmt) == trimmed
    m1 = load_instance(example("m1.toml"))
    slow = load_plan(example("m1-plan.json"))
    for fmt in ("lacam", "eecbs", "tracker", "asprilo"):
        with pytest.raises(InputError, match="no slow edges"):
            plan_text(slow, m1, fmt)


def _back(plan, instance, fmt):
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / ("p.json" if fmt == "json" else "p.txt")
        path.write_text(plan_text(plan, instance, fmt))
        return load_plan(path, instance)


def test_convert_writes_a_plan_in_each_format(tmp_path):
    eecbs = str(DATA / "planners" / "eecbs-random-32-32-10-random-1-N10.txt")
    flags = [*RANDOM, "--agents", "10", "--horizon", "60"]
    for fmt in PLAN_FORMATS:
        out = tmp_path / f"plan-{fmt}.{'json' if fmt == 'json' else 'txt'}"
        done = run_cli("convert", *flags, "--plan", eecbs, "--to", fmt, "-o", str(out))
        assert done.returncode == 0, done.stderr
        done = run_cli("check", *flags, str(out))
        assert done.returncode == 0 and "the plan is valid" in done.stdout, (fmt, done.stderr)
    done = run_cli("convert", *flags, "--plan", eecbs, "--to", "tracker", "-o", str(tmp_path / "sub.json"))
    submission = json.loads((tmp_path / "sub.json").read_text())
    assert {k: submission[k] for k in ("map_name", "scen_type", "type_id", "agents", "solution_cost")} == {
        "map_name": "random-32-32-10",
        "scen_type": "random",
        "type_id": 1,
        "agents": 10,
        "solution_cost": 232,
    }
    done = run_cli("check", str(REAL), str(tmp_path / "sub.json"), "--horizon", "60")
    assert done.returncode == 0, done.stderr
    done = run_cli("convert", *flags, "--to", "eecbs")
    assert done.returncode == 2 and "--to eecbs writes a plan: give it with --plan" in done.stderr
    done = run_cli("convert", str(example("m1.toml")), "--plan", str(example("m1-plan.json")), "--to", "lacam")
    assert done.returncode == 2 and "no slow edges" in done.stderr


def test_explain_gives_the_alternative_in_the_planners_format():
    done = run_cli(
        "explain",
        str(example("scenario1.toml")),
        "--plan",
        str(example("scenario1-plan1.json")),
        "-q",
        "why does robot 2 wait at cell 8",
        "-q",
        "why does robot 1 wait at cell 11",
        "--json",
        "--plan-format",
        "eecbs",
    )
    assert done.returncode == 0, done.stderr
    first, second = (json.loads(line) for line in done.stdout.splitlines())
    formatted = first["alternative"]["formatted"]
    assert formatted["format"] == "eecbs" and formatted["text"].startswith("Agent 0: (2,2)->")
    instance = load_instance(example("scenario1.toml"))
    plan = plan_from_eecbs(formatted["text"], instance)
    assert {str(p.agent): list(p.path) for p in plan} == first["alternative"]["plan"]
    assert second["alternative"] is None  # a necessary wait has no alternative to give
    assert list(first) == list(second)  # the record's fields as SEMANTICS.md lists them
    text = run_cli(
        "explain",
        str(example("scenario1.toml")),
        "--plan",
        str(example("scenario1-plan1.json")),
        "-q",
        "why does robot 2 wait at cell 8",
        "--plan-format",
        "tracker",
    )
    assert text.returncode == 0 and "the alternative plan as tracker writes it:\nwu2l\n2lu\n" in text.stdout


def test_explain_says_when_the_alternative_does_not_fit_the_format():
    done = run_cli(
        "explain",
        str(example("m1.toml")),
        "--plan",
        str(example("m1-plan.json")),
        "-q",
        "why does robot 1 charge at 14",
        "--json",
        "--plan-format",
        "lacam",
        "--time-limit",
        "60",
    )
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["outcome"] == "alternative"
    assert record["alternative"]["formatted"] == {
        "format": "lacam",
        "error": "a LaCAM plan has no slow edges (intransit) and no charges",
    }


@pytest.mark.parametrize("fmt", PLAN_FORMATS)
def test_a_planted_collision_survives_every_format_and_check_finds_it(tmp_path, fmt):
    """Agents 1 and 2 of scenario 1 both at 7 at step 1: written in each format, read back, checked."""
    instance = load_instance(example("scenario1.toml"))
    planted = Plan((AgentPlan(1, (11, 7, 6, 5)), AgentPlan(2, (8, 7, 6, 2))))
    path = tmp_path / ("p.json" if fmt == "json" else "p.txt")
    path.write_text(plan_text(planted, instance, fmt))
    found = check_plan(instance, load_plan(path, instance))
    assert [(v.constraint, v.agents, v.time, v.location) for v in found if v.constraint == "collision"] == [
        ("collision", (1, 2), 1, 7),
        ("collision", (1, 2), 2, 6),
    ]
