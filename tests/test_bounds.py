"""Bounds that hold before the work (issue 38): a script's length and its parse speed, the size
of what an instance file expands to, and the memory limit of the whole process. Each test is a
reproduction an outside probe ran: it failed before the bound was there."""

from __future__ import annotations

import random
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from conftest import EXAMPLES, run_cli
from mmapf_ql.errors import InputError
from mmapf_ql.query.parser import MAX_SCRIPT_LINES, _parse_with_positions, parse_script, parse_statement

# ---- scripts: parse speed and length -------------------------------------------------------


def _questions(count: int, seed: int = 0) -> str:
    """A generated script: a few shapes of questions, each with its own numbers, as a tool writes them."""
    rng = random.Random(seed)
    shapes = [
        "why does agent {a} wait at {x} at {t}",
        "why does robot {a} visit cell {x}",
        "why doesn't agent {a} charge less than {n} times",
        "why does agent {a} move from {x} to {y} at {t}",
        "assume why does agent {a} wait at {x} at time {t} for {n} steps",
    ]
    return "".join(
        rng.choice(shapes).format(
            a=rng.randint(1, 50),
            x=rng.randint(1, 1024),
            y=rng.randint(1, 1024),
            t=rng.randint(0, 300),
            n=rng.randint(1, 5),
        )
        + "\n"
        for _ in range(count)
    )


def test_a_hundred_thousand_lines_parse_in_seconds():
    """The probe measured 6,000 lines/s: a 100,000-line script took 17 s and a million lines did
    not end in 120 s. Each shape of line is parsed once now."""
    text = _questions(100_000)
    started = time.process_time()
    lines = parse_script(text, "big.mmq")
    took = time.process_time() - started
    assert len(lines) == 100_000 and all(entry.error is None for entry in lines)
    assert took < 6.0, f"{100_000 / took:,.0f} lines/s"


def test_the_fast_parse_is_the_parse_with_positions():
    """Statements, spans and errors are those of the parser with positions, line by line."""
    text = _questions(2_000, seed=1) + (EXAMPLES / "tour.mmq").read_text() + (EXAMPLES / "scenarios.mmq").read_text()
    extra = [
        "  assume   why does agent 2 wait at 8 ?  # a comment",
        'load "a#b.toml"  # the first # is in the path',
        'plan "x\\"#y.json"',
        "set time-limit 1.5",
        "set time-limit 12",
        "set weight collision 7",
        "why does robot 2 wait at cell 8 (at any time)",
        "why does agent 1 visit 2147483648",
        "why does agent 1 visit 0007",
        "why does agent r2d2 visit x-5",
        "what would let agent 1 visit 9",  # SEMANTICS.md 6: a rule of its own, events, foils, changes
        "why does agent 2 visit 7 rather than 9",
        "why doesn't robot 1 visit 9",
        "what if cell 9 were blocked",
        "what if agent 1 started at 4",
        'why not plan "mine.json"',
        "why doesn't robot 1 follow 11, 7, 6",
        "why does robot 1 go from 4 to 5 instead of 6",
        "what would let agent 2 follow 3 4 5",
    ]
    for number, raw in enumerate([*text.splitlines(), *extra], 1):
        try:
            slow = _parse_with_positions(raw, number, "f.mmq")
        except InputError as exc:
            with pytest.raises(InputError) as caught:
                parse_statement(raw, number, "f.mmq")
            assert str(caught.value) == str(exc)
            continue
        fast = parse_statement(raw, number, "f.mmq")
        assert fast == slow and getattr(fast, "span", None) == getattr(slow, "span", None), raw
        inner = getattr(fast, "query", None)
        assert getattr(inner, "span", None) == getattr(getattr(slow, "query", None), "span", None), raw


def test_a_million_line_script_is_refused_at_once(tmp_path):
    script = tmp_path / "huge.mmq"
    script.write_text("why does agent 2 wait at 8\n" * 1_000_000)
    for command in ("run", "parse", "fmt"):
        started = time.monotonic()
        done = run_cli(command, str(script))
        assert time.monotonic() - started < 5
        assert done.returncode == 2, done.stderr
        assert f"reads scripts of up to {MAX_SCRIPT_LINES:,}" in done.stderr and "Traceback" not in done.stderr


# ---- instance files: sizes refused before the memory is spent ------------------------------

TIME = Path("/usr/bin/time")


@dataclass
class Measured:
    returncode: int
    stderr: str
    cpu: float  # seconds, user + system
    peak_mb: float  # the peak resident set


def measured(*args: str, python: list[str] | None = None) -> Measured:
    """A command line in a child process under /usr/bin/time: its CPU time and peak RSS."""
    if not TIME.exists():
        pytest.skip("/usr/bin/time is not installed (Debian: time)")
    with tempfile.NamedTemporaryFile("r", suffix=".time") as report:
        done = subprocess.run(
            [str(TIME), "-o", report.name, "-f", "%U %S %M", sys.executable, *(python or ["-m", "mmapf_ql"]), *args],
            capture_output=True,
            text=True,
            timeout=300,
        )
        user, system, peak_kb = report.read().split()[-3:]
    return Measured(done.returncode, done.stderr, float(user) + float(system), int(peak_kb) / 1000)


def _grid_toml(path: Path, side: int) -> Path:
    rows = "\n".join("." * side for _ in range(side))
    path.write_text(
        f'name = "grid{side}"\nhorizon = 10\nmax_battery = 10\nmap = """\n{rows}\n"""\n'
        "[[agent]]\nid = 1\nstart = 1\ngoal = 2\n"
    )
    return path


BOMB = (
    "#const t=4. #const b=10.\nvertex(1..2000).\n"
    + "edge(1..2000,1..2000).\n" * 30
    + "agent(1). init(1,1). goal(1,2).\n"
)
"""The probe's 700-byte file: each line 4 million facts, under the 4 million a fact may stand
for; it ran `convert` for 101 s into MemoryError at a 6 GB cap."""


SMALL = BOMB.replace("2000", "2")
"""The bomb's shape with two vertices: the baseline, a process that starts, reads and ends."""
AT_ONCE = 0.5
"""CPU seconds a refusal may take beyond the same command on a small input (the bombs took 100 s)."""


def refused_at_once(done: Measured, baseline: Measured) -> None:
    assert baseline.returncode == 0, baseline.stderr
    assert done.cpu < baseline.cpu + AT_ONCE and done.peak_mb < 150, (done, baseline)


def test_a_700_byte_range_bomb_is_refused_at_once(tmp_path):
    bomb, small = tmp_path / "bomb.lp", tmp_path / "small.lp"
    bomb.write_text(BOMB)
    small.write_text(SMALL)
    done = measured("convert", str(bomb))
    assert done.returncode == 2 and "more than 20,000,000 facts" in done.stderr and "bomb.lp:7:1" in done.stderr
    refused_at_once(done, measured("convert", str(small)))


def test_a_snapshot_holding_the_bomb_is_refused_at_once(tmp_path):
    import msgpack

    from mmapf_ql.engine import Session, snapshot
    from mmapf_ql.formats import load_instance

    state = msgpack.unpackb(snapshot.dumps(Session(load_instance(EXAMPLES / "scenario1.toml"))))
    script = tmp_path / "s.mmq"
    script.write_text("show state\n")
    (tmp_path / "small.msgpack").write_bytes(msgpack.packb(state))
    (tmp_path / "bomb.msgpack").write_bytes(msgpack.packb({**state, "instance": BOMB}))
    done = measured("run", str(script), "--restore", str(tmp_path / "bomb.msgpack"))
    assert done.returncode == 2 and "more than 20,000,000 facts" in done.stderr
    refused_at_once(done, measured("run", str(script), "--restore", str(tmp_path / "small.msgpack")))


def test_a_2000_by_2000_toml_map_is_refused_at_once(tmp_path):
    """A 4 MB TOML passed the 4 M-vertex limit and ran into MemoryError at 5.8 GB after 108 s."""
    done = measured("solve", str(_grid_toml(tmp_path / "huge.toml", 2000)))
    assert done.returncode == 2 and "building the floor: a 2,000 × 2,000 map" in done.stderr, done.stderr
    refused_at_once(done, measured("solve", str(_grid_toml(tmp_path / "small.toml", 2))))


def test_the_memory_limit_refuses_a_floor_before_building_it(tmp_path):
    """With --memory-limit 100 on a 1000 × 1000 map the peak RSS was 2.1 GB and the exit code 0."""
    done = measured("solve", str(_grid_toml(tmp_path / "k1000.toml", 1000)), "--memory-limit", "100")
    assert done.returncode == 2 and "the memory limit is 100 MB" in done.stderr and "Traceback" not in done.stderr
    assert done.peak_mb <= 100, done


@pytest.mark.parametrize("limit, code", [(150, 2), (250, 0)])
def test_the_memory_limit_bounds_the_peak_of_the_whole_process(tmp_path, limit, code):
    """A 300 × 300 floor takes about 200 MB from reading to the plan: under 150 MB it is refused
    with the stage that would pass the limit, under 250 MB it is solved; either way the peak RSS
    stays under the limit."""
    done = measured("solve", str(_grid_toml(tmp_path / "k300.toml", 300)), "--memory-limit", str(limit))
    assert done.returncode == code, done.stderr
    assert code == 0 or "the memory limit is 150 MB" in done.stderr
    assert done.peak_mb <= limit, done


def test_a_wrong_estimate_still_ends_in_a_message(tmp_path):
    """The estimates made a hundred times too small: the address-space guard, or the next
    stage's estimate, stops the process with a message, never the OOM killer."""
    wrong = "import sys; from mmapf_ql import cli, memory_limit; memory_limit.VERTEX_BYTES = memory_limit.EDGE_BYTES = 1; sys.exit(cli.main())"
    done = measured(
        "solve", str(_grid_toml(tmp_path / "k500.toml", 500)), "--memory-limit", "100", python=["-c", wrong]
    )
    assert done.returncode == 2 and "memory limit" in done.stderr and "100 MB" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr
    from mmapf_ql.memory_limit import ADDRESS_SPACE_MARGIN_MB

    assert done.peak_mb <= 100 + ADDRESS_SPACE_MARGIN_MB, done


def test_convert_writes_what_the_reader_reads(tmp_path):
    """`convert` of a 1000 × 1000 map wrote 190 MB that the reader refused at its 64 MB: the
    compact form (ranges, pools, no default modes) is 43 bytes a cell there, 38 here."""
    from mmapf_ql.formats import load_instance
    from mmapf_ql.formats.asp_facts import parse_facts, write_facts

    instance = load_instance(_grid_toml(tmp_path / "k300.toml", 300))
    text = write_facts(instance)
    assert len(text) / len(instance.vertices) < 45
    assert parse_facts(text, name=instance.name) == instance


def test_convert_refuses_what_the_reader_would_refuse(tmp_path, monkeypatch):
    from mmapf_ql import cli
    from mmapf_ql.cli import instances

    monkeypatch.setattr(instances, "MAX_FILE_BYTES", 1000)
    out = tmp_path / "m2.lp"
    assert cli.main(["convert", str(EXAMPLES / "m2.toml"), "-o", str(out)]) == 2
    assert not out.exists()
