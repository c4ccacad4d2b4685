"""One test per defect an outside probe found (issue 14): the server never dies, never blocks,
never loses state, never leaks a file. The generated-input side of the same property is
tests/test_fuzz.py; schema-breaking LSP messages are in tests/test_lsp_transport.py."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import threading
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import msgpack
import pytest

from conftest import LONG_SOLVE, example, run_cli
from mmapf_ql import cli
from mmapf_ql.engine import Session, SessionOptions, snapshot, strategy
from mmapf_ql.engine.request import SolveRequest
from mmapf_ql.errors import InputError
from mmapf_ql.files import write_atomic
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.pipe.client import DaemonClient
from mmapf_ql.solver import ProgramPool


def main(*argv: str) -> tuple[int, str]:
    """The command line in-process: its exit code and stderr (a traceback would escape)."""
    err = io.StringIO()
    with redirect_stderr(err), redirect_stdout(io.StringIO()):
        try:
            code = cli.main(list(argv))
        except SystemExit as exc:
            code = exc.code
    return code, err.getvalue()


# ---- state that survives -------------------------------------------------------------------


def test_a_write_that_fails_leaves_the_previous_file(tmp_path, monkeypatch):
    target = tmp_path / "state.msgpack"
    target.write_bytes(b"the previous good snapshot")

    def full_disk(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full_disk)
    with pytest.raises(InputError, match="No space left"):
        write_atomic(target, b"x" * 100_000)
    assert target.read_bytes() == b"the previous good snapshot"
    assert [p.name for p in tmp_path.iterdir()] == ["state.msgpack"]  # no temporary left behind

    def killed(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", killed)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, b"y" * 100_000)
    assert target.read_bytes() == b"the previous good snapshot"


def test_run_save_killed_mid_write_keeps_the_previous_snapshot(tmp_path):
    """SIGKILL while --save writes: the snapshot is the old one or the new one, never empty."""
    state = tmp_path / "state.msgpack"
    script = f'load "{example("scenario1.toml")}"\nplan "{example("scenario1-plan1.json")}"\n'
    assert run_cli("run", "-", "--save", str(state), stdin=script).returncode == 0
    good = state.read_bytes()
    for delay in (0.3, 0.6, 0.9):
        proc = subprocess.Popen(
            [sys.executable, "-m", "mmapf_ql", "run", "-", "--save", str(state)],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        proc.stdin.write(script.encode())
        proc.stdin.close()
        time.sleep(delay)
        proc.kill()
        proc.wait()
        assert state.read_bytes() == good
        assert snapshot.loads(state.read_bytes()).given_plan is not None


def _session_state() -> dict:
    session = Session(load_instance(example("scenario1.toml")), load_plan(example("scenario1-plan1.json")))
    return msgpack.unpackb(snapshot.dumps(session))


@pytest.mark.parametrize(
    "edit",
    [
        lambda s: s["current_plan"]["plan"].__setitem__("1", [11, 999, 1000]),  # a jump off the floor
        lambda s: s["steps"].append(["why does agent 99 wait at 8", None]),  # a kept step for agent 99
        lambda s: s["options"].__setitem__("weights", [[c, -5, p] for c, _, p in s["options"]["weights"]]),
        lambda s: s["options"].__setitem__("weights", [[c, w, 0] for c, w, _ in s["options"]["weights"]]),
        lambda s: s["options"].__setitem__("time_limit", -1),
        lambda s: s["options"].__setitem__("ties", 10**18),
        lambda s: s["options"].__setitem__("threads", 10_000),
        lambda s: s.__setitem__("instance", 5),
    ],
)
def test_an_edited_snapshot_is_refused(edit):
    state = _session_state()
    edit(state)
    with pytest.raises(InputError):
        snapshot.loads(msgpack.packb(state))


# ---- sockets -------------------------------------------------------------------------------


def _start_daemon(path: Path) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-m", "mmapf_ql", "daemon", "--socket", str(path)], stderr=subprocess.PIPE)
    assert b"listening" in proc.stderr.readline()
    return proc


def test_a_second_daemon_leaves_the_live_socket_alone_and_sigterm_removes_it(tmp_path):
    path = tmp_path / "d.sock"
    first = _start_daemon(path)
    second = run_cli("daemon", "--socket", str(path))
    assert second.returncode == 2 and "already listening" in second.stderr
    client = DaemonClient(path)  # the live daemon is still reachable
    assert client.call("open", {"base": str(tmp_path)}) == {"ok": True}
    client.close()
    first.send_signal(signal.SIGTERM)
    assert first.wait(timeout=10) == 0
    assert not path.exists()


def test_daemon_options_are_validated(daemon):
    client = DaemonClient(daemon)
    for options in (
        {"objective": "../../etc/passwd"},
        {"ties": "abc"},
        {"keep": "no"},
        {"threads": -3},
        {"memory_limit": 0},
        {"nonsense": 1},
    ):
        with pytest.raises(InputError) as caught:
            client.call("open", {"base": ".", "options": options})
        assert "Traceback" not in str(caught.value) and "site-packages" not in str(caught.value)
    assert client.call("open", {"base": ".", "options": {"ties": 2}}) == {"ok": True}


def test_the_daemon_does_not_quote_files_the_client_did_not_open(daemon, tmp_path):
    secret = tmp_path / "secret.lp"
    secret.write_text("password(hunter2) and more\n")
    client = DaemonClient(daemon)
    client.call("open", {"base": str(tmp_path), "file": "s.mmq"})
    result = client.call("line", {"line": 1, "text": f'load "{secret}"'})
    assert "secret.lp:1" in result["error"] and "hunter2" not in result["error"]


def test_a_client_that_hangs_up_stops_its_solve_and_no_one_elses(daemon):
    """A leaves in the middle of a minute-long solve; B's answer still comes, and soon."""
    a = DaemonClient(daemon)
    a.call("open", {"base": str(LONG_SOLVE.parent)})
    a.call("line", {"line": 1, "text": f'load "{LONG_SOLVE.name}"'})
    a.sock.sendall(msgpack.packb([0, 99, "line", {"line": 2, "text": "show plan"}]))  # starts the long solve
    time.sleep(1.0)
    a.sock.close()
    b = DaemonClient(daemon)
    b.call("open", {"base": str(example("m1.toml").parent)})
    started = time.monotonic()
    assert "loaded" in b.call("line", {"line": 1, "text": 'load "scenario1.toml"'})["text"]
    answer = b.call("line", {"line": 2, "text": "why does agent 2 wait at 8"})
    assert answer["json"]["outcome"] in ("alternative", "necessary")
    assert time.monotonic() - started < 30  # not behind the departed client's minute-long solve


# ---- cancellation is local -----------------------------------------------------------------


def test_one_sessions_interrupt_does_not_stop_another_sessions_solve():
    pool = ProgramPool()
    instance = load_instance(LONG_SOLVE)
    a = Session(instance, options=SessionOptions(time_limit=3, strategy="horizon"), pool=pool)
    b = Session(instance, options=SessionOptions(time_limit=3, strategy="horizon"), pool=pool)
    a.current_plan()  # grounds the shared program
    results = {}
    runner = threading.Thread(target=lambda: results.setdefault("b", b.solve(SolveRequest())))
    runner.start()
    time.sleep(0.5)
    a.interrupt()  # A's cancel: B's solve goes on to its own time limit
    runner.join()
    assert results["b"].status in ("feasible", "optimal")


def test_grounding_does_not_hold_the_pool_lock_and_an_interrupt_abandons_it():
    """Interrupts and lookups take the pool's lock; a grounding in progress must not hold it. clingo
    cannot stop a grounding: the interrupted session stops waiting for it at once (Cancelled), and
    the grounding ends on its own thread, into the pool, where the next question finds it."""
    from mmapf_ql.engine.context import Cancelled

    pool = ProgramPool()
    instance = load_instance(example("m3.toml")).with_horizon(200)
    session = Session(instance, options=SessionOptions(strategy="horizon"), pool=pool)
    outcome = []

    def ground() -> None:
        try:
            strategy.horizon_program(session.context())
            outcome.append("grounded")
        except Cancelled:
            outcome.append("cancelled")

    waiting = threading.Thread(target=ground)
    waiting.start()
    time.sleep(0.3)
    started = time.monotonic()
    session.interrupt()
    waiting.join(timeout=5)
    assert time.monotonic() - started < 0.5 and outcome == ["cancelled"]
    while pool.grounding():
        time.sleep(0.1)
    assert pool.programs(instance), "the abandoned grounding ended into the pool"
    session.resume()
    started = time.monotonic()
    strategy.horizon_program(session.context())  # warm now
    assert time.monotonic() - started < 0.1


# ---- numbers and sizes ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, message",
    [
        ("vertex(1..1000000000).", "too long"),
        ("vertex(4294967298).", "larger than"),
        ("vertex(intransit).", "reserved"),
        ("#const t=2147483647.", "horizon"),
        ('init_battery(1,"x").', "the battery is a number"),
    ],
)
def test_facts_out_of_range_are_refused(tmp_path, text, message):
    base = "#const t=4. #const b=10. vertex(1..3). edge(1,2). edge(2,3). agent(1). init(1,1). goal(1,3).\n"
    path = tmp_path / "i.lp"
    path.write_text(base + text + "\n")
    with pytest.raises(InputError, match=message):
        load_instance(path)


@pytest.mark.parametrize(
    "argv",
    [
        ["solve", str(example("m1.toml")), "--threads", "65"],
        ["solve", str(example("m1.toml")), "--horizon", "-5"],
        ["solve", str(example("m1.toml")), "--horizon", str(2**32 + 1)],
        ["solve", str(example("m1.toml")), "--memory-limit", "0"],
        ["solve", str(example("m1.toml")), "-o", "/nonexistent-folder/plan.json"],
        ["explain", str(example("m1.toml")), "-q", "why does agent 1 wait at 4 for 4294967297 steps"],
        ["explain", str(example("m1.toml")), "-q", "set weight collision 4294967297"],
        ["explain", str(example("m1.toml")), "-q", "why does agent 1 visit " + "9" * 5000],
        ["run", "-", "--save", "/nonexistent-folder/state.msgpack"],
        ["daemon", "--socket", "/tmp/" + "x" * 120],
    ],
)
def test_bad_numbers_and_paths_exit_2_with_a_message(argv, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    code, err = main(*argv)
    assert code == 2 and err.startswith("mmapf-ql: ") and "Traceback" not in err


def test_a_timed_out_unknown_is_not_a_no(tmp_path):
    """With a time limit too short for anything, no answer claims that no plan exists."""
    done = run_cli("run", str(example("scenarios.mmq")), "--time-limit", "0.000001", "--json")
    assert "no plan exists" not in done.stdout and "cannot be carried out" not in done.stdout


def test_a_memory_limit_refuses_before_grounding():
    session = Session(
        load_instance(example("m3.toml")).with_horizon(400), options=SessionOptions(strategy="horizon", memory_limit=50)
    )
    with pytest.raises(InputError, match="memory limit of 50 MB"):
        session.current_plan()


def test_serve_on_a_port_that_does_not_exist():
    done = run_cli("serve", "--tcp", "127.0.0.1:99999")
    assert done.returncode == 2 and "65535" in done.stderr and "Traceback" not in done.stderr


# ---- issue 38: tracebacks that remained, outputs onto special paths ---------------------------

REAL = Path(__file__).resolve().parent.parent / "bench" / "real"


def _toml_without_agents() -> str:
    text = example("m1.toml").read_text()
    return text[: text.index("[[")]


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: _toml_without_agents() + "edge = 5\n", "edge is an array of tables"),
        (lambda t: _toml_without_agents() + "edge = [1, 2]\n", "edge is an array of tables"),
        (lambda t: _toml_without_agents() + 'agent = "x"\n', "agent is an array of tables"),
        (lambda t: _toml_without_agents() + "agent = [1, 2]\n", "agent is an array of tables"),
        (lambda t: t.replace("waypoints = [", "waypoints = 5 #", 1), "waypoints is a list of cells"),
    ],
)
def test_toml_values_of_the_wrong_kind_are_refused_with_a_message(tmp_path, edit, message):
    path = tmp_path / "i.toml"
    path.write_text(edit(example("m1.toml").read_text()))
    code, err = main("solve", str(path))
    assert code == 2 and message in err and "Traceback" not in err


@pytest.mark.parametrize(
    "name, message",
    [("x" * 300 + ".toml", "is too long"), ("a\\u0000b.toml", "not found"), ("/dev/zero", "not a regular file")],
)
def test_a_load_of_a_path_the_system_cannot_take_is_a_message(tmp_path, name, message):
    script = tmp_path / "s.mmq"
    script.write_text(f'load "{name}"\nload "a\0b.toml"\n')
    code, err = main("run", str(script))
    assert code == 1 and message in err and "NUL byte" in err and "Traceback" not in err


def test_the_daemon_says_dev_zero_is_not_a_regular_file(daemon):
    client = DaemonClient(daemon)
    client.call("open", {"base": "/"})
    result = client.call("line", {"line": 1, "text": 'load "/dev/zero"'})
    assert "not a regular file" in result["error"] and "not found" not in result["error"]


def _report_args(tmp_path: Path, *extra: str) -> list[str]:
    return [
        "report",
        str(example("m1.toml")),
        "--plan",
        str(example("m1-plan.json")),
        "-o",
        str(tmp_path / "r.html"),
        "--workers",
        "1",
        "--no-pictures",
        *extra,
    ]


@pytest.fixture(scope="module")
def answered_report(tmp_path_factory) -> list[str]:
    folder = tmp_path_factory.mktemp("report")
    assert main(*_report_args(folder))[0] == 0
    return (folder / "r.jsonl").read_text().splitlines()


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda r: {k: v for k, v in r.items() if k != "outcome"}, "its outcome is not one of"),
        (lambda r: {**r, "stats": {"seconds": "abc"}}, "no number of seconds"),
        (lambda r: {**r, "stats": None}, "no number of seconds"),
        (lambda r: {**r, "counterfactuals": [{"violations": [{"constraint": "x"}]}]}, "known constraints"),
        (lambda r: {**r, "alternative": 5}, "no comparison"),
    ],
)
def test_a_resumed_report_refuses_lines_that_are_not_answer_records(tmp_path, answered_report, edit, message):
    import json

    resumed = tmp_path / "r.jsonl"
    resumed.write_text(json.dumps(edit(json.loads(answered_report[0]))) + "\n")
    code, err = main(*_report_args(tmp_path, "--resume", str(resumed)))
    assert code == 2 and message in err and "r.jsonl:1" in err and "Traceback" not in err


def test_a_resumed_report_refuses_json_nested_too_deeply(tmp_path):
    resumed = tmp_path / "r.jsonl"
    resumed.write_text('{"query": "q", "x": ' + "[" * 100_000 + "]" * 100_000 + "}\n")
    code, err = main(*_report_args(tmp_path, "--resume", str(resumed)))
    assert code == 2 and "nested too deeply" in err and "Traceback" not in err


def test_a_report_on_a_full_disk_is_a_message(tmp_path, answered_report):
    from mmapf_ql.report.events import questions
    from mmapf_ql.report.store import AnswerFile
    from mmapf_ql.report.worker import Result

    instance = load_instance(example("m1.toml"))
    asked = questions(instance, load_plan(example("m1-plan.json"), instance), set(), set())
    store = AnswerFile(tmp_path / "r.jsonl", asked, resume=False)

    class Full(io.StringIO):
        def flush(self):
            raise OSError(28, "No space left on device")

    store._records = Full()
    with pytest.raises(InputError, match=r"cannot write .*No space left on device"):
        store.add(Result(0, answered_report[0]))


def _special(tmp_path: Path, kind: str) -> Path:
    path = tmp_path / f"out-{kind}"
    if kind == "symlink":
        (tmp_path / "target.json").write_text("the target")
        path.symlink_to(tmp_path / "target.json")
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    return path


@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
@pytest.mark.parametrize(
    "command",
    [
        lambda out: ["solve", str(example("m1.toml")), "-o", str(out)],
        lambda out: ["convert", str(example("m1.toml")), "-o", str(out)],
        lambda out: ["render", str(example("m1.toml")), "-o", str(out)],
        lambda out: ["run", str(example("scenarios.mmq")), "--save", str(out)],
        lambda out: [*_report_args(out.parent), "--json", str(out)],
    ],
)
def test_outputs_onto_special_paths_are_refused(tmp_path, kind, command):
    """`-o` onto a symlink or a FIFO replaced it with a regular file (as root, /dev/full too), and
    `report --json FIFO` hung: only regular files are written, anything else is refused at once."""
    out = _special(tmp_path, kind)
    started = time.monotonic()
    code, err = main(*command(out))
    assert time.monotonic() - started < 60
    assert code == 2 and "writes regular files only" in err, err
    if kind == "symlink":
        assert out.is_symlink() and (tmp_path / "target.json").read_text() == "the target"
    if kind == "fifo":
        assert not out.is_file()


def test_a_device_is_never_replaced():
    code, err = main("solve", str(example("m1.toml")), "-o", "/dev/full")
    assert code == 2 and "it is a device" in err
    assert Path("/dev/full").is_char_device()


def test_a_solve_stopped_by_the_memory_limit_says_so():
    """`solve --memory-limit 300 --time-limit 60` said "no plan found within the time limit" after
    15.9 s: it was the memory budget. (The makespan objective: clingo's programs, which the memory
    budget stops at 150 MB, above the 45 MB a process holds after reading the floor; the native core
    needs far less for the sum of costs.)"""
    done = run_cli(
        "solve",
        str(REAL / "random-32-32-10.map"),
        "--scen",
        str(REAL / "random-32-32-10-random-1.scen"),
        "--agents",
        "50",
        "--horizon",
        "100",
        "--objective",
        "makespan",
        "--memory-limit",
        "150",
        "--time-limit",
        "60",
    )
    assert done.returncode == 1
    assert "within the memory limit of 150 MB" in done.stderr and "time limit" not in done.stderr


def test_a_fifo_named_as_an_instance_is_refused_not_waited_on(tmp_path):
    """`mkfifo inst.lp; mmapf-ql check inst.lp p.json` hung: the asprilo sniffing opened it."""
    fifo = tmp_path / "inst.lp"
    os.mkfifo(fifo)
    code, err = main("check", str(fifo), str(example("m1-plan.json")))
    assert code == 2 and "not a regular file" in err
