"""The plain encoding with a foil's constraint written out (not encodings/queries.lp's
templates): the reference the property tests of SEMANTICS.md 6's types compare with."""

from __future__ import annotations

import clingo

from mmapf_ql.engine import SessionOptions
from mmapf_ql.model import Instance
from mmapf_ql.query import Query
from mmapf_ql.resources import encoding
from mmapf_ql.solver import ProgramKey
from mmapf_ql.solver.codec import decode
from mmapf_ql.solver.facts import program_facts
from mmapf_ql.solver.key import default_weights
from mmapf_ql.vocabulary import Objective, QueryId

# ---- the constraints written out, apart from encodings/queries.lp ----------------------------


def written_out(q: Query, instance: Instance) -> str:
    """The question's hard constraint as plain ASP over mmapf.lp's atoms (SEMANTICS.md 6's table)."""
    a, x, y, s, z, n = q.agent, q.place, q.to, q.time, q.foil, q.count
    match q.type:  # the paper's (section 3; QW4 and QC4 aside), then section 6's
        case QueryId.QW1:
            return f":- plan({a},T,{x}), plan({a},T+1,{x})."
        case QueryId.QW2:
            return f":- plan({a},{s},{x}), plan({a},{s}+1,{x})."
        case QueryId.QW3:
            return f":- plan({a},T,{x}) : time(T), {s} <= T, T <= {s}+{n}."
        case QueryId.QC1:
            return f":- charge({a},T), plan({a},T,{x})."
        case QueryId.QC2:
            return f":- charge({a},{s})."
        case QueryId.QC3:
            return f":- charge({a},{s}), plan({a},{s},{x})."
        case QueryId.QP1:
            return f":- planLength({a},L), L >= {n}."
        case QueryId.QP2:
            return f":- plan({a},T,{x})."
        case QueryId.QP3:
            return f":- plan({a},{s},{x})."
        case QueryId.QP4:
            return f":- move({a},T,{x},{y}). :- slow({a},T,{x},{y})."
        case QueryId.QP5:
            return f":- move({a},{s},{x},{y}). :- slow({a},{s},{x},{y})."
        case QueryId.QN1:
            return f":- not visit({a},{x})."
        case QueryId.QN2:
            return f":- not plan({a},{s},{x})."
        case QueryId.QN3:
            return f"ok :- plan({a},T,{x}), plan({a},T+1,{x}). :- not ok."
        case QueryId.QN4:
            return f":- not plan({a},{s},{x}). :- not plan({a},{s}+1,{x})."
        case QueryId.QN5:
            return f"ok :- charge({a},T), plan({a},T,{x}). :- not ok."
        case QueryId.QN6:
            return f"ok :- move({a},T,{x},{y}). ok :- slow({a},T,{x},{y}). :- not ok."
        case QueryId.QR1:
            return f":- plan({a},T,{x}). :- not visit({a},{z})."
        case QueryId.QR2:
            return (
                f":- move({a},T,{x},{y}). :- slow({a},T,{x},{y}). "
                f"ok :- move({a},T,{x},{z}). ok :- slow({a},T,{x},{z}). :- not ok."
            )
        case QueryId.QR3:
            return f":- not plan({a},{s},{x}). :- not move({a},{s},{x},{z}), not slow({a},{s},{x},{z})."
        case QueryId.QR4:
            return f":- charge({a},T), plan({a},T,{x}). ok :- charge({a},T), plan({a},T,{z}). :- not ok."
        case QueryId.QR5:
            return f":- planLength({a},L), L > {z}."
        case QueryId.QF2:
            return " ".join(f":- not plan({a},{i},{v})." for i, v in enumerate(q.path or ()))
    raise ValueError(q)


def reference(instance: Instance, extra: str, objective: str, relaxed=frozenset()) -> list[int] | None:
    """The optimum of the plain program (no windows, no redundant facts) with ``extra`` added, or
    None when it has no answer set: the seed's way, one fresh Control. Its cost: the penalty of
    its violations (where something is relaxed), then its plan's cost under the objective."""
    ctl = clingo.Control(["--opt-mode=opt"], logger=lambda *_: None)
    for name in ("mmapf.lp", f"objective_{objective}.lp"):
        ctl.load(str(encoding(name)))
    key = ProgramKey(relaxed, Objective(objective), default_weights() if relaxed else (), pruning=False)
    ctl.add("base", [], program_facts(instance, key) + f"#const t={instance.horizon}. #const b={instance.max_battery}.")
    ctl.add("foil", [], extra)
    ctl.ground([("base", []), ("foil", [])])
    best: list = []
    result = ctl.solve(on_model=lambda m: best.append(m.symbols(shown=True)))
    assert result.exhausted
    if not best:
        return None
    plan, violations = decode(best[-1], instance.agent_ids)
    penalty = list(SessionOptions().penalty(violations))[:1] if relaxed else []
    return [*penalty, *plan.cost.key(Objective(objective))]
