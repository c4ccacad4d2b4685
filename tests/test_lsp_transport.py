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


@pytest.fixture
def server():
    proc = subprocess.Popen([sys.executable, "-m", "mmapf_ql", "serve"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdin.write(frame({"jsonrpc": "2.0", "id": 1, "method": "initialize",
                            "params": {"processId": None, "rootUri": None, "capabilities": {}}}))
    proc.stdin.flush()
    assert read_frame(proc.stdout)["result"]["serverInfo"]["name"] == "mmapf-ql"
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
    server.stdin.write(frame(b'{"jsonrpc": "2.0", "id": 2, "method": ') + frame(
        {"jsonrpc": "2.0", "id": 3, "method": "shutdown"}))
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
