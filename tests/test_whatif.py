"""What-if questions (SEMANTICS.md 6, WI1-WI8): changes of the instance kept in the session like
assumptions (stacked, undone, reset, shown, saved in snapshots, in the daemon's and the language
server's sessions), their outcomes against the plain program on the changed floor, and the
changes that leave no solution or no instance."""

from __future__ import annotations

import json
import os
import sys
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import EXAMPLES, ROOT, example, run_cli
from foils import reference
from mmapf_ql.check import check_plan
from mmapf_ql.engine import Session, SessionOptions, snapshot
from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.engine.whatif import apply, restricting
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.model import NORMAL, SLOW, Edge
from mmapf_ql.pipe.client import DaemonClient
from mmapf_ql.query import Query, parse_query, parse_script
from mmapf_ql.query.semantic import QueryError, problems
from mmapf_ql.vocabulary import QueryId

sys.path.insert(0, str(ROOT / "bench"))
from family_floors import family_floors
from generate import generate


def corridor(**options) -> Session:
    return Session(load_instance(example("corridor.toml")), options=SessionOptions(**options))


def ask(session: Session, text: str) -> dict:
    return session.explain(parse_query(text)).to_json()


# ---- the changes ---------------------------------------------------------------------------


def test_each_change_makes_its_instance():
    base = load_instance(example("m1.toml"))
    assert 12 in apply(base, parse_query("what if 12 were blocked")).obstacles
    assert 15 not in apply(base, parse_query("what if 15 were free")).obstacles
    assert 1 in apply(base, parse_query("what if there were a station at 1")).charging
    assert 14 not in apply(base, parse_query("what if there were no station at 14")).charging
    normal = apply(base, parse_query("what if the edge from 3 to 4 were normal"))
    assert normal.edge_modes[(3, 4)] == normal.edge_modes[(4, 3)] == NORMAL
    slow = apply(base, parse_query("what if the edge from 1 to 2 were slow"))
    assert slow.edge_modes[(1, 2)] == slow.edge_modes[(2, 1)] == SLOW and slow.edge_modes[(2, 3)] == NORMAL
    agent = lambda text: apply(base, parse_query(text)).agent(1)  # noqa: E731
    assert agent("what if agent 1 started at 2").start == 2
    assert agent("what if agent 1 had its goal at 20").goal == 20
    assert agent("what if agent 1 had battery 3").battery == 3
    assert agent("what if agent 1 had waypoint 11").waypoints == (*base.agent(1).waypoints, 11)
    assert 7 not in agent("what if agent 1 had no waypoint 7").waypoints
    assert apply(base, parse_query("what if agent 2 were not there")).agent_ids == (1,)
    assert apply(base, parse_query("what if the horizon were 30")).horizon == 30
    assert restricting(base, parse_query("what if 12 were blocked"))
    assert not restricting(base, parse_query("what if 15 were free"))
    assert restricting(base, parse_query("what if the horizon were 17"))


def test_a_what_if_record_has_its_change():
    session = corridor()
    record = ask(session, "what if the edge from 1 to 6 were slow")  # into the wall: no plan uses it
    assert record["type"] == "WI5" and record["outcome"] == "unchanged"
    assert record["change"] == {
        "type": "WI5",
        "kind": "edge-mode",
        "text": "what if the edge from 1 to 6 were slow",
        "place": 1,
        "to": 6,
        "mode": "slow",
    }
    assert record["alternative"] is None and record["counterfactuals"] == [] and record["optimal"] is True
    record = ask(session, "what if agent 2 had battery 4")
    assert record["change"]["battery"] == 4 and record["change"]["what"] == "battery"
    assert ask(session, "what if the horizon were 15")["change"]["horizon"] == 15


def test_blocking_the_only_corridor_leaves_no_solution_and_names_the_obstacle_to_remove():
    session = corridor()
    record = ask(session, "what if 8 were blocked")
    assert record["type"] == "WI1" and record["outcome"] == "no-solution"
    programs = {cf["program"] for cf in record["counterfactuals"]}
    assert programs == {"obstacles-hard", "obstacles-only"}
    only = [cf for cf in record["counterfactuals"] if cf["program"] == "obstacles-only"]
    assert {v["location"] for v in only[0]["violations"]} == {8}
    assert "removing the obstacle at 8 would allow one" in record["explanation"]
    assert session.current_plan() is None
    with pytest.raises(InputError, match="no solution"):
        session.explain(parse_query("why does agent 1 visit 3"))
    session.undo()
    assert session.current_plan() is not None and 8 not in session.instance.obstacles


def test_blocking_an_agents_start_is_no_solution_with_qus_explanation_not_a_traceback():
    session = corridor()
    record = ask(session, "what if 1 were blocked")  # agent 1 starts on 1
    assert record["outcome"] == "no-solution"
    assert "removing the obstacle at 1 would allow one" in record["explanation"]
    done = run_cli("explain", str(example("corridor.toml")), "-q", "what if cell 20 were blocked", "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["outcome"] == "no-solution"


def test_changes_that_cannot_be_made_are_clear_errors():
    session = corridor()
    with pytest.raises(QueryError, match="a battery holds at most 30"):
        session.explain(parse_query("what if agent 1 had battery 31"))
    with pytest.raises(QueryError, match="unknown place 99"):
        session.explain(parse_query("what if 99 were blocked"))
    with pytest.raises(QueryError, match="there is no edge from 1 to 7"):
        session.explain(parse_query("what if the edge from 1 to 7 were slow"))
    assert session.kept == () and session.instance is session.base
    solo = Session(
        load_instance(example("corridor.toml")).with_agents((load_instance(example("corridor.toml")).agent(1),))
    )
    assert [p.message for p in problems(parse_query("what if agent 1 were not there"), solo.instance)] == [
        "agent 1 is the only agent: without it there is no instance"
    ]


def test_a_change_that_changes_nothing_says_so():
    session = corridor()
    session.prepare()
    record = ask(session, "what if 6 were blocked")  # it is an obstacle already
    assert record["outcome"] == "unchanged" and record["stats"]["calls"] == 0
    assert "(6 is blocked already: nothing changes)" in record["explanation"]


# ---- outcomes ------------------------------------------------------------------------------


def test_replanned_compares_with_the_current_plan_and_lists_what_it_breaks():
    session = corridor()
    before = session.current_plan()
    record = ask(session, "what if 12 were free")
    assert record["outcome"] == "replanned" and record["alternative"]["comparison"] == "better"
    assert record["alternative"]["cost"]["sum_of_costs"] < before.cost.sum_of_costs
    assert record["counterfactuals"][0]["program"] == "current-plan"
    assert record["counterfactuals"][0]["violations"] == []  # the current plan still works there
    assert session.current_plan() != before and session.current_plan().cost.sum_of_costs == 16
    record = ask(session, "what if the edge from 2 to 3 were slow")
    assert record["outcome"] == "replanned"
    assert {v["constraint"] for v in record["counterfactuals"][0]["violations"]} == {"non_edge"}
    assert "the current plan would not work: agent 1 moves from 2 to 3 at step 1" in record["explanation"]


def test_a_restricting_change_the_optimal_plan_keeps_is_unchanged_without_a_search():
    session = corridor()
    session.prepare()
    record = ask(session, "what if agent 1 had waypoint 2")  # it passes 2 anyway
    assert record["outcome"] == "unchanged" and record["optimal"] and record["stats"]["calls"] == 0
    assert "the current plan stays as it is" in record["explanation"]
    record = ask(session, "what if 4 were blocked")  # agent 2's only way to its goal 5
    assert record["outcome"] == "no-solution"


def test_removing_an_agent_keeps_the_others_plans():
    session = corridor()
    assert ask(session, "what if agent 2 were not there")["outcome"] == "unchanged"  # agent 1 never waits
    session.undo()
    record = ask(session, "what if agent 1 were not there")
    assert record["outcome"] == "replanned"  # agent 2 no longer waits for it
    assert record["counterfactuals"][0]["violations"] == []
    assert set(record["alternative"]["plan"]) == {"2"}
    assert session.current_plan().cost.sum_of_costs == 7


# ---- the session: stacking, undo, reset, show, snapshots ----------------------------------


def test_changes_stack_and_undo_in_order():
    session = corridor()
    plans = [session.current_plan()]
    for text in ("what if 12 were free", "what if 7 were free", "what if the horizon were 20"):
        session.explain(parse_query(text))
        plans.append(session.current_plan())
    assert [q.type for q in session.changes] == ["WI2", "WI2", "WI8"]
    assert session.instance.horizon == 20 and not {7, 12} & session.instance.obstacles
    assert plans[2].cost.sum_of_costs == 12  # both cells free: agent 1 takes 2, 7, 12, 17
    session.explain(parse_query("why does agent 1 visit 7"))  # asked on the changed floor, kept with keep on
    assert [q.type for q in session.kept] == ["WI2", "WI2", "WI8", "QP2"]
    session.undo()
    assert session.current_plan() == plans[3]
    session.undo()
    assert session.instance.horizon == 16 and session.current_plan() == plans[2]
    session.undo()
    assert 7 in session.instance.obstacles and session.current_plan() == plans[1]
    session.reset()
    assert session.instance is session.base and session.current_plan() == plans[0] and session.kept == ()


def test_show_state_lists_the_changes(tmp_path):
    script = tmp_path / "w.mmq"
    script.write_text(
        f'load "{example("corridor.toml")}"\nwhat if 12 were free\nassume why does not agent 2 visit 12\n'
        "show state\nundo\nundo\nshow assumptions\n"
    )
    done = run_cli("run", str(script))
    assert done.returncode == 0, done.stderr
    assert "1. what if 12 were free  (a change of the instance)" in done.stdout
    assert "2. why does not agent 2 visit 12" in done.stdout
    assert "floor changes: 12 were free" in done.stdout
    assert "undone: what if 12 were free (the floor is as before it" in done.stdout
    assert done.stdout.rstrip().endswith("assumptions: none")


def test_snapshots_keep_the_changes_and_their_order(tmp_path):
    session = corridor()
    session.explain(parse_query("what if 12 were free"))
    session.assume(parse_query("why does agent 1 visit 13"))
    session.explain(parse_query("what if the horizon were 20"))
    restored = snapshot.loads(snapshot.dumps(session))
    assert restored.kept == session.kept and restored.instance == session.instance
    assert restored.base == session.base and 12 in restored.base.obstacles
    assert restored.current_plan() == session.current_plan()
    restored.undo()
    session.undo()
    assert restored.instance == session.instance and restored.current_plan() == session.current_plan()
    restored.undo()
    restored.undo()
    assert restored.instance == restored.base and restored.kept == ()
    save = tmp_path / "s.msgpack"
    script = tmp_path / "w.mmq"
    script.write_text(f'load "{example("corridor.toml")}"\nwhat if 12 were free\n')
    assert run_cli("run", str(script), "--save", str(save)).returncode == 0
    after = tmp_path / "after.mmq"
    after.write_text("show state\nundo\nshow state\n")
    done = run_cli("run", str(after), "--restore", str(save))
    assert done.returncode == 0, done.stderr
    assert "floor changes: 12 were free" in done.stdout and "floor changes: none" in done.stdout


def test_a_plan_given_after_a_change_is_about_the_changed_floor(tmp_path):
    session = corridor()
    session.explain(parse_query("what if 12 were free"))
    plan = session.current_plan()
    session.use_plan(plan)  # folds the change into the floor: the plan is about it
    assert session.kept == () and 12 not in session.base.obstacles
    assert 12 in {x for p in plan for x in p.path}  # agent 1 steps aside into 12
    with pytest.raises(InputError, match="not valid"):
        corridor().use_plan(plan)  # on the floor before the change it is not a plan


def test_the_daemon_keeps_changes_per_client(daemon):
    a, b = DaemonClient(daemon), DaemonClient(daemon)
    for client in (a, b):
        client.call("open", {"base": str(EXAMPLES), "file": "x.mmq", "options": {}})
        client.call("line", {"line": 1, "text": 'load "corridor.toml"'})
    record = a.call("line", {"line": 2, "text": "what if 12 were free"})["json"]
    assert record["type"] == "WI2" and record["outcome"] == "replanned"
    assert "12 were free" in a.call("line", {"line": 3, "text": "show state"})["text"]
    assert "floor changes: none" in b.call("line", {"line": 3, "text": "show state"})["text"]
    assert a.call("line", {"line": 4, "text": "undo"})["text"].startswith("undone: what if 12 were free")
    a.close()
    b.close()


# ---- against the plain program on the changed floor ----------------------------------------


def _changes(instance, rnd: int) -> list[Query]:
    cells = [v for v in instance.vertices if v not in instance.obstacles]
    starts = {a.start for a in instance.agents}
    out = [Query(QueryId.WI1, place=cells[rnd % len(cells)])]
    out += [Query(QueryId.WI2, place=x) for x in sorted(instance.obstacles, key=str)[:1]]
    out += [Query(QueryId.WI3, place=cells[(rnd // 3) % len(cells)])]
    out += [Query(QueryId.WI4, place=x) for x in sorted(instance.charging, key=str)[:1]]
    edge = instance.edges[rnd % len(instance.edges)]
    out.append(Query(QueryId.WI5, place=edge.src, to=edge.dst, what="normal" if edge.slow else "slow"))
    agent = instance.agents[rnd % len(instance.agents)]
    free = [x for x in cells if x not in starts]
    out.append(Query(QueryId.WI6, agent.id, free[rnd % len(free)], what="goal"))
    out.append(Query(QueryId.WI6, agent.id, count=max(0, agent.battery - 2), what="battery"))
    out.append(Query(QueryId.WI6, agent.id, cells[(rnd // 5) % len(cells)], what="waypoint"))
    out.append(Query(QueryId.WI7, agent.id))
    out.append(Query(QueryId.WI8, count=max(0, instance.horizon - 1 - rnd % 2)))
    return [q for q in out if not problems(q, instance)]


@settings(
    max_examples=int(os.environ.get("WHATIF_EXAMPLES", 25)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    spec=family_floors(),
    seed=st.integers(0, 10_000),
    rule=st.sampled_from(["leave", "stay"]),
    pick=st.integers(0, 10_000),
    strategy=st.sampled_from(["auto", "horizon", "bounded", "native"]),
)
def test_what_if_answers_as_the_plain_program_on_the_changed_floor(spec, seed, rule, pick, strategy):
    try:
        instance = generate(spec, seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    session = Session(instance, options=SessionOptions(keep=False, time_limit=None, strategy=strategy))
    before = session.current_plan()
    assume(before is not None)
    changes = _changes(instance, pick)
    change = changes[pick % len(changes)]
    record = session.explain(change)
    assert record.optimal
    changed = _by_hand(instance, change)
    best = reference(changed, "", "soc")
    kept = (
        before if change.type != "WI7" else replace(before, agents=tuple(p for p in before if p.agent != change.agent))
    )
    if best is None:
        assert record.outcome == "no-solution" and session.current_plan() is None
        return
    assert session.current_plan() is not None
    assert list(session.current_plan().cost.key("soc")) == best
    assert check_plan(changed, session.current_plan()) == []
    if record.outcome == "unchanged":
        assert check_plan(changed, kept) == [] and list(kept.cost.key("soc")) == best
    else:
        assert record.outcome == "replanned"
        assert check_plan(changed, kept) != [] or list(kept.cost.key("soc")) > best
        assert record.counterfactuals[0].program == "current-plan"
        assert {v.constraint for v in record.counterfactuals[0].violations} == {
            v.constraint for v in check_plan(changed, kept)
        }
    session.undo()
    assert session.instance == instance and session.current_plan() == before


def _by_hand(instance, change: Query):
    """The changed instance, built here from SEMANTICS.md 6's table (not engine/whatif.py)."""
    x = change.place
    match change.type:
        case "WI1":
            return replace(instance, obstacles=instance.obstacles | {x})
        case "WI2":
            return replace(instance, obstacles=instance.obstacles - {x})
        case "WI3":
            return replace(instance, charging=instance.charging | {x})
        case "WI4":
            return replace(instance, charging=instance.charging - {x})
        case "WI5":
            mode = SLOW if change.what == "slow" else NORMAL
            return replace(
                instance,
                edges=tuple(
                    Edge(e.src, e.dst, mode) if {e.src, e.dst} == {x, change.to} else e for e in instance.edges
                ),
            )
        case "WI6":
            agents = []
            for a in instance.agents:
                if a.id == change.agent:
                    a = (
                        replace(a, goal=x)
                        if change.what == "goal"
                        else replace(a, battery=change.count)
                        if change.what == "battery"
                        else replace(a, waypoints=tuple(dict.fromkeys((*a.waypoints, x))))
                    )
                agents.append(a)
            return replace(instance, agents=tuple(agents))
        case "WI7":
            return replace(instance, agents=tuple(a for a in instance.agents if a.id != change.agent))
        case "WI8":
            return replace(instance, horizon=change.count)
    raise ValueError(change)


def test_the_runner_reads_what_ifs_from_scripts():
    session = corridor()
    runner = ScriptRunner(EXAMPLES, session)
    outputs = [runner.run_line(e) for e in parse_script("what if 12 were free\nundo\nundo\n")]
    assert outputs[0].answer.outcome == "replanned"
    assert outputs[1].text.startswith("undone: what if 12 were free")
    assert outputs[2].error is not None and "nothing to undo" in outputs[2].error.message


def test_a_what_ifs_optimum_is_the_next_questions_and_not_solved_again():
    """The what-if solved Π on the changed floor and dropped it: the next question solved it again
    (on a large floor, a second full search)."""
    session = Session(load_instance(example("corridor.toml")), options=SessionOptions(keep=False))
    answer = session.explain(parse_query("what if 12 were free"))
    assert answer.outcome == "replanned" and answer.optimal
    known = session.shared.optima.get((tuple(session.kept_parts()), session.options))
    assert known is not None and known.optimal and known.plan == session.current_plan()
