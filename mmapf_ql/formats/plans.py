"""Plans as JSON (SEMANTICS.md section 5), as ASP facts, and as the paper's Fig. 1 table;
``load_plan`` also reads the planners' own files, told by their content: LaCAM, LaCAM3 and PIBT2
(``formats/lacam.py``), EECBS and MAPF-LNS2 (``formats/eecbs.py``), MAPF Tracker solutions
(``formats/tracker.py``) and asprilo plans (``formats/asprilo.py``).

The table marks a charge with ``+`` after the position (``14+``: charges at 14 at that step),
so every format carries the same information and round-trips.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from mmapf_ql.errors import InputError
from mmapf_ql.files import read_text, write_atomic
from mmapf_ql.formats.asp_facts import FactReader
from mmapf_ql.formats.lacam import looks_like_lacam, plan_from_lacam
from mmapf_ql.limits import MAX_HORIZON, is_whole
from mmapf_ql.model import INTRANSIT, AgentPlan, Instance, Name, Plan, Position, parse_name

PLAN_VOCABULARY = {"plan": 3, "charge": 2, "planLength": 2}


def _position(value: Any, where: str) -> Position:
    if is_whole(value):
        return value
    if isinstance(value, str):
        if value == INTRANSIT:
            return INTRANSIT
        try:
            return parse_name(value)
        except ValueError:
            pass
    raise InputError(f'{where}: {value!r} is not a vertex or "intransit"')


# ---- JSON ----------------------------------------------------------------------------------


def plan_to_json(plan: Plan) -> dict[str, Any]:
    return {
        "plan": {str(p.agent): list(p.path) for p in plan},
        "charges": {str(p.agent): list(p.charges) for p in plan},
    }


def plan_from_json(data: Any, file: str = "<json>") -> Plan:
    if not isinstance(data, dict) or not isinstance(data.get("plan"), dict):
        raise InputError('a JSON plan is an object {"plan": {"1": [11, 7, ...]}, "charges": {"1": []}}', file=file)
    charges = data.get("charges") or {}
    if not isinstance(charges, dict):
        raise InputError('"charges" is an object of lists of times, {"1": [9]}', file=file)
    agents = []
    for key, path in data["plan"].items():
        try:
            agent = parse_name(str(key))
        except ValueError as exc:
            raise InputError(f"agent {key!r}: {exc}", file=file) from None
        if not isinstance(path, list) or not path:
            raise InputError(f"agent {key}: the path must be a non-empty list of positions", file=file)
        times = charges.get(str(key), [])
        if not isinstance(times, list) or not all(is_whole(t, 0, MAX_HORIZON) for t in times):
            raise InputError(f"agent {key}: charges must be a list of times (0 to {MAX_HORIZON:,})", file=file)
        try:
            positions = tuple(_position(v, f"agent {key}, time {t}") for t, v in enumerate(path))
        except InputError as exc:
            exc.file = file
            raise
        agents.append(AgentPlan(agent, positions, tuple(sorted(times))))
    return Plan(tuple(agents))


# ---- ASP facts -----------------------------------------------------------------------------


def plan_to_facts(plan: Plan) -> str:
    lines = []
    for p in plan:
        lines.append(" ".join(f"plan({p.agent},{t},{x})." for t, x in enumerate(p.path)))
        lines.append(f"planLength({p.agent},{p.length})." + "".join(f" charge({p.agent},{t})." for t in p.charges))
    return "\n".join(lines) + "\n"


def plan_from_facts(text: str, file: str = "<facts>") -> Plan:
    reader = FactReader(text, file, PLAN_VOCABULARY, constants=())
    steps: dict[Name, dict[int, Position]] = {}
    charges: dict[Name, list[int]] = {}
    for _, pred, args, tok in reader.statements():
        if pred == "plan":
            agent, time, where = args
            if not is_whole(time, 0, MAX_HORIZON):
                raise reader.fail(tok, f"the time in plan(A,T,X) must be a number from 0 to {MAX_HORIZON:,}")
            if time in steps.setdefault(agent, {}) and steps[agent][time] != where:
                raise reader.fail(tok, f"agent {agent} is at two places at time {time}")
            steps[agent][time] = where
        elif pred == "charge":
            if not is_whole(args[1], 0, MAX_HORIZON):
                raise reader.fail(tok, f"the time in charge(A,T) must be a number from 0 to {MAX_HORIZON:,}")
            charges.setdefault(args[0], []).append(args[1])
    agents = []
    for agent, by_time in steps.items():
        length = max(by_time)
        missing = [t for t in range(length + 1) if t not in by_time]
        if missing:
            raise InputError(f"agent {agent} has no plan/3 fact for time {missing[0]}", file=file)
        agents.append(
            AgentPlan(agent, tuple(by_time[t] for t in range(length + 1)), tuple(sorted(charges.get(agent, []))))
        )
    return Plan(tuple(agents))


# ---- the Fig. 1 table ----------------------------------------------------------------------


def plan_table(plan: Plan, marked: Iterable[tuple[Name, int]] = ()) -> str:
    """Time rows, one column per agent, ``-`` once an agent has left; ``*`` marks given cells."""
    marks = set(marked)
    horizon = plan.makespan
    header = ["Time"] + [f"A{p.agent}" for p in plan]
    rows = [header]
    for t in range(horizon + 1):
        row = [str(t)]
        for p in plan:
            cell = "-" if p.at(t) is None else str(p.at(t)) + ("+" if t in p.charges else "")
            row.append(cell + ("*" if (p.agent, t) in marks else ""))
        rows.append(row)
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows)


def plan_from_table(text: str, file: str = "<table>") -> Plan:
    rows = [
        (number, line.split())
        for number, line in enumerate(text.splitlines(), 1)
        if line.strip() and not line.startswith("#")
    ]
    if not rows or rows[0][1][0].lower() != "time":
        raise InputError(
            "a plan table starts with a header line 'Time A1 A2 ...'", file=file, line=rows[0][0] if rows else 1
        )
    first, header = rows[0]
    try:
        agents = [parse_name(h[1:] if h[:1] in "AaRr" and h[1:] else h) for h in header[1:]]
    except ValueError as exc:
        raise InputError(f"the header names agents A1 A2 ...: {exc}", file=file, line=first) from None
    if len(set(agents)) != len(agents):
        raise InputError("the header names an agent twice", file=file, line=first)
    paths: dict[Name, list[Position]] = {a: [] for a in agents}
    charges: dict[Name, list[int]] = {a: [] for a in agents}
    for time, (number, cells) in enumerate(rows[1:]):
        if len(cells) != len(agents) + 1:
            raise InputError(f"expected {len(agents) + 1} columns", file=file, line=number)
        if cells[0] != str(time):
            raise InputError(
                f"the time column counts 0, 1, 2, ...: expected {time}, not {cells[0]!r}", file=file, line=number
            )
        for agent, cell in zip(agents, cells[1:], strict=True):
            cell = cell.rstrip("*")
            if cell == "-":
                continue
            if cell.endswith("+"):
                charges[agent].append(time)
                cell = cell[:-1]
            try:
                paths[agent].append(_position(cell, f"line {number}"))
            except InputError as exc:
                raise InputError(exc.message, file=file, line=number) from None
    return Plan(tuple(AgentPlan(a, tuple(paths[a]), tuple(charges[a])) for a in agents))


def planner_format(text: str) -> str | None:
    """The planner whose file this is, by its content; None for mmapf-ql's own forms."""
    from mmapf_ql.formats.asprilo import looks_like_asprilo_plan
    from mmapf_ql.formats.eecbs import looks_like_eecbs
    from mmapf_ql.formats.tracker import looks_like_tracker

    for name, looks in (
        ("lacam", looks_like_lacam),
        ("eecbs", looks_like_eecbs),
        ("asprilo", looks_like_asprilo_plan),
        ("tracker", looks_like_tracker),
    ):
        if looks(text):
            return name
    return None


def load_plan(
    path: str | Path, instance: Instance | None = None, *, flip_up_down: bool = False, check_goals: bool = True
) -> Plan:
    """A plan file in any of the formats: a planner's by its content (it needs the grid
    ``instance`` it was planned for), the others by extension (.json, .lp, anything else a table).
    ``flip_up_down`` swaps u and d in MAPF Tracker strings; ``check_goals=False`` takes a LaCAM
    file's goals as they are (an asprilo instance takes its goals from the plan)."""
    path = Path(path)
    text = read_text(path, "plan file")
    fmt = planner_format(text)
    if fmt == "lacam":
        return plan_from_lacam(text, instance, str(path), check_goals=check_goals)
    if fmt == "eecbs":
        from mmapf_ql.formats.eecbs import plan_from_eecbs

        return plan_from_eecbs(text, instance, str(path))
    if fmt == "asprilo":
        from mmapf_ql.formats.asprilo import plan_from_asprilo

        return plan_from_asprilo(text, instance, str(path))
    if fmt == "tracker":
        from mmapf_ql.formats.tracker import plan_from_tracker

        return plan_from_tracker(text, instance, str(path), flip_up_down)
    if path.suffix == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(f"invalid JSON: {exc.msg}", str(path), exc.lineno, exc.colno) from None
        except (RecursionError, ValueError) as exc:  # nested too deeply; a number of 5,000 digits
            raise InputError(f"invalid JSON: {str(exc).split(';')[0]}", str(path)) from None
        return plan_from_json(data, str(path))
    if path.suffix == ".lp":
        return plan_from_facts(text, str(path))
    return plan_from_table(text, str(path))


def write_plan(plan: Plan, path: Path) -> None:
    if path.suffix == ".json":
        text = json.dumps(plan_to_json(plan)) + "\n"
    elif path.suffix == ".lp":
        text = plan_to_facts(plan)
    else:
        text = plan_table(plan) + "\n"
    write_atomic(path, text)
