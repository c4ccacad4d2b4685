"""Save and restore a session as a versioned msgpack snapshot, validated on load.

A snapshot holds data only: the instance as ASP facts (read back by the data-only reader),
plans as position lists, kept queries as canonical sentences (parsed again), the options.
"""

from __future__ import annotations

import msgpack

from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.session import Session, Step
from mmapf_ql.errors import InputError
from mmapf_ql.formats.asp_facts import parse_facts, write_facts
from mmapf_ql.formats.plans import plan_from_json, plan_to_json
from mmapf_ql.query import parse_query, print_query

FORMAT, VERSION = "mmapf-ql-session", 1
MAX_BYTES = 64 << 20


def _plan(plan):
    return plan_to_json(plan) if plan is not None else None


def dumps(session: Session) -> bytes:
    return msgpack.packb({
        "format": FORMAT, "version": VERSION,
        "instance": write_facts(session.instance), "name": session.instance.name,
        "options": session.options.to_json(),
        "given_plan": _plan(session.given_plan),
        "current_plan": _plan(session.current_plan()),
        "steps": [[print_query(s.query), _plan(s.previous)] for s in session.steps],
    })


def loads(data: bytes, file: str = "<snapshot>") -> Session:
    if len(data) > MAX_BYTES:
        raise InputError("the snapshot is too large", file=file)
    try:
        unpacker = msgpack.Unpacker(max_buffer_size=MAX_BYTES, max_str_len=MAX_BYTES, max_bin_len=0,
                                    max_array_len=1 << 20, max_map_len=1 << 16, raw=False,
                                    strict_map_key=True)
        unpacker.feed(data)
        state = unpacker.unpack()
        if unpacker.tell() != len(data):
            raise ValueError("trailing bytes after the snapshot")
    except Exception as exc:  # msgpack raises several unrelated types for corrupt input
        raise InputError(f"not an mmapf-ql snapshot: {exc}", file=file) from None
    if not isinstance(state, dict) or state.get("format") != FORMAT:
        raise InputError("not an mmapf-ql snapshot (no mmapf-ql-session header)", file=file)
    if state.get("version") != VERSION:
        raise InputError(f"snapshot version {state.get('version')!r} is not supported (this is {VERSION})",
                         file=file)
    try:
        instance = parse_facts(state["instance"], file, str(state["name"]))
        options = SessionOptions.from_json(state["options"])
        session = Session(instance, options=options)
        if state["given_plan"] is not None:
            session.use_plan(plan_from_json(state["given_plan"], file))
        for sentence, previous in state["steps"]:
            session.steps.append(Step(parse_query(sentence), plan_from_json(previous, file)
                                      if previous is not None else None))
        current = state["current_plan"]
        session._set_current(plan_from_json(current, file) if current is not None else None)
    except InputError as exc:
        exc.file = file
        raise
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"the snapshot is damaged: {exc!r}", file=file) from None
    return session
