"""Real floors end to end: a Moving AI map with LaCAM's plan, as a user asks about it, from the
command line and from a script (examples/random10.toml points at bench/real/)."""

from __future__ import annotations

import json

import pytest

from conftest import ROOT, example, run_cli
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance

REAL = ROOT / "bench" / "real"
LACAM10 = REAL / "plans" / "lacam-random-32-32-10-random-1-N10.txt"


def test_a_toml_floor_can_be_a_benchmark_map():
    floor = load_instance(example("random10.toml"))
    assert (floor.name, len(floor.agents), len(floor.vertices), floor.horizon, floor.at_goal) == (
        "random10",
        10,
        1024,
        60,
        "stay",
    )
    assert floor.agents[8].start == 10 * 32 + 29 + 1  # the scenario's (29, 10)


@pytest.mark.parametrize(
    "table,message",
    [
        ('[movingai]\nmap = "../bench/real/random-32-32-10.map"\n', "missing key 'agents'"),
        ("movingai = 5\n", "is a table"),
        ('[movingai]\nmap = "nowhere.map"\nagents = 2\n', "nowhere.map"),
        ('at_goal = "hover"\n[movingai]\nmap = "../bench/real/random-32-32-10.map"\nagents = 2\n', "at_goal"),
    ],
)
def test_a_benchmark_table_that_does_not_fit(tmp_path, table, message):
    path = example("random10.toml").parent / "bad-benchmark.toml"
    path.write_text(table, encoding="utf-8")
    try:
        with pytest.raises(InputError, match=message):
            load_instance(path)
    finally:
        path.unlink()


def test_a_script_about_lacams_plan():
    done = run_cli("run", "examples/real.mmq", "--json")
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in done.stdout.splitlines()]
    answers = [r for r in records if "outcome" in r]
    assert [a["outcome"] for a in answers] == ["alternative", "necessary", "necessary", "alternative"]
    assert all(a["optimal"] for a in answers)
    assert answers[0]["alternative"]["comparison"] == "better" and answers[0]["at_goal"] == "stay"
    assert "at_goal" not in answers[-1]  # after set at-goal leave: the record of SEMANTICS.md 5


def test_a_real_floor_explained_exactly_and_fast(tmp_path):
    """LaCAM's plan for 10 agents on random-32-32-10: the optimum is the sum of shortest paths
    (232, LaCAM's is 238), and a wait in LaCAM's plan has a better alternative."""
    done = run_cli(
        "explain",
        str(REAL / "random-32-32-10.map"),
        "--scen",
        str(REAL / "random-32-32-10-random-1.scen"),
        "--agents",
        "10",
        "--horizon",
        "60",
        "--plan",
        str(REAL / "plans" / "lacam-random-32-32-10-random-1-N10.txt"),
        "-q",
        "why does agent 5 wait at 552 at 13",
        "-q",
        "why does agent 9 visit 350 at 0",
        "--json",
    )
    assert done.returncode == 0, done.stderr
    import json

    first, second = (json.loads(line) for line in done.stdout.splitlines())
    assert (first["outcome"], first["alternative"]["comparison"], first["optimal"]) == ("alternative", "better", True)
    assert first["alternative"]["cost"]["sum_of_costs"] == 232
    assert second["outcome"] == "necessary" and second["optimal"]  # it starts there
