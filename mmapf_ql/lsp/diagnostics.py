"""textDocument/publishDiagnostics for the scripts, as they are opened, edited and saved.

Syntax errors and names the loaded instance lacks are published at once, with the document's
version and, where one is known, a quick fix in their ``data``; hints that a question does not
describe the current plan follow when the plan is known (computed off the loop). Errors in the
instance and plan files a script reads go to those files (instance_files).
"""

from __future__ import annotations

import asyncio
import logging
from dataclasses import dataclass, field
from pathlib import Path

from lsprotocol import types

from mmapf_ql.engine.applies import does_not_apply
from mmapf_ql.errors import InputError
from mmapf_ql.files import checked_path, is_file
from mmapf_ql.formats.plans import load_plan
from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.fixes import Fix, as_data, name_fixes, syntax_fix
from mmapf_ql.lsp.instance_files import InstanceFiles
from mmapf_ql.lsp.preparation import Preparation
from mmapf_ql.lsp.ranges import line_range, span_range
from mmapf_ql.lsp.server import MmqServer
from mmapf_ql.lsp.sync import Feature
from mmapf_ql.model import Instance
from mmapf_ql.query import Assume, Load, Query, UsePlan
from mmapf_ql.query.names import names_in
from mmapf_ql.query.parser import ScriptLine
from mmapf_ql.query.semantic import problems
from mmapf_ql.vocabulary import QueryId

log = logging.getLogger("mmapf_ql.lsp")
DEBOUNCE_SECONDS = 0.3
SOURCE = "mmapf-ql"


def _diagnostic(
    rng: types.Range,
    message: str,
    severity: types.DiagnosticSeverity = types.DiagnosticSeverity.Error,
    fixes: list[Fix] | None = None,
) -> types.Diagnostic:
    return types.Diagnostic(range=rng, message=message, severity=severity, source=SOURCE, data=as_data(fixes or []))


@dataclass
class Checked:
    """What a script's static check found: its own diagnostics, and for every instance or plan
    file it reads, that file's error (None: the file is fine)."""

    diagnostics: list[types.Diagnostic] = field(default_factory=list)
    files: dict[Path, InputError | None] = field(default_factory=dict)


def _syntax(entry: ScriptLine) -> types.Diagnostic:
    err = entry.error
    assert err is not None
    rest = entry.text[err.column - 1 :].split() if err.column else []
    column = err.column or 1
    rng = line_range(entry.line, column, column + max(1, len(rest[0]) if rest else 1))
    fixes = [syntax_fix(entry.line, entry.text, err.suggestion)] if err.suggestion else []
    return _diagnostic(rng, err.message, fixes=fixes)


def _query_problems(entry: ScriptLine, query: Query, instance: Instance) -> list[types.Diagnostic]:
    """A problem with a name is marked on that name, with its near names as fixes."""
    found = problems(query, instance)
    refs = {ref.field: ref for ref in names_in(entry.text)} if found else {}
    out = []
    for problem in found:
        ref = refs.get(problem.field) if problem.field else None
        if ref is None:
            out.append(_diagnostic(span_range(query.span, entry.line), problem.message))
        else:
            out.append(
                _diagnostic(
                    line_range(entry.line, ref.column, ref.end_column),
                    problem.message,
                    fixes=name_fixes(entry.line, ref, problem.suggestions),
                )
            )
    return out


def static_diagnostics(doc: Document) -> Checked:
    """Everything that needs no solving: syntax, files, names."""
    found = Checked()
    if doc.refused is not None:
        found.diagnostics.append(_diagnostic(line_range(1), doc.refused))
        return found
    instance = None
    for entry in doc.lines:
        if entry.error is not None:
            found.diagnostics.append(_syntax(entry))
            continue
        st = entry.statement
        if isinstance(st, (Load, UsePlan)):
            path = doc.base / st.path
            try:
                path = checked_path(path, "instance file" if isinstance(st, Load) else "plan file").resolve()
                if isinstance(st, Load):
                    instance = None
                    instance = doc.instance_of(path)
                elif instance is not None:
                    load_plan(path, instance)
                found.files.setdefault(path, None)
            except InputError as exc:
                where = Path(exc.file) if exc.file else path
                if is_file(where):  # a missing file has no URI to publish on: the script line says it
                    found.files[where.resolve()] = exc
                found.diagnostics.append(_diagnostic(span_range(st.span, entry.line), exc.brief()))
            continue
        query = st if isinstance(st, Query) else st.query if isinstance(st, Assume) else None
        if query is not None:
            if instance is None:
                found.diagnostics.append(
                    _diagnostic(
                        span_range(query.span, entry.line),
                        'no instance loaded: add a line load "warehouse.toml" above',
                        types.DiagnosticSeverity.Warning,
                    )
                )
                continue
            found.diagnostics += _query_problems(entry, query, instance)
    return found


def plan_hints(doc: Document) -> list[types.Diagnostic]:
    """Hints for questions that do not describe the plan they are asked about, where that plan is
    known without solving (given, or solved already: by a question, or by the idle preparation,
    after which the diagnostics are published again). Opening or editing a script never solves."""
    hints = []
    for step in doc.replay(solve=False):
        st = step.entry.statement
        if not isinstance(st, Query) or st.type == QueryId.QU or step.session is None:
            continue
        plan = step.output.answer.current if step.output and step.output.answer else step.session.known_plan()
        if plan is not None and (note := does_not_apply(st, plan)):
            hints.append(_diagnostic(span_range(st.span, step.entry.line), note, types.DiagnosticSeverity.Hint))
    return hints


class Diagnostics(Feature):
    """Publishes a script's diagnostics when it is opened, saved, or has not changed for
    ``DEBOUNCE_SECONDS``, hands the files it reads to the instance-file checks, and after a pass
    without errors has the document prepared."""

    def __init__(self, server: MmqServer, files: InstanceFiles, preparation: Preparation):
        self.server, self.files, self.preparation = server, files, preparation
        self._debounce: dict[str, asyncio.TimerHandle] = {}
        self._republishing: set[asyncio.Future] = set()
        preparation.on_prepared.append(self._republish)

    def _send(self, doc: Document, diagnostics: list[types.Diagnostic]) -> None:
        self.server.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=doc.uri, diagnostics=diagnostics, version=doc.version)
        )

    async def publish(self, uri: str) -> None:
        doc = self.server.documents.get(uri)
        if doc is None:
            return
        text = doc.text
        checked = static_diagnostics(doc)
        found = checked.diagnostics
        self._send(doc, found)
        self.files.publish(uri, checked.files)
        if any(d.severity == types.DiagnosticSeverity.Error for d in found):
            return
        try:  # no solving, and never queued behind a solve: a busy document gets its hints later
            none: list[types.Diagnostic] = []
            hints = await self.server.if_idle(doc, lambda: plan_hints(doc), none)
        except Exception:  # hints are a nicety; a failure is logged, the diagnostics stand
            log.exception("computing plan hints failed")
            return
        if hints and self.server.documents.get(uri) is doc and doc.text == text:  # not edited meanwhile
            self._send(doc, found + hints)
        self.preparation.prepare(doc)

    def _republish(self, uri: str) -> None:
        """The preparation made a current plan known: the plan hints can be given now."""
        task = asyncio.ensure_future(self.publish(uri))
        self._republishing.add(task)  # held until done: a task nobody holds may be collected
        task.add_done_callback(self._republishing.discard)

    async def on_open(self, uri: str) -> None:
        await self.publish(uri)

    def on_change(self, uri: str) -> None:
        """One pass, ``DEBOUNCE_SECONDS`` after the last change."""
        loop = asyncio.get_running_loop()
        if (pending := self._debounce.pop(uri, None)) is not None:
            pending.cancel()
        self._debounce[uri] = loop.call_later(DEBOUNCE_SECONDS, lambda: asyncio.ensure_future(self.publish(uri)))

    async def on_save(self, uri: str) -> None:
        await self.publish(uri)

    async def on_files_changed(self) -> None:
        """Every open script again: a file one of them reads may have changed."""
        for uri in list(self.server.documents):
            if not uri.startswith("mmapf-scratch:"):
                await self.publish(uri)

    def on_close(self, uri: str) -> None:
        self.server.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))
