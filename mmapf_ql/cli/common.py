"""What the commands share: their exit codes, and the instance their arguments name."""

from __future__ import annotations

import argparse

from mmapf_ql.errors import InputError

EXIT_OK, EXIT_FAIL, EXIT_INPUT = 0, 1, 2  # done; a question or a check failed; bad input (a message, no traceback)


def load_instance_from(args: argparse.Namespace):
    """The instance named by the instance flags: a Moving AI map is built from them, and
    --horizon and --at-goal override what any other file says."""
    from mmapf_ql.formats import load_instance

    options = {}
    if str(args.instance).lower().endswith(".map"):
        from mmapf_ql.model import parse_name

        try:
            charging = tuple(parse_name(c) for c in args.charging.split(",") if c.strip())
        except ValueError as exc:
            raise InputError(f"--charging takes vertex numbers separated by commas: {exc}") from None
        options = dict(
            scen=args.scen, agents=args.agents, horizon=args.horizon, max_battery=args.max_battery, charging=charging
        )
    instance = load_instance(args.instance, **options)
    if args.horizon is not None and instance.horizon != args.horizon:
        instance = instance.with_horizon(args.horizon)
    if args.at_goal is not None and instance.at_goal != args.at_goal:
        instance = instance.with_at_goal(args.at_goal)
    return instance
