from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import settings

from browser import Chromium

# The property tests draw the same examples on every run, so a run takes the time measured: drawn
# at random, a fresh clone once gave test_what_pairs_of_agents_lose_keeps_the_optimum a floor whose
# proofs took over ten minutes. HYPOTHESIS_PROFILE=explore draws new examples (and keeps failures).
settings.register_profile("repeatable", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
DATA = Path(__file__).resolve().parent / "data"
LONG_SOLVE = DATA / "bottleneck.toml"  # proving its plan optimal takes a minute
RECORD_FIELDS = ["query", "type", "outcome", "alternative", "counterfactuals", "explanation", "optimal", "stats"]
"""The answer record's fields in the order `--json` writes them (SEMANTICS.md section 5)."""


def example(name: str) -> Path:
    return EXAMPLES / name


def run_cli(*args: str, stdin: str | None = None, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """The real command line in a child process, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "mmapf_ql", *args],
        input=stdin,
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        timeout=600,
    )


@pytest.fixture
def write(tmp_path: Path):
    def _write(name: str, text: str) -> Path:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return _write


@pytest.fixture
def daemon(tmp_path):
    """A real `mmapf-ql daemon` on a socket in tmp_path."""
    path = tmp_path / "mmapf.sock"
    proc = subprocess.Popen([sys.executable, "-m", "mmapf_ql", "daemon", "--socket", str(path)], stderr=subprocess.PIPE)
    for _ in range(100):
        if path.exists():
            break
        time.sleep(0.1)
    assert path.exists(), "the daemon did not start"
    yield path
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture
def chromium():
    """Headless Chromium on a pipe (tests/browser.py), for the pictures, the report page and the VS Code webview."""
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.skip("Chromium is not installed (Debian: chromium; `make system-deps` installs it)")
    browser = Chromium(path)
    yield browser
    browser.close()
