from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import pytest_lsp
from hypothesis import settings
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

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
SERVER = ClientServerConfig(server_command=[sys.executable, "-m", "mmapf_ql", "serve"])
"""The language server as an editor starts it: `mmapf-ql serve` on stdio."""


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        "capable_client: the `client` fixture's client also supports inlay-hint and code-lens refreshes "
        "and file watchers registered by the server",
    )
    config.addinivalue_line(
        "markers", "initialization_options(options): what the `client` fixture's client sends in initialize"
    )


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


@pytest_lsp.fixture(config=SERVER)
async def client(lsp_client: LanguageClient, request: pytest.FixtureRequest):
    """The real language server and a client with work-done progress, which sends the options
    of the test's ``initialization_options`` mark (none without it). A test marked
    ``capable_client`` gets a client that also supports what the views use: inlay-hint and
    code-lens refreshes, and file watchers registered by the server. That one records the
    refreshes and registrations asked for (``client.refreshes``, ``client.registrations``) and
    the server's capabilities (``client.server_capabilities``)."""
    if request.node.get_closest_marker("capable_client") is None:
        options = request.node.get_closest_marker("initialization_options")
        await lsp_client.initialize_session(
            types.InitializeParams(
                capabilities=types.ClientCapabilities(window=types.WindowClientCapabilities(work_done_progress=True)),
                initialization_options=options.args[0] if options else None,
            )
        )
    else:
        await _initialize_capable(lsp_client)
    yield
    await lsp_client.shutdown_session()


async def _initialize_capable(lsp_client: LanguageClient) -> None:
    lsp_client.refreshes = []
    lsp_client.registrations = []

    @lsp_client.feature(types.WORKSPACE_INLAY_HINT_REFRESH)
    def inlay_refresh(params: None) -> None:
        lsp_client.refreshes.append("inlay")

    @lsp_client.feature(types.WORKSPACE_CODE_LENS_REFRESH)
    def lens_refresh(params: None) -> None:
        lsp_client.refreshes.append("lens")

    @lsp_client.feature(types.CLIENT_REGISTER_CAPABILITY)
    def register_capability(params: types.RegistrationParams) -> None:
        lsp_client.registrations += params.registrations

    result = await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=types.ClientCapabilities(
                window=types.WindowClientCapabilities(work_done_progress=True),
                workspace=types.WorkspaceClientCapabilities(
                    inlay_hint=types.InlayHintWorkspaceClientCapabilities(refresh_support=True),
                    code_lens=types.CodeLensWorkspaceClientCapabilities(refresh_support=True),
                    did_change_watched_files=types.DidChangeWatchedFilesClientCapabilities(dynamic_registration=True),
                ),
            )
        )
    )
    lsp_client.server_capabilities = result.capabilities
