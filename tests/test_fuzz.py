"""Every input surface against generated junk: the property is always the same. Bad input is an
InputError (a message with its file and line; exit 2 on the command line), never a traceback,
and nothing out of clingo's range is accepted silently.

The inputs are valid files with a few mutations (a value swapped for one of the wrong type or
range, a line dropped or doubled, the text cut short, stray bytes), so that they get past the
first check and reach the code behind it.
"""

from __future__ import annotations

import io
import json
import re
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout, suppress
from pathlib import Path

import msgpack
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mmapf_ql import cli
from mmapf_ql.engine import Session, snapshot
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan, plan_to_json
from mmapf_ql.query.parser import parse_script

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
REAL = ROOT / "bench" / "real"

JUNK = [
    "5",
    '"x"',
    "[1]",
    "[]",
    "{}",
    "-1",
    "-5",
    "0",
    "4294967298",
    "2147483648",
    "99999999999999999999",
    "1" * 5000,
    "1e400",
    "inf",
    "nan",
    "true",
    "null",
    '"\u00ff"',
    "x",
    "",
    "#",
    ",",
    "(",
    "intransit",
    "1.5",
    "..",
    "0x10",
    "\t",
    "[[1]]",
    '{"a": 1}',
    "[" * 3000,
]
FUZZ = settings(
    max_examples=int(__import__("os").environ.get("FUZZ_EXAMPLES", "60")),
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@st.composite
def mutated(draw, text: str) -> bytes:
    """``text`` with one to three mutations."""
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["value", "value", "value", "drop", "double", "cut", "bytes"]))
        i = draw(st.integers(0, max(0, len(lines) - 1)))
        if kind == "value" and lines:
            tokens = list(re.finditer(r'-?\d+|"[^"]*"|\w+', lines[i]))
            if tokens:
                t = draw(st.sampled_from(tokens))
                lines[i] = lines[i][: t.start()] + draw(st.sampled_from(JUNK)) + lines[i][t.end() :]
        elif kind == "drop" and lines:
            del lines[i]
        elif kind == "double" and lines:
            lines.insert(i, lines[i])
        elif kind == "cut":
            joined = "\n".join(lines)
            lines = joined[: draw(st.integers(0, len(joined)))].splitlines()
    data = ("\n".join(lines) + "\n").encode()
    if draw(st.booleans()) and draw(st.booleans()):
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.binary(min_size=1, max_size=4)) + data[at:]
    return data


def _only_input_errors(call) -> None:
    with suppress(InputError):
        call()


def _write(tmp_path: Path, name: str, data: bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(data)
    return path


# ---- instances -----------------------------------------------------------------------------


@pytest.mark.parametrize("example", ["m1.toml", "m2.toml", "scenario6.toml"])
@FUZZ
@given(data=st.data())
def test_toml_instances(tmp_path, example, data):
    path = _write(tmp_path, "i.toml", data.draw(mutated((EXAMPLES / example).read_text())))
    _only_input_errors(lambda: load_instance(path))


@FUZZ
@given(data=st.data())
def test_fact_instances(tmp_path, data):
    from mmapf_ql.formats.asp_facts import write_facts

    text = write_facts(load_instance(EXAMPLES / "m1.toml"))
    path = _write(tmp_path, "i.lp", data.draw(mutated(text)))
    _only_input_errors(lambda: load_instance(path))


@FUZZ
@given(data=st.data())
def test_movingai_maps_and_scenarios(tmp_path, data):
    scen_text = "\n".join((REAL / "random-32-32-10-random-1.scen").read_text().splitlines()[:12])
    map_text = (REAL / "random-32-32-10.map").read_text()
    which = data.draw(st.sampled_from(["map", "scen", "both"]))
    m = data.draw(mutated(map_text)) if which != "scen" else map_text.encode()
    s = data.draw(mutated(scen_text)) if which != "map" else scen_text.encode()
    path = _write(tmp_path, "f.map", m)
    _write(tmp_path, "f.scen", s)
    agents = data.draw(st.sampled_from([1, 3, 10, 0, -1, 2**40]))
    _only_input_errors(lambda: load_instance(path, scen=str(tmp_path / "f.scen"), agents=agents))


# ---- plans ---------------------------------------------------------------------------------


def _plan_texts():
    from mmapf_ql.formats.plans import plan_table, plan_to_facts

    instance = load_instance(EXAMPLES / "m1.toml")
    plan = load_plan(EXAMPLES / "m1-plan.json", instance)
    return instance, {
        ".json": json.dumps(plan_to_json(plan), indent=1),
        ".txt": plan_table(plan),
        ".lp": plan_to_facts(plan),
    }


@pytest.mark.parametrize("suffix", [".json", ".txt", ".lp"])
@FUZZ
@given(data=st.data())
def test_plan_files(tmp_path, suffix, data):
    instance, texts = _plan_texts()
    path = _write(tmp_path, "p" + suffix, data.draw(mutated(texts[suffix])))
    _only_input_errors(lambda: load_plan(path, instance))


@FUZZ
@given(data=st.data())
def test_lacam_plans(tmp_path, data):
    instance = load_instance(REAL / "random-32-32-10.map", scen=str(REAL / "random-32-32-10-random-1.scen"), agents=10)
    text = (REAL / "plans" / "lacam-random-32-32-10-random-1-N10.txt").read_text()
    path = _write(tmp_path, "p.txt", data.draw(mutated(text)))
    _only_input_errors(lambda: load_plan(path, instance))


def test_plans_nested_too_deep_are_refused(tmp_path):
    path = _write(tmp_path, "p.json", b"[" * 100_000 + b"]" * 100_000)
    with pytest.raises(InputError):
        load_plan(path, load_instance(EXAMPLES / "m1.toml"))


# ---- scripts and snapshots -----------------------------------------------------------------


@FUZZ
@given(data=st.data())
def test_scripts_parse_or_say_where(data):
    text = data.draw(mutated((EXAMPLES / "tour.mmq").read_text())).decode("utf-8", "replace")
    for entry in parse_script(text, "s.mmq"):
        assert entry.error is None or (entry.error.line == entry.line and entry.error.column >= 1)


@FUZZ
@given(data=st.data())
def test_snapshots(data):
    session = Session(load_instance(EXAMPLES / "scenario1.toml"), load_plan(EXAMPLES / "scenario1-plan1.json"))
    state = msgpack.unpackb(snapshot.dumps(session))
    state["options"]["ties"] = 3
    text = json.dumps(state, indent=1)
    mutated_text = data.draw(mutated(text)).decode("utf-8", "replace")
    try:
        packed = msgpack.packb(json.loads(mutated_text))
    except (ValueError, RecursionError, OverflowError):  # not JSON, or nothing msgpack can hold
        return
    _only_input_errors(lambda: snapshot.loads(packed))


# ---- the command line ----------------------------------------------------------------------

OPTION_VALUES = ["-1", "0", "65", "2147483648", "a,b", "999", "abc", "1e400", "nan", "-0.5", "", "x" * 200]


@FUZZ
@given(
    option=st.sampled_from(
        [
            "--horizon",
            "--agents",
            "--charging",
            "--threads",
            "--ties",
            "--time-limit",
            "--max-battery",
            "--at-goal",
            "--objective",
        ]
    ),
    value=st.sampled_from(OPTION_VALUES),
)
def test_cli_options(tmp_path, option, value):
    m1 = str(EXAMPLES / "m1.toml")
    real = [str(REAL / "random-32-32-10.map"), "--scen", str(REAL / "random-32-32-10-random-1.scen")]
    for instance in ([m1], real):
        argv = (
            ["solve", *instance, option, value, "--time-limit", "0.5"]
            if option != "--time-limit"
            else ["solve", *instance, option, value]
        )
        stderr = io.StringIO()
        with redirect_stderr(stderr), redirect_stdout(io.StringIO()):
            try:
                code = cli.main(argv)
            except SystemExit as exc:  # argparse's own usage errors exit 2
                code = exc.code
        assert code in (0, 1, 2), stderr.getvalue()
        assert "Traceback" not in stderr.getvalue()


# ---- the servers: LSP messages and daemon frames -------------------------------------------

JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**40), 2**40) | st.floats(allow_nan=False) | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=12), inner, max_size=4),
    max_leaves=12,
)
LSP_METHODS = [
    "initialize",
    "textDocument/hover",
    "textDocument/completion",
    "textDocument/codeLens",
    "textDocument/didOpen",
    "textDocument/didChange",
    "textDocument/didClose",
    "mmapf/explain",
    "mmapf/solve",
    "mmapf/state",
    "workspace/executeCommand",
    "$/cancelRequest",
    "shutdownx",
    "",
]
WILD_NUMBERS = st.sampled_from([-1, 0, 3, 2**31, 2**31 - 1, 10**12, -(2**40)])


@st.composite
def lsp_messages(draw, uri: str):
    method = draw(st.sampled_from(LSP_METHODS) | st.integers() | st.none())
    position = {"line": draw(WILD_NUMBERS), "character": draw(WILD_NUMBERS)}
    params = draw(
        st.sampled_from(
            [
                {
                    "textDocument": {
                        "uri": draw(st.sampled_from([uri, "file:///dev/zero", "untitled:x", "", "file://"]))
                    },
                    "position": position,
                },
                {"uri": uri, "query": draw(st.text(max_size=40)), "line": draw(WILD_NUMBERS)},
                {"instance": draw(st.sampled_from(["/etc/passwd", "/dev/zero", str(EXAMPLES / "m1.toml"), ""]))},
                {
                    "textDocument": {"uri": uri, "version": draw(WILD_NUMBERS)},
                    "contentChanges": [
                        {"range": {"start": position, "end": position}, "text": draw(st.text(max_size=20))}
                    ],
                },
            ]
        )
        | JSON
    )
    message = {"jsonrpc": draw(st.sampled_from(["2.0", "2.0", "1.0"])), "method": method, "params": params}
    if draw(st.booleans()):
        message["id"] = draw(st.integers(1000, 10**6) | st.text(min_size=1, max_size=8))
    return message


@pytest.fixture(scope="module")
def lsp_server():
    from test_lsp_transport import frame, started_server

    proc = started_server(stderr=subprocess.DEVNULL)
    uri = (EXAMPLES / "fuzz.mmq").as_uri()
    proc.stdin.write(frame({"jsonrpc": "2.0", "method": "initialized", "params": {}}))
    proc.stdin.write(
        frame(
            {
                "jsonrpc": "2.0",
                "method": "textDocument/didOpen",
                "params": {
                    "textDocument": {
                        "uri": uri,
                        "languageId": "mmapf-ql",
                        "version": 1,
                        "text": 'load "scenario1.toml"\nwhy does agent 2 wait at 8\n',
                    }
                },
            }
        )
    )
    proc.stdin.flush()
    yield proc, uri
    proc.kill()
    proc.wait()


def _answer(proc, wanted, timeout: float = 60.0) -> dict:
    """The response to request ``wanted``, skipping notifications and other responses; a server
    that stops answering is killed after ``timeout`` (and the read fails)."""
    import threading

    from test_lsp_transport import read_frame

    watchdog = threading.Timer(timeout, proc.kill)
    watchdog.start()
    try:
        while True:
            message = read_frame(proc.stdout)
            assert "traceback" not in json.dumps(message.get("error", {})).lower()  # errors carry messages
            if message.get("id") == wanted and "method" not in message:
                return message
    finally:
        watchdog.cancel()


@FUZZ
@given(data=st.data())
def test_lsp_messages_never_end_the_server(lsp_server, data):
    from test_lsp_transport import frame

    proc, uri = lsp_server
    message = data.draw(lsp_messages(uri))
    proc.stdin.write(frame(message))
    probe = f"probe-{data.draw(st.integers(0, 10**9))}"
    proc.stdin.write(
        frame(
            {
                "jsonrpc": "2.0",
                "id": probe,
                "method": "textDocument/completion",
                "params": {"textDocument": {"uri": uri}, "position": {"line": 1, "character": 0}},
            }
        )
    )
    proc.stdin.flush()
    reply = _answer(proc, probe)
    assert proc.poll() is None
    assert "result" in reply or "error" in reply
    assert "traceback" not in json.dumps(reply).lower()


@pytest.fixture(scope="module")
def daemon_socket(tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzzd") / "d.sock"
    proc = subprocess.Popen([sys.executable, "-m", "mmapf_ql", "daemon", "--socket", str(path)], stderr=subprocess.PIPE)
    proc.stderr.readline()
    yield path
    proc.terminate()
    proc.wait(timeout=10)


@FUZZ
@given(
    frame_bytes=st.one_of(
        st.binary(max_size=64),
        st.builds(lambda m, p: msgpack.packb([0, 7, m, p]), st.sampled_from(["open", "line", "x", ""]), JSON),
        st.builds(lambda p: msgpack.packb([0, 8, "open", {"base": ".", "options": p}]), JSON),
        st.builds(lambda t, n: msgpack.packb([0, 9, "line", {"line": n, "text": t}]), st.text(max_size=60), JSON),
    )
)
def test_daemon_frames_never_end_the_daemon(daemon_socket, frame_bytes):
    import socket

    from mmapf_ql.pipe.client import DaemonClient

    with socket.socket(socket.AF_UNIX) as junk:
        junk.connect(str(daemon_socket))
        junk.settimeout(5)
        try:
            junk.sendall(frame_bytes)
            junk.recv(1 << 16)
        except OSError:
            pass
    probe = DaemonClient(daemon_socket)
    assert probe.call("open", {"base": str(EXAMPLES)}) == {"ok": True}
    probe.close()
