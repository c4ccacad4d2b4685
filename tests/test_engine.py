"""The explanation engine: the paper's scenarios as acceptance tests, then every query type with
each outcome it can have, hypothetical chains, snapshots, time limits and bad input."""

from __future__ import annotations

import json

import pytest

from conftest import LONG_SOLVE, RECORD_FIELDS, example, run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.engine import Session, SessionOptions, snapshot
from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.query import parse_query


def ask(session: Session, text: str) -> dict:
    return session.explain(parse_query(text)).to_json()


def violations(record: dict, program: str) -> list[list[tuple]]:
    return [
        [(v["constraint"], tuple(v["agents"]), v["time"], v["location"]) for v in cf["violations"]]
        for cf in record["counterfactuals"]
        if cf["program"] == program
    ]


@pytest.fixture
def scenario1() -> Session:
    return Session(load_instance(example("scenario1.toml")), load_plan(example("scenario1-plan1.json")))


@pytest.fixture(scope="module")
def m1_instance():
    return load_instance(example("m1.toml"))


def m1(instance, **options) -> Session:
    """M1 with a pinned optimal plan, so the questions below are about a known plan."""
    return Session(instance, load_plan(example("m1-plan.json")), SessionOptions(keep=False, **options))


# ---- the paper's scenarios ---------------------------------------------------------------


def test_scenario1_alternative_of_the_same_cost(scenario1):
    record = ask(scenario1, "why does robot 2 wait at cell 8?")
    assert record["type"] == "QW1" and record["outcome"] == "alternative"
    assert record["alternative"]["comparison"] == "same"
    assert record["alternative"]["cost"] == {"sum_of_costs": 7, "makespan": 4, "charges": 0}
    assert record["alternative"]["plan"] == {"1": [11, 11, 7, 6, 5], "2": [8, 7, 6, 2]}  # Plan 2
    assert record["counterfactuals"] == [] and record["optimal"] is True
    assert record["explanation"].startswith("Actually, agent 2 does not have to wait at 8.")
    assert record["stats"]["calls"] == 1 and record["stats"]["models"] >= 1


def test_scenario2_necessary_with_both_counterfactuals(scenario1):
    ask(scenario1, "why does robot 2 wait at cell 8?")
    record = ask(scenario1, "why does robot 1 wait at cell 11?")
    assert record["outcome"] == "necessary" and record["alternative"] is None
    assert violations(record, "current-plan") == [[("collision", (1, 2), 1, 7), ("collision", (1, 2), 2, 6)]]
    any_plan = violations(record, "any-plan")
    assert any_plan[0] == [("collision", (1, 2), 1, 7)]
    assert [("waypoint", (1,), None, 7)] in any_plan  # the tie the paper mentions
    assert len(any_plan) == len({tuple(v) for v in any_plan}) <= 3
    assert (
        "Agent 1 has to wait at 11 in the current plan; otherwise agents 1 and 2 would collide at 7 "
        "at step 1 and at 6 at step 2."
    ) in record["explanation"]
    assert record["stats"]["calls"] >= 3


def test_scenario3_shorter_plan_is_necessary():
    session = Session(load_instance(example("warehouse12.toml")))
    record = ask(session, "why doesn't robot 1 follow a shorter plan whose length is smaller than 22")
    assert record["type"] == "QP1" and record["outcome"] == "necessary"
    kinds = {k for vs in violations(record, "any-plan") for k, a, *_ in vs if a == (1,)}
    assert kinds and kinds <= {"goal", "waypoint"}
    assert "would not reach its goal 144" in record["explanation"] or "waypoint" in record["explanation"]


def test_scenario4_charging_less_is_necessary(m1_instance):
    record = ask(m1(m1_instance), "why doesn't robot 2 charge less than 1 time")
    assert record["type"] == "QC4" and record["outcome"] == "necessary"
    assert violations(record, "current-plan") == [[("min_battery", (2,), 8, 5)]]
    assert violations(record, "any-plan")[0]
    assert "the battery of agent 2 would run out at step 8" in record["explanation"]


def test_scenario5_avoiding_an_edge_gives_a_longer_plan(m1_instance):
    record = ask(m1(m1_instance), "why does robot 1 move from cell 27 to cell 17")
    assert record["type"] == "QP4" and record["outcome"] == "alternative"
    assert record["alternative"]["comparison"] == "worse"
    plan = record["alternative"]["plan"]["1"]
    assert not any(plan[t] == 27 and plan[t + 1] == 17 for t in range(len(plan) - 1))
    assert "Here is an alternative plan that is worse (sum of costs" in record["explanation"]


def test_scenario6_no_solution_and_the_obstacle_to_remove():
    record = ask(Session(load_instance(example("scenario6.toml"))), "why does not the instance have a solution?")
    assert record["type"] == "QU" and record["outcome"] == "no-solution"
    assert violations(record, "obstacles-hard") == [[("collision", (1, 2), 3, 8)]]
    only = violations(record, "obstacles-only")
    assert [("obstacle", (2,), 1, 2)] in only and all(v[0][0] == "obstacle" and v[0][3] == 2 for v in only)
    assert record["explanation"] == (
        "There is no solution because agents 1 and 2 would collide at 8 at "
        "step 3; removing the obstacle at 2 would allow one."
    )


# ---- every type, each outcome --------------------------------------------------------------

CORRIDOR = '''horizon = 4
max_battery = 3
map = """
..C..
"""
[[agent]]
id = 1
start = 1
goal = 5
'''

CASES = [  # (instance, question, outcome, comparison)
    ("scenario1", "why does agent 2 wait at 8", "alternative", "same"),
    ("scenario1", "why does agent 2 wait at 8 at 0", "alternative", "same"),
    ("scenario1", "why does agent 2 wait at 8 at 0 for 1 step", "alternative", "same"),
    ("scenario1", "why doesn't agent 2 wait at 8 at 0 for less than 1 step", "alternative", "same"),
    ("scenario1", "why is there no solution", "solvable", None),
    ("m1", "why does agent 2 charge at 17", "alternative", "worse"),
    ("m1", "why does agent 1 charge at 17", "necessary", None),
    ("m1", "why does agent 1 charge at time 9", "alternative", "worse"),
    ("m1", "why does agent 1 charge at 17 at 9", "alternative", "worse"),
    ("m1", "why doesn't agent 1 have a plan shorter than 16", "necessary", None),
    ("m1", "why does agent 1 visit 2", "alternative", "same"),
    ("m1", "why does agent 1 visit 8", "alternative", "worse"),
    ("m1", "why does agent 1 visit 1", "necessary", None),
    ("m1", "why does agent 1 visit 24 at 5", "alternative", "worse"),
    ("m1", "why does agent 1 visit 1 at 0", "necessary", None),
    ("m1", "why does agent 1 move from 1 to 2", "alternative", "same"),
    ("m1", "why does agent 1 move from 24 to 25", "necessary", None),
    ("m1", "why does agent 1 move from 1 to 2 at 0", "alternative", "same"),
    ("corridor", "why does agent 1 charge at time 2", "necessary", None),
    ("corridor", "why does agent 1 charge at 3 at 2", "necessary", None),
    ("corridor", "why does agent 1 move from 3 to 4 at 2", "necessary", None),
    ("corridor", "why doesn't agent 1 charge less than 1 time", "necessary", None),
]


@pytest.mark.parametrize("name,text,outcome,comparison", CASES, ids=[c[1] for c in CASES])
def test_outcomes(name, text, outcome, comparison, m1_instance, scenario1, write):
    if name == "m1":
        session = m1(m1_instance)
    elif name == "corridor":
        session = Session(load_instance(write("corridor.toml", CORRIDOR)))
    else:
        session = scenario1
    current = session.current_plan()
    record = ask(session, text)
    assert record["outcome"] == outcome
    if comparison:
        alt = record["alternative"]
        assert alt["comparison"] == comparison
        plan = load_plan_json(alt)
        assert check_plan(session.instance, plan) == []
        assert plan != current
    else:
        assert record["alternative"] is None
    if outcome == "necessary":
        assert record["counterfactuals"] and all(
            cf["plan"] is None or cf["violations"] for cf in record["counterfactuals"]
        )
    assert record["explanation"]


def load_plan_json(alt: dict):
    from mmapf_ql.formats.plans import plan_from_json

    return plan_from_json(alt)


@pytest.mark.parametrize(
    "text",
    [
        "why does agent 1 wait at 11 at 0",
        "why does agent 1 wait at 11 at 0 for 1 step",
        "why doesn't agent 1 wait at 11 at 0 for less than 1 step",
    ],
)
def test_wait_types_necessary(text, scenario1):
    ask(scenario1, "why does agent 2 wait at 8")
    record = ask(scenario1, text)
    assert record["outcome"] == "necessary"
    assert violations(record, "current-plan") == [[("collision", (1, 2), 1, 7), ("collision", (1, 2), 2, 6)]]


def test_makespan_objective_compares_by_makespan(m1_instance):
    record = ask(m1(m1_instance, objective="makespan"), "why does agent 1 visit 8")
    assert record["outcome"] == "alternative"
    assert record["alternative"]["cost"]["makespan"] >= 16


def test_weights_change_the_preferred_violation(scenario1):
    ask(scenario1, "why does agent 2 wait at 8")
    scenario1.set_option(parse_set("set weight waypoint 5"))
    record = ask(scenario1, "why does agent 1 wait at 11")
    assert all(v[0] != "waypoint" for vs in violations(record, "any-plan") for v in vs)


def parse_set(text):
    from mmapf_ql.query import parse_statement

    return parse_statement(text)


# ---- hypothetical state ------------------------------------------------------------------


def test_chain_with_undo_and_reset(scenario1):
    plan1 = scenario1.current_plan()
    ask(scenario1, "why does agent 2 wait at 8")
    assert [q.type for q in scenario1.kept] == ["QW1"] and scenario1.current_plan() != plan1
    assert ask(scenario1, "why does agent 1 wait at 11")["outcome"] == "necessary"
    scenario1.undo()
    assert scenario1.kept == () and scenario1.current_plan() == plan1
    assert ask(scenario1, "why does agent 1 wait at 11")["outcome"] == "alternative"
    scenario1.reset()
    assert scenario1.kept == () and scenario1.current_plan() == plan1
    with pytest.raises(InputError, match="nothing to undo"):
        scenario1.undo()


def test_assume_and_accept():
    session = Session(
        load_instance(example("scenario1.toml")), load_plan(example("scenario1-plan1.json")), SessionOptions(keep=False)
    )
    ask(session, "why does agent 2 wait at 8")
    assert session.kept == ()
    plan2 = session.accept()
    assert session.current_plan() == plan2 and len(session.kept) == 1
    session.undo()
    replaced = session.assume(parse_query("why does agent 2 wait at 8"))
    assert replaced is not None and not any(x == 8 for t, x in replaced.waits(2))


def test_assuming_what_no_plan_allows_leaves_no_current_plan(m1_instance):
    session = Session(m1_instance, options=SessionOptions(keep=False))
    robot1 = session.current_plan().of(1)
    assert 17 in {robot1.at(t) for t in robot1.charges}
    assert session.assume(parse_query("why does agent 1 charge at 17")) is None  # it must, to get there
    assert session.current_plan() is None
    with pytest.raises(InputError, match="no current plan"):
        session.require_plan()
    session.undo()
    assert session.current_plan() is not None
    script = f'load "{example("m1.toml")}"\nassume why does agent 1 charge at 17\n'
    out = list(ScriptRunner(example("."), Session(m1_instance)).run(script))[-1]
    assert "there is no current plan now" in out.text


def test_answers_are_cached_per_state(scenario1):
    session = Session(scenario1.instance, options=SessionOptions(keep=False))
    first = session.explain(parse_query("why does agent 1 visit 6"))
    again = session.explain(parse_query("why does  agent 1 visit cell 6?"))
    assert again is first


def test_snapshot_round_trip(scenario1, tmp_path):
    ask(scenario1, "why does agent 2 wait at 8")
    restored = snapshot.loads(snapshot.dumps(scenario1))
    assert restored.kept == scenario1.kept
    assert restored.current_plan() == scenario1.current_plan()
    assert restored.instance == scenario1.instance
    assert ask(restored, "why does agent 1 wait at 11")["outcome"] == "necessary"
    restored.undo()
    assert restored.current_plan() == load_plan(example("scenario1-plan1.json"))


@pytest.mark.parametrize(
    "data,message",
    [
        (b"\x00garbage\xff", "not an mmapf-ql snapshot"),
        (__import__("msgpack").packb({"format": "something-else"}), "no mmapf-ql-session header"),
        (__import__("msgpack").packb({"format": "mmapf-ql-session", "version": 99}), "version 99"),
        (__import__("msgpack").packb({"format": "mmapf-ql-session", "version": 1}), "damaged"),
    ],
)
def test_bad_snapshots_are_clear_errors(data, message):
    with pytest.raises(InputError, match=message):
        snapshot.loads(data)


def test_time_limit_reports_not_optimal():
    session = Session(load_instance(LONG_SOLVE), options=SessionOptions(time_limit=2.0, keep=False))
    record = ask(session, "why does agent 1 visit 2")
    assert record["optimal"] is False
    assert record["outcome"] in ("alternative", "necessary", "unknown")
    if record["alternative"]:
        from mmapf_ql.formats.plans import plan_from_json

        assert check_plan(session.instance, plan_from_json(record["alternative"])) == []


def test_a_time_limit_not_reached_searches_as_no_limit_does():
    """The proof-oriented search runs first under a time limit too: branch-and-bound, which a
    limit used to switch to, enumerated 50-60 plans here where the cores need 2-3 (and on
    generated floors took 5-20x longer to prove the same relaxed programs)."""
    questions = ["why does not agent 2 have a plan shorter than 16", "why does agent 1 charge at 13"]
    runs = []
    for limit in (None, 600.0):
        session = Session(load_instance(example("m2.toml")), options=SessionOptions(time_limit=limit, keep=False))
        session.current_plan()
        runs.append(
            [
                (r["outcome"], r["optimal"], r["alternative"], r["stats"]["models"])
                for r in (ask(session, q) for q in questions)
            ]
        )
    assert runs[0] == runs[1]
    assert all(models <= 5 for *_, models in runs[1])


def test_time_limit_without_any_plan_is_a_clear_error():
    session = Session(load_instance(example("m3.toml")), options=SessionOptions(time_limit=0.001, keep=False))
    out = next(iter(ScriptRunner(example("."), session).run("why does agent 1 visit 25\n")))
    assert out.answer is None and "within the time limit of 0.001 s" in out.error.message


def test_unknown_agent_and_cell_are_errors_not_crashes(scenario1):
    runner = ScriptRunner(example("."), scenario1, file="s.mmq")
    outs = list(runner.run("why does agent 7 wait at 8\nwhy does agent 1 visit 99\nwhy does agent 1 visit 6\n"))
    assert "unknown agent 7" in outs[0].error.message and outs[0].error.line == 1
    assert "unknown place 99" in outs[1].error.message and outs[1].error.line == 2
    assert outs[2].answer is not None


# ---- the CLI -------------------------------------------------------------------------------


def test_cli_explain_json_chain():
    done = run_cli(
        "explain",
        "examples/scenario1.toml",
        "--plan",
        "examples/scenario1-plan1.json",
        "-q",
        "why does robot 2 wait at cell 8?",
        "-q",
        "why does robot 1 wait at cell 11?",
        "--json",
    )
    assert done.returncode == 0, done.stderr
    first, second = [json.loads(line) for line in done.stdout.splitlines()]
    assert (first["outcome"], second["outcome"]) == ("alternative", "necessary")
    assert set(first) == set(RECORD_FIELDS)
    assert set(first["stats"]) == {"calls", "models", "seconds"}


def test_cli_run_parses_the_whole_script_before_it_solves(tmp_path):
    script = tmp_path / "s.mmq"
    script.write_text(
        f'load "{example("scenario1.toml")}"\nwhy does agent 1 visit 6\n'
        "why does agent wait at 8\nwhy does agent 1 vist 3\n"
    )
    done = run_cli("run", str(script))
    assert done.returncode == 2 and done.stdout == ""  # nothing solved
    assert "s.mmq:3:16: expected an agent id" in done.stderr and "s.mmq:4" in done.stderr
    done = run_cli(
        "explain", str(example("scenario1.toml")), "-q", "why does agent 1 visit 6", "-q", "why does agent wait at 8"
    )
    assert done.returncode == 2 and done.stdout == "" and "--query 2:1:16" in done.stderr


def test_cli_run_goes_on_after_lines_that_fail(tmp_path):
    script = tmp_path / "s.mmq"
    script.write_text(f'load "{example("scenario1.toml")}"\nwhy does agent 9 visit 3\nwhy does agent 1 visit 6\n')
    done = run_cli("run", str(script))
    assert done.returncode == 1
    assert "s.mmq:2" in done.stderr
    assert "? why does agent 1 visit 6" in done.stdout and "Traceback" not in done.stderr


def test_cli_run_stdin_save_and_restore(tmp_path):
    state = tmp_path / "state.msgpack"
    done = run_cli(
        "run",
        "-",
        "--json",
        "--save",
        str(state),
        stdin=f'load "{example("scenario1.toml")}"\nplan "{example("scenario1-plan1.json")}"\n'
        "why does agent 2 wait at 8\n",
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.splitlines()[-1])["outcome"] == "alternative"
    done = run_cli(
        "run", "-", "--json", "--restore", str(state), stdin="why does agent 1 wait at 11\nshow assumptions\n"
    )
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in done.stdout.splitlines()]
    assert records[0]["outcome"] == "necessary"
    assert "why does agent 2 wait at 8" in records[1]["text"]
    (tmp_path / "bad.msgpack").write_bytes(b"nope")
    done = run_cli("run", "-", "--restore", str(tmp_path / "bad.msgpack"), stdin="")
    assert done.returncode == 2 and "not an mmapf-ql snapshot" in done.stderr
