"""``mmapf-ql report``: the plan's events as questions, answered on workers, written as JSON
lines (resumable) and as one HTML page."""

from __future__ import annotations

import json
import sys
from argparse import Namespace
from pathlib import Path

from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.errors import InputError
from mmapf_ql.files import read_text, writable, write_atomic
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.model import Instance, Plan, parse_name
from mmapf_ql.query import Query, parse_query, parse_script
from mmapf_ql.report.events import asked as with_script
from mmapf_ql.report.events import questions
from mmapf_ql.report.page import Row, report_html
from mmapf_ql.report.runner import run_job
from mmapf_ql.report.store import AnswerFile, pictures_path
from mmapf_ql.report.worker import Job, Result
from mmapf_ql.vocabulary import QueryId


def _paths(args: Namespace) -> tuple[Path, Path]:
    page = Path(args.output) if args.output else Path(f"{Path(args.instance).stem}-report.html")
    if args.resume and args.json and Path(args.resume) != Path(args.json):
        raise InputError("--resume FILE writes to FILE: give --json the same file, or leave it out")
    answers = Path(args.resume or args.json or page.with_suffix(".jsonl"))
    for path in (page, answers, pictures_path(answers)):  # before any question is asked
        writable(path)
    return page, answers


def _change(text: str) -> Query:
    """``--what-if "9 were blocked"`` (or the whole question): a what-if change."""
    query = parse_query(text if text.lower().startswith("what") else f"what if {text}")
    if not query.kind.change:
        raise InputError(f"--what-if takes a change of the floor ('9 were blocked'), not {text!r}")
    return query


def _script(path: str, instance: Instance) -> tuple[list[Query], dict[Query, Plan]]:
    """A script's questions (``--script``), asked besides the plan's events, each of the same
    plan; its foil plans (QF1) read relative to it. Only questions: what-if changes are
    ``--what-if``'s, and commands have no place in a report."""
    script = Path(path)
    found, foils = [], {}
    for entry in parse_script(read_text(script, "script"), path):
        if entry.error is not None:
            raise entry.error
        st = entry.statement
        if not isinstance(st, Query):
            raise InputError("report --script asks questions only; a command has no place there", path, entry.line)
        if st.kind.change:
            raise InputError("a what-if change is --what-if's ('--what-if \"9 were blocked\"')", path, entry.line)
        if st.type == QueryId.QF1:
            foils[st] = load_plan(script.parent / (st.file or ""), instance)
        found.append(st)
    return found, foils


def run(args: Namespace, instance: Instance) -> int:
    from tqdm import tqdm

    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers takes a number of processes from 1, not {args.workers}")
    try:
        agents = {parse_name(a) for a in args.agent}
    except ValueError as exc:
        raise InputError(f"--agent: {exc}") from None
    if unknown := agents - set(instance.agent_ids):
        raise InputError(f"--agent: no agent {', '.join(map(str, sorted(unknown, key=str)))} in {instance.name}")
    plan: Plan | None = load_plan(args.plan, instance, flip_up_down=args.flip_up_down)
    options = SessionOptions(
        objective=args.objective,
        time_limit=args.time_limit,
        ties=args.ties,
        keep=False,
        memory_limit=args.memory_limit,
    )
    session = Session(instance, plan, options)  # a plan that breaks the rules is refused here, with what it breaks
    page, answers = _paths(args)
    changes = []
    for text in args.what_if:  # the floor every question is asked on (SEMANTICS.md 6's what-ifs)
        changes.append(session.explain(_change(text)).to_json())
    instance, plan = session.instance, session.current_plan()
    if plan is None:  # the changes leave no plan: nothing to ask, the page says why
        write_atomic(page, report_html(instance, None, [], changes))
        print(f"mmapf-ql: the changed floor has no plan ({changes[-1]['outcome']}); wrote {page}", file=sys.stderr)
        return 0
    script_queries, foils = _script(args.script, instance) if args.script else ([], {})
    asked = with_script(questions(instance, plan, agents, set(args.type)), script_queries)
    store = AnswerFile(answers, asked, resume=bool(args.resume))
    todo = store.missing()
    job = Job(
        instance,
        plan,
        options,
        tuple(q.query for q in asked),
        pictures=not args.no_pictures,
        foils=tuple(foils.get(q.query) for q in asked),
    )
    print(
        f"mmapf-ql: {len(asked)} questions about {instance.name}'s plan"
        + (f", {store.resumed} answered in {answers} already" if args.resume else "")
        + f"; {len(todo)} to ask",
        file=sys.stderr,
        flush=True,
    )
    progress = tqdm(
        total=len(asked), initial=store.resumed, desc="answering", unit="question", file=sys.stderr, disable=None
    )

    def deliver(result: Result) -> None:
        store.add(result)
        progress.update(1)

    try:
        run_job(job, todo, args.workers, args.ray, deliver)
    except KeyboardInterrupt:
        progress.close()
        store.finish()
        print(
            f"mmapf-ql: stopped; {len(store.lines)} of {len(asked)} answers kept in {answers} "
            f"(--resume {answers} continues)",
            file=sys.stderr,
        )
        raise
    finally:
        progress.close()
    store.finish()
    rows = [Row(q, json.loads(store.lines[q.index]), store.pictures.get(q.index)) for q in asked]
    write_atomic(page, report_html(instance, plan, rows, changes))
    errors = sum("error" in row.record for row in rows)
    print(f"mmapf-ql: wrote {page} and {answers}" + (f"; {errors} questions failed" if errors else ""), file=sys.stderr)
    return 1 if errors else 0
