"""The VS Code extension (editors/vscode) with its real toolchain: its own tests (tsc, esbuild, the
grammar tests, the node tests); the vsix that plain `npx vsce package` makes from the files a clone
has, with no network; the real server's part of what the extension relies on; and a real plan page
as the extension's webview shows it, under its policy, in a real browser."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

from conftest import EXAMPLES, ROOT
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.picture.animate import animation_html

VSCODE = ROOT / "editors" / "vscode"
SOURCE = "\n".join(path.read_text() for path in sorted((VSCODE / "src").glob("*.ts")))
# 92 KB today, the minified bundle nearly all of it; unminified it would be ~125 KB, with
# node_modules megabytes
VSIX_BOUND = 110_000


def need(program: str, hint: str) -> str:
    path = shutil.which(program)
    if path is None:
        pytest.skip(f"{program} is not installed ({hint})")
    return path


def constant(name: str) -> str:
    """A string constant of the extension's TypeScript."""
    return re.search(rf'const {name} = "([^"]+)"', SOURCE).group(1)


@pytest.fixture(scope="module")
def npm() -> str:
    path = need("npm", "Node.js 20+")
    if not (VSCODE / "node_modules").is_dir():
        pytest.skip("editors/vscode has no node_modules: `make test` runs `npm ci` there first")
    return path


def test_vscode_extension_builds_and_passes_grammar_and_node_tests(npm):
    done = subprocess.run([npm, "test"], cwd=VSCODE, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "questions.mmq run successfuly" in done.stdout and "# fail 0" in done.stdout


# ---- the vsix -------------------------------------------------------------------------------


def clone_of_extension(into: Path) -> Path:
    """The extension's files as a clone has them once committed (tracked or not ignored), with the
    installed node_modules linked in: no out/, no old vsix."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard", "."],
        cwd=VSCODE,
        capture_output=True,
        check=True,
    ).stdout.decode()
    for name in filter(None, listed.split("\0")):
        if (VSCODE / name).is_file():  # a tracked file deleted in the work tree is not there
            (into / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(VSCODE / name, into / name)
    (into / "node_modules").symlink_to(VSCODE / "node_modules")
    return into


def offline() -> list[str]:
    """A prefix that runs a command in a network namespace of its own, where that is allowed: vsce
    3.9 packages without a single connect(), and `make test` must keep working offline."""
    unshare = shutil.which("unshare")
    if unshare and subprocess.run([unshare, "-rn", "true"], capture_output=True).returncode == 0:
        return [unshare, "-rn"]
    return []


def test_plain_vsce_package_makes_a_small_vsix_of_the_bundle_offline(npm, tmp_path):
    need("git", "to list the extension's files")
    extension = clone_of_extension(tmp_path / "vscode")
    done = subprocess.run(
        [*offline(), shutil.which("npx") or "npx", "vsce", "package"],
        cwd=extension,
        capture_output=True,
        text=True,
        timeout=600,
    )
    output = done.stdout + done.stderr
    assert done.returncode == 0, output
    # off a terminal vsce answers its own questions ("repository missing, continue?") with yes
    assert "WARNING" not in output and "Do you want to continue" not in output, output
    [vsix] = extension.glob("*.vsix")
    manifest = json.loads((VSCODE / "package.json").read_text())
    with zipfile.ZipFile(vsix) as archive:
        names = set(archive.namelist())
        bundle = archive.read(f"extension/{os.path.normpath(manifest['main'])}").decode()
        packaged = json.loads(archive.read("extension/package.json"))
    grammar = f"extension/{os.path.normpath(manifest['contributes']['grammars'][0]['path'])}"
    assert {
        "extension/package.json",
        "extension/LICENSE.txt",
        "extension/readme.md",
        "extension/language-configuration.json",
        grammar,
    } <= names
    assert packaged == manifest
    shipped = [n for n in names if n.startswith("extension/")]
    assert not [n for n in shipped if n.startswith(("extension/node_modules/", "extension/src/", "extension/test/"))]
    assert not [n for n in shipped if n.endswith((".ts", ".map"))]
    assert bundle.count("\n") < 200 and "sourceMappingURL" not in bundle  # minified, no map
    assert "vscode-languageclient" in bundle or "LanguageClient" in bundle  # the client is inside
    assert vsix.stat().st_size < VSIX_BOUND, f"{vsix.stat().st_size} bytes"


# ---- what the extension takes from the real server ---------------------------------------------


@pytest_lsp.fixture(config=ClientServerConfig(server_command=[sys.executable, "-m", "mmapf_ql", "serve"]))
async def server(lsp_client: LanguageClient):
    """A real server; each test initializes it, since the capabilities are what it reads."""
    yield
    await lsp_client.shutdown_session()


async def initialize(client: LanguageClient) -> types.InitializeResult:
    return await client.initialize_session(types.InitializeParams(capabilities=types.ClientCapabilities()))


@pytest.mark.asyncio
async def test_the_server_declares_the_command_the_extension_leaves_to_it(server):
    """The language client registers the server's commands; the extension's Show plan is one."""
    result = await initialize(server)
    assert constant("SHOW_PLAN") in result.capabilities.execute_command_provider.commands


@pytest.mark.asyncio
async def test_the_explain_lens_marks_exactly_the_questions(server, tmp_path):
    """Show plan sends the cursor's line only where the server puts its Explain lens."""
    client = server
    await initialize(client)
    script = tmp_path / "s.mmq"
    text = (
        f'load "{EXAMPLES / "scenario1.toml"}"\nplan "{EXAMPLES / "scenario1-plan1.json"}"\n'
        "# a comment\nwhy does robot 2 wait at cell 8?\n\nshow assumptions\nwhy does robot 1 wait at cell 11?\n"
    )
    script.write_text(text)
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=script.as_uri(), language_id="mmapf-ql", version=1, text=text)
        )
    )
    lenses = await client.text_document_code_lens_async(
        types.CodeLensParams(text_document=types.TextDocumentIdentifier(uri=script.as_uri()))
    )
    explained = [lens.range.start.line for lens in lenses if lens.command.command == constant("EXPLAIN")]
    assert sorted(explained) == [3, 6]


# ---- the plan page in the webview ---------------------------------------------------------------


def webview_page(page: str, nonce: str) -> dict:
    """What src/planPage.ts makes of a page, run by node from the TypeScript source."""
    script = (
        "const { webviewPage } = require('./test/source').loadSource('planPage');"
        "const page = require('fs').readFileSync(0, 'utf8');"
        "process.stdout.write(JSON.stringify(webviewPage(page, process.argv[1])));"
    )
    done = subprocess.run(
        [need("node", "Node.js 20+"), "-e", script, nonce],
        cwd=VSCODE,
        input=page,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


# the policy's refusals, recorded from the first line of the page on
RECORD_VIOLATIONS = (
    "window.violations = [];"
    "document.addEventListener('securitypolicyviolation',"
    " e => violations.push(e.effectiveDirective));"
)


def open_recording_violations(chromium, page: Path) -> None:
    chromium.open("about:blank")
    chromium.send("Page.enable")
    chromium.send("Page.addScriptToEvaluateOnNewDocument", {"source": RECORD_VIOLATIONS})
    chromium.send("Page.navigate", {"url": page.as_uri()})
    loaded = f"document.URL === {json.dumps(page.as_uri())} && document.readyState === 'complete'"
    for _ in range(200):
        if chromium.evaluate(loaded):
            return
        chromium.evaluate("new Promise(r => setTimeout(r, 25))")
    raise AssertionError(f"{page} did not load")


def test_the_plan_page_animates_under_the_webview_policy_and_nothing_else_runs(npm, tmp_path, chromium):
    instance, plan = load_instance(EXAMPLES / "m1.toml"), load_plan(EXAMPLES / "m1-plan.json")
    view = webview_page(animation_html(instance, plan), "dGVzdC1ub25jZQ==")
    assert view["enableScripts"]
    page = tmp_path / "webview.html"
    page.write_text(view["html"], encoding="utf-8")
    open_recording_violations(chromium, page)
    assert chromium.evaluate("getComputedStyle(document.body).backgroundColor") == "rgb(250, 250, 250)"  # its style
    chromium.evaluate("document.getElementById('slider').focus()")
    chromium.press("ArrowRight", 39)
    assert chromium.evaluate("document.getElementById('step').textContent") == f"step 1 of {plan.makespan}"
    assert chromium.evaluate("violations") == []
    injected = chromium.evaluate(
        "(() => { const s = document.createElement('script');"
        " s.textContent = 'window.injected = true'; document.body.append(s);"
        " return window.injected === true; })()"
    )
    assert injected is False
    assert chromium.evaluate("new Promise(r => setTimeout(() => r(violations), 100))") == ["script-src-elem"]
