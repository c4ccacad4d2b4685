"""What a foil forces (SEMANTICS.md 6: a visit, a place at a time, an edge, a wait, a path) in the
geometry the bounded programs stand on: an agent's shortest tour counts it (a lower bound of every
plan that keeps the foil, exact for an agent alone where its battery does not bind), its windows
leave out what no such plan uses (every optimal plan stays inside them), and the structural check
proves the impossible foils at once. On small random floors under both goal rules."""

from __future__ import annotations

import os
import sys

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import ROOT, example
from foils import reference, written_out
from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.engine.bounded.hard import impossible
from mmapf_ql.engine.bounded.programs import restrictions
from mmapf_ql.engine.request import SolveRequest, parts
from mmapf_ql.formats import load_instance
from mmapf_ql.geometry import UNREACHABLE, among, geometry
from mmapf_ql.model import INTRANSIT
from mmapf_ql.query import parse_query
from mmapf_ql.query.generate import foil_instances
from mmapf_ql.query.semantic import problems
from mmapf_ql.restriction import NONE, Restriction
from mmapf_ql.solver import Bounds, ProgramKey
from mmapf_ql.solver.facts import window_size, windows

sys.path.insert(0, str(ROOT / "bench"))
from family_floors import family_floors
from generate import generate

floors = family_floors(agents=(1, 3), stations=(0, 2), slow_edges=(0, 3), battery=(4, 12), slack=(1, 4))


@settings(
    max_examples=int(os.environ.get("FORCED_EXAMPLES", 40)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(spec=floors, seed=st.integers(0, 10_000), rule=st.sampled_from(["leave", "stay"]), pick=st.integers(0, 10_000))
def test_tours_and_windows_hold_every_optimal_plan_that_keeps_the_foil(spec, seed, rule, pick):
    try:
        instance = generate(spec, seed).with_at_goal(rule)
    except ValueError:
        assume(False)
    session = Session(instance, options=SessionOptions(keep=False, time_limit=None, strategy="horizon"))
    plan = session.current_plan()
    assume(plan is not None)
    questions = [q for q in foil_instances(plan, instance) if not problems(q, instance)]
    assume(questions)
    query = questions[pick % len(questions)]
    found = restrictions(parts(query, instance))
    g = geometry(instance)
    result = session.solve(SolveRequest(parts=parts(query, instance)))  # the horizon program: unpruned
    assert result.proven
    for agent in instance.agents:
        r = found.get(agent.id, NONE)
        tour = g.tours.charged(agent, r)
        if result.plan is None:
            continue
        own = result.plan.of(agent.id)
        assert g.tours.shortest(agent, 0, True, r) <= own.length, (query, agent.id)
        assert g.tours.shortest(agent, None, False, r) <= own.length, (query, agent.id)
        assert tour <= own.length, (query, agent.id)
        spans = g.windows.of(agent, own.length, 0, True, r)
        for t, x in enumerate(own.path):
            if x != INTRANSIT:
                assert x in spans and spans[x][0] <= t <= spans[x][1], (query, agent.id, t, x, spans.get(x))
    if result.plan is None:  # no plan: the structural check may say so without a search, never wrongly
        return
    assert not any(impossible(instance, a, found.get(a.id, NONE)) for a in instance.agents), query


@settings(
    max_examples=int(os.environ.get("FORCED_EXAMPLES", 40)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(spec=floors, seed=st.integers(0, 10_000), pick=st.integers(0, 10_000))
def test_an_agent_alone_has_exactly_its_forced_tour(spec, seed, pick):
    """Alone on the floor with a battery that lasts, an agent's optimum under a forced visit,
    edge or wait (and a vertex or edge ruled out) is its tour: the bound is tight."""
    try:
        instance = generate(spec, seed)
    except ValueError:
        assume(False)
    agent = instance.agents[0]
    solo = among(instance, (agent,))
    session = Session(solo, options=SessionOptions(keep=False, time_limit=None))
    plan = session.current_plan()
    assume(plan is not None)
    kinds = ("QN1", "QN3", "QN6", "QR1", "QR2")
    questions = [q for q in foil_instances(plan, solo) if q.type in kinds and not problems(q, solo)]
    assume(questions)
    query = questions[pick % len(questions)]
    r = restrictions(parts(query, solo)).get(agent.id, NONE)
    tour = geometry(solo).tours.charged(agent, r)
    best = reference(solo, written_out(query, solo), "soc")
    if best is None:
        assert tour == UNREACHABLE or tour > solo.horizon or agent.battery < tour, query
        return
    assert tour <= best[0], query
    if agent.battery >= best[0]:  # nothing to charge: the tour is the plan
        assert tour == best[0], query


# ---- what the foils change, by hand ----------------------------------------------------------


def test_a_forced_visit_lengthens_the_tour_and_narrows_the_windows():
    instance = load_instance(example("m1.toml"))
    g, agent = geometry(instance), instance.agent(2)  # 30 -> 1 through waypoints 27, 5, 11 (15 steps)
    plain = g.tours.charged(agent)
    visit = Restriction(visits=frozenset({8}))  # row 1, beyond its waypoint 5: three steps more
    assert (plain, g.tours.charged(agent, visit)) == (15, 18)
    assert g.tours.charged(agent, Restriction(visits=frozenset({10}))) == UNREACHABLE  # 19 steps: past the horizon
    assert g.tours.shortest(agent, 0, True, visit) > g.tours.shortest(agent, 0, True)
    assert g.tours.charged(agent, visit) > plain
    cap = g.tours.charged(agent, visit)
    wide, narrow = g.windows.of(agent, cap), g.windows.of(agent, cap, restriction=visit)
    assert set(narrow) <= set(wide) and sum(hi - lo for lo, hi in narrow.values()) < sum(
        hi - lo for lo, hi in wide.values()
    )
    at = Restriction(present=frozenset({(3, 28)}))  # 30 -> 29 -> 28 by step 2 at the earliest
    assert g.tours.shortest(agent, 0, True, at) >= 3 + g.graph.distances(28).get(agent.goal)
    assert g.tours.shortest(agent, 0, True, Restriction(present=frozenset({(1, 28)}))) == UNREACHABLE


def test_forced_edges_waits_and_paths_count_their_steps():
    instance = load_instance(example("scenario1.toml"))
    g, agent = geometry(instance), instance.agent(1)  # 11 -> 5 through 7: 3 steps
    assert g.tours.shortest(agent) == 3
    assert g.tours.shortest(agent, 0, True, Restriction(waits=frozenset({(None, 6)}))) == 4
    assert g.tours.shortest(agent, 0, True, Restriction(traverses=frozenset({(10, 6)}))) == 5  # 11 10 6 7 6 5
    assert g.tours.shortest(agent, 0, True, Restriction(traverses=frozenset({(11, 5)}))) == UNREACHABLE  # no edge
    path = restrictions(parts(parse_query("why does not agent 1 follow 11 11 7"), instance))[1]
    assert g.tours.shortest(agent, 0, True, path) == 4  # at 7 at step 2, then 6 and 5
    broken = restrictions(parts(parse_query("why does not agent 1 follow 11 6"), instance))[1]
    assert g.tours.shortest(agent, 0, True, broken) == UNREACHABLE  # 11 and 6 are not neighbours
    assert impossible(instance, agent, broken)


def test_bounded_programs_ground_less_for_a_forced_visit():
    """The bounded program of "why does not agent 2 visit 8" on M1: its agent's cap starts at its
    forced tour, and the windows keep to the cells a tour through 8 can reach."""
    instance = load_instance(example("m1.toml"))
    query = parse_query("why does not agent 2 visit 8")
    found = restrictions(parts(query, instance))
    g = geometry(instance)
    tours = {a.id: g.tours.charged(a, found.get(a.id, NONE)) for a in instance.agents}
    caps = Bounds(tuple((a, t + 2) for a, t in tours.items()))
    forced = windows(instance, ProgramKey(bounds=caps, restrictions=tuple(found.items())))
    plain = windows(instance, ProgramKey(bounds=caps))
    assert window_size({2: forced[2]}) < window_size({2: plain[2]})
    engines = {
        s: Session(instance, options=SessionOptions(keep=False, strategy=s, time_limit=None))
        for s in ("horizon", "bounded")
    }
    answers = {s: e.explain(query) for s, e in engines.items()}
    assert answers["horizon"].outcome == answers["bounded"].outcome
    assert answers["horizon"].alternative.cost == answers["bounded"].alternative.cost
