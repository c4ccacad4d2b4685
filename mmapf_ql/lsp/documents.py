"""An open script and the session state it builds, line by line.

Evaluating a document replays its statements in order through the script runner. Sessions (one
per instance a document loads) and their groundings and answers are kept between replays, so
replaying the lines before a hovered question costs no new solving.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mmapf_ql.engine.answer import Answer
from mmapf_ql.engine.context import Cancelled
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.script import Output, ScriptRunner
from mmapf_ql.engine.session import Session
from mmapf_ql.errors import InputError
from mmapf_ql.files import checked_path
from mmapf_ql.formats import read_instance
from mmapf_ql.formats.definitions import InstanceSource
from mmapf_ql.model import Instance, Plan
from mmapf_ql.query import Assume, Load, Query, Show, parse_script
from mmapf_ql.query.parser import ScriptLine, script_too_long
from mmapf_ql.solver import ProgramPool, Progress, SolveResult

MAX_DOCUMENT_CHARS = 1 << 20
"""Scripts are questions, one per line: a megabyte is tens of thousands of them. A larger
document gets one diagnostic and no features, instead of a server busy parsing it."""


def _stamps(files: tuple[str, ...]) -> tuple[float, ...]:
    try:
        return tuple(Path(f).stat().st_mtime for f in files)
    except (OSError, ValueError):
        return ()


@dataclass
class Step:
    entry: ScriptLine
    output: Output | None  # None: not evaluated (it would need solving)
    session: Session | None  # the session after the line ran


class Document:
    def __init__(self, uri: str, path: Path | None, text: str, pool: ProgramPool, version: int | None = None):
        self.uri, self.path, self.pool = uri, path, pool
        self.base = path.parent if path else Path.cwd()
        self.lock = threading.RLock()  # one evaluation of a document at a time
        self._instances: dict[Path, tuple[tuple[float, ...], InstanceSource]] = {}  # with its files' mtimes
        self._sessions: dict[Path, Session] = {}
        self.progress: Progress | None = None
        self.operation: Any = None  # the lsp.server.Operation holding the lock (a request, the preparation)
        self._stopped = False  # interrupted: the operation under way stops at its next line or solve
        self.update(text, version)

    def update(self, text: str, version: int | None = None) -> None:
        """Keep the text; it is parsed when a feature first needs it, so that a burst of edits
        costs one parse, not one per keystroke."""
        self.text, self.version = text, version
        self._lines: list[ScriptLine] | None = None

    @property
    def too_large(self) -> bool:
        return self.refused is not None

    @property
    def refused(self) -> str | None:
        """Why the server does not read this script (a diagnostic says it), or None."""
        if len(self.text) > MAX_DOCUMENT_CHARS:
            return (
                f"the script is {len(self.text) >> 20} MB; the server reads scripts "
                f"of up to {MAX_DOCUMENT_CHARS >> 20} MB (split it, or run it with mmapf-ql run)"
            )
        return script_too_long(self.text)

    @property
    def lines(self) -> list[ScriptLine]:
        lines = self._lines
        if lines is None:
            lines = [] if self.too_large else parse_script(self.text, str(self.path) if self.path else self.uri)
            self._lines = lines
        return lines

    # ---- sessions ------------------------------------------------------------------------
    def instance_of(self, path: Path) -> Instance:
        return self.source_of(path).instance

    def source_of(self, path: Path) -> InstanceSource:
        """The instance in a file and where it defines its names, read again only when one of its
        files changed (a benchmark floor's TOML names a map and a scenario)."""
        path = checked_path(path, "instance file").resolve()
        known = self._instances.get(path)
        if known is None or known[0] != _stamps(known[1].definitions.files):
            source = read_instance(path)
            known = self._instances[path] = (_stamps(source.definitions.files), source)
        return known[1]

    def open_session(self, path: Path, options: SessionOptions) -> Session:
        instance = self.instance_of(path)
        session = self._sessions.get(path.resolve())
        if session is not None and session.base is instance:  # what-if changes are undone by the restart
            session.restart(options)
        else:
            session = self._sessions[path.resolve()] = Session(instance, options=options, pool=self.pool)
        session.progress = self._report
        if self._stopped:  # interrupted while the instance was read: before any solve
            session.interrupt()
        return session

    def _report(self, models, cost, elapsed) -> None:
        if self.progress is not None:
            self.progress(models, cost, elapsed)

    def interrupt(self) -> None:
        """Stop the operation under way (a request, the preparation): its running solve and
        everything after it, at the next line, solve or grounding it waits for (Cancelled)."""
        self._stopped = True
        for session in list(self._sessions.values()):
            session.interrupt()

    def resume(self) -> None:
        """Clear an interruption: the next operation starts (under the document's lock)."""
        self._stopped = False
        for session in list(self._sessions.values()):
            session.resume()

    @property
    def stopped(self) -> bool:
        return self._stopped

    # ---- evaluation ----------------------------------------------------------------------
    def replay(self, upto: int | None = None, solve: bool = True) -> Iterator[Step]:
        """Run the statements up to line ``upto`` (1-based, inclusive). Without ``solve``, stop
        before the first question or assumption whose answer is not known yet, and before a
        ``show`` (it may need the current plan solved)."""
        runner = ScriptRunner(self.base, open_session=self.open_session, file=str(self.path) if self.path else self.uri)
        for entry in self.lines:
            if upto is not None and entry.line > upto:
                return
            if self._stopped:
                raise Cancelled()
            st = entry.statement
            if not solve and isinstance(st, (Query, Assume, Show)):
                query = st if isinstance(st, Query) else None
                if (
                    runner.session is None
                    or query is None
                    or runner.session.cached(query, _foil(runner, query)) is None
                ):
                    yield Step(entry, None, runner.session)
                    return
            out = runner.run_line(entry)
            yield Step(entry, out, runner.session)

    def evaluate(self, line: int, solve: bool = True) -> Step | None:
        """The step of the statement on ``line`` after replaying everything before it."""
        last = None
        for step in self.replay(line, solve):
            last = step
        return last if last is not None and last.entry.line == line else None

    def prepare(self) -> tuple[SolveResult, bool] | None:
        """Π's optimum for the first question not answered yet (``Session.prepare``), solved while
        the server is idle, and whether that made the current plan known (the plan hints need
        it); None where there is nothing to solve. Its errors are the question's to report; any
        request stops it (Cancelled, ``MmqServer.in_solver``)."""
        last = None
        for step in self.replay(solve=False):
            last = step
        if last is None or last.output is not None or last.session is None:
            return None
        known = last.session.plan_known
        try:
            return last.session.prepare(), not known
        except InputError:
            return None

    def known_answers(self) -> dict[int, Answer]:
        """The answers already known, by line, without solving (lenses and inlay hints show them)."""
        return {
            s.entry.line: s.output.answer
            for s in self.replay(solve=False)
            if s.output is not None and s.output.answer is not None
        }

    def instance_at(self, line: int) -> Instance | None:
        """The instance loaded before ``line``, without solving anything."""
        source = self.source_at(line)
        return source.instance if source is not None else None

    def source_at(self, line: int) -> InstanceSource | None:
        current: InstanceSource | None = None
        for entry in self.lines:
            if entry.line >= line:
                break
            if isinstance(entry.statement, Load):
                try:
                    current = self.source_of(self.base / entry.statement.path)
                except InputError:
                    current = None
        return current

    def entry_at(self, line: int) -> ScriptLine | None:
        for entry in self.lines:
            if entry.line == line:
                return entry
        return None


def _foil(runner: ScriptRunner, query: Query) -> Plan | None:
    """A QF1 line's foil plan, to find its answer; None where it cannot be read (the line's
    error, when it is run)."""
    try:
        return runner.foil(query)
    except InputError:
        return None
