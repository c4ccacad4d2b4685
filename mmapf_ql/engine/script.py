"""Run a query script against a session, one statement at a time, never stopping at a bad line.

The CLI (``mmapf-ql run``) and the daemons share this runner, so a script means the same thing
wherever it runs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from mmapf_ql.engine.answer import Answer
from mmapf_ql.engine.narrate import render_answer
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.session import Session
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan, plan_table
from mmapf_ql.model import Plan
from mmapf_ql.query import ast, parse_script, print_query, print_statement
from mmapf_ql.query.parser import ScriptLine
from mmapf_ql.query.semantic import check_query
from mmapf_ql.solver import Progress
from mmapf_ql.vocabulary import QueryId, Status


@dataclass
class Output:
    line: int
    statement: str  # the canonical statement, or the raw line for a syntax error
    answer: Answer | None = None
    text: str = ""
    error: InputError | None = None

    def to_json(self) -> dict:
        if self.answer is not None:
            return self.answer.to_json()
        if self.error is not None:
            return {"line": self.line, "error": self.error.message, "column": self.error.column}
        return {"line": self.line, "command": self.statement, "text": self.text}

    def render(self) -> str:
        return render_answer(self.answer) if self.answer is not None else self.text


OpenSession = Callable[[Path, SessionOptions], Session]
"""How a ``load`` line gets its session: the daemons hand out warm ones."""


class ScriptRunner:
    def __init__(
        self,
        base: Path,
        session: Session | None = None,
        options: SessionOptions | None = None,
        progress: Progress | None = None,
        file: str | None = None,
        open_session: OpenSession | None = None,
    ):
        self.base, self.session, self.progress, self.file = base, session, progress, file
        self.options = session.options if session else (options or SessionOptions())
        self.open_session = open_session or self._new_session

    def _new_session(self, path: Path, options: SessionOptions) -> Session:
        return Session(load_instance(path), options=options, progress=self.progress)

    def run(self, text: str) -> Iterator[Output]:
        for entry in parse_script(text, self.file):
            yield self.run_line(entry)

    def run_line(self, entry: ScriptLine) -> Output:
        if entry.error is not None:
            return Output(entry.line, entry.text, error=entry.error)
        statement = entry.statement
        assert statement is not None  # a line without an error has its statement
        try:
            return self._execute(entry.line, statement)
        except InputError as exc:
            if exc.line is None:  # point at the script line (the message names any other file)
                exc.file, exc.line = self.file, entry.line
                exc.column = statement.span.column if statement.span else 1
            elif exc.file is None:
                exc.file = self.file
            return Output(entry.line, print_statement(statement), error=exc)

    def _need_session(self) -> Session:
        if self.session is None:
            raise InputError('no instance loaded: start the script with load "warehouse.toml"')
        return self.session

    def foil(self, query: ast.Query) -> Plan | None:
        """A QF1 question's foil plan, read beside the script (None for any other question)."""
        if query.type != QueryId.QF1:
            return None
        return load_plan(self.base / (query.file or ""), self._need_session().instance)

    def _execute(self, line: int, st) -> Output:
        out = Output(line, print_statement(st))
        match st:
            case ast.Load(path=path):
                self.session = self.open_session(self.base / path, self.options)
                instance = self.session.instance
                out.text = (
                    f"loaded {instance.name}: {len(instance.agents)} agents, {len(instance.vertices)} "
                    f"vertices, horizon {instance.horizon}, max battery {instance.max_battery}"
                )
            case ast.UsePlan(path=path):
                session = self._need_session()
                session.use_plan(load_plan(self.base / path, session.instance))
                out.text = f"current plan from {path}:\n{plan_table(session.require_plan())}"
            case ast.Query(type=QueryId.QF1):
                out.answer = self._need_session().explain(st, foil=self.foil(st))
            case ast.Query():
                out.answer = self._need_session().explain(st)
            case ast.Assume(query=query):
                session = self._need_session()
                check_query(query, session.instance)
                replaced = session.assume(query)
                out.text = f"assumed: {print_query(query)}"
                if replaced:
                    out.text += f"\nthe current plan broke it; the new current plan:\n{plan_table(replaced)}"
                elif session.current_status == Status.UNSATISFIABLE:
                    out.text += "\nno plan keeps it: there is no current plan now ('undo' takes it back)"
                elif session.current_plan() is None:
                    out.text += (
                        "\nno plan keeping it was found before the search stopped: there is no "
                        "current plan now ('undo' takes it back, 'set time-limit' allows more time)"
                    )
            case ast.Accept():
                plan = self._need_session().accept()
                out.text = f"accepted; the current plan is now:\n{plan_table(plan)}"
            case ast.Undo():
                session = self._need_session()
                undone = session.undo()
                out.text = f"undone: {print_query(undone)}"
                if undone.kind.change:
                    out.text += " (the floor is as before it; the plan before it is current again)"
            case ast.Reset():
                self._need_session().reset()
                out.text = "reset: no constraints or changes kept"
            case ast.Show(what=what):
                out.text = self._show(what)
            case ast.SetOption():
                if self.session is not None or st.option == "at-goal":  # at-goal changes the loaded instance
                    session = self._need_session()
                    session.set_option(st)
                    self.options = session.options
                else:
                    self.options = self.options.apply(st)
                out.text = f"{print_statement(st)}: ok"
        return out

    def _show(self, what: str) -> str:
        session = self._need_session()
        parts = []
        if what in ("plan", "state"):
            plan = session.current_plan()
            parts.append(
                "no current plan (the instance has no solution)"
                if plan is None
                else f"current plan (sum of costs {plan.cost.sum_of_costs}, makespan {plan.cost.makespan}, "
                f"charges {plan.cost.charges}):\n{plan_table(plan)}"
            )
        if what in ("assumptions", "state"):
            kept = session.kept  # constraints and what-if changes, in the order they were kept
            parts.append(
                "assumptions: none"
                if not kept
                else "assumptions:\n"
                + "\n".join(
                    f"  {i}. {print_query(q)}{'  (a change of the instance)' if q.kind.change else ''}"
                    for i, q in enumerate(kept, 1)
                )
            )
        if what == "state":
            parts.append(f"options: {session.options.to_json()}")
            parts.append(f"at-goal: {session.instance.at_goal}")
            changes = session.changes
            parts.append(
                "floor changes: none"
                if not changes
                else "floor changes: " + "; ".join(print_query(q).removeprefix("what if ") for q in changes)
            )
        return "\n".join(parts)
