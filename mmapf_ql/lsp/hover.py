"""textDocument/hover: a question's explanation, or a summary of a loaded instance."""

from __future__ import annotations

from lsprotocol import types

from mmapf_ql.errors import InputError
from mmapf_ql.lsp.markdown import answer_markdown, instance_markdown
from mmapf_ql.lsp.pictures import Pictures
from mmapf_ql.lsp.ranges import span_range
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.query import Load, Query, print_query


def _markdown(value: str, rng: types.Range) -> types.Hover:
    return types.Hover(contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=value), range=rng)


def register(server: MmqServer, pictures: Pictures) -> None:
    @server.feature(types.TEXT_DOCUMENT_HOVER)
    async def hover(ls: MmqServer, params: types.HoverParams) -> types.Hover | None:
        doc = ls.document(params.text_document.uri)
        line = params.position.line + 1
        entry = doc.entry_at(line)
        if entry is None or entry.statement is None:
            return None
        st = entry.statement
        rng = span_range(st.span, line)
        if isinstance(st, Load):
            try:
                return _markdown(instance_markdown(doc.instance_of(doc.base / st.path)), rng)
            except InputError as exc:
                return _markdown(f"**cannot load**: {exc.message}", rng)
        if not isinstance(st, Query):
            return None
        step = await ls.in_solver(
            doc, lambda: doc.evaluate(line), f"Explaining: {print_query(st)}", params.work_done_token
        )
        if step is None or step.output is None:
            return None
        if step.output.error is not None:
            return _markdown(f"**error**: {step.output.error.message}", rng)
        answer = step.output.answer
        if answer is None or step.session is None:
            return None
        ls.answered()
        text = answer_markdown(answer)
        if pictures.in_hovers:
            text += "\n\n" + pictures.markdown(step.session.instance, answer)
        return _markdown(text, rng)
