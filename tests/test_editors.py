"""The editor integrations in editors/, each driven by the real editor against the real server:
headless Neovim; Emacs in batch mode with eglot (the VS Code extension is tests/test_vscode.py's).
Each skips, saying why, only where its editor is not installed."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EDITORS = ROOT / "editors"
SCRIPT = ROOT / "tests" / "editors" / "scenario1.mmq"
SERVER = [sys.executable, "-m", "mmapf_ql", "serve"]


def need(program: str, hint: str) -> str:
    path = shutil.which(program)
    if path is None:
        pytest.skip(f"{program} is not installed ({hint}; `make system-deps` installs it)")
    return path


def run_editor(argv: list[str], tmp_path: Path, **env: str) -> dict:
    """Runs an editor test script, which writes what it saw to $MMAPF_QL_RESULT."""
    result = tmp_path / "result.json"
    environment = {
        **os.environ,
        "MMAPF_QL_CMD": json.dumps(SERVER),
        "MMAPF_QL_RESULT": str(result),
        "PYTHONPATH": str(ROOT),
        **env,
    }
    done = subprocess.run(argv, cwd=SCRIPT.parent, env=environment, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stdout + done.stderr
    assert result.exists(), f"the editor wrote no result:\n{done.stdout}{done.stderr}"
    return json.loads(result.read_text())


def assert_scenario1(seen: dict) -> None:
    """What the server says about tests/editors/scenario1.mmq, as the editor received it."""
    assert sorted(d["line"] for d in seen["diagnostics"]) == [4, 5]
    messages = {d["line"]: d["message"] for d in seen["diagnostics"]}
    assert "unknown agent 9 (agents: 1, 2)" in messages[4] and "say 'at', not 'in'" in messages[5]
    assert seen["hover"].startswith("**alternative (same)**")
    assert "Actually, agent 2 does not have to wait at 8." in seen["hover"]


def assert_features(seen: dict) -> None:
    """Go to definition, the quick fix, formatting, the outline and showPlan, as the editor used them."""
    assert seen["definition"] == {"file": "scenario1.toml", "line": 21, "text": "id = 2"}
    assert seen["actions"] == ["Replace 'in' with 'at'"]
    script = SCRIPT.read_text().splitlines()
    assert seen["formatted"] == [
        *script[:3],
        "why does agent 2 wait at 8",
        "why does agent 9 wait at 8",
        "why does agent 1 wait at 11",
    ]
    assert seen["symbols"] == [
        'load "../../examples/scenario1.toml"',
        "QW1 why does agent 2 wait at 8",
        "QW1 why does agent 9 wait at 8",
        "QW1 why does agent 1 wait at 11",
    ]
    assert seen["picture"]["title"] == "QW1: why does agent 2 wait at 8 → alternative"
    assert seen["picture"]["svg"].endswith(".svg") and seen["picture_readable"] is True


# ---- Neovim -------------------------------------------------------------------------------


def test_neovim_headless_gets_diagnostics_hover_definition_fixes_formatting_outline_and_pictures(tmp_path):
    nvim = need("nvim", "Debian: neovim")
    seen = run_editor(
        [nvim, "--headless", "--clean", "-u", str(ROOT / "tests/editors/nvim_init.lua"), SCRIPT.name],
        tmp_path,
        MMAPF_QL_NVIM=str(EDITORS / "nvim"),
    )
    assert seen["filetype"] == "mmapf-ql" and seen["attached"]
    assert_scenario1(seen)
    assert_features(seen)


# ---- Emacs --------------------------------------------------------------------------------


def test_emacs_batch_with_eglot_gets_diagnostics_hover_definition_fixes_formatting_outline_and_pictures(tmp_path):
    emacs = need("emacs", "Debian: emacs-nox")
    seen = run_editor(
        [emacs, "--batch", "-q", "-l", str(ROOT / "tests/editors/emacs_test.el"), SCRIPT.name],
        tmp_path,
        MMAPF_QL_EMACS=str(EDITORS / "emacs"),
    )
    if "skip" in seen:
        pytest.skip(seen["skip"])
    assert seen["mode"] == "mmapf-ql-mode" and seen["connected"] is True
    assert seen["faces"] == {"comment": "font-lock-comment-delimiter-face", "question": "font-lock-keyword-face"}
    assert_scenario1(seen)
    assert_features(seen)
