"""`mmapf-ql report`: a plan's events as questions, answered on worker processes and on a local
Ray cluster, resumed after a SIGKILL, surviving a killed worker and Ctrl-C; the page is checked
in headless Chromium. Everything runs the real command with real clingo."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import DATA, RECORD_FIELDS, ROOT, example, run_cli
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.report.events import questions

M2, M2_PLAN = example("m2.toml"), DATA / "m2-waits.json"  # the optimal plan, two robots waiting at their goals
M1, M1_PLAN = example("m1.toml"), DATA / "m1-events.json"  # every kind of event
REAL = ROOT / "bench" / "real"


def report_args(instance: Path, plan: Path, out: Path, *more: str) -> list[str]:
    return ["report", str(instance), "--plan", str(plan), "-o", str(out), *more]


def records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def timeless(path: Path) -> list[str]:
    """The JSON lines as the byte-identical comparison defines them: each record without its
    ``stats.seconds``, the one field that differs from run to run."""
    out = []
    for record in records(path):
        record.get("stats", {}).pop("seconds", None)
        out.append(json.dumps(record))
    return out


def texts(instance: Path, plan: Path) -> list[str]:
    loaded = load_instance(instance)
    return [q.text for q in questions(loaded, load_plan(plan, loaded))]


@pytest.fixture(scope="module")
def sequential(tmp_path_factory) -> Path:
    """M2's report answered by one worker, one question after another: the reference."""
    out = tmp_path_factory.mktemp("sequential") / "m2.html"
    done = run_cli(*report_args(M2, M2_PLAN, out, "--workers", "1"))
    assert done.returncode == 0, done.stderr
    return out.with_suffix(".jsonl")


# ---- events → questions --------------------------------------------------------------------


def test_every_event_becomes_its_question():
    assert texts(M1, M1_PLAN) == [
        "why does agent 1 wait at 14 at 4",
        "why does agent 1 charge at 14 at 5",
        "why does agent 1 charge at 17 at 10",
        "why does not agent 1 charge less than 2 times",
        "why does not agent 1 have a plan shorter than 17",
        "why does agent 2 wait at 30 at 0",
        "why does agent 2 wait at 30 at 0 for 2 steps",
        "why does agent 2 wait at 30 at 1",
        "why does agent 2 charge at 17 at 6",
        "why does not agent 2 have a plan shorter than 17",
    ]


def test_only_agents_longer_than_their_shortest_tour_are_asked_about_their_length():
    # agents 2 and 4 take their shortest tours, agents 1 and 3 wait at their goals at the end
    asked = [t for t in texts(M2, M2_PLAN) if "shorter than" in t]
    assert asked == [
        "why does not agent 1 have a plan shorter than 19",
        "why does not agent 3 have a plan shorter than 22",
    ]


def test_agent_and_type_filters(tmp_path):
    out = tmp_path / "m1.html"
    done = run_cli(*report_args(M1, M1_PLAN, out, "--agent", "2", "--type", "QW2", "--workers", "1"))
    assert done.returncode == 0, done.stderr
    assert [r["query"] for r in records(out.with_suffix(".jsonl"))] == [
        "why does agent 2 wait at 30 at 0",
        "why does agent 2 wait at 30 at 1",
    ]


# ---- the same answers, however they are computed ---------------------------------------------


def test_records_are_the_answer_records_of_explain_json(sequential):
    found = records(sequential)
    assert [r["query"] for r in found] == texts(M2, M2_PLAN)
    for record in found:
        assert list(record) == RECORD_FIELDS
    # a question asked on its own with explain --json (no state kept) has the same record
    first = found[0]
    done = run_cli("explain", str(M2), "--plan", str(M2_PLAN), "--no-keep", "--json", "-q", first["query"])
    assert done.returncode == 0, done.stderr
    alone = json.loads(done.stdout)
    assert alone["query"] == first["query"] and alone["outcome"] == first["outcome"]
    # the objective's levels; a tie (another plan as good) may end at another step: under the
    # sum of costs the makespan is not part of what is optimal
    for level in ("sum_of_costs", "charges"):
        assert alone["alternative"]["cost"][level] == first["alternative"]["cost"][level]


def test_two_workers_answer_as_one(sequential, tmp_path):
    out = tmp_path / "m2.html"
    done = run_cli(*report_args(M2, M2_PLAN, out, "--workers", "2"))
    assert done.returncode == 0, done.stderr
    assert timeless(out.with_suffix(".jsonl")) == timeless(sequential)


def test_a_local_ray_cluster_answers_as_one_worker(sequential, tmp_path):
    pytest.importorskip("ray", reason="Ray is the cluster extra: pip install 'mmapf-ql[cluster]'")
    out = tmp_path / "m2.html"
    done = run_cli(*report_args(M2, M2_PLAN, out, "--ray", "local", "--workers", "2"))
    assert done.returncode == 0, done.stderr
    assert timeless(out.with_suffix(".jsonl")) == timeless(sequential)


# ---- nothing lost -------------------------------------------------------------------------------


def start(args: list[str]) -> subprocess.Popen:
    """The command in a session of its own, as a terminal runs it: its process group is its own,
    and Ctrl-C is not ignored. (A suite started in the background by a shell without job control
    ignores SIGINT, and an ignored signal is inherited: Python then never raises
    KeyboardInterrupt.)"""
    return subprocess.Popen(
        [sys.executable, "-m", "mmapf_ql", *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def complete_lines(path: Path) -> int:
    return path.read_text().count("\n") if path.exists() else 0


def wait_for_answers(path: Path, proc: subprocess.Popen, count: int = 1) -> None:
    for _ in range(6000):
        if complete_lines(path) >= count:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.01)
    raise AssertionError("no answer within a minute")


def workers_of(pid: int) -> list[int]:
    """The command's worker processes: its children running mmapf_ql.report.worker."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
                command = (entry / "cmdline").read_bytes()
            except (OSError, IndexError):
                continue
            if ppid == pid and b"mmapf_ql.report.worker" in command:
                found.append(int(entry.name))
    return found


def started(tmp_path: Path, workers: str) -> tuple[subprocess.Popen, Path, list[int]]:
    """M2's report on ``workers`` workers, once its first answer is written: the command, its
    JSON lines and its workers."""
    out = tmp_path / "m2.html"
    answers = out.with_suffix(".jsonl")
    proc = start(report_args(M2, M2_PLAN, out, "--workers", workers))
    # the workers first: scanning /proc on a loaded machine can outlast the rest of the report
    while len(running := workers_of(proc.pid)) < int(workers):
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.01)
    wait_for_answers(answers, proc)
    return proc, answers, running


def alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_resume_after_sigkill_recomputes_nothing_already_written(sequential, tmp_path):
    proc, answers, workers = started(tmp_path, "1")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate()
    kept = [json.loads(line) for line in answers.read_text().split("\n")[:-1]]  # not a line cut short
    total = len(texts(M2, M2_PLAN))
    assert 1 <= len(kept) < total
    for _ in range(100):
        if not any(alive(w) for w in workers):
            break
        time.sleep(0.05)
    assert not any(alive(w) for w in workers), "a worker outlived the killed command"
    # mark what was written: a recomputed answer would not carry the mark
    for record in kept:
        record["stats"]["seconds"] = 999.0
    answers.write_text("".join(json.dumps(r) + "\n" for r in kept))
    done = run_cli(*report_args(M2, M2_PLAN, tmp_path / "m2.html", "--resume", str(answers), "--workers", "2"))
    assert done.returncode == 0, done.stderr
    assert f"{len(kept)} answered in {answers} already; {total - len(kept)} to ask" in done.stderr
    final = records(answers)
    assert [r["query"] for r in final] == texts(M2, M2_PLAN)  # each question once, in order
    assert {r["query"] for r in final if r["stats"]["seconds"] == 999.0} == {r["query"] for r in kept}
    assert timeless(answers) == timeless(sequential)  # the mark is in the seconds only


def test_a_killed_worker_is_replaced_and_every_question_answered_once(sequential, tmp_path):
    proc, answers, workers = started(tmp_path, "2")
    assert len(workers) == 2
    os.kill(workers[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    assert timeless(answers) == timeless(sequential)


def test_ctrl_c_stops_every_worker_and_keeps_what_is_done(tmp_path):
    proc, answers, workers = started(tmp_path, "1")  # one worker: the rest takes long enough to interrupt
    os.killpg(proc.pid, signal.SIGINT)  # what the terminal sends the foreground group
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr, stderr
    assert f"--resume {answers} continues" in stderr
    assert not any(alive(w) for w in workers)
    kept = [r["query"] for r in records(answers)]
    assert kept and kept == [t for t in texts(M2, M2_PLAN) if t in kept]  # whole lines, in question order


# ---- bad input -----------------------------------------------------------------------------------


def test_bad_input_is_a_message_and_exit_2(tmp_path, write):
    out = tmp_path / "m1.html"
    for args, message in [
        (["--workers", "0"], "--workers takes a number"),
        (["--agent", "7"], "no agent 7"),
        (["--resume", str(tmp_path / "none.jsonl")], "does not exist"),
        (
            ["--resume", str(write("other.jsonl", '{"query": "why does agent 1 wait at 3 at 2"}\n'))],
            "answers a question this report does not ask",
        ),
    ]:
        done = run_cli(*report_args(M1, M1_PLAN, out, *args))
        assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr, (args, done.stderr)
    broken = write("broken.json", json.dumps({"plan": {"1": [1, 3], "2": [30]}, "charges": {}}))
    done = run_cli(*report_args(M1, broken, out))
    assert done.returncode == 2 and "not valid" in done.stderr and "Traceback" not in done.stderr


def test_without_ray_the_message_names_the_extra(tmp_path):
    out = tmp_path / "m1.html"
    # Python's own way to make a module absent: an import of it raises ImportError
    code = (
        "import sys; sys.modules['ray'] = None; from mmapf_ql.cli import main; "
        f"sys.exit(main({report_args(M1, M1_PLAN, out, '--ray', 'auto')!r}))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 2 and "pip install 'mmapf-ql[cluster]'" in done.stderr, done.stderr


# ---- the page ------------------------------------------------------------------------------------


def test_the_summary_names_why_an_event_is_needed(tmp_path):
    # in the pocket, robot 1 cannot be faster: robot 2 is in the corridor
    out = tmp_path / "pocket.html"
    done = run_cli(*report_args(DATA / "pocket.toml", DATA / "pocket-plan.json", out, "--workers", "1"))
    assert done.returncode == 0, done.stderr
    necessary = [r for r in records(out.with_suffix(".jsonl")) if r["counterfactuals"]]
    assert [r["query"] for r in necessary] == ["why does not agent 1 have a plan shorter than 5"]
    page = out.read_text()
    summary = page[page.index('<table id="summary">') : page.index("</table>")]
    assert "<th>collision, goal</th>" in summary
    assert 'class="wait" data-place="2"' in page  # the heat map: robot 1 waits at 2


LOADED = (
    "window.pictures.then(() => [...document.images].every(i => i.complete && i.naturalWidth > 100))"
    ".catch(e => String(e))"
)
"""Every picture unpacked and decoded as an image (or the error that stopped one)."""


def test_the_page_in_chromium_rows_filters_sorting_images(tmp_path, chromium):
    out = tmp_path / "m1.html"
    done = run_cli(*report_args(M1, M1_PLAN, out, "--workers", "2"))
    assert done.returncode == 0, done.stderr
    page = out.read_text()
    assert "http://" not in page.replace('xmlns="http://www.w3.org/2000/svg"', "") and "https://" not in page
    chromium.open(out.as_uri())
    asked = texts(M1, M1_PLAN)
    rows = "[...document.querySelectorAll('#answers tbody tr')]"
    visible = f"{rows}.filter(r => r.style.display !== 'none').map(r => r.cells[4].textContent)"
    assert chromium.evaluate(f"{rows}.map(r => r.cells[4].textContent)") == asked
    assert chromium.evaluate("[...document.images].length") == len(asked)
    assert chromium.evaluate(LOADED) is True
    assert "no state carried" in chromium.evaluate("document.getElementById('nostate').textContent")
    # a filter by event kind, then by text
    chromium.evaluate(
        "(() => { const s = document.getElementById('event'); s.value = 'charge';"
        " s.dispatchEvent(new Event('input')); })()"
    )
    assert chromium.evaluate(visible) == [t for t in asked if " charge at " in t]
    assert chromium.evaluate("document.getElementById('shown').textContent") == f"3 of {len(asked)} rows"
    chromium.evaluate(
        "(() => { const s = document.getElementById('event'); s.value = '';"
        " s.dispatchEvent(new Event('input'));"
        " const f = document.getElementById('filter'); f.value = 'agent 2';"
        " f.dispatchEvent(new Event('input')); })()"
    )
    assert chromium.evaluate(visible) == [t for t in asked if "agent 2" in t]
    # sorting by seconds, twice: up, then down
    chromium.evaluate("document.querySelectorAll('#answers th')[7].click()")
    seconds = chromium.evaluate(f"{rows}.map(r => parseFloat(r.cells[7].textContent))")
    assert seconds == sorted(seconds) and len(seconds) == len(asked)
    chromium.evaluate("document.querySelectorAll('#answers th')[7].click()")
    assert chromium.evaluate(f"{rows}.map(r => parseFloat(r.cells[7].textContent))") == sorted(seconds, reverse=True)


def test_lacam_plan_on_a_real_floor(tmp_path, chromium):
    """LaCAM's 20-agent plan on random-32-32-10: one robot's events (the bench has the rest)."""
    out = tmp_path / "real.html"
    done = run_cli(
        "report",
        str(REAL / "random-32-32-10.map"),
        "--scen",
        str(REAL / "random-32-32-10-random-1.scen"),
        "--agents",
        "20",
        "--horizon",
        "60",
        "--at-goal",
        "stay",
        "--agent",
        "13",
        "--plan",
        str(REAL / "plans" / "lacam-random-32-32-10-random-1-N20.txt"),
        "-o",
        str(out),
        "--workers",
        "2",
    )
    assert done.returncode == 0, done.stderr
    found = records(out.with_suffix(".jsonl"))
    assert [r["type"] for r in found] == ["QW2", "QP1"] and all("error" not in r for r in found)
    chromium.open(out.as_uri())
    assert chromium.evaluate("document.querySelectorAll('#answers tbody tr').length") == 2
    assert chromium.evaluate(LOADED) is True
