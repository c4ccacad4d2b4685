"""textDocument/codeLens and the mmapf-ql.explain command end to end."""

from __future__ import annotations

import pytest
from lsprotocol import types
from pytest_lsp import LanguageClient

from lsp_helpers import SCENARIO, eventually, open_doc, plain


@pytest.mark.asyncio
async def test_code_lens_and_explain_command(client: LanguageClient):
    uri = open_doc(client, SCENARIO)
    lenses = await client.text_document_code_lens_async(
        types.CodeLensParams(text_document=types.TextDocumentIdentifier(uri=uri))
    )
    assert [lens.range.start.line for lens in lenses] == [3, 4, 5]
    assert lenses[0].command.command == "mmapf-ql.explain"
    record = plain(
        await client.workspace_execute_command_async(
            types.ExecuteCommandParams(command="mmapf-ql.explain", arguments=[uri, 3])
        )
    )
    assert record["outcome"] == "alternative" and record["type"] == "QW1"
    await eventually(
        lambda: client.text_document_code_lens_async(
            types.CodeLensParams(text_document=types.TextDocumentIdentifier(uri=uri))
        ),
        lambda lenses: lenses[0].command.title.startswith("alternative (same)"),
    )
