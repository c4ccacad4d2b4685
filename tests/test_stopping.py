"""Stopped work stops (issue 38): a cancel, didClose, a hang-up, EOF, exit or SIGTERM ends the
work it was for within a second, and the next request on the same document is answered at once.
Measured as CPU time of the server process (/proc/PID/stat, every thread), not wall time: after
the cancel the process goes quiet. Each test is a reproduction an outside probe ran, against the
real server or daemon and the real solver.

The heavy work is a real floor: random-32-32-10 with 50 agents and LaCAM's plan, asked with
clingo's bounded programs and no time limit, where a question takes 30 s of CPU (a hundred
programs, pairs of agents, many solves; the native core answers it in a second)."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import msgpack
import pytest

from conftest import EXAMPLES, LONG_SOLVE, ROOT
from test_lsp_transport import frame, read_frame

REAL = ROOT / "bench" / "real"
PLAN50 = REAL / "plans" / "lacam-random-32-32-10-random-1-N50.txt"
QUESTION = "why does agent 1 visit 2"
HEAVY = "set strategy bounded\nset time-limit none\n"
"""With these, QUESTION on the 50-agent floor with LaCAM's plan takes 30 s of CPU, most of it many
small solves."""
TICK = os.sysconf("SC_CLK_TCK")
QUIET = 0.15
"""CPU seconds a quiet process may spend in one second (its loops, a log line)."""


def cpu(pid: int) -> float:
    """User and system CPU seconds of a process, all its threads."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def cpu_over(pid: int, seconds: float) -> float:
    before = cpu(pid)
    time.sleep(seconds)
    return cpu(pid) - before


def busy_for(pid: int, seconds: float) -> None:
    """Wait until the process has worked ``seconds`` of CPU (the machine may be shared)."""
    start = cpu(pid)
    deadline = time.monotonic() + 30 * seconds
    while cpu(pid) - start < seconds:
        assert time.monotonic() < deadline, "the work did not start"
        time.sleep(0.1)


@pytest.fixture(scope="module")
def floor50(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("floor50")
    path = folder / "r50.toml"
    path.write_text(
        f'name = "r50"\nhorizon = 100\nat_goal = "stay"\n[movingai]\nmap = "{REAL / "random-32-32-10.map"}"\n'
        f'scen = "{REAL / "random-32-32-10-random-1.scen"}"\nagents = 50\ncharging = []\n'
    )
    return path


class Server:
    """``mmapf-ql serve`` on raw pipes, its messages read on a thread, its log in a file."""

    def __init__(self, log: Path):
        self.log = log
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "mmapf_ql", "serve", "--log-level", os.environ.get("MMAPF_QL_TEST_LOG", "info")],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=log.open("wb"),
        )
        self.messages: list[tuple[float, dict]] = []
        self.send({"jsonrpc": "2.0", "id": 0, "method": "initialize", "params": {"capabilities": {}}})
        threading.Thread(target=self._read, daemon=True).start()
        self.response(0)
        self.send({"jsonrpc": "2.0", "method": "initialized", "params": {}})

    def _read(self) -> None:
        try:
            while True:
                self.messages.append((time.monotonic(), read_frame(self.proc.stdout)))
        except (AssertionError, OSError, ValueError):
            pass

    @property
    def pid(self) -> int:
        return self.proc.pid

    def send(self, message: dict) -> float:
        self.proc.stdin.write(frame(message))
        self.proc.stdin.flush()
        return time.monotonic()

    def request(self, msg_id, method: str, params: dict) -> float:
        return self.send({"jsonrpc": "2.0", "id": msg_id, "method": method, "params": params})

    def cancel(self, msg_id) -> float:
        return self.send({"jsonrpc": "2.0", "method": "$/cancelRequest", "params": {"id": msg_id}})

    def response(self, msg_id, timeout: float = 120.0) -> tuple[float, dict]:
        """When the answer to ``msg_id`` arrived, and the answer."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for at, message in list(self.messages):
                if message.get("id") == msg_id and "method" not in message:
                    return at, message
            time.sleep(0.01)
        raise AssertionError(f"no answer to {msg_id} in {timeout} s")

    def logged(self, text: str) -> list[tuple[float, str]]:
        return [
            (at, m["params"]["message"])
            for at, m in list(self.messages)
            if m.get("method") == "window/logMessage" and text in m["params"]["message"]
        ]

    def open(self, uri: str, text: str) -> None:
        self.send(
            {
                "jsonrpc": "2.0",
                "method": "textDocument/didOpen",
                "params": {"textDocument": {"uri": uri, "languageId": "mmapf-ql", "version": 1, "text": text}},
            }
        )

    def hover(self, msg_id, uri: str, line: int) -> float:
        position = {"line": line, "character": 3}
        return self.request(msg_id, "textDocument/hover", {"textDocument": {"uri": uri}, "position": position})

    def stop(self) -> None:
        self.proc.kill()
        self.proc.wait()


@pytest.fixture
def server(tmp_path):
    running = Server(tmp_path / "server.log")
    yield running
    running.stop()


def groundings_running(log: Path) -> int:
    """How many of the pool's groundings have begun and not ended, from the server's log."""
    text = log.read_text()
    return text.count("grounding a program of") - text.count("grounded ")


def after_groundings(log: Path, timeout: float = 30.0) -> float:
    """Wait until no grounding runs (an abandoned one ends on its own); how long that took."""
    started = time.monotonic()
    while groundings_running(log) > 0:
        assert time.monotonic() - started < timeout, "a grounding did not end"
        time.sleep(0.05)
    return time.monotonic() - started


def _explain(server: Server, floor: Path) -> dict:
    """mmapf/explain's params for the heavy question, on a document of its own."""
    uri = floor.with_name(f"heavy-{len(server.messages)}.mmq").as_uri()
    server.open(uri, f'load "{floor}"\nplan "{PLAN50}"\n{HEAVY}')
    return {"uri": uri, "query": QUESTION}


# ---- a cancel ---------------------------------------------------------------------------------


@pytest.mark.parametrize("after", [3.0, 8.0])
def test_a_cancel_stops_a_bounded_search_within_a_second(server, floor50, after):
    """A cancel was answered in 1-3 ms while the CPU stayed at 99 %, and the next request on the
    same document was unanswered after 90 s: the bounded search looped over many solves and never
    looked for a cancel between them."""
    heavy = _explain(server, floor50)
    server.request("heavy", "mmapf/explain", heavy)
    busy_for(server.pid, after)
    cancelled = server.cancel("heavy")
    answered, reply = server.response("heavy", timeout=5)
    assert reply["error"]["code"] == -32800 and answered - cancelled < 0.5
    after_groundings(server.log)  # clingo cannot stop a grounding: the one under way ends on its own
    time.sleep(1.0)
    assert cpu_over(server.pid, 1.0) < QUIET, "still working a second after the cancel"
    asked = server.request("next", "mmapf/state", {"uri": heavy["uri"]})
    answered, reply = server.response("next", timeout=30)
    assert reply["result"]["instance"] == "r50" and answered - asked < 2.0


def test_a_cancel_stops_a_long_solve_within_a_second(server):
    """One long clingo solve (a minute-long proof): the cancel reaches its handle."""
    server.request("long", "mmapf/explain", {"instance": str(LONG_SOLVE), "query": "why does agent 1 visit 2"})
    busy_for(server.pid, 3.0)
    server.cancel("long")
    assert server.response("long", timeout=5)[1]["error"]["code"] == -32800
    time.sleep(1.0)
    assert cpu_over(server.pid, 1.0) < QUIET


def _big_grounding_ended(log: Path) -> bool:
    """Whether the server logged the end of a grounding of over 10,000 window triples."""
    counts = [line.split("grounded ")[1].split()[0] for line in log.read_text().splitlines() if "grounded " in line]
    return any(count.isdigit() and int(count) > 10_000 for count in counts)


def test_a_cancel_during_a_grounding_abandons_it(server, tmp_path):
    """clingo cannot stop a grounding: the request is answered at once, the next request on the
    same document too (it does not wait for the grounding), and the grounding ends on a thread of
    its own, into the pool; a second after it ends, the process is quiet."""
    wide = tmp_path / "m1-1500.toml"
    wide.write_text((EXAMPLES / "m1.toml").read_text().replace("horizon = ", "horizon = 1500 #", 1))
    uri = (tmp_path / "wide.mmq").as_uri()
    plan = EXAMPLES / "m1-plan.json"
    server.open(uri, f'load "{wide}"\nplan "{plan}"\nset strategy horizon\nwhy does agent 1 visit 2\n')
    time.sleep(1.0)
    server.hover("grounding", uri, 3)
    busy_for(server.pid, 1.5)  # the horizon program's grounding takes 8 s
    assert not _big_grounding_ended(server.log)
    server.cancel("grounding")
    assert server.response("grounding", timeout=5)[1]["error"]["code"] == -32800
    asked = server.request("next", "mmapf/state", {"uri": uri, "line": 1})
    answered, reply = server.response("next", timeout=10)
    assert reply["result"]["plan"] is not None and answered - asked < 2.0
    deadline = time.monotonic() + 120
    while not _big_grounding_ended(server.log):  # the abandoned grounding ends on its own
        assert time.monotonic() < deadline, "the grounding did not end"
        time.sleep(0.1)
    time.sleep(1.0)
    assert cpu_over(server.pid, 1.0) < QUIET


def test_didclose_stops_the_documents_work(server, floor50, tmp_path):
    uri = (tmp_path / "r50.mmq").as_uri()
    server.open(uri, f'load "{floor50}"\nplan "{PLAN50}"\n{HEAVY}{QUESTION}\n')
    server.hover("heavy", uri, 4)
    busy_for(server.pid, 5.0)
    server.send({"jsonrpc": "2.0", "method": "textDocument/didClose", "params": {"textDocument": {"uri": uri}}})
    after_groundings(server.log)
    time.sleep(1.0)
    assert cpu_over(server.pid, 1.0) < QUIET


# ---- the end of the process -----------------------------------------------------------------


def test_eof_during_a_solve_ends_the_server_within_a_second(server, floor50):
    """With stdin at EOF during a solve the server was still alive after 300 s at 100 % CPU."""
    server.request("heavy", "mmapf/explain", _explain(server, floor50))
    busy_for(server.pid, 4.0)
    closed = time.monotonic()
    server.proc.stdin.close()
    server.proc.wait(timeout=30)
    assert time.monotonic() - closed < 1.5


def test_exit_without_shutdown_ends_the_server_at_once_without_tracebacks(server, floor50):
    """`exit` without `shutdown` took 4.6 s and wrote 18,915 tracebacks (9 MB) to the log."""
    server.request("heavy", "mmapf/explain", _explain(server, floor50))
    busy_for(server.pid, 4.0)
    sent = server.send({"jsonrpc": "2.0", "method": "exit"})
    assert server.proc.wait(timeout=30) == 1  # exit before shutdown: 1, as LSP says
    assert time.monotonic() - sent < 1.5
    log = server.log.read_text()
    assert "Traceback" not in log and len(log) < 20_000


# ---- the idle preparation, and many heavy documents -----------------------------------------


def test_opening_heavy_scripts_starts_no_solve_and_a_cheap_question_is_answered(server, floor50, tmp_path):
    """A script without a `plan` line got its plan hints from a full solve on a solver thread:
    four heavy scripts took every solver thread, and a cheap question went unanswered for 90 s.
    Now opening solves nothing; only the idle preparation does, one document at a time, and it
    gives way to any request."""
    for n in range(4):
        server.open((tmp_path / f"heavy{n}.mmq").as_uri(), f'load "{floor50}"\n{HEAVY}{QUESTION}\n')
    busy_for(server.pid, 3.0)
    tour = EXAMPLES.joinpath("tour.mmq")
    server.open(tour.as_uri(), tour.read_text())
    time.sleep(0.5)
    asked = server.hover("cheap", tour.as_uri(), 8)
    answered, reply = server.response("cheap", timeout=30)
    assert "alternative" in reply["result"]["contents"]["value"]
    assert answered - asked < 2.0, f"the cheap question took {answered - asked:.2f} s"
    time.sleep(1.0)  # the preparation's messages
    # one preparation at a time: each "preparing" ends ("prepared", "gave way") before the next
    events = server.logged("prepar")
    running = 0
    for _, message in events:
        running += 1 if message.startswith("preparing:") else -1
        assert running <= 1, events
    before = [message for at, message in events if at < asked]
    if before and before[-1].startswith("preparing:"):  # one was under way: it gave way to the question
        gave_way = [at - asked for at, message in events if at > asked and "gave way" in message]
        assert gave_way and gave_way[0] < 0.5, [(round(at - asked, 2), m) for at, m in events]


def test_the_preparation_yields_to_a_request_within_50_ms():
    """In process: the session the preparation solves in stops within a solve's slice of the
    interrupt (or stops waiting for a grounding: it is abandoned, to end on its own), at six
    moments of a bounded search."""
    from mmapf_ql.engine import Session
    from mmapf_ql.engine.context import Cancelled
    from mmapf_ql.engine.options import SessionOptions
    from mmapf_ql.formats import load_instance
    from mmapf_ql.formats.plans import load_plan
    from mmapf_ql.vocabulary import Strategy

    instance = load_instance(REAL / "random-32-32-10.map", scen=str(REAL / "random-32-32-10-random-1.scen"), agents=50)
    instance = instance.with_horizon(100)
    waits = []
    for after in (0.5, 2.0, 3.0, 4.0, 5.0, 7.0):
        session = Session(
            instance, load_plan(PLAN50, instance), SessionOptions(time_limit=None, strategy=Strategy.BOUNDED)
        )
        ended: list[float] = []

        def prepare(session=session, ended=ended) -> None:
            with contextlib.suppress(Cancelled):
                session.prepare()
            ended.append(time.monotonic())

        thread = threading.Thread(target=prepare)
        thread.start()
        time.sleep(after)
        if ended:  # it proved the optimum already (a shared memo): nothing to stop
            thread.join()
            continue
        asked = time.monotonic()
        session.interrupt()
        thread.join(timeout=5)
        waits.append(ended[0] - asked)
    # within a solve's slice (50 ms); only clingo's own preparation of a search, which it does not
    # interrupt (the first solve after a grounding: up to a second on this floor), takes longer
    waits.sort()
    assert waits and waits[len(waits) // 2 - 1] <= 0.05 and waits[-1] < 1.5, waits  # half of them within 50 ms


# ---- the daemon ---------------------------------------------------------------------------------


def _daemon(path: Path) -> subprocess.Popen:
    """A real daemon, its log (at info) in ``path``.log."""
    log = path.with_suffix(".log")
    proc = subprocess.Popen(
        [sys.executable, "-m", "mmapf_ql", "daemon", "--socket", str(path), "--log-level", "info"],
        stderr=log.open("wb"),
    )
    deadline = time.monotonic() + 30
    while "daemon listening" not in log.read_text():
        assert time.monotonic() < deadline and proc.poll() is None, "the daemon did not start"
        time.sleep(0.05)
    return proc


def _open_heavy(client, floor: Path) -> None:
    client.call("open", {"base": str(floor.parent)})
    client.call("line", {"line": 1, "text": f'load "{floor}"'})
    client.call("line", {"line": 2, "text": f'plan "{PLAN50}"'})
    for line, text in enumerate(HEAVY.splitlines(), start=3):
        client.call("line", {"line": line, "text": text})


def test_a_client_that_hangs_up_stops_its_solve_within_a_second(tmp_path, floor50):
    """Client A hung up mid-solve and its call ran on until 254 s; B, asking the same question on
    the same instance, waited 90 s and 255 s for an answer it gets in 7 s alone."""
    from mmapf_ql.pipe.client import DaemonClient

    path = tmp_path / "d.sock"
    proc = _daemon(path)
    try:
        a = DaemonClient(path)
        _open_heavy(a, floor50)
        a.sock.sendall(msgpack.packb([0, 99, "line", {"line": 5, "text": QUESTION}]))
        busy_for(proc.pid, 4.0)
        a.sock.close()
        after_groundings(path.with_suffix(".log"))
        time.sleep(1.0)
        assert cpu_over(proc.pid, 1.0) < QUIET, "A's solve went on after it hung up"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_sigterm_during_a_solve_ends_the_daemon_within_a_second(tmp_path, floor50):
    """The daemon given SIGTERM during a big solve removed its socket, but was alive after 120 s."""
    from mmapf_ql.pipe.client import DaemonClient

    path = tmp_path / "d.sock"
    proc = _daemon(path)
    client = DaemonClient(path)
    _open_heavy(client, floor50)
    client.sock.sendall(msgpack.packb([0, 99, "line", {"line": 5, "text": QUESTION}]))
    busy_for(proc.pid, 4.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 0
    took = time.monotonic() - sent
    assert took < 2.0, f"the daemon took {took:.2f} s to leave"  # its work stops, or is left, after 1 s
    assert not path.exists()


def test_a_client_that_floods_and_never_reads_holds_bounded_memory(tmp_path):
    """Small requests, never a reply read: the daemon grew from 37 to 370 MB, and kept it."""
    import socket

    path = tmp_path / "d.sock"
    proc = _daemon(path)
    try:

        def resident() -> float:
            return int(Path(f"/proc/{proc.pid}/statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6

        before = resident()
        flood = socket.socket(socket.AF_UNIX)
        flood.connect(str(path))
        flood.setblocking(False)
        request = msgpack.packb([0, 1, "open", {"base": "."}]) * 100
        sent, started = 0, time.monotonic()
        while time.monotonic() - started < 8:
            try:
                flood.send(request)
                sent += 100
            except BlockingIOError:
                time.sleep(0.01)
        assert resident() - before < 40, f"{sent} requests sent; the daemon holds {resident() - before:.0f} MB more"
        flood.close()
        from mmapf_ql.pipe.client import DaemonClient

        probe = DaemonClient(path)  # and it serves on
        assert probe.call("open", {"base": str(EXAMPLES)}) == {"ok": True}
        probe.close()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
