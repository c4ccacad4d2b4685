"""What the commands share: their exit codes, and the instance their arguments name."""

from __future__ import annotations

import argparse
from pathlib import Path

from mmapf_ql.errors import InputError

EXIT_OK, EXIT_FAIL, EXIT_INPUT = 0, 1, 2  # done; a question or a check failed; bad input (a message, no traceback)


def load_instance_from(args: argparse.Namespace):
    """The instance named by the instance flags: a Moving AI map is built from them, and
    --horizon and --at-goal override what any other file says. A MAPF Tracker submission given
    as the plan names its map, scenario and agents (found beside the map, or in the folder given
    as the instance); an asprilo instance takes its robots' goals from the plan."""
    from mmapf_ql.formats import load_instance

    path = Path(args.instance)
    plan = getattr(args, "plan", None)
    scen, agents = args.scen, args.agents
    if plan and (path.is_dir() or (path.suffix.lower() == ".map" and not scen)):
        from mmapf_ql.formats.tracker import named_instance

        found = named_instance(Path(plan), path if path.is_dir() else path.parent)
        if found is not None:
            map_path, scen, named = found
            if not path.is_dir() and map_path.name != path.name:
                raise InputError(f"the submission is for {map_path.name}, not {path.name}", file=str(plan))
            path, agents = map_path, agents or named
    if path.is_dir():
        raise InputError(
            f"{path} is a folder: give an instance file, or a MAPF Tracker submission (with map_name, "
            "scen_type, type_id) as the plan to find its map and scenario there",
            file=str(path),
        )
    options: dict = {}
    suffix = path.suffix.lower()
    if suffix in (".map", ".lp"):
        from mmapf_ql.model import parse_name

        try:
            charging = tuple(parse_name(c) for c in args.charging.split(",") if c.strip())
        except ValueError as exc:
            raise InputError(f"--charging takes vertex numbers separated by commas: {exc}") from None
        options = dict(horizon=args.horizon, max_battery=args.max_battery, charging=charging)
    if suffix == ".map":
        options.update(scen=scen, agents=agents or 2)
    elif suffix == ".lp":
        from mmapf_ql.formats.asprilo import is_asprilo_instance

        if is_asprilo_instance(path):
            options.update(plan=Path(plan) if plan else None, flip_up_down=getattr(args, "flip_up_down", False))
        else:
            options = {}
    instance = load_instance(path, **options)
    if args.horizon is not None and instance.horizon != args.horizon:
        instance = instance.with_horizon(args.horizon)
    if args.at_goal is not None and instance.at_goal != args.at_goal:
        instance = instance.with_at_goal(args.at_goal)
    return instance


def load_plan_from(args: argparse.Namespace, instance):
    """The plan the flags name, read against the instance (any format, by content or extension)."""
    from mmapf_ql.formats.plans import load_plan

    return load_plan(args.plan, instance, flip_up_down=getattr(args, "flip_up_down", False))
