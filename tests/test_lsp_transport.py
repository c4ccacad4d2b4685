"""The server's message loop against raw bytes: malformed JSON, absurd and over-large
Content-Length, garbage headers. Each is refused with a JSON-RPC error and the server goes on."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def frame(payload: dict | bytes) -> bytes:
    body = payload if isinstance(payload, bytes) else json.dumps(payload).encode()
    return b"Content-Length: %d\r\n\r\n" % len(body) + body


def read_frame(stream) -> dict:
    length = None
    while True:
        line = stream.readline()
        assert line, "the server closed its output"
        if not line.strip():
            break
        name, _, value = line.decode().partition(":")
        if name.lower() == "content-length":
            length = int(value)
    return json.loads(stream.read(length))


def started_server(stderr=subprocess.PIPE) -> subprocess.Popen:
    """``mmapf-ql serve`` on raw pipes, initialized (its initialize answer read)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "mmapf_ql", "serve"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=stderr,
    )
    proc.stdin.write(
        frame(
            {
                "jsonrpc": "2.0",
                "id": 1,
                "method": "initialize",
                "params": {"processId": None, "rootUri": None, "capabilities": {}},
            }
        )
    )
    proc.stdin.flush()
    assert read_frame(proc.stdout)["result"]["serverInfo"]["name"] == "mmapf-ql"
    return proc


@pytest.fixture
def server():
    proc = started_server()
    yield proc
    proc.kill()
    proc.wait()


def responses_until(proc, wanted_id) -> list[dict]:
    out = []
    while True:
        message = read_frame(proc.stdout)
        if "id" not in message:
            continue  # notifications (logs, diagnostics)
        out.append(message)
        if message["id"] == wanted_id:
            return out


def test_malformed_json_gets_a_parse_error(server):
    server.stdin.write(
        frame(b'{"jsonrpc": "2.0", "id": 2, "method": ') + frame({"jsonrpc": "2.0", "id": 3, "method": "shutdown"})
    )
    server.stdin.flush()
    got = responses_until(server, 3)
    assert got[0]["id"] is None and got[0]["error"]["code"] == -32700
    assert got[-1] == {"jsonrpc": "2.0", "id": 3, "result": None}


def test_absurd_and_oversized_messages_are_refused_without_reading_them(server):
    big = 9 << 20  # over the 8 MiB limit: skipped in chunks, never held in memory
    server.stdin.write(b"Content-Length: 99999999999999\r\n\r\n" + b"x" * 1000)
    server.stdin.write(b"Content-Length: %d\r\n\r\n" % big)
    server.stdin.write(b"y" * big)
    server.stdin.write(b"Content-Type: x\r\n\r\n")  # a header without a length
    server.stdin.write(frame({"jsonrpc": "2.0", "id": 4, "method": "shutdown"}))
    server.stdin.flush()
    got = responses_until(server, 4)
    errors = [m["error"] for m in got if "error" in m]
    assert any("99999999999999 bytes refused" in e["message"] for e in errors)
    assert any(f"{big} bytes refused" in e["message"] for e in errors)
    assert any("Content-Length" in e["message"] for e in errors)
    assert got[-1]["result"] is None  # and the server still answers


def test_unknown_method_and_exit(server):
    server.stdin.write(frame({"jsonrpc": "2.0", "id": 5, "method": "mmapf/nonsense", "params": {}}))
    server.stdin.write(frame({"jsonrpc": "2.0", "id": 6, "method": "shutdown"}))
    server.stdin.write(frame({"jsonrpc": "2.0", "method": "exit"}))
    server.stdin.flush()
    got = responses_until(server, 6)
    assert got[0]["error"]["code"] == -32601
    assert server.wait(timeout=10) == 0
    assert b"Traceback" not in server.stderr.read()


SCHEMA_BREAKERS = [
    {"jsonrpc": "2.0", "id": 10, "method": "textDocument/hover", "params": {}},
    {
        "jsonrpc": "2.0",
        "id": 11,
        "method": "textDocument/hover",
        "params": {"textDocument": {"uri": "file:///x.mmq"}, "position": {"line": -1, "character": 0}},
    },
    {
        "jsonrpc": "2.0",
        "id": 12,
        "method": "textDocument/hover",
        "params": {"textDocument": {"uri": "file:///x.mmq"}, "position": {"line": 0, "character": 2**31}},
    },
    {"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {}},
    {
        "jsonrpc": "2.0",
        "method": "textDocument/didChange",
        "params": {
            "textDocument": {"uri": "file:///x.mmq", "version": 2},
            "contentChanges": [
                {"range": {"start": {"line": -3, "character": 0}, "end": {"line": 0, "character": 0}}, "text": "x"}
            ],
        },
    },
    {"jsonrpc": "2.0", "id": 13, "method": "initialize", "params": {}},
    {"jsonrpc": "2.0", "id": 14, "method": 7, "params": {}},
    {"jsonrpc": "2.0", "id": 15},
    {"jsonrpc": "2.0", "id": 16, "params": {}},
    [1, 2, 3],
    "text",
    {"id": 17, "method": "shutdown"},
]


def test_messages_that_break_the_schema_are_answered_and_the_server_goes_on(server):
    """Each one used to kill the server (pygls raised out of its JSON hook)."""
    for message in SCHEMA_BREAKERS:
        server.stdin.write(frame(message))
    server.stdin.write(frame({"jsonrpc": "2.0", "id": 99, "method": "shutdown"}))
    server.stdin.flush()
    got = responses_until(server, 99)
    errors = {m["id"]: m["error"] for m in got if "error" in m}
    for msg_id in (10, 11, 12, 13):
        assert errors[msg_id]["code"] == -32602, errors
    assert errors[14]["code"] == -32600
    assert got[-1] == {"jsonrpc": "2.0", "id": 99, "result": None}
    assert all("traceback" not in json.dumps(e).lower() for e in errors.values())


# ---- TCP: a token, or nothing --------------------------------------------------------------


@pytest.fixture
def tcp_server(tmp_path):
    import os
    import re

    env = {**os.environ, "MMAPF_QL_TOKEN": "s3cret-token"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "mmapf_ql", "serve", "--tcp", "127.0.0.1:0"],
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    line = proc.stderr.readline().decode()
    port = int(re.search(r"127\.0\.0\.1:(\d+)", line).group(1))
    yield port
    proc.kill()
    proc.wait()


def _initialize(token=None) -> dict:
    options = {"token": token} if token is not None else None
    return {
        "jsonrpc": "2.0",
        "id": 1,
        "method": "initialize",
        "params": {"processId": None, "rootUri": None, "capabilities": {}, "initializationOptions": options},
    }


def test_tcp_clients_must_send_the_token(tcp_server):
    import socket

    for message in (_initialize(), _initialize("wrong"), {"jsonrpc": "2.0", "id": 1, "method": "shutdown"}):
        with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:
            conn.sendall(frame(message))
            stream = conn.makefile("rb")
            reply = read_frame(stream)
            assert reply["error"]["code"] == -32001 and "token" in reply["error"]["message"]
            assert stream.read() == b""  # and the server hung up
    with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:
        conn.sendall(frame(_initialize("s3cret-token")))
        assert read_frame(conn.makefile("rb"))["result"]["serverInfo"]["name"] == "mmapf-ql"


def test_tcp_refuses_a_first_message_that_is_not_json(tcp_server):
    import socket

    for junk in (frame(b"{not json"), frame(b"[1, 2]"), frame(b'{"method": 5}')):
        with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:
            conn.sendall(junk)
            assert read_frame(conn.makefile("rb"))["error"]["code"] == -32001
    with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:  # and it serves on
        conn.sendall(frame(_initialize("s3cret-token")))
        assert read_frame(conn.makefile("rb"))["result"]["serverInfo"]["name"] == "mmapf-ql"


def test_tcp_takes_a_token_that_is_not_a_string_for_no_token(tcp_server):
    """initializationOptions of the wrong type are taken as not given (lsp/options.py): such a token
    is refused, and an ill-typed option beside the right token is ignored."""
    import socket

    for token in (42, ["s3cret-token"], {"token": "s3cret-token"}):
        with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:
            conn.sendall(frame(_initialize(token)))
            assert read_frame(conn.makefile("rb"))["error"]["code"] == -32001
    message = _initialize("s3cret-token")
    message["params"]["initializationOptions"]["pictures"] = "yes"
    with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:
        conn.sendall(frame(message))
        assert read_frame(conn.makefile("rb"))["result"]["serverInfo"]["name"] == "mmapf-ql"


# ---- issue 38: ids, requests after shutdown, TCP tokens and slow clients ----------------------


def test_a_request_with_an_id_that_is_no_number_or_string_gets_invalid_request(server):
    """An id that is an object or an array got no reply at all (an array: -32603)."""
    for bad in ({"a": 1}, [1], True):
        server.stdin.write(frame({"jsonrpc": "2.0", "id": bad, "method": "shutdown"}))
    server.stdin.write(frame({"jsonrpc": "2.0", "id": 20, "method": "textDocument/completion", "params": {}}))
    server.stdin.flush()
    got = responses_until(server, 20)
    refused = [m for m in got if m["id"] is None]
    assert len(refused) == 3 and all(m["error"]["code"] == -32600 for m in refused)


def test_requests_after_shutdown_get_invalid_request(server):
    """pygls answered nothing after shutdown: a client waiting for its answer hung."""
    server.stdin.write(frame({"jsonrpc": "2.0", "id": 30, "method": "shutdown"}))
    for msg_id, method in ((31, "textDocument/hover"), (32, "mmapf/state"), (33, "shutdown")):
        server.stdin.write(frame({"jsonrpc": "2.0", "id": msg_id, "method": method, "params": {}}))
    server.stdin.write(frame({"jsonrpc": "2.0", "method": "textDocument/didClose", "params": {}}))
    server.stdin.flush()
    got = responses_until(server, 33)
    assert got[0] == {"jsonrpc": "2.0", "id": 30, "result": None}
    assert [(m["id"], m["error"]["code"]) for m in got[1:]] == [(31, -32600), (32, -32600), (33, -32600)]
    server.stdin.write(frame({"jsonrpc": "2.0", "method": "exit"}))
    server.stdin.flush()
    assert server.wait(timeout=10) == 0


def test_a_lone_surrogate_token_does_not_end_the_tcp_server(tcp_server):
    """The token "\\ud800" made the server exit 2 with "'utf-8' codec can't encode character"."""
    import socket

    message = json.dumps(_initialize("x")).replace('"token": "x"', '"token": "\\ud800"').encode()
    with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:
        conn.sendall(frame(message))
        assert read_frame(conn.makefile("rb"))["error"]["code"] == -32001
    with socket.create_connection(("127.0.0.1", tcp_server), timeout=10) as conn:  # and it serves on
        conn.sendall(frame(_initialize("s3cret-token")))
        assert read_frame(conn.makefile("rb"))["result"]["serverInfo"]["name"] == "mmapf-ql"


def test_slow_and_idle_tcp_clients_never_hold_the_slot(tcp_server, monkeypatch):
    """A client sending a byte every 4 s held the only slot for 37 s, three idle connections
    delayed a real editor by 30 s, and a refused idle client got no -32001."""
    import socket
    import threading
    import time

    idle = [socket.create_connection(("127.0.0.1", tcp_server)) for _ in range(3)]
    slow = socket.create_connection(("127.0.0.1", tcp_server))

    def drip() -> None:
        for byte in b"Content-Length: 300\r\n\r\n":
            try:
                slow.send(bytes([byte]))
            except OSError:
                return
            time.sleep(1.0)

    threading.Thread(target=drip, daemon=True).start()
    time.sleep(0.5)
    started = time.monotonic()
    with socket.create_connection(("127.0.0.1", tcp_server), timeout=30) as editor:
        editor.sendall(frame(_initialize("s3cret-token")))
        assert read_frame(editor.makefile("rb"))["result"]["serverInfo"]["name"] == "mmapf-ql"
        assert time.monotonic() - started < 5.0  # it waited 30 s behind idle ones
    for conn in (slow, *idle):  # each refused within the 10 s, in all, with -32001
        conn.settimeout(15)
        assert read_frame(conn.makefile("rb"))["error"]["code"] == -32001
        assert time.monotonic() - started < 14
        conn.close()
