"""The formatter behind `mmapf-ql fmt` and the language server's textDocument/formatting:
canonical statements, comments and blank lines kept, a second pass a no-op; the command line's
exit codes as black and ruff have them."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from conftest import EXAMPLES, run_cli
from lsp_helpers import apply_edits, change_doc, ident, open_doc
from mmapf_ql.query import parse_script
from mmapf_ql.query.formatting import format_script

pytestmark = pytest.mark.capable_client  # the server's tests below take the client that has it

MESSY = """# a comment line

LOAD "scenario1.toml"   # the floor
  Why does Robot 2 wait at cell 8?
why does agent 1 visit location 9 at time step 3 # where
set time-limit 10.0
assume WHY DOESN'T agent 2 charge less than 2 times
"""


def statements(text: str) -> list:
    return [(entry.line, entry.statement) for entry in parse_script(text)]


@pytest.mark.parametrize("script", [*sorted(EXAMPLES.glob("*.mmq")), None], ids=lambda p: p.name if p else "messy")
def test_formatting_keeps_meaning_comments_and_blank_lines_and_is_idempotent(script):
    text = script.read_text() if script else MESSY
    once = format_script(text)
    assert once.errors == ()
    assert statements(once.text) == statements(text)  # the same statements on the same lines
    lines, formatted = text.splitlines(), once.text.splitlines()

    def kept(text_lines: list[str]) -> list[str]:
        return [line for line in text_lines if line.lstrip().startswith("#") or not line.strip()]

    assert kept(formatted) == kept(lines)
    assert format_script(once.text).text == once.text


def test_the_canonical_forms_and_where_comments_go():
    assert format_script(MESSY).text.splitlines()[2:] == [
        'load "scenario1.toml"  # the floor',
        "  why does agent 2 wait at 8",
        "why does agent 1 visit 9 at 3  # where",
        "set time-limit 10",
        "assume why does not agent 2 charge less than 2 times",
    ]


def test_a_statement_whose_printed_form_would_read_back_otherwise_is_left_as_written():
    text = "set time-limit 1234567\nset time-limit 0.0000001\nSET time-limit 2.50\n"
    assert format_script(text).text == "set time-limit 1234567\nset time-limit 0.0000001\nset time-limit 2.5\n"


def test_a_line_that_does_not_parse_is_kept_and_reported():
    formatted = format_script("Why does agent 2 wait at 8\nwhy does agent wait at 8\n", "x.mmq")
    assert formatted.text == "why does agent 2 wait at 8\nwhy does agent wait at 8\n"
    (error,) = formatted.errors
    assert (error.line, error.column) == (2, 16)


def test_fmt_check_reports_rewrites_and_refuses_what_does_not_parse(tmp_path):
    messy, clean, broken = tmp_path / "messy.mmq", tmp_path / "clean.mmq", tmp_path / "broken.mmq"
    messy.write_text(MESSY)
    clean.write_text(format_script(MESSY).text)
    broken.write_text("why does agent 2 wait at 8\nwhy does agent wait at 8\n")
    done = run_cli("fmt", "--check", str(messy), str(clean))
    assert done.returncode == 1 and done.stdout == f"would reformat {messy}\n"
    assert messy.read_text() == MESSY  # --check changes nothing
    assert run_cli("fmt", "--check", str(clean)).returncode == 0
    done = run_cli("fmt", str(messy))
    assert done.returncode == 0 and done.stdout == f"reformatted {messy}\n"
    assert messy.read_text() == clean.read_text()
    done = run_cli("fmt", str(broken))
    assert done.returncode == 2 and f"{broken}:2:16: expected an agent id" in done.stderr
    assert broken.read_text() == "why does agent 2 wait at 8\nwhy does agent wait at 8\n"
    assert "Traceback" not in done.stderr


def test_fmt_reads_standard_input_and_writes_standard_output():
    done = run_cli("fmt", "-", stdin="Why does Robot 2 wait at cell 8?  # q\n")
    assert done.returncode == 0 and done.stdout == "why does agent 2 wait at 8  # q\n"


# ---- the language server's textDocument/formatting and rangeFormatting ----------------------

AS_TYPED = f'''# questions, as people type them
LOAD "{EXAMPLES / "scenario1.toml"}"   # the paper's floor

Why does Robot 2 wait at cell 8?
   why doesn't robot 1 wait at location 9 at time step 3 for less than 2 steps  # kept
why does agent wait at 8
'''


@pytest.mark.asyncio
async def test_formatting_writes_every_statement_canonically_and_twice_changes_nothing(client: LanguageClient):
    uri = open_doc(client, AS_TYPED, "messy.mmq")
    edits = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=ident(uri), options=types.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    formatted = apply_edits(AS_TYPED, edits)
    assert formatted.splitlines() == [
        "# questions, as people type them",
        f'load "{EXAMPLES / "scenario1.toml"}"  # the paper\'s floor',
        "",
        "why does agent 2 wait at 8",
        "   why does not agent 1 wait at 9 at 3 for less than 2 steps  # kept",
        "why does agent wait at 8",  # a line that does not parse is left alone
    ]
    change_doc(client, uri, formatted, 2)
    again = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=ident(uri), options=types.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    assert list(again) == []


@pytest.mark.asyncio
async def test_range_formatting_touches_only_the_lines_in_the_range(client: LanguageClient):
    uri = open_doc(client, AS_TYPED, "messy-range.mmq")
    edits = await client.text_document_range_formatting_async(
        types.DocumentRangeFormattingParams(
            text_document=ident(uri),
            range=types.Range(types.Position(3, 0), types.Position(4, 0)),
            options=types.FormattingOptions(tab_size=4, insert_spaces=True),
        )
    )
    assert [(e.range.start.line, e.new_text) for e in edits] == [(3, "why does agent 2 wait at 8")]
