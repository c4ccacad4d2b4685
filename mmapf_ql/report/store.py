"""The report's answers on disk: FILE, one answer record per line (as ``explain --json`` prints
it), and FILE's pictures beside it (``<FILE>.pictures.jsonl``: the query and its SVG).

While the report runs, lines are appended in the order answers arrive, each flushed (a picture
before its record: a record on disk always has its picture), so a killed run leaves every answer
it got; ``--resume`` reads them back (a line cut short by the kill is dropped) and asks only the
rest. At the end both files are rewritten in question order, at once: the same questions give
the same file, however many workers answered them, in whatever order.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO

from mmapf_ql.errors import InputError
from mmapf_ql.files import read_text, write_atomic
from mmapf_ql.report.events import Question
from mmapf_ql.report.worker import Result


def pictures_path(path: Path) -> Path:
    return path.with_name(path.name + ".pictures.jsonl")


def _entries(path: Path, what: str) -> list[tuple[int, dict, str]]:
    out: list[tuple[int, dict, str]] = []
    if not path.exists():
        return out
    for number, line in enumerate(read_text(path, what).splitlines(), 1):
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue  # cut short by a kill: asked again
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
            if not path.exists():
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
                self.lines[by_text[entry["query"]]] = line  # as written: kept, not recomputed
        self.resumed = len(self.lines)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._records = self._open(path, resume)
        self._svgs = self._open(pictures_path(path), resume)

    @staticmethod
    def _open(path: Path, append: bool) -> IO[str]:
        try:
            stream = path.open("a" if append else "w", encoding="utf-8")
        except OSError as exc:
            raise InputError(f"cannot write {path}: {exc.strerror or exc}", str(path)) from None
        if append and stream.tell() and path.read_bytes()[-1:] != b"\n":
            stream.write("\n")  # after a line cut short
        return stream

    def missing(self) -> list[int]:
        return [q.index for q in self.questions if q.index not in self.lines]

    def add(self, result: Result) -> None:
        if result.svg is not None:
            self._svgs.write(json.dumps({"query": self.questions[result.index].text, "svg": result.svg}) + "\n")
            self._svgs.flush()
            self.pictures[result.index] = result.svg
        self._records.write(result.line + "\n")
        self._records.flush()
        self.lines[result.index] = result.line

    def close(self) -> None:
        self._records.close()
        self._svgs.close()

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
