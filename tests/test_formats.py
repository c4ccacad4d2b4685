"""Instance and plan formats: loading, round trips, and every refusal of bad input."""

from __future__ import annotations

import dataclasses

import pytest

from conftest import EXAMPLES, example
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.asp_facts import parse_facts, write_facts
from mmapf_ql.formats.plans import (
    load_plan,
    plan_from_facts,
    plan_from_json,
    plan_from_table,
    plan_table,
    plan_to_facts,
    plan_to_json,
)
from mmapf_ql.model import INTRANSIT, SLOW, AgentPlan, Plan


def test_scenario1_toml_is_the_papers_floor():
    inst = load_instance(example("scenario1.toml"))
    assert inst.vertices == tuple(range(1, 13))
    assert len(inst.edges) == 2 * (3 * 3 + 2 * 4)
    assert [(a.id, a.start, a.goal, a.waypoints) for a in inst.agents] == [(1, 11, 5, (7,)), (2, 8, 2, (7,))]
    assert inst.horizon == 4 and inst.grid.rows == 3 and inst.grid.cols == 4


def test_slow_zone_cells_and_edge_overrides(write):
    inst = load_instance(
        write(
            "w.toml",
            'horizon = 5\nmax_battery = 3\nmap = """\n.S.\n"""\n'
            '[[edge]]\nfrom = 1\nto = 2\nmode = "normal"\nboth_ways = false\n'
            "[[agent]]\nid = 1\nstart = [1, 1]\ngoal = [1, 3]\n",
        )
    )
    modes = inst.edge_modes
    assert modes[(1, 2)] == "n" and modes[(2, 1)] == SLOW and modes[(2, 3)] == SLOW
    assert inst.agents[0].battery == 3 and inst.agents[0].goal == 3


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.stem)
def test_facts_round_trip(path):
    inst = load_instance(path)
    again = parse_facts(write_facts(inst), name=inst.name)
    assert again == inst


def test_facts_accept_ranges_strings_and_comments():
    inst = parse_facts(
        "#const t=3. #const b=5.\n%* block\ncomment *%\nvertex(1..3). % line\n"
        'edge(1,2). edge(2,3). mode(2,3,"s").\nagent(r1). init(r1,1). goal(r1,3).\n'
    )
    assert inst.vertices == (1, 2, 3) and inst.edge_modes[(2, 3)] == "s"
    assert inst.agents[0].id == "r1" and inst.agents[0].battery == 5


@pytest.mark.parametrize(
    "text,message,line,column",
    [
        ("#const t=3. #const b=5.\n#script (python)\nimport os\n#end.", "#script is not allowed", 2, 1),
        ('#const t=3. #const b=5.\n#include "other.lp".', "#include is not allowed", 2, 1),
        ("#const t=3. #const b=5.\nvertex(X) :- agent(X).", "expected a ground term", 2, 8),
        ("#const t=3. #const b=5.\nvertex(1) :- agent(1).", "facts only, no rules", 2, 11),
        ("#const t=3. #const b=5.\nrobot(1).", "unknown predicate robot/1", 2, 1),
        ("#const t=3. #const horizon=5.", "unknown constant 'horizon'", 1, 20),
        ('#const t=3. #const b=5.\nvertex("a). #script").', "is not a name", 2, 8),
        ("#const t=3.\nvertex(1).", "missing #const b", None, None),
        ("#const t=3. #const b=5.\nvertex(1). edge(1,2).", "2 is not a vertex", 2, 12),
        ("#const t=3. #const b=5.\nvertex(1). agent(1). init(1,1).", "agent 1 has no goal", 2, 12),
    ],
)
def test_facts_refusals_name_line_and_column(text, message, line, column):
    with pytest.raises(InputError) as err:
        parse_facts(text, "inst.lp")
    assert message in err.value.message
    assert (err.value.line, err.value.column) == (line, column)
    assert err.value.file == "inst.lp"


@pytest.mark.parametrize(
    "text,message",
    [
        ('horizon = 4\nmap = """\n..\n"""\n[[agent]]\nid = 1\nstart = 1\ngoal = 2\n', "missing key 'max_battery'"),
        (
            'horizon = 4\nmax_battery = 3\nmap = """\n.X\n"""\n[[agent]]\nid = 1\nstart = 1\ngoal = 2\n',
            "unknown cell 'X'",
        ),
        ('horizon = 4\nmax_battery = 3\nmap = """\n..\n...\n"""\n', "row 2 has 3 cells"),
        (
            'horizon = 4\nmax_battery = 3\nmap = """\n..\n"""\n[[agent]]\nid = 1\nstart = 1\ngoal = 9\n',
            "cell 9 is outside the map",
        ),
        (
            'horizon = 4\nmax_battery = 3\nmap = """\n..\n"""\n[[agent]]\nid = 1\nstart = 1\ngoal = 2\nbattery = 7\n',
            "battery must be an integer in 0..3",
        ),
        ('horizon = 4\nmax_battery = 3\nmap = """\n..\n"""\n', "no [[agent]] tables"),
        ("horizon = = 4", "invalid TOML"),
    ],
)
def test_toml_refusals(write, text, message):
    with pytest.raises(InputError) as err:
        load_instance(write("bad.toml", text))
    assert message in str(err.value)


def test_toml_error_points_at_the_line(write):
    with pytest.raises(InputError) as err:
        load_instance(write("bad.toml", 'horizon = 4\nmax_battery = 3\nmap = """\n.X\n"""\n'))
    assert err.value.line == 4


def test_missing_and_unknown_files(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_instance(tmp_path / "nope.toml")
    (tmp_path / "x.yaml").write_text("")
    with pytest.raises(InputError, match="unknown instance format"):
        load_instance(tmp_path / "x.yaml")


def test_movingai_import(write):
    map_path = write("tiny.map", "type octile\nheight 3\nwidth 4\nmap\n..@.\n.T..\n....\n")
    write(
        "tiny.map.scen",
        "version 1\n0\ttiny.map\t4\t3\t0\t0\t3\t2\t5.0\n0\ttiny.map\t4\t3\t3\t0\t0\t2\t5.0\n"
        "0\ttiny.map\t4\t3\t1\t2\t2\t2\t1.0\n",
    )
    inst = load_instance(map_path, agents=2, charging=(5,), max_battery=9)
    assert inst.obstacles == frozenset({3, 6}) and inst.charging == frozenset({5})
    assert [(a.start, a.goal, a.battery) for a in inst.agents] == [(1, 12, 9), (4, 9, 9)]
    assert inst.horizon == 12 and len(inst.vertices) == 12
    with pytest.raises(InputError, match="3 agents, 5 asked for"):
        load_instance(map_path, agents=5)


def test_movingai_terrains(write):
    # . G passable, @ O T obstacles, S swamp (a slow zone), W water (joined to water only)
    map_path = write("t.map", "type octile\nheight 2\nwidth 5\nmap\n.GS@W\nOT.WW\n")
    write("t.map.scen", "version 1\n0\tt.map\t5\t2\t0\t0\t4\t1\t5.0\n")
    inst = load_instance(map_path, agents=1)
    assert inst.obstacles == frozenset({4, 6, 7})
    modes = inst.edge_modes
    assert modes[(2, 3)] == modes[(3, 2)] == modes[(3, 8)] == modes[(3, 4)] == SLOW  # every edge at the swamp
    assert modes[(1, 2)] == modes[(6, 7)] == "n"
    water = {5, 9, 10}
    assert {(x, y) for x, y in modes if x in water or y in water} == {(5, 10), (10, 5), (9, 10), (10, 9)}
    assert len(inst.vertices) == 10  # water and obstacles stay vertices


@pytest.mark.parametrize(
    "scen,agents,message,line,column",
    [
        ("version 1\n0\ttiny.map\t4\t3\t4\t0\t0\t0\t1\n", 1, "(4, 0) is outside the 4 x 3 map", 2, 16),
        ("version 1\n0\ttiny.map\t4\t3\t0\t0\t1\t3\t1\n", 1, "(1, 3) is outside the 4 x 3 map", 2, 20),
        ("version 1\n0\ttiny.map\t4\t3\t0\t0\t1\t-1\t1\n", 1, "(1, -1) is outside the 4 x 3 map", 2, 20),
        ("version 1\n0\ttiny.map\t4\t3\t0\t0\t1\t1\t1\n", 0, "must be at least 1, not 0", None, None),
        ("version 1\n0\ttiny.map\t4\t3\t0\t0\t1\t1\t1\n", 2, "the scenario has 1 agents, 2 asked for", None, None),
    ],
)
def test_movingai_scenario_refusals(write, scen, agents, message, line, column):
    map_path = write("tiny.map", "type octile\nheight 3\nwidth 4\nmap\n....\n....\n....\n")
    write("tiny.map.scen", scen)
    with pytest.raises(InputError) as err:
        load_instance(map_path, agents=agents)
    assert message in err.value.message
    assert (err.value.file.endswith("tiny.map.scen"), err.value.line, err.value.column) == (True, line, column)


def test_movingai_bad_header(write):
    with pytest.raises(InputError, match="starts with 'type octile'"):
        load_instance(write("bad.map", "type octile\nmap\n...\n"))


PLAN = Plan((AgentPlan(1, (1, 2, INTRANSIT, 4, 4), (1,)), AgentPlan("r2", (4, 3, 2), ())))


def test_plan_formats_round_trip():
    assert plan_from_json(plan_to_json(PLAN)) == PLAN
    assert plan_from_facts(plan_to_facts(PLAN)) == PLAN
    assert plan_from_table(plan_table(PLAN)) == PLAN


def test_plan_table_is_the_papers_figure():
    plan = load_plan(example("scenario1-plan1.json"))
    assert plan_table(plan).splitlines() == [
        "Time  A1  A2",
        "   0  11   8",
        "   1   7   8",
        "   2   6   7",
        "   3   5   6",
        "   4   -   2",
    ]


def test_plan_refusals(write):
    with pytest.raises(InputError, match="invalid JSON") as err:
        load_plan(write("p.json", '{"plan": {"1": [1,}}'))
    assert err.value.line == 1
    with pytest.raises(InputError, match="not a vertex"):
        load_plan(write("p.json", '{"plan": {"1": [1, "A-B"]}}'))
    with pytest.raises(InputError, match="no plan/3 fact for time 1"):
        load_plan(write("p.lp", "plan(1,0,1). plan(1,2,3)."))
    with pytest.raises(InputError, match="unknown predicate"):
        load_plan(write("p.lp", "plan(1,0,1). move(1,0,2)."))


def test_instance_dataclasses_are_frozen():
    inst = load_instance(example("scenario1.toml"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        inst.horizon = 5
