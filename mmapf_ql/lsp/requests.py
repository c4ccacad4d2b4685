"""Custom requests (docs/protocol.md): mmapf/explain, mmapf/solve, mmapf/state.

Each works on an open document (``uri``) or on an instance file (``instance``, optionally
``plan``), which gets a scratch document of its own, so both take the same path through the
solver thread, progress and cancellation.
"""

from __future__ import annotations

from typing import Any

from pygls.exceptions import JsonRpcInvalidParams

from mmapf_ql.engine.script import ScriptRunner
from mmapf_ql.errors import InputError
from mmapf_ql.formats.plans import plan_to_json
from mmapf_ql.lsp.documents import Document
from mmapf_ql.query import Query, parse_query, print_query
from mmapf_ql.query.parser import ScriptLine
from mmapf_ql.query.printer import quote

EXPLAIN, SOLVE, STATE = "mmapf/explain", "mmapf/solve", "mmapf/state"


def _param(params: Any, name: str, default=None):
    if isinstance(params, dict):
        return params.get(name, default)
    return getattr(params, name, default)


def _document(ls, params) -> Document:
    uri = _param(params, "uri")
    if uri is not None:
        return ls.document(uri)
    instance = _param(params, "instance")
    if instance is None:
        raise JsonRpcInvalidParams("give the uri of an open document, or an instance path")
    plan = _param(params, "plan")
    text = f"load {quote(str(instance))}\n" + (f"plan {quote(str(plan))}\n" if plan else "")
    key = f"mmapf-scratch:{text}"
    if key not in ls.documents:
        ls.documents[key] = Document(key, None, text, ls.pool)
    return ls.documents[key]


def _line(params) -> int | None:
    """The 1-based line a request names (``position`` or ``line``, 0-based as in LSP)."""
    position = _param(params, "position")
    line = _param(position, "line") if position is not None else _param(params, "line")
    return None if line is None else int(line) + 1


def _session_before(doc: Document, line: int | None):
    steps = list(doc.replay(line))
    session = steps[-1].session if steps else None
    if session is None:
        raise InputError("the document loads no instance above that line")
    return session


async def explain_at(ls, doc: Document, line: int | None, text: str | None) -> dict:
    """The answer record for the question on ``line``, or for the question ``text`` asked after
    ``line`` (default: after the document's last line)."""
    if text is None:
        entry = doc.entry_at(line) if line is not None else None
        if entry is None or not isinstance(entry.statement, Query):
            raise JsonRpcInvalidParams(f"line {line} of {doc.uri} holds no question")
        title = print_query(entry.statement)
    else:
        try:
            query = parse_query(text)
        except InputError as exc:
            raise JsonRpcInvalidParams(str(exc)) from None
        title = print_query(query)

    def work():
        if text is None:
            output = doc.evaluate(line).output
        else:
            upto = line if line is not None else (doc.lines[-1].line if doc.lines else 0)
            runner = ScriptRunner(doc.base, _session_before(doc, upto))
            output = runner.run_line(ScriptLine(upto + 1, text, query))
        if output.error is not None:
            raise output.error
        return output.answer.to_json()

    return await _run(ls, doc, work, f"Explaining: {title}")


async def _run(ls, doc: Document, work, title: str | None = None):
    try:
        return await ls.in_solver(doc, work, title)
    except InputError as exc:
        raise JsonRpcInvalidParams(str(exc)) from None


def _solve_record(session, plan) -> dict:
    record = plan_to_json(plan) if plan is not None else {"plan": None, "charges": None}
    return {**record, "cost": plan.cost.to_json() if plan else None, "status": str(session.current_status),
            "optimal": session.current_status.proven}


def _state_record(session, plan) -> dict:
    return {"instance": session.instance.name, "plan": plan_to_json(plan) if plan is not None else None,
            "assumptions": [print_query(q) for q in session.kept], "options": session.options.to_json()}


async def _about_session(ls, params, record, title: str | None = None) -> dict:
    """``record(session, current plan)`` for the session a request names, on the solver thread."""
    doc = _document(ls, params)

    def work():
        session = _session_before(doc, _line(params))
        return record(session, session.current_plan())
    return await _run(ls, doc, work, title)


def register(server) -> None:
    @server.feature(EXPLAIN)
    async def explain(ls, params):
        return await explain_at(ls, _document(ls, params), _line(params), _param(params, "query"))

    @server.feature(SOLVE)
    async def solve(ls, params):
        return await _about_session(ls, params, _solve_record, "Solving")

    @server.feature(STATE)
    async def state(ls, params):
        return await _about_session(ls, params, _state_record)
