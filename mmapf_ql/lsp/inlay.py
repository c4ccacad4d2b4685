"""textDocument/inlayHint: after each question whose answer is known, its outcome
("→ alternative, same", "→ necessary: collision at 7 at step 1"). A hint never starts a solve;
the server asks the client to refresh them when an answer arrives (MmqServer.answered)."""

from __future__ import annotations

from lsprotocol import types

from mmapf_ql.engine.answer import Answer
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.model import Violation
from mmapf_ql.query import Query


def short_violation(v: Violation) -> str:
    where = f" at {v.location}" if v.location is not None else ""
    when = f" at step {v.time}" if v.time is not None else ""
    return f"{v.constraint}{where}{when}"


def hint_label(answer: Answer) -> str:
    if answer.changes:  # "→ changes, better: 6 free, 11 free"
        changes = ", ".join(c["text"].removeprefix("what if ").removeprefix("there were ") for c in answer.changes)
        comparison = f", {answer.alternative.comparison}" if answer.alternative else ""
        return f"→ {answer.outcome}{comparison}: {changes.replace(' were ', ' ')}"
    if answer.alternative is not None:
        return f"→ {answer.outcome}, {answer.alternative.comparison}"
    first = next((c.violations[0] for c in answer.counterfactuals if c.violations), None)
    return f"→ {answer.outcome}" + (f": {short_violation(first)}" if first is not None else "")


def register(server: MmqServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_INLAY_HINT, types.InlayHintOptions(resolve_provider=False))
    async def inlay_hints(ls: MmqServer, params: types.InlayHintParams) -> list[types.InlayHint]:
        doc = ls.document(params.text_document.uri)
        first, last = params.range.start.line + 1, params.range.end.line + 1
        known: dict[int, Answer] = await ls.if_idle(doc, doc.known_answers, {})
        hints = []
        for entry in doc.lines:
            answer = known.get(entry.line)
            st = entry.statement
            if answer is None or not isinstance(st, Query) or st.span is None or not first <= entry.line <= last:
                continue
            hints.append(
                types.InlayHint(
                    position=types.Position(entry.line - 1, st.span.end_column - 1),
                    label=hint_label(answer),
                    padding_left=True,
                )
            )
        return hints
