"""Save and restore a session as a versioned msgpack snapshot, validated on load.

A snapshot holds data only: the instance as ASP facts (read back by the data-only reader),
plans as position lists, kept queries and what-if changes as canonical sentences (parsed again,
the changes made again on the instance, which is the one before them), the options.
"""

from __future__ import annotations

import msgpack

from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.session import Session
from mmapf_ql.errors import InputError
from mmapf_ql.formats.asp_facts import parse_facts, write_facts
from mmapf_ql.formats.plans import plan_from_json, plan_to_json
from mmapf_ql.query import parse_query, print_query
from mmapf_ql.vocabulary import Status

FORMAT, VERSION = "mmapf-ql-session", 2
READS = (1, 2)
"""Version 2 adds what-if changes among the steps, and how each step's previous plan came about."""
MAX_BYTES = 64 << 20


def _plan(plan):
    return plan_to_json(plan) if plan is not None else None


def dumps(session: Session) -> bytes:
    return msgpack.packb(
        {
            "format": FORMAT,
            "version": VERSION,
            "instance": write_facts(session.base),
            "name": session.base.name,
            "options": session.options.to_json(),
            "given_plan": _plan(session.given_plan),
            "current_plan": _plan(session.current_plan()),
            "steps": [
                [print_query(s.query), _plan(s.previous), str(s.status) if s.status is not None else None]
                for s in session.steps
            ],
        }
    )


def loads(data: bytes, file: str = "<snapshot>") -> Session:
    if len(data) > MAX_BYTES:
        raise InputError("the snapshot is too large", file=file)
    try:
        unpacker = msgpack.Unpacker(
            max_buffer_size=MAX_BYTES,
            max_str_len=MAX_BYTES,
            max_bin_len=0,
            max_array_len=1 << 20,
            max_map_len=1 << 16,
            raw=False,
            strict_map_key=True,
        )
        unpacker.feed(data)
        state = unpacker.unpack()
        if unpacker.tell() != len(data):
            raise ValueError("trailing bytes after the snapshot")
    except Exception as exc:  # msgpack raises several unrelated types for corrupt input
        raise InputError(f"not an mmapf-ql snapshot: {exc}", file=file) from None
    if not isinstance(state, dict) or state.get("format") != FORMAT:
        raise InputError("not an mmapf-ql snapshot (no mmapf-ql-session header)", file=file)
    if state.get("version") not in READS:
        raise InputError(f"snapshot version {state.get('version')!r} is not supported (this is {VERSION})", file=file)
    try:
        _expect(
            state,
            {
                "instance": str,
                "name": str,
                "options": dict,
                "given_plan": (dict, type(None)),
                "current_plan": (dict, type(None)),
                "steps": list,
            },
        )
        instance = parse_facts(state["instance"], file, state["name"])
        session = Session(instance, options=SessionOptions.from_json(state["options"]))
        steps = []
        for step in state["steps"]:
            if not (isinstance(step, list) and len(step) in (2, 3) and isinstance(step[0], str)):
                raise InputError("a kept step is [sentence, plan, how that plan came about]")
            status = step[2] if len(step) == 3 else None
            if status is not None and status not in tuple(Status):
                raise InputError(f"a kept step's status is one of {', '.join(Status)}, not {status!r}")
            steps.append((parse_query(step[0]), _read_plan(step[1], file), Status(status) if status else None))
        session.restore(_read_plan(state["given_plan"], file), steps, _read_plan(state["current_plan"], file))
    except InputError as exc:
        exc.file = file
        raise
    return session


def _expect(state: dict, fields: dict) -> None:
    for name, kind in fields.items():
        if name not in state:
            raise InputError(f"the snapshot is damaged: it has no {name!r}")
        if not isinstance(state[name], kind):
            raise InputError(f"the snapshot is damaged: {name!r} has the wrong type")


def _read_plan(data, file: str):
    return plan_from_json(data, file) if data is not None else None
