"""textDocument/completion: the words that can follow at the cursor, from the parser's expected
tokens, the options of ``set`` lines, and the agent ids and places of the instance loaded above
the cursor."""

from __future__ import annotations

import re
from collections.abc import Iterable

from lsprotocol import types

from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.query.ast import CONSTRAINT_NAMES, OPTIONS
from mmapf_ql.query.parser import PATTERN_WORDS, expected_after, line_parser

_AFTER_AGENT = {"agent", "robot"}
_AFTER_PLACE = {"at", "visit", "visiting", "through", "from", "to", "cell", "location", "vertex", "station"}
MAX_PLACES = 500


def keywords(terminals: Iterable[str]) -> list[str]:
    words: list[str] = []
    for name in terminals:
        if name in PATTERN_WORDS:
            words += PATTERN_WORDS[name]
            continue
        if name.startswith("__ANON") or name == "$END":
            words += ["?"] if name != "$END" else []
            continue
        pattern = line_parser().get_terminal(name).pattern
        if pattern.type == "str":
            words.append(pattern.value)
    return sorted(set(words))


def settings(words: list[str]) -> list[types.CompletionItem]:
    """After ``set``: the option names; after ``set OPTION`` (and its constraint): its values when
    they are words. The parser's OPTION token is a pattern, so it cannot list them itself."""
    if len(words) == 1:
        return [
            types.CompletionItem(label=name, kind=types.CompletionItemKind.Property, detail=about)
            for name, (_, _, about) in OPTIONS.items()
        ]
    needs_target, kind, _ = OPTIONS.get(words[1].lower(), (False, None, ""))
    if needs_target and len(words) == 2:
        return [types.CompletionItem(label=c, kind=types.CompletionItemKind.EnumMember) for c in CONSTRAINT_NAMES]
    if isinstance(kind, tuple) and len(words) == 2 + needs_target:
        return [types.CompletionItem(label=v, kind=types.CompletionItemKind.EnumMember) for v in kind]
    if kind == "seconds" and len(words) == 2:
        return [types.CompletionItem(label="none", kind=types.CompletionItemKind.EnumMember)]
    return []


def items_at(doc: Document, line: int, text: str) -> list[types.CompletionItem]:
    found = re.search(r"[\w'-]*$", text)
    partial = found.group() if found else ""
    prefix = text[: len(text) - len(partial)]
    terminals = expected_after(prefix)
    items = [types.CompletionItem(label=w, kind=types.CompletionItemKind.Keyword) for w in keywords(terminals)]
    words = prefix.split()
    if "OPTION" in terminals and words and words[0].lower() == "set":
        items += settings(words)
    if terminals & {"INT", "CONST"}:
        previous = prefix.split()[-1].lower() if prefix.split() else ""
        instance = doc.instance_at(line)
        if instance is not None and previous in _AFTER_AGENT:
            items += [
                types.CompletionItem(
                    label=str(a.id),
                    kind=types.CompletionItemKind.Variable,
                    detail=f"agent {a.id}: {a.start} → {a.goal}",
                )
                for a in instance.agents
            ]
        elif instance is not None and previous in _AFTER_PLACE:
            items += [
                types.CompletionItem(label=str(v), kind=types.CompletionItemKind.Constant)
                for v in instance.vertices[:MAX_PLACES]
            ]
    return [item for item in items if item.label.lower().startswith(partial.lower())]


def register(server: MmqServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_COMPLETION, types.CompletionOptions(trigger_characters=[" "]))
    def completion(ls: MmqServer, params: types.CompletionParams) -> types.CompletionList:
        doc = ls.document(params.text_document.uri)
        lines = doc.text.splitlines()
        row = params.position.line
        text = lines[row][: params.position.character] if row < len(lines) else ""
        return types.CompletionList(is_incomplete=False, items=items_at(doc, row + 1, text))
