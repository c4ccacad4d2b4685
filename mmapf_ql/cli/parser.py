"""Every command, its flags and their help; the flag groups several commands share."""

from __future__ import annotations

import argparse

from mmapf_ql.cli.instances import cmd_check, cmd_convert, cmd_render, cmd_solve
from mmapf_ql.cli.scripts import cmd_explain, cmd_fmt, cmd_parse, cmd_report, cmd_run
from mmapf_ql.cli.servers import cmd_daemon, cmd_serve
from mmapf_ql.formats.writers import PLAN_FORMATS
from mmapf_ql.limits import DEFAULT_BUDGET, seconds
from mmapf_ql.model import GOAL_RULES
from mmapf_ql.vocabulary import Objective

DESCRIPTION = "The ``mmapf-ql`` command line: one subcommand per job, bad input → message + exit 2."


def _instance_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "instance",
        help="warehouse .toml, ASP facts or an asprilo instance .lp, or Moving AI .map (a folder: the map a "
        "MAPF Tracker submission names)",
    )
    p.add_argument("--scen", help="Moving AI scenario file (default: beside the .map)")
    p.add_argument(
        "--agents", type=int, help="Moving AI: the first N agents of the scenario (default: a submission's, else 2)"
    )
    p.add_argument("--horizon", type=int, help="override the instance's horizon")
    p.add_argument("--max-battery", type=int, help="Moving AI: the battery capacity")
    p.add_argument("--charging", default="", help="Moving AI: charging cells, comma separated")
    p.add_argument(
        "--at-goal",
        choices=GOAL_RULES,
        help="after its plan an agent leaves the floor or stays on its goal until every plan "
        "has ended (default: the instance's rule; Moving AI: stay)",
    )


PLANS = "a plan file: .json, .lp or a table, or a planner's own (LaCAM, PIBT2, EECBS, MAPF-LNS2, MAPF Tracker, asprilo)"


def _flip_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--flip-up-down",
        action="store_true",
        help="MAPF Tracker strings: u increases y (origin at the bottom left); a submission's flip_up_down decides",
    )


def _seconds(text: str) -> float | None:
    try:
        return seconds(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _solver_args(
    p: argparse.ArgumentParser,
    *,
    time_limit: str = f"seconds each question may take, every search in it together (default {DEFAULT_BUDGET:g}; "
    "none: until proven); the answer says what is proven",
    budget: float | None = DEFAULT_BUDGET,
    ties: bool = True,
    threads: bool = True,
) -> None:
    """The solver's flags, in the order every solving command lists them: solve has no ties, report
    no threads."""
    p.add_argument("--objective", choices=[str(o) for o in Objective], default=str(Objective.SOC))
    p.add_argument("--time-limit", type=_seconds, default=budget, metavar="SECONDS", help=time_limit)
    if ties:
        p.add_argument("--ties", type=int, default=3, help="equally minimal violation sets to report")
    if threads:
        p.add_argument("--threads", type=int, default=1, help="clingo solver threads")
    _memory_arg(p)


def _memory_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--memory-limit",
        type=float,
        metavar="MB",
        help="megabytes the process may take (default: 1650, at most half the machine's): reading, "
        "the floor, its geometry and each grounding are estimated first and refused past it",
    )


def _engine_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="one answer record (JSON) per line")
    _solver_args(p)
    p.add_argument(
        "--no-keep", action="store_true", help="do not keep an alternative's constraint nor make it the current plan"
    )
    p.add_argument("--svg", metavar="DIR", help="also draw each answer as DIR/<line>-<type>.svg")


def _log_level_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--log-level", default="warning", choices=("debug", "info", "warning", "error"))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mmapf-ql", description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("solve", help="compute an optimal plan")
    _instance_args(p)
    _solver_args(
        p,
        time_limit="seconds (default: none, until proven); report the best plan found so far",
        budget=None,
        ties=False,
    )
    p.add_argument("--json", action="store_true")
    p.add_argument("--output", "-o", help="write the plan to FILE (.json, .lp or .txt table)")
    p.set_defaults(run=cmd_solve)

    p = sub.add_parser("check", help="validate a plan against an instance")
    _instance_args(p)
    p.add_argument("plan", help=PLANS)
    _flip_arg(p)
    p.add_argument("--json", action="store_true")
    _memory_arg(p)
    p.set_defaults(run=cmd_check)

    p = sub.add_parser("explain", help="answer questions about a plan")
    _instance_args(p)
    p.add_argument("--plan", help="the plan asked about (default: an optimal plan): " + PLANS)
    _flip_arg(p)
    p.add_argument("--query", "-q", action="append", required=True, help="a question; repeat for a chain")
    p.add_argument(
        "--plan-format",
        choices=PLAN_FORMATS,
        help="also give each alternative plan in this planner's format (--json: the record's "
        "alternative.formatted; text: after the answer)",
    )
    _engine_args(p)
    p.set_defaults(run=cmd_explain)

    p = sub.add_parser("run", help="run a query script (.mmq)")
    p.add_argument("script", help="a .mmq script, or - for standard input")
    p.add_argument("--save", help="write the session to a msgpack snapshot at the end")
    p.add_argument("--restore", help="start from a msgpack snapshot")
    p.add_argument("--connect", metavar="SOCKET", help="run through a daemon (mmapf-ql daemon) at SOCKET")
    _engine_args(p)
    p.set_defaults(run=cmd_run)

    from mmapf_ql.report.events import EVENTS

    p = sub.add_parser("report", help="explain every wait, charge and detour of a plan: JSON lines and an HTML page")
    _instance_args(p)
    p.add_argument("--plan", required=True, help="the plan to report on: " + PLANS)
    _flip_arg(p)
    p.add_argument("--output", "-o", help="the HTML page (default: <instance>-report.html)")
    p.add_argument("--json", metavar="FILE", help="the answer records, one a line (default: the page's name, .jsonl)")
    p.add_argument("--resume", metavar="FILE", help="continue a stopped report from its JSON lines")
    p.add_argument("--agent", action="append", default=[], help="only this agent's events; repeat for more")
    p.add_argument(
        "--what-if",
        action="append",
        default=[],
        metavar="CHANGE",
        help="ask every question on the floor with this change ('9 were blocked', as after 'what if'); repeat for more",
    )
    p.add_argument(
        "--script", help="also ask a script's questions (contrastive, foil, what would let ...) of the same plan"
    )
    p.add_argument(
        "--type",
        action="append",
        default=[],
        choices=tuple(EVENTS),
        help="only events asked as this query type; repeat for more",
    )
    p.add_argument(
        "--workers", type=int, help="worker processes, or Ray actors (default: the cores, the cluster's CPUs)"
    )
    p.add_argument(
        "--ray", metavar="ADDRESS", help="answer on a Ray cluster: auto, HOST:PORT, or local (a private one)"
    )
    _solver_args(p, threads=False)
    p.add_argument("--no-pictures", action="store_true", help="leave the answers' pictures out of the page")
    p.set_defaults(run=cmd_report)

    p = sub.add_parser("daemon", help="serve scripts over msgpack-RPC on a Unix socket, with warm groundings")
    p.add_argument("--socket", required=True, help="the socket file to create (owner-only)")
    _log_level_arg(p)
    p.set_defaults(run=cmd_daemon)

    p = sub.add_parser("serve", help="the language server for .mmq scripts (LSP over stdio)")
    p.add_argument(
        "--tcp",
        metavar="HOST:PORT",
        help="listen on a loopback TCP port instead of stdio (clients send a token: initializationOptions.token)",
    )
    p.add_argument(
        "--token-file",
        help="where the TCP token is kept (default $XDG_RUNTIME_DIR/mmapf-ql/lsp-token; $MMAPF_QL_TOKEN overrides it)",
    )
    _log_level_arg(p)
    p.set_defaults(run=cmd_serve)

    p = sub.add_parser("parse", help="check a query script without solving; print canonical forms")
    p.add_argument("script", help="a .mmq script, or - for standard input")
    p.add_argument("--json", action="store_true", help="one JSON object per statement")
    p.set_defaults(run=cmd_parse)

    p = sub.add_parser("fmt", help="rewrite scripts in canonical form (comments and blank lines kept)")
    p.add_argument("scripts", nargs="+", metavar="SCRIPT", help=".mmq scripts, or - (standard input to output)")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 if a script would change")
    p.set_defaults(run=cmd_fmt)

    p = sub.add_parser("render", help="draw an instance and a plan as SVG, or animate a plan as HTML")
    _instance_args(p)
    p.add_argument("--plan", help="the plan to draw (--animate solves one if absent): " + PLANS)
    _flip_arg(p)
    p.add_argument(
        "--animate", action="store_true", help="write a self-contained HTML page with a time slider instead of an SVG"
    )
    p.add_argument(
        "--focus",
        metavar="AGENTS",
        help="agents to draw at full strength, comma separated (the first is the one asked about): the others "
        "faint, and a large floor cropped to their paths",
    )
    p.add_argument("--output", "-o", help="the file to write (default: the instance's name, .svg or .html)")
    _memory_arg(p)
    p.set_defaults(run=cmd_render)

    p = sub.add_parser("convert", help="write an instance as ASP facts, or a plan in a planner's format")
    _instance_args(p)
    p.add_argument("--plan", help="the plan to write (default: write the instance): " + PLANS)
    _flip_arg(p)
    p.add_argument(
        "--to",
        choices=PLAN_FORMATS,
        help="the plan's format (default json); without --plan, asprilo writes the instance as asprilo Md facts",
    )
    p.add_argument("--output", "-o", help="the file to write (default: standard output)")
    _memory_arg(p)
    p.set_defaults(run=cmd_convert)
    return parser
