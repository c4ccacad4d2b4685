"""The goal rule (SEMANTICS.md 2): ``leave`` (the paper's) or ``stay`` (the MAPF benchmarks'), in
every instance format, on the command line, in scripts and snapshots, in the checker and in the
pictures."""

from __future__ import annotations

import dataclasses
import json

import pytest

from conftest import run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.engine import Session, snapshot
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.asp_facts import parse_facts, write_facts
from mmapf_ql.formats.plans import plan_to_json
from mmapf_ql.model import LEAVE, STAY, AgentPlan, Plan
from mmapf_ql.picture import plan_svg
from mmapf_ql.picture.animate import frames
from mmapf_ql.query.ast import SetOption

# cells 1-5 on top, 6-10 below; agent 1 steps from 1 onto its goal 2, agent 2 goes from 5 to 1
TWO_ROWS = '''name = "two-rows"
horizon = 8
max_battery = 10
map = """
. . . . .
. . . . .
"""
[[agent]]
id = 1
start = 1
goal = 2
battery = 1
[[agent]]
id = 2
start = 5
goal = 1
'''
THROUGH = Plan((AgentPlan(1, (1, 2)), AgentPlan(2, (5, 4, 3, 2, 1))))  # passes 2 at step 3
AROUND = Plan((AgentPlan(1, (1, 2)), AgentPlan(2, (5, 10, 9, 8, 7, 6, 1))))  # keeps off 2


@pytest.fixture
def two_rows(write):
    return load_instance(write("two_rows.toml", TWO_ROWS))


def found(instance, plan):
    return [(v.constraint, v.agents, v.time, v.location) for v in check_plan(instance, plan)]


def test_the_rule_is_a_field_of_the_instance(two_rows):
    assert two_rows.at_goal == LEAVE
    stay = two_rows.with_at_goal(STAY)
    assert stay.at_goal == STAY and stay != two_rows and stay.with_at_goal(LEAVE) == two_rows
    assert stay.with_horizon(3).at_goal == STAY
    with pytest.raises(ValueError, match="leave or stay"):
        two_rows.with_at_goal("sit")
    with pytest.raises(dataclasses.FrozenInstanceError):
        stay.at_goal = LEAVE


def test_toml_says_at_goal(write):
    assert load_instance(write("s.toml", 'at_goal = "stay"\n' + TWO_ROWS)).at_goal == STAY
    name, rest = TWO_ROWS.split("\n", 1)
    with pytest.raises(InputError, match='at_goal must be "leave" or "stay", not \'sit\'') as err:
        load_instance(write("bad.toml", f'{name}\nat_goal = "sit"\n{rest}'))
    assert err.value.line == 2


def test_asp_facts_say_at_goal(two_rows):
    stay = two_rows.with_at_goal(STAY)
    text = write_facts(stay)
    assert "at_goal(stay)." in text and "at_goal" not in write_facts(two_rows)
    assert parse_facts(text, name=stay.name) == stay
    base = "#const t=3. #const b=5.\nvertex(1..2). edge(1,2). agent(1). init(1,1). goal(1,2).\n"
    assert parse_facts(base + "at_goal(leave).").at_goal == LEAVE
    with pytest.raises(InputError, match="the goal rule is leave or stay") as err:
        parse_facts(base + "at_goal(sit).", "i.lp")
    assert (err.value.line, err.value.column) == (3, 1)
    with pytest.raises(InputError, match="two goal rules"):
        parse_facts(base + "at_goal(stay). at_goal(leave).")


def test_moving_ai_stays_unless_told(write):
    write("m.map.scen", "version 1\n0\tm.map\t3\t1\t0\t0\t2\t0\t2\n")
    path = write("m.map", "type octile\nheight 1\nwidth 3\nmap\n...\n")
    assert load_instance(path, agents=1).at_goal == STAY
    assert load_instance(path, agents=1, at_goal=LEAVE).at_goal == LEAVE


def test_checker_stay_collisions(two_rows):
    stay = two_rows.with_at_goal(STAY)
    assert found(two_rows, THROUGH) == []
    assert found(stay, THROUGH) == [("collision", (1, 2), 3, 2)]
    assert found(stay, AROUND) == []  # agent 1 stays on 2 with an empty battery: staying does not drain it
    # an agent that ends off its goal breaks the goal rule and does not stay
    short = Plan((AgentPlan(1, (1,)), AgentPlan(2, (5, 10, 9, 8, 7, 6, 1))))
    assert found(stay, short) == [("goal", (1,), None, 2)]


def test_checker_orders_the_pair_as_for_every_collision(write):
    # numbers before names: the staying agent "r1" comes second
    instance = load_instance(write("n.toml", TWO_ROWS.replace("id = 1", 'id = "r1"'))).with_at_goal(STAY)
    plan = Plan((AgentPlan("r1", (1, 2)), AgentPlan(2, (5, 4, 3, 2, 1))))
    assert found(instance, plan) == [("collision", (2, "r1"), 3, 2)]


def test_cli_at_goal_for_every_format(write, tmp_path):
    toml = write("two_rows.toml", TWO_ROWS)
    through = write("through.json", json.dumps(plan_to_json(THROUGH)))
    assert run_cli("check", str(toml), str(through)).returncode == 0
    result = run_cli("check", str(toml), str(through), "--at-goal", "stay", "--json")
    assert result.returncode == 1
    assert json.loads(result.stdout)["violations"] == [
        {"constraint": "collision", "agents": [1, 2], "time": 3, "location": 2}
    ]
    facts = run_cli("convert", str(toml), "--at-goal", "stay")
    assert "at_goal(stay)." in facts.stdout
    lp = write("two_rows.lp", facts.stdout)
    assert run_cli("check", str(lp), str(through)).returncode == 1  # the facts carry the rule
    assert run_cli("check", str(lp), str(through), "--at-goal", "leave").returncode == 0
    write("m.map.scen", "version 1\n0\tm.map\t3\t1\t0\t0\t2\t0\t2\n")
    movingai = write("m.map", "type octile\nheight 1\nwidth 3\nmap\n...\n")
    assert "at_goal(stay)." in run_cli("convert", str(movingai), "--agents", "1").stdout
    assert "at_goal" not in run_cli("convert", str(movingai), "--agents", "1", "--at-goal", "leave").stdout
    bad = run_cli("check", str(toml), str(through), "--at-goal", "sit")
    assert bad.returncode == 2 and "invalid choice: 'sit'" in bad.stderr


def run_script(write, *lines: str):
    write("two_rows.toml", TWO_ROWS)
    write("through.json", json.dumps(plan_to_json(THROUGH)))
    write("around.json", json.dumps(plan_to_json(AROUND)))
    return run_cli("run", str(write("s.mmq", "\n".join(lines) + "\n")))


def test_script_set_at_goal(write):
    result = run_script(
        write,
        'load "two_rows.toml"',
        'plan "around.json"',
        "set at-goal stay",
        "show state",
        "set at-goal leave",
        "show state",
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("at-goal: stay") == 1 and result.stdout.count("at-goal: leave") == 1
    result = run_script(write, 'load "two_rows.toml"', 'plan "through.json"', "set at-goal stay", "show state")
    assert result.returncode == 1
    assert (
        "s.mmq:3:1: the given plan is not valid under at-goal stay: agents 1 and 2 collide at 2 at step 3"
        in result.stderr
    )
    assert "at-goal: leave" in result.stdout  # the refused setting changed nothing
    result = run_script(write, "set at-goal stay")
    assert result.returncode == 1 and "s.mmq:1:1: no instance loaded" in result.stderr
    result = run_script(write, 'load "two_rows.toml"', "set at-goal sit")
    assert result.returncode == 2 and "set at-goal takes one of: leave, stay" in result.stderr  # parsed first


def test_options_accept_at_goal_and_nothing_else():
    options = SessionOptions()
    assert options.apply(SetOption("at-goal", STAY)) == options  # the rule is the instance's
    with pytest.raises(InputError, match="set at-goal takes leave or stay, not 'sit'"):
        options.apply(SetOption("at-goal", "sit"))
    with pytest.raises(InputError, match="unknown option"):
        options.apply(SetOption("at-gaol", STAY))


def test_session_solves_again_under_the_new_rule(two_rows):
    session = Session(two_rows)
    assert session.current_plan().cost.sum_of_costs == 5  # agent 2 passes 2 after agent 1 has left
    session.set_option(SetOption("at-goal", STAY))
    plan = session.current_plan()
    assert session.instance == two_rows.with_at_goal(STAY)
    assert check_plan(session.instance, plan) == [] and found(two_rows.with_at_goal(STAY), THROUGH)
    assert plan.cost.sum_of_costs == 7
    session.set_option(SetOption("at-goal", LEAVE))
    assert session.current_plan().cost.sum_of_costs == 5


def test_snapshot_keeps_the_rule(two_rows):
    session = Session(two_rows.with_at_goal(STAY), AROUND)
    restored = snapshot.loads(snapshot.dumps(session))
    assert restored.instance.at_goal == STAY and restored.instance == session.instance
    assert restored.given_plan == AROUND


def test_pictures_draw_the_agent_on_its_goal_after_its_plan(two_rows):
    stay = two_rows.with_at_goal(STAY)
    leave_fig, stay_fig = plan_svg(two_rows, AROUND), plan_svg(stay, AROUND)
    assert "stays on its goal" not in leave_fig.svg and 'class="stay"' not in leave_fig.svg
    assert 'class="stay"' in stay_fig.svg and "agent 1 stays on 2 from step 2 to 6" in stay_fig.svg
    assert len(frames(leave_fig.panels[0], AROUND)["1"]) == 2
    steps = frames(stay_fig.panels[0], AROUND)["1"]
    assert len(steps) == 7 and steps[1:] == [stay_fig.panels[0].centre(2)] * 6
