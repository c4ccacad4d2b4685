"""The ``mmapf-ql`` command line: one subcommand per job, bad input → message + exit 2."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from mmapf_ql.errors import InputError
from mmapf_ql.files import read_bytes, read_text, write_atomic
from mmapf_ql.model import GOAL_RULES, Plan, Violation
from mmapf_ql.vocabulary import Objective, Status

EXIT_OK, EXIT_FAIL, EXIT_INPUT = 0, 1, 2


def _instance_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="warehouse .toml, ASP facts .lp, or Moving AI .map")
    p.add_argument("--scen", help="Moving AI scenario file (default: beside the .map)")
    p.add_argument("--agents", type=int, default=2, help="Moving AI: the first N agents of the scenario")
    p.add_argument("--horizon", type=int, help="override the instance's horizon")
    p.add_argument("--max-battery", type=int, help="Moving AI: the battery capacity")
    p.add_argument("--charging", default="", help="Moving AI: charging cells, comma separated")
    p.add_argument(
        "--at-goal",
        choices=GOAL_RULES,
        help="after its plan an agent leaves the floor or stays on its goal until every plan "
        "has ended (default: the instance's rule; Moving AI: stay)",
    )


def load_instance_from(args: argparse.Namespace):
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


def cmd_solve(args: argparse.Namespace) -> int:
    from mmapf_ql.formats.plans import plan_table, plan_to_json, write_plan

    instance = load_instance_from(args)
    result = _solve(instance, args.objective, args.time_limit, args.threads, args.memory_limit)
    if not result.found:
        if result.status == Status.UNKNOWN:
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
    from mmapf_ql.formats.plans import load_plan

    instance = load_instance_from(args)
    violations = check_plan(instance, load_plan(args.plan, instance))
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
    from mmapf_ql.formats.asp_facts import write_facts

    text = write_facts(load_instance_from(args))
    if args.output:
        write_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    return EXIT_OK


def cmd_render(args: argparse.Namespace) -> int:
    from mmapf_ql.check import check_plan
    from mmapf_ql.formats.plans import load_plan
    from mmapf_ql.picture import animation_html, plan_svg
    from mmapf_ql.picture.draw import DRAWN
    from mmapf_ql.wording import describe_violation

    instance = load_instance_from(args)
    plan: Plan | None = None
    broken: tuple[Violation, ...] = ()
    if args.plan:
        plan = load_plan(args.plan, instance)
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
    if args.animate:
        assert plan is not None  # --animate without --plan solved for one
        text = animation_html(instance, plan)
    else:
        text = plan_svg(instance, plan, violations=broken).svg
    write_atomic(out, text)
    print(f"wrote {out}", file=sys.stderr)
    return EXIT_OK


def _solve(instance, objective: str, time_limit: float | None, threads: int, memory_limit: float | None = None):
    """The instance's optimal plan, solved as a session solves it (same program, progress)."""
    from mmapf_ql.engine import Session, SessionOptions
    from mmapf_ql.progress import StderrProgress

    progress = StderrProgress(f"solving {instance.name}")
    options = SessionOptions(
        objective=Objective(objective), time_limit=time_limit or None, threads=threads, memory_limit=memory_limit
    )
    result = Session(instance, options=options, progress=progress).solve(frozenset(), [])
    progress.done()
    return result


def _optimal_plan(instance):
    result = _solve(instance, Objective.SOC, None, 1)
    if not result.found:
        raise InputError(f"{instance.name} has no plan within the horizon {instance.horizon}: give one with --plan")
    return result.plan


def _parses(*scripts: tuple[str, str]) -> bool:
    """Parse everything before the first solve: a slip on the last line should not cost a
    long solve on the first. Prints every syntax error."""
    from mmapf_ql.query.parser import parse_script

    errors = [entry.error for text, file in scripts for entry in parse_script(text, file) if entry.error is not None]
    for error in errors:
        print(f"mmapf-ql: {error}", file=sys.stderr)
    return not errors


def read_script(path: str) -> tuple[str, str, Path]:
    """The script text, the name to report errors under, and the folder paths are relative to."""
    if path == "-":
        return sys.stdin.read(), "<stdin>", Path.cwd()
    script = Path(path)
    return read_text(script, "script"), path, script.resolve().parent


def cmd_parse(args: argparse.Namespace) -> int:
    from mmapf_ql.query import Query, parse_script, print_statement

    text, name, _ = read_script(args.script)
    failed = False
    for entry in parse_script(text, name):
        if entry.error is not None:
            failed = True
            print(f"mmapf-ql: {entry.error}", file=sys.stderr)
            continue
        st = entry.statement
        assert st is not None and st.span is not None  # a line that parsed: its statement, with its span
        if args.json:
            record = {"line": entry.line, "text": print_statement(st)}
            if isinstance(st, Query):
                record.update(type=st.type, args=dict(zip(st.kind.fields, st.args, strict=True)))
            record["span"] = {"line": st.span.line, "column": st.span.column, "end_column": st.span.end_column}
            print(json.dumps(record))
        else:
            print(print_statement(st))
    return EXIT_FAIL if failed else EXIT_OK


def cmd_fmt(args: argparse.Namespace) -> int:
    """Rewrite scripts in canonical form, as black and ruff do: ``--check`` only says which files
    would change (exit 1); a file with a line that does not parse is left alone (exit 2)."""
    from mmapf_ql.query.formatting import format_script

    status = EXIT_OK
    for path in args.scripts:
        text, name, _ = read_script(path)
        formatted = format_script(text, name)
        if formatted.errors:
            for error in formatted.errors:
                print(f"mmapf-ql: {error}", file=sys.stderr)
            status = EXIT_INPUT
            continue
        if path == "-":
            sys.stdout.write(formatted.text)
        elif formatted.changed(text):
            if args.check:
                print(f"would reformat {path}")
                status = max(status, EXIT_FAIL)
            else:
                write_atomic(path, formatted.text)
                print(f"reformatted {path}")
    return status


def _session_options(args: argparse.Namespace):
    from mmapf_ql.engine.options import SessionOptions

    return SessionOptions(
        objective=args.objective,
        time_limit=args.time_limit or None,
        ties=args.ties,
        threads=args.threads,
        keep=not args.no_keep,
        memory_limit=args.memory_limit,
    )


def _emit(record: dict | None, text: str, error: str | None, as_json: bool, progress=None) -> bool:
    """Print one script line's result as `run` does (errors on stderr); True when it ran."""
    if progress is not None:
        progress.done()
    if error is not None:
        print(f"mmapf-ql: {error}", file=sys.stderr)
        return False
    if as_json:
        print(json.dumps(record), flush=True)
    else:
        print(text + "\n", flush=True)
    return True


def _print_output(output, as_json: bool, progress=None) -> bool:
    if output.error is not None:
        return _emit(None, "", str(output.error), as_json, progress)
    return _emit(output.to_json(), output.render(), None, as_json, progress)


class _Pictures:
    """``--svg DIR``: each answer's picture as DIR/<what>-<type>.svg, its path on stderr."""

    def __init__(self, directory: str | None):
        self.directory = Path(directory) if directory else None
        if self.directory is not None:
            try:
                self.directory.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise InputError(f"--svg: cannot use {directory} as a folder: {exc.strerror}") from None

    def save(self, stem: str, query_type: str, svg: str | None) -> None:
        if self.directory is None or svg is None:
            return
        path = self.directory / f"{stem}-{query_type.lower()}.svg"
        write_atomic(path, svg)
        print(f"picture: {path}", file=sys.stderr)

    def save_answer(self, stem: str, session, output) -> None:
        if self.directory is not None and output.answer is not None:
            from mmapf_ql.picture import answer_svg

            self.save(stem, output.answer.type, answer_svg(session.instance, output.answer).svg)


def _run_connected(args: argparse.Namespace, text: str, name: str, base: Path) -> int:
    from mmapf_ql.pipe.client import DaemonClient
    from mmapf_ql.progress import StderrProgress

    if args.save or args.restore:
        raise InputError("--save and --restore work in-process only, not with --connect")
    pictures = _Pictures(args.svg)
    progress = StderrProgress("solving")
    client = DaemonClient(args.connect, progress)
    options = {
        "objective": args.objective,
        "time_limit": args.time_limit or None,
        "ties": args.ties,
        "threads": args.threads,
        "keep": not args.no_keep,
        "memory_limit": args.memory_limit,
    }
    ok = True
    try:
        client.call("open", {"base": str(base), "file": name, "options": options})
        for number, raw in enumerate(text.splitlines(), 1):
            result = client.call("line", {"line": number, "text": raw, "svg": pictures.directory is not None})
            if not result.get("skip"):
                ok &= _emit(result.get("json"), result.get("text", ""), result.get("error"), args.json, progress)
                if result.get("svg"):
                    pictures.save(f"line{number:03d}", result["json"]["type"], result["svg"])
    finally:
        client.close()
    return EXIT_OK if ok else EXIT_FAIL


def cmd_daemon(args: argparse.Namespace) -> int:
    import asyncio
    import logging

    from mmapf_ql.pipe.daemon import serve

    logging.basicConfig(
        stream=sys.stderr,
        level=getattr(logging, args.log_level.upper()),
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
    )
    try:
        asyncio.run(
            serve(
                Path(args.socket),
                ready=lambda: print(f"mmapf-ql daemon listening on {args.socket}", file=sys.stderr, flush=True),
            )
        )
    except KeyboardInterrupt:
        pass
    except OSError as exc:
        raise InputError(f"cannot listen on {args.socket}: {exc.strerror or exc}") from None
    return EXIT_OK


def cmd_explain(args: argparse.Namespace) -> int:
    from mmapf_ql.engine import Session
    from mmapf_ql.engine.script import ScriptRunner
    from mmapf_ql.formats.plans import load_plan
    from mmapf_ql.progress import StderrProgress
    from mmapf_ql.query.parser import parse_script

    if not _parses(*((text, f"--query {number}") for number, text in enumerate(args.query, 1))):
        return EXIT_INPUT
    instance = load_instance_from(args)
    pictures = _Pictures(args.svg)
    progress = StderrProgress("solving")
    session = Session(instance, load_plan(args.plan, instance) if args.plan else None, _session_options(args), progress)
    runner = ScriptRunner(Path.cwd(), session, file="--query")
    ok = True
    for number, text in enumerate(args.query, 1):
        for entry in parse_script(text, f"--query {number}"):
            output = runner.run_line(entry)
            ok &= _print_output(output, args.json, progress)
            pictures.save_answer(f"query{number}", session, output)
    return EXIT_OK if ok else EXIT_FAIL


def cmd_run(args: argparse.Namespace) -> int:
    from mmapf_ql.engine import snapshot
    from mmapf_ql.engine.script import ScriptRunner
    from mmapf_ql.progress import StderrProgress

    text, name, base = read_script(args.script)
    if not _parses((text, name)):
        return EXIT_INPUT
    if args.connect:
        return _run_connected(args, text, name, base)
    pictures = _Pictures(args.svg)
    session = None
    if args.restore:
        session = snapshot.loads(read_bytes(args.restore, "snapshot", snapshot.MAX_BYTES), args.restore)
    progress = StderrProgress("solving")
    if session is not None:
        session.progress = progress
    runner = ScriptRunner(base, session, _session_options(args), progress, file=name)
    ok = True
    for output in runner.run(text):
        ok &= _print_output(output, args.json, progress)
        pictures.save_answer(f"line{output.line:03d}", runner.session, output)
    if args.save:
        if runner.session is None:
            raise InputError("nothing to save: the script loaded no instance")
        write_atomic(args.save, snapshot.dumps(runner.session))
    return EXIT_OK if ok else EXIT_FAIL


def cmd_report(args: argparse.Namespace) -> int:
    from mmapf_ql.report.command import run

    return run(args, load_instance_from(args))


def cmd_serve(args: argparse.Namespace) -> int:
    import logging

    from mmapf_ql.lsp.app import build_server
    from mmapf_ql.lsp.token import tcp_token
    from mmapf_ql.lsp.transport import serve_stdio, serve_tcp

    # stdout carries protocol messages only: anything printed by mistake goes to stderr
    protocol_out = sys.stdout.buffer
    sys.stdout = sys.stderr
    logging.basicConfig(
        stream=sys.stderr,
        level=getattr(logging, args.log_level.upper()),
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
    )
    if args.tcp:
        host, _, port = args.tcp.rpartition(":")
        if not (port.isascii() and port.isdigit() and len(port) <= 5):
            raise InputError(f"--tcp takes HOST:PORT with a port from 1 to 65535, not {args.tcp!r}")
        token, where = tcp_token(args.token_file)
        try:
            serve_tcp(
                build_server(),
                host or "127.0.0.1",
                int(port),
                token,
                ready=lambda bound: print(
                    f"mmapf-ql: listening on {host or '127.0.0.1'}:{bound}; "
                    f"clients authenticate with the token {where}",
                    file=sys.stderr,
                    flush=True,
                ),
            )
        except (ValueError, OSError) as exc:
            raise InputError(f"--tcp {args.tcp}: {exc}") from None
    else:
        server = build_server()
        serve_stdio(server, sys.stdin.buffer, protocol_out)
    return EXIT_OK


def _memory_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--memory-limit",
        type=float,
        metavar="MB",
        help="megabytes one program may take "
        "(default: 1650, at most half the machine's); larger programs are refused before grounding",
    )


def _engine_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="one answer record (JSON) per line")
    p.add_argument("--objective", choices=[str(o) for o in Objective], default=str(Objective.SOC))
    p.add_argument("--time-limit", type=float, help="seconds per solver call (anytime search)")
    p.add_argument("--ties", type=int, default=3, help="equally minimal violation sets to report")
    p.add_argument("--threads", type=int, default=1, help="clingo solver threads")
    _memory_arg(p)
    p.add_argument(
        "--no-keep", action="store_true", help="do not keep an alternative's constraint nor make it the current plan"
    )
    p.add_argument("--svg", metavar="DIR", help="also draw each answer as DIR/<line>-<type>.svg")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mmapf-ql", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("solve", help="compute an optimal plan")
    _instance_args(p)
    p.add_argument("--objective", choices=[str(o) for o in Objective], default=str(Objective.SOC))
    p.add_argument("--time-limit", type=float, help="seconds; report the best plan found so far")
    p.add_argument("--threads", type=int, default=1, help="clingo solver threads")
    _memory_arg(p)
    p.add_argument("--json", action="store_true")
    p.add_argument("--output", "-o", help="write the plan to FILE (.json, .lp or .txt table)")
    p.set_defaults(run=cmd_solve)

    p = sub.add_parser("check", help="validate a plan against an instance")
    _instance_args(p)
    p.add_argument("plan", help="plan file (.json, .lp, a table, or a LaCAM result)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=cmd_check)

    p = sub.add_parser("explain", help="answer questions about a plan")
    _instance_args(p)
    p.add_argument("--plan", help="the plan asked about (default: an optimal plan)")
    p.add_argument("--query", "-q", action="append", required=True, help="a question; repeat for a chain")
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
    p.add_argument("--plan", required=True, help="the plan to report on (.json, .lp, a table or a LaCAM result)")
    p.add_argument("--output", "-o", help="the HTML page (default: <instance>-report.html)")
    p.add_argument("--json", metavar="FILE", help="the answer records, one a line (default: the page's name, .jsonl)")
    p.add_argument("--resume", metavar="FILE", help="continue a stopped report from its JSON lines")
    p.add_argument("--agent", action="append", default=[], help="only this agent's events; repeat for more")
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
    p.add_argument("--objective", choices=("soc", "makespan"), default="soc")
    p.add_argument("--time-limit", type=float, help="seconds per solver call (anytime search)")
    p.add_argument("--ties", type=int, default=3, help="equally minimal violation sets to report")
    _memory_arg(p)
    p.add_argument("--no-pictures", action="store_true", help="leave the answers' pictures out of the page")
    p.set_defaults(run=cmd_report)

    p = sub.add_parser("daemon", help="serve scripts over msgpack-RPC on a Unix socket, with warm groundings")
    p.add_argument("--socket", required=True, help="the socket file to create (owner-only)")
    p.add_argument("--log-level", default="warning", choices=("debug", "info", "warning", "error"))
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
    p.add_argument("--log-level", default="warning", choices=("debug", "info", "warning", "error"))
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
    p.add_argument(
        "--plan", help="the plan to draw (.json, .lp, a table or a LaCAM result); --animate solves one if absent"
    )
    p.add_argument(
        "--animate", action="store_true", help="write a self-contained HTML page with a time slider instead of an SVG"
    )
    p.add_argument("--output", "-o", help="the file to write (default: the instance's name, .svg or .html)")
    p.set_defaults(run=cmd_render)

    p = sub.add_parser("convert", help="write an instance as ASP facts")
    _instance_args(p)
    p.add_argument("--output", "-o")
    p.set_defaults(run=cmd_convert)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except InputError as exc:
        print(f"mmapf-ql: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("\nmmapf-ql: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`| head`): not an error worth a traceback
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (stdout for the rest of the process: never closed)
        return EXIT_OK
