"""The commands on an instance and its plans: ``solve``, ``check``, ``convert`` and ``render``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mmapf_ql.cli.common import EXIT_FAIL, EXIT_OK, load_instance_from, load_plan_from
from mmapf_ql.errors import InputError
from mmapf_ql.files import MAX_FILE_BYTES, write_atomic
from mmapf_ql.model import Plan, Violation
from mmapf_ql.vocabulary import Objective, Status, Stop


def cmd_solve(args: argparse.Namespace) -> int:
    from mmapf_ql.engine import SessionOptions
    from mmapf_ql.formats.plans import plan_table, plan_to_json, write_plan

    instance = load_instance_from(args)
    result = _solve(instance, args.objective, args.time_limit, args.threads, args.memory_limit)
    if not result.found:
        if result.status == Status.UNKNOWN and result.stopped == Stop.MEMORY:
            limit = SessionOptions(memory_limit=args.memory_limit).memory_limit
            print(
                f"no plan found within the memory limit of {limit:g} MB: the programs that would prove "
                "or find one do not fit it (raise it with --memory-limit)",
                file=sys.stderr,
            )
        elif result.status == Status.UNKNOWN:
            print(f"no plan found within the time limit of {args.time_limit}s", file=sys.stderr)
        else:
            print(
                f"no plan exists for {instance.name} within the horizon {instance.horizon}; "
                "ask `why does the instance have no solution` (mmapf-ql explain) for the reason",
                file=sys.stderr,
            )
        return EXIT_FAIL
    cost = result.plan.cost
    if args.output:
        write_plan(result.plan, Path(args.output))
    if args.json:
        print(json.dumps({**plan_to_json(result.plan), "cost": cost.to_json(), "optimal": result.optimal}))
    else:
        print(plan_table(result.plan))
        note = "optimal" if result.optimal else "not proven optimal (time limit)"
        print(f"sum of costs {cost.sum_of_costs}, makespan {cost.makespan}, charges {cost.charges} ({note})")
    return EXIT_OK


def cmd_check(args: argparse.Namespace) -> int:
    from mmapf_ql.check import check_plan

    instance = load_instance_from(args)
    violations = check_plan(instance, load_plan_from(args, instance))
    if args.json:
        print(json.dumps({"valid": not violations, "violations": [v.to_json() for v in violations]}))
    else:
        from mmapf_ql.wording import describe_violation

        for v in violations:
            print(describe_violation(v))
        if not violations:
            print("the plan is valid")
    return EXIT_FAIL if violations else EXIT_OK


def cmd_convert(args: argparse.Namespace) -> int:
    """The instance as ASP facts (or asprilo's), or with --plan the plan in the format --to names."""
    from mmapf_ql.formats.asp_facts import write_facts

    instance = load_instance_from(args)
    if args.plan:
        from mmapf_ql.formats.writers import plan_text

        scen = Path(args.scen) if args.scen else None
        as_submission = args.to == "tracker" and bool(args.output) and Path(args.output).suffix == ".json"
        text = plan_text(load_plan_from(args, instance), instance, args.to or "json", scen, as_submission)
    elif args.to == "asprilo":
        from mmapf_ql.formats.asprilo import instance_to_asprilo

        text = instance_to_asprilo(instance)
    elif args.to is not None:
        raise InputError(f"--to {args.to} writes a plan: give it with --plan")
    else:
        text = write_facts(instance)
        if len(text) > MAX_FILE_BYTES:
            raise InputError(
                f"the instance's facts would be {len(text) >> 20} MB, and instance files are read up to "
                f"{MAX_FILE_BYTES >> 20} MB: keep this floor in its TOML or Moving AI form"
            )
    if args.output:
        write_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    return EXIT_OK


def cmd_render(args: argparse.Namespace) -> int:
    from mmapf_ql.check import check_plan
    from mmapf_ql.picture import animation_html, plan_svg
    from mmapf_ql.picture.draw import DRAWN
    from mmapf_ql.wording import describe_violation

    instance = load_instance_from(args)
    plan: Plan | None = None
    broken: tuple[Violation, ...] = ()
    if args.plan:
        plan = load_plan_from(args, instance)
        found = check_plan(instance, plan)
        unknown = [v for v in found if v.constraint in ("unknown_vertex", "unknown_agent")]
        if unknown:
            raise InputError(f"cannot draw the plan: {describe_violation(unknown[0])}", file=args.plan)
        broken = tuple(v for v in found if v.constraint in DRAWN)
        for v in found:
            print(f"mmapf-ql: note: {describe_violation(v)}", file=sys.stderr)
    elif args.animate:
        plan = _optimal_plan(instance)
    suffix = ".html" if args.animate else ".svg"
    out = Path(args.output) if args.output else Path(Path(args.instance).stem + suffix)
    focus = _focus(instance, args.focus) if args.focus else None
    if args.animate:
        assert plan is not None  # --animate without --plan solved for one
        text = animation_html(instance, plan, focus=focus)
    else:
        text = plan_svg(instance, plan, violations=broken, focus=focus).svg
    write_atomic(out, text)
    print(f"wrote {out}", file=sys.stderr)
    return EXIT_OK


def _focus(instance, text: str):
    """``--focus 3,5``: those agents at full strength, the first as the one asked about."""
    from mmapf_ql.model import parse_name
    from mmapf_ql.picture.focus import focus_on

    try:
        agents = tuple(parse_name(a) for a in text.split(",") if a.strip())
    except ValueError as exc:
        raise InputError(f"--focus takes agents separated by commas: {exc}") from None
    unknown = [a for a in agents if a not in instance.agent_ids]
    if unknown or not agents:
        raise InputError(f"--focus: the instance has no agent {unknown[0] if unknown else text!r}")
    return focus_on(instance, agents)


def _solve(instance, objective: str, time_limit: float | None, threads: int, memory_limit: float | None = None):
    """The instance's optimal plan, solved as a session solves it (same program, progress)."""
    from mmapf_ql.engine import Session, SessionOptions
    from mmapf_ql.engine.request import SolveRequest
    from mmapf_ql.progress import StderrProgress

    progress = StderrProgress(f"solving {instance.name}")
    options = SessionOptions(
        objective=Objective(objective), time_limit=time_limit or None, threads=threads, memory_limit=memory_limit
    )
    result = Session(instance, options=options, progress=progress).solve(SolveRequest())
    progress.done()
    return result


def _optimal_plan(instance):
    """The plan ``render --animate`` draws when it is given none."""
    result = _solve(instance, Objective.SOC, None, 1)
    if not result.found:
        raise InputError(f"{instance.name} has no plan within the horizon {instance.horizon}: give one with --plan")
    return result.plan
