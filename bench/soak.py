"""The daemon's soak test (``make soak``; not in CI's default path).

    python bench/soak.py                       # 4 clients x 1,000 questions
    python bench/soak.py --clients 2 --questions 200

A real ``mmapf-ql daemon`` serves ``--clients`` threads, each asking ``--questions`` questions
about M1 and Scenario 1 in random order, mixed with clients that hang up in the middle of a
question and with junk frames on connections of their own. Every valid question must get exactly
one answer that decides what the in-process answer decides (outcome, costs, violations). The daemon's RSS after
the first 100 answers and at the end must differ by under 10 %. Prints the numbers; exits 1 when
a property fails.
"""

from __future__ import annotations

import argparse
import os
import random
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mmapf_ql.engine import Session, SessionOptions  # noqa: E402
from mmapf_ql.formats import load_instance  # noqa: E402
from mmapf_ql.formats.plans import load_plan  # noqa: E402
from mmapf_ql.pipe import rpc  # noqa: E402
from mmapf_ql.pipe.client import DaemonClient  # noqa: E402
from mmapf_ql.query import print_query  # noqa: E402
from mmapf_ql.query.generate import query_instances  # noqa: E402

EXAMPLES = ROOT / "examples"
FLOORS = [("m1.toml", "m1-plan.json"), ("scenario1.toml", "scenario1-plan1.json")]
JUNK = [b"\xc1\xc1\xc1", b"\x93\x00\x01", rpc.request(1, "line", "not a map"), b"\xdd" + b"\xff" * 4, os.urandom(64)]


def _record(answer: dict) -> dict:
    """What an answer decides: its outcome, costs and violations. (Which of several equally good
    plans it shows may change with the order questions reach a shared grounding: clingo's
    multi-shot state steers the search. The costs and violations do not change.)"""
    alternative = answer.get("alternative") or {}
    return {
        "query": answer.get("query"),
        "outcome": answer.get("outcome"),
        "optimal": answer.get("optimal"),
        "comparison": alternative.get("comparison"),
        "cost": alternative.get("cost"),
        "violations": sorted(
            (c["program"], sorted(map(str, c["violations"]))) for c in answer.get("counterfactuals", [])
        ),
    }


def reference() -> dict[str, list[tuple[str, dict]]]:
    """Per floor, its questions and their in-process answer records."""
    out = {}
    for floor, plan_file in FLOORS:
        instance = load_instance(EXAMPLES / floor)
        plan = load_plan(EXAMPLES / plan_file, instance)
        session = Session(instance, plan, SessionOptions(keep=False))
        out[floor] = [(print_query(q), _record(session.explain(q).to_json())) for q in query_instances(plan)]
    return out


def rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


class Tally:
    def __init__(self):
        self.lock = threading.Lock()
        self.answered = self.wrong = self.hung_up = self.junk = 0
        self.failures: list[str] = []

    def add(self, **counts) -> None:
        with self.lock:
            for name, n in counts.items():
                setattr(self, name, getattr(self, name) + n)


def client(
    path: Path,
    questions: dict,
    count: int,
    seed: int,
    tally: Tally,
    first_hundred: threading.Event,
    at_hundred: list,
    pid: int,
) -> None:
    rng = random.Random(seed)
    sessions = {}
    for floor, plan_file in FLOORS:
        c = DaemonClient(path)
        c.call("open", {"base": str(EXAMPLES), "file": f"soak-{seed}.mmq", "options": {"keep": False}})
        c.call("line", {"line": 1, "text": f'load "{floor}"'})
        c.call("line", {"line": 2, "text": f'plan "{plan_file}"'})
        sessions[floor] = c
    for number in range(count):
        roll = rng.random()
        if roll < 0.04:  # a client that asks and hangs up at once
            floor, _ = rng.choice(FLOORS)
            text, _ = rng.choice(questions[floor])
            leaving = DaemonClient(path)
            leaving.call("open", {"base": str(EXAMPLES)})
            leaving.sock.sendall(
                rpc.request(1, "line", {"line": 1, "text": f'load "{floor}"'})
                + rpc.request(2, "line", {"line": 2, "text": text})
            )
            leaving.sock.close()
            tally.add(hung_up=1)
        elif roll < 0.07:  # junk on a connection of its own
            with socket.socket(socket.AF_UNIX) as junk:
                junk.connect(str(path))
                junk.sendall(rng.choice(JUNK))
            tally.add(junk=1)
        floor = rng.choice([f for f, _ in FLOORS])
        text, expected = rng.choice(questions[floor])
        result = sessions[floor].call("line", {"line": 3 + number, "text": text})
        got = _record(result.get("json") or {})
        if got != expected:
            tally.add(wrong=1)
            with tally.lock:
                tally.failures.append(f"{floor}: {text}: {result.get('error') or got}")
        tally.add(answered=1)
        with tally.lock:
            if tally.answered >= 100 and not first_hundred.is_set():
                at_hundred.append(rss_kb(pid))
                first_hundred.set()
    for c in sessions.values():
        c.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--clients", type=int, default=4)
    parser.add_argument("--questions", type=int, default=1000, help="per client")
    args = parser.parse_args(argv)
    questions = reference()
    folder = Path(tempfile.mkdtemp(prefix="mmapf-soak-"))
    path = folder / "d.sock"
    daemon = subprocess.Popen(
        [sys.executable, "-m", "mmapf_ql", "daemon", "--socket", str(path)], stderr=subprocess.PIPE
    )
    daemon.stderr.readline()
    tally, first_hundred, at_hundred = Tally(), threading.Event(), []
    started = time.perf_counter()
    threads = [
        threading.Thread(
            target=client, args=(path, questions, args.questions, seed, tally, first_hundred, at_hundred, daemon.pid)
        )
        for seed in range(args.clients)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    seconds = time.perf_counter() - started
    end_rss = rss_kb(daemon.pid)
    alive = daemon.poll() is None
    daemon.terminate()
    daemon.wait(timeout=30)
    first = at_hundred[0] if at_hundred else end_rss
    growth = (end_rss - first) / first if first else 0.0
    expected = args.clients * args.questions
    print(
        f"{'clients':>8} {'questions':>10} {'answered':>9} {'wrong':>6} {'hung up':>8} {'junk':>5} "
        f"{'seconds':>8} {'RSS@100 MB':>11} {'RSS end MB':>11} {'growth':>7}"
    )
    print(
        f"{args.clients:>8} {expected:>10} {tally.answered:>9} {tally.wrong:>6} {tally.hung_up:>8} "
        f"{tally.junk:>5} {seconds:>8.1f} {first / 1024:>11.0f} {end_rss / 1024:>11.0f} {growth:>7.1%}"
    )
    for failure in tally.failures[:10]:
        print(f"!! {failure}", file=sys.stderr)
    ok = alive and tally.answered == expected and tally.wrong == 0 and growth < 0.10
    if not alive:
        print("!! the daemon died", file=sys.stderr)
    if growth >= 0.10:
        print(f"!! RSS grew by {growth:.1%} after the first 100 answers", file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
