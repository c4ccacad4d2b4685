"""A plan in the file format of the planner a user runs (``convert --to``, ``explain
--plan-format``): each writer's output reads back as the same plan (docs/formats.md says where a
format cannot carry something)."""

from __future__ import annotations

import json
from pathlib import Path

from mmapf_ql.model import Instance, Plan

PLAN_FORMATS = ("lacam", "eecbs", "tracker", "asprilo", "json")


def plan_text(plan: Plan, instance: Instance, fmt: str, scenario: Path | None = None, json_name: bool = False) -> str:
    """The plan as ``fmt`` writes it, against ``instance`` (its agents in order). A tracker plan
    is its bare strings, or with ``json_name`` a JSON submission naming ``scenario``'s map."""
    if fmt == "lacam":
        from mmapf_ql.formats.lacam import plan_to_lacam

        return plan_to_lacam(plan, instance)
    if fmt == "eecbs":
        from mmapf_ql.formats.eecbs import plan_to_eecbs

        return plan_to_eecbs(plan, instance)
    if fmt == "tracker":
        from mmapf_ql.formats.tracker import plan_to_submission, plan_to_tracker

        return plan_to_submission(plan, instance, scenario) if json_name else plan_to_tracker(plan, instance)
    if fmt == "asprilo":
        from mmapf_ql.formats.asprilo import plan_to_asprilo

        return plan_to_asprilo(plan, instance)
    if fmt == "json":
        from mmapf_ql.formats.plans import plan_to_json

        return json.dumps(plan_to_json(plan)) + "\n"
    raise ValueError(f"unknown plan format {fmt!r}: {', '.join(PLAN_FORMATS)}")
