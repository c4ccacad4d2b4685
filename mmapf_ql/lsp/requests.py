"""Custom requests (docs/protocol.md): mmapf/explain, mmapf/solve, mmapf/state.

Each works on an open document (``uri``) or on an instance file (``instance``, optionally
``plan``), which gets a scratch document of its own, so both take the same path through the
solver thread, progress and cancellation. Their params are typed (lsp/params.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pygls.exceptions import JsonRpcInvalidParams

from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.engine.session import Session
from mmapf_ql.errors import InputError
from mmapf_ql.formats.plans import plan_to_json
from mmapf_ql.lsp.documents import Document, Step
from mmapf_ql.lsp.params import EXPLAIN, SOLVE, STATE, ExplainParams, SessionParams, Target
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.model import Plan
from mmapf_ql.query import Load, Query, UsePlan, parse_query, print_query
from mmapf_ql.query.parser import ScriptLine
from mmapf_ql.query.printer import quote

Record = dict[str, Any]


def target_document(ls: MmqServer, params: Target) -> Document:
    if params.uri is not None:
        return ls.document(params.uri)
    if params.instance is None:
        raise JsonRpcInvalidParams("give the uri of an open document, or an instance path")
    text = f"load {quote(params.instance)}\n" + (f"plan {quote(params.plan)}\n" if params.plan else "")
    key = f"mmapf-scratch:{text}"
    if key not in ls.documents:
        ls.documents[key] = Document(key, None, text, ls.pool)
    return ls.documents[key]


def replayed(doc: Document, line: int | None) -> list[Step]:
    """The steps up to ``line`` (1-based; None: all), solving what they ask. A ``load`` or
    ``plan`` line that failed is the request's error: an answer about another instance or plan
    than the one named would be wrong without a word."""
    steps = list(doc.replay(line))
    for step in steps:
        if isinstance(step.entry.statement, (Load, UsePlan)) and step.output and step.output.error is not None:
            raise step.output.error
    return steps


def session_before(doc: Document, line: int | None) -> Session:
    """The session after the lines up to ``line`` (1-based; None: all), solving what they ask."""
    steps = replayed(doc, line)
    session = steps[-1].session if steps else None
    if session is None:
        raise InputError("the document loads no instance above that line")
    return session


def question_at(doc: Document, line: int | None) -> Query:
    entry = doc.entry_at(line) if line is not None else None
    if entry is None or not isinstance(entry.statement, Query):
        raise JsonRpcInvalidParams(f"line {line} of {doc.uri} holds no question")
    return entry.statement


async def explain_at(ls: MmqServer, doc: Document, line: int | None, text: str | None) -> Record:
    """The answer record for the question on ``line``, or for the question ``text`` asked after
    ``line`` (default: after the document's last line)."""
    if text is None:
        title = print_query(question_at(doc, line))
    else:
        try:
            query = parse_query(text)
        except InputError as exc:
            raise JsonRpcInvalidParams(str(exc)) from None
        title = print_query(query)

    def work() -> Record:
        if text is None:
            steps = replayed(doc, line) if line is not None else []
            step = steps[-1] if steps and steps[-1].entry.line == line else None
            output = step.output if step is not None else None
        else:
            upto = line if line is not None else (doc.lines[-1].line if doc.lines else 0)
            runner = ScriptRunner(doc.base, session_before(doc, upto))
            output = runner.run_line(ScriptLine(upto + 1, text, query))
        if output is None:
            raise InputError(f"line {line} could not be evaluated")
        if output.error is not None:
            raise output.error
        assert output.answer is not None
        return output.answer.to_json()

    record = await run(ls, doc, work, f"Explaining: {title}")
    ls.answered()
    return record


async def run(ls: MmqServer, doc: Document, work: Callable[[], Any], title: str | None = None) -> Any:
    """``work`` on the solver thread; an InputError is the request's InvalidParams."""
    try:
        return await ls.in_solver(doc, work, title)
    except InputError as exc:
        raise JsonRpcInvalidParams(str(exc)) from None


def _solve_record(session: Session, plan: Plan | None) -> Record:
    record = plan_to_json(plan) if plan is not None else {"plan": None, "charges": None}
    return {
        **record,
        "cost": plan.cost.to_json() if plan else None,
        "status": str(session.current_status),
        "optimal": session.current_status.proven,
    }


def _state_record(session: Session, plan: Plan | None) -> Record:
    return {
        "instance": session.instance.name,
        "plan": plan_to_json(plan) if plan is not None else None,
        "assumptions": [print_query(q) for q in session.kept],
        "options": session.options.to_json(),
    }


async def _about_session(
    ls: MmqServer, params: SessionParams, record: Callable[[Session, Plan | None], Record], title: str | None = None
) -> Record:
    """``record(session, current plan)`` for the session a request names, on the solver thread."""
    doc = target_document(ls, params)
    line = None if params.line is None else params.line + 1

    def work() -> Record:
        session = session_before(doc, line)
        return record(session, session.current_plan())

    return await run(ls, doc, work, title)


def register(server: MmqServer) -> None:
    @server.feature(EXPLAIN)
    async def explain(ls: MmqServer, params: ExplainParams) -> Record:
        return await explain_at(ls, target_document(ls, params), params.at_line(), params.query)

    @server.feature(SOLVE)
    async def solve(ls: MmqServer, params: SessionParams) -> Record:
        return await _about_session(ls, params, _solve_record, "Solving")

    @server.feature(STATE)
    async def state(ls: MmqServer, params: SessionParams) -> Record:
        return await _about_session(ls, params, _state_record)
