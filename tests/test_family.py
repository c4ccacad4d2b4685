"""The family benchmark's kept plans (bench/family.py --plans): two versions of the engine must be
asked the same questions, so a kept plan is read back, not solved again, and a kept file that is
not a plan of its instance stops the run with its name."""

from __future__ import annotations

import json
import sys

import pytest

from conftest import ROOT
from mmapf_ql.check import check_plan
from mmapf_ql.formats.plans import plan_from_json, plan_to_json
from mmapf_ql.model import AgentPlan

sys.path.insert(0, str(ROOT / "bench"))
import family
from generate import FAMILIES, generate


def test_the_plan_asked_about_is_kept_and_read_back(tmp_path, capsys):
    kept = tmp_path / "m1-0.json"
    argv = ["--family", "m1", "--seeds", "1", "--sample", "1", "--levers", "auto", "--plans", str(tmp_path)]
    assert family.main(argv) == 0 and kept.exists()
    instance, optimum = generate(FAMILIES["m1"], 0), plan_from_json(json.loads(kept.read_text()))
    assert check_plan(instance, optimum) == []
    # a plan that is not the optimum (one agent waits on its goal a step longer) is what is asked about
    for p in optimum:
        slower = optimum.replace(AgentPlan(p.agent, (*p.path, p.path[-1]), p.charges))
        if check_plan(instance, slower) == []:
            break
    else:
        pytest.fail("no agent can wait on its goal a step longer")
    kept.write_text(json.dumps(plan_to_json(slower)))
    assert family.plan_asked_about(instance, 60.0, kept) == slower != optimum


def test_a_kept_file_that_is_not_a_plan_of_the_instance(tmp_path):
    kept = tmp_path / "m1-0.json"
    kept.write_text(json.dumps({"plan": {"1": [1, 2], "2": [3]}}))
    with pytest.raises(SystemExit, match=r"m1-0\.json: not a plan of this instance"):
        family.plan_asked_about(generate(FAMILIES["m1"], 0), 60.0, kept)


def test_the_stay_rule_asks_about_its_own_plans(tmp_path, capsys):
    """Under ``--at-goal stay`` the floors are asked about as the stay rule has them, and their plans
    are kept apart from the leave rule's (where an arrived agent blocks its goal, they differ)."""
    argv = ["--family", "m1", "--seeds", "1", "--sample", "1", "--levers", "auto", "--plans", str(tmp_path)]
    assert family.main([*argv, "--at-goal", "stay"]) == 0
    assert "(at goal: stay)" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["m1-0-stay.json"]
    instance = generate(FAMILIES["m1"], 0).with_at_goal("stay")
    kept = plan_from_json(json.loads((tmp_path / "m1-0-stay.json").read_text()))
    assert check_plan(instance, kept) == []
