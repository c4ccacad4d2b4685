"""The report's answers on disk: FILE, one answer record per line (as ``explain --json`` prints
it), and FILE's pictures beside it (``<FILE>.pictures.jsonl``: the query and its SVG).

While the report runs, lines are appended in the order answers arrive, each flushed (a picture
before its record: a record on disk always has its picture), so a killed run leaves every answer
it got; ``--resume`` reads them back (a line cut short by the kill is dropped) and asks only the
rest. At the end both files are rewritten in question order, at once: the same questions give
the same file, however many workers answered them, in whatever order.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from pathlib import Path
from typing import IO, Any

from mmapf_ql.constraints import GROUP_OF
from mmapf_ql.errors import InputError
from mmapf_ql.files import open_append, read_text, write_atomic
from mmapf_ql.report.events import Question
from mmapf_ql.report.worker import Result
from mmapf_ql.vocabulary import Comparison, Outcome

OUTCOMES = tuple(str(o) for o in Outcome)
COMPARISONS = tuple(str(c) for c in Comparison)


def pictures_path(path: Path) -> Path:
    return path.with_name(path.name + ".pictures.jsonl")


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _record_problem(entry: dict) -> str | None:
    """What keeps a resumed line from being an answer record the page can show, or None: the
    fields the page reads, with their types (an error record has its message instead)."""
    if "error" in entry:
        return None if isinstance(entry["error"], str) else "its error is not a message"
    if entry.get("outcome") not in OUTCOMES:
        return f"its outcome is not one of {', '.join(OUTCOMES)}"
    alternative = entry.get("alternative")
    if alternative is not None and (
        not isinstance(alternative, dict) or alternative.get("comparison") not in COMPARISONS
    ):
        return "its alternative has no comparison (better, same or worse)"
    counterfactuals = entry.get("counterfactuals", [])
    if not isinstance(counterfactuals, list) or not all(
        isinstance(c, dict)
        and isinstance(c.get("violations", []), list)
        and all(isinstance(v, dict) and v.get("constraint") in GROUP_OF for v in c.get("violations", []))
        for c in counterfactuals
    ):
        return "its counterfactuals are not lists of violations of known constraints"
    stats = entry.get("stats", {})
    if not isinstance(stats, dict) or not _number(stats.get("seconds", 0.0)):
        return "its stats have no number of seconds"
    if not isinstance(entry.get("explanation", ""), str):
        return "its explanation is not text"
    return None


def _entries(path: Path, what: str) -> list[tuple[int, dict, str]]:
    out: list[tuple[int, dict, str]] = []
    if not os.path.lexists(path):
        return out
    for number, line in enumerate(read_text(path, what).splitlines(), 1):
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue  # cut short by a kill: asked again
        except RecursionError:
            raise InputError("not a report's answer record (nested too deeply)", str(path), number) from None
        if not isinstance(entry, dict) or not isinstance(entry.get("query"), str):
            raise InputError(f"not a report's answer record (no query): {line[:60]}", str(path), number)
        out.append((number, entry, line))
    return out


class AnswerFile:
    def __init__(self, path: Path, questions: tuple[Question, ...], resume: bool):
        self.path, self.questions = path, questions
        self.lines: dict[int, str] = {}
        self.pictures: dict[int, str] = {}
        by_text = {q.text: q.index for q in questions}
        if resume:
            if not os.path.lexists(path):
                raise InputError(f"--resume: {path} does not exist (start without --resume)", str(path))
            for _, entry, _ in _entries(pictures_path(path), "pictures"):
                if entry["query"] in by_text and isinstance(entry.get("svg"), str):
                    self.pictures[by_text[entry["query"]]] = entry["svg"]
            for number, entry, line in _entries(path, "answers"):
                if entry["query"] not in by_text:
                    raise InputError(
                        f"answers a question this report does not ask ({entry['query']}): "
                        "another plan, instance or --agent/--type?",
                        str(path),
                        number,
                    )
                if problem := _record_problem(entry):
                    raise InputError(
                        f"not a report's answer record ({problem}): remove the line to ask its question again",
                        str(path),
                        number,
                    )
                self.lines[by_text[entry["query"]]] = line  # as written: kept, not recomputed
        self.resumed = len(self.lines)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot write {path}: {exc.strerror or exc}", str(path)) from None
        self._records = self._open(path, resume)
        self._svgs = self._open(pictures_path(path), resume)

    @staticmethod
    def _open(path: Path, append: bool) -> IO[str]:
        stream = open_append(path, append)
        if append and stream.tell() and path.read_bytes()[-1:] != b"\n":
            _write(stream, path, "\n")  # after a line cut short
        return stream

    def missing(self) -> list[int]:
        return [q.index for q in self.questions if q.index not in self.lines]

    def add(self, result: Result) -> None:
        if result.svg is not None:
            text = json.dumps({"query": self.questions[result.index].text, "svg": result.svg}) + "\n"
            _write(self._svgs, pictures_path(self.path), text)
            self.pictures[result.index] = result.svg
        _write(self._records, self.path, result.line + "\n")
        self.lines[result.index] = result.line

    def close(self) -> None:
        for stream in (self._records, self._svgs):
            with contextlib.suppress(OSError):  # what did not fit the disk was reported when it was written
                stream.close()

    def finish(self) -> None:
        """Both files in question order, each replaced at once."""
        self.close()
        done = [q for q in self.questions if q.index in self.lines]
        write_atomic(self.path, "".join(self.lines[q.index] + "\n" for q in done))
        write_atomic(
            pictures_path(self.path),
            "".join(
                json.dumps({"query": q.text, "svg": self.pictures[q.index]}) + "\n"
                for q in done
                if q.index in self.pictures
            ),
        )


def _write(stream: IO[str], path: Path, text: str) -> None:
    """Append and flush, or an InputError (a full disk: ENOSPC) instead of a traceback."""
    try:
        stream.write(text)
        stream.flush()
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}", str(path)) from None
