"""Scripts piped through the msgpack-RPC daemon: same output as in-process, clients apart,
bad frames refused while the other clients go on."""

from __future__ import annotations

import contextlib
import json
import socket
import stat
import threading

import msgpack
import pytest

from conftest import EXAMPLES, example, run_cli
from mmapf_ql.pipe.client import DaemonClient


def normalized(stdout: str) -> list[dict]:
    records = [json.loads(line) for line in stdout.splitlines()]
    for r in records:
        if "stats" in r:
            r["stats"].pop("seconds")
    return records


@pytest.mark.parametrize("script", ["scenarios.mmq", "tour.mmq"])
def test_connect_prints_what_in_process_run_prints(daemon, script):
    local = run_cli("run", str(example(script)), "--json")
    piped = run_cli("run", "--connect", str(daemon), str(example(script)), "--json")
    assert piped.returncode == local.returncode == 0, piped.stderr
    assert normalized(piped.stdout) == normalized(local.stdout)
    text = run_cli("run", "--connect", str(daemon), str(example("scenarios.mmq")))
    assert "Actually, agent 2 does not have to wait at 8." in text.stdout


def test_errors_go_to_stderr_with_line_and_column(daemon, tmp_path):
    script = tmp_path / "bad.mmq"
    script.write_text(f'load "{example("scenario1.toml")}"\nwhy does agent 9 wait at 8\nwhy does agent 1 visit 6\n')
    done = run_cli("run", "--connect", str(daemon), str(script))
    assert done.returncode == 1
    assert f"{script}:2:" in done.stderr and "agent 9" in done.stderr
    assert "? why does agent 1 visit 6" in done.stdout
    script.write_text(f'load "{example("scenario1.toml")}"\nwhy does agent wait at 8\nwhy does agent 1 visit 6\n')
    done = run_cli("run", "--connect", str(daemon), str(script))
    assert done.returncode == 2 and f"{script}:2:16: expected an agent id" in done.stderr


def test_socket_is_owner_only(daemon):
    assert stat.S_IMODE(daemon.stat().st_mode) == 0o600


def test_two_clients_have_their_own_sessions(daemon):
    a, b = DaemonClient(daemon), DaemonClient(daemon)
    for client in (a, b):
        client.call("open", {"base": str(EXAMPLES), "file": "x.mmq", "options": {}})
        client.call("line", {"line": 1, "text": 'load "scenario1.toml"'})
        client.call("line", {"line": 2, "text": 'plan "scenario1-plan1.json"'})
    results = {}

    def ask(name, client, text):
        results[name] = client.call("line", {"line": 3, "text": text})

    threads = [
        threading.Thread(target=ask, args=("a", a, "why does agent 2 wait at 8")),
        threading.Thread(target=ask, args=("b", b, "why does agent 1 visit 6")),
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert results["a"]["json"]["outcome"] == "alternative" and results["b"]["json"]["type"] == "QP2"
    assert "why does agent 2 wait at 8" in a.call("line", {"line": 4, "text": "show assumptions"})["text"]
    assert "none" in b.call("line", {"line": 4, "text": "show assumptions"})["text"]
    a.close()
    b.close()


def _raw(path) -> socket.socket:
    sock = socket.socket(socket.AF_UNIX)
    sock.connect(str(path))
    return sock


def _read_all(sock) -> list:
    decoder = msgpack.Unpacker(raw=False)
    sock.settimeout(10)
    while True:
        data = sock.recv(1 << 16)
        if not data:
            return list(decoder)
        decoder.feed(data)


@pytest.mark.parametrize(
    "payload",
    [
        b"\xc1\xc1\xc1 not msgpack",
        msgpack.packb([0, 1, "line", {"text": "x" * (2 << 20)}]),
        msgpack.packb({"not": "a request"}),
    ],
    ids=["garbage", "oversized", "not-a-request"],
)
def test_bad_frames_close_only_that_connection(daemon, payload):
    good = DaemonClient(daemon)
    good.call("open", {"base": str(EXAMPLES), "file": "g.mmq", "options": {}})
    good.call("line", {"line": 1, "text": 'load "scenario1.toml"'})
    bad = _raw(daemon)
    with contextlib.suppress(BrokenPipeError):  # the daemon stopped reading an oversized frame and hung up
        bad.sendall(payload)
    messages = _read_all(bad)  # the daemon answers with an error notification, then closes
    assert messages and messages[-1][0] == 2 and messages[-1][1] == "error"
    bad.close()
    answer = good.call("line", {"line": 2, "text": "why does agent 1 visit 6"})
    assert answer["json"]["type"] == "QP2"
    good.close()


def test_unknown_method_is_an_error_response(daemon):
    client = DaemonClient(daemon)
    with pytest.raises(Exception, match="unknown method"):
        client.call("nonsense", {})
    assert client.call("open", {"base": ".", "options": {}}) == {"ok": True}
    client.close()
