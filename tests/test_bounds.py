"""Bounds that hold before the work (issue 38): a script's length and its parse speed, the size
of what an instance file expands to, and the memory limit of the whole process. Each test is a
reproduction an outside probe ran: it failed before the bound was there."""

from __future__ import annotations

import random
import time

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
