"""The commands on questions: ``explain``, ``run`` (in-process or through a daemon), ``parse``,
``fmt`` and ``report``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mmapf_ql.cli.common import EXIT_FAIL, EXIT_INPUT, EXIT_OK, load_instance_from, load_plan_from
from mmapf_ql.errors import InputError
from mmapf_ql.files import read_bytes, read_text, write_atomic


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
                record.update(type=st.type_id, args=st.fields_json())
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
    """The session's options from the flags: for a session in this process, or (as JSON) a daemon's."""
    from mmapf_ql.engine.options import SessionOptions

    return SessionOptions(
        objective=args.objective,
        time_limit=args.time_limit,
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
    """``run --connect``: the daemon runs each line in its warm session and this prints what an
    in-process run prints; the session stays in the daemon, so there is nothing to save here."""
    from mmapf_ql.pipe.client import DaemonClient
    from mmapf_ql.progress import StderrProgress

    if args.save or args.restore:
        raise InputError("--save and --restore work in-process only, not with --connect")
    pictures = _Pictures(args.svg)
    progress = StderrProgress("solving")
    client = DaemonClient(args.connect, progress)
    ok = True
    try:
        options = _session_options(args).to_json()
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


def cmd_explain(args: argparse.Namespace) -> int:
    from mmapf_ql.engine import Session
    from mmapf_ql.engine.script import ScriptRunner
    from mmapf_ql.progress import StderrProgress
    from mmapf_ql.query.parser import parse_script

    if not _parses(*((text, f"--query {number}") for number, text in enumerate(args.query, 1))):
        return EXIT_INPUT
    instance = load_instance_from(args)
    pictures = _Pictures(args.svg)
    progress = StderrProgress("solving")
    session = Session(instance, load_plan_from(args, instance) if args.plan else None, _session_options(args), progress)
    runner = ScriptRunner(Path.cwd(), session, file="--query")
    ok = True
    for number, text in enumerate(args.query, 1):
        for entry in parse_script(text, f"--query {number}"):
            output = runner.run_line(entry)
            if args.plan_format and output.error is None:
                ok &= _emit_formatted(output, session.instance, args.plan_format, args.json, progress)
            else:
                ok &= _print_output(output, args.json, progress)
            pictures.save_answer(f"query{number}", session, output)
    return EXIT_OK if ok else EXIT_FAIL


def _emit_formatted(output, instance, fmt: str, as_json: bool, progress=None) -> bool:
    """``explain --plan-format``: the alternative plan in a planner's format as well, in the
    record (``alternative.formatted``: the format and its text, or why the plan does not fit
    it) or, as text, after the answer (docs/decisions.md)."""
    from mmapf_ql.formats.writers import plan_text

    record = output.to_json()
    text = output.render()
    alternative = output.answer.alternative if output.answer is not None else None
    if alternative is not None and isinstance(record.get("alternative"), dict):
        try:
            formatted = {"format": fmt, "text": plan_text(alternative.plan, instance, fmt)}
            text += f"\nthe alternative plan as {fmt} writes it:\n" + formatted["text"].rstrip("\n")
        except InputError as exc:
            formatted = {"format": fmt, "error": exc.message}
            text += f"\nthe alternative plan cannot be written as {fmt}: {exc.message}"
        record["alternative"]["formatted"] = formatted
    return _emit(record, text, None, as_json, progress)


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
