"""A report worker process (``python -m mmapf_ql.report.worker``): one warm session for one
instance and plan, answering question numbers read from stdin, results written to stdout.

Every question is answered in a child forked from the warm session, so it starts from the same
solver state as every other question: a clingo ``Control`` that has solved before searches
differently (other plans among equally good ones, other ties), and answers would depend on which
questions a worker happened to get. Forked, they depend on nothing but the question, and nothing
a question does (its kept constraint, its learnt clauses) reaches the next one. The warm session
has Π's optimum and the groundings the questions need: forking costs milliseconds, grounding a
program again costs tenths of a second.

Messages are pickles: first the Job, then question indices; the replies are ("ready", pid) (or
("failed", message) when the warm-up itself is refused), then one Result per index.
"""

from __future__ import annotations

import ctypes
import json
import os
import pickle
import signal
import sys
import traceback
from dataclasses import dataclass
from typing import BinaryIO

from mmapf_ql.engine import Session, SessionOptions
from mmapf_ql.errors import InputError
from mmapf_ql.model import Instance, Plan
from mmapf_ql.query.ast import Query
from mmapf_ql.query.printer import print_query
from mmapf_ql.solver import ProgramPool


@dataclass(frozen=True)
class Job:
    """What every worker needs, shipped to it once."""

    instance: Instance
    plan: Plan
    options: SessionOptions  # keep=False: no question leaves state for the next
    questions: tuple[Query, ...]
    pictures: bool = True
    foils: tuple[Plan | None, ...] = ()  # a foil plan per question (QF1, report --script), None for the others


@dataclass(frozen=True)
class Result:
    index: int
    line: str  # the answer record as `explain --json` prints it, or an error record
    svg: str | None = None
    worker: int = 0  # the pid of the worker that answered


def error_line(query: Query, message: str) -> str:
    return json.dumps({"query": print_query(query), "type": query.type, "error": message})


class Answerer:
    def __init__(self, job: Job):
        self.job = job
        pool = ProgramPool()
        # Π's optimum, once: every Π_h costs at least that much (the engine's floor), and the pool
        # shares it with the session below. Then the programs the questions need where the
        # horizon program answers (the optimum grounded it): the relaxed ones, and the one that
        # looks for plans at the floor. Bounded programs are per question.
        Session(job.instance, options=job.options, pool=pool).current_plan()
        self.session = Session(job.instance, job.plan, job.options, pool=pool)
        hard = job.options.key()
        if any(program.key == hard for program in pool.programs(job.instance)):
            relevant = sorted({tuple(sorted(q.kind.relevant)) for q in job.questions})
            self.session.ground([frozenset(r) for r in relevant])

    def answer(self, index: int) -> Result:
        """The question's answer, from a child forked off the warm session."""
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: answer, write, leave without running the parent's cleanup
            code = 0
            try:
                die_with_parent()
                os.close(read)
                with os.fdopen(write, "wb") as out:
                    out.write(pickle.dumps(self._answer(index)))
            except KeyboardInterrupt:  # Ctrl-C reaches the whole process group: the parent reports it
                code = 130
            except BaseException:  # a bug: its traceback on stderr, an error record for the question
                traceback.print_exc()
                code = 1
            finally:
                os._exit(code)
        os.close(write)
        with os.fdopen(read, "rb") as stream:
            data = stream.read()
        _, status = os.waitpid(pid, 0)
        if not data:
            why = f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status) else f"exit {os.WEXITSTATUS(status)}"
            return Result(
                index,
                error_line(self.job.questions[index], f"the process answering it died ({why})"),
                worker=os.getpid(),
            )
        return pickle.loads(data)

    def _answer(self, index: int) -> Result:
        query = self.job.questions[index]
        foil = self.job.foils[index] if index < len(self.job.foils) else None
        try:
            answer = self.session.explain(query, foil=foil)
        except InputError as exc:
            return Result(index, error_line(query, exc.message), worker=os.getppid())
        svg = None
        if self.job.pictures:
            from mmapf_ql.picture import answer_svg

            svg = answer_svg(self.job.instance, answer).svg
        return Result(index, json.dumps(answer.to_json()), svg, os.getppid())


def die_with_parent() -> None:
    """Linux: be killed when the process that started this one dies, so that a SIGKILL of the
    command (or of a Ray actor) leaves no worker behind. Elsewhere a no-op."""
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _send(out: BinaryIO, message: object) -> None:
    out.write(pickle.dumps(message))
    out.flush()


def main() -> None:
    protocol = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # a stray print must not corrupt the replies
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the command's to handle: it stops us
    die_with_parent()
    inbox = sys.stdin.buffer
    job = pickle.load(inbox)
    try:
        answerer = Answerer(job)
    except InputError as exc:
        _send(protocol, ("failed", str(exc)))
        return
    _send(protocol, ("ready", os.getpid()))
    while True:
        try:
            index = pickle.load(inbox)
        except EOFError:
            return
        _send(protocol, answerer.answer(index))


if __name__ == "__main__":  # run as the module itself, so that its pickles name mmapf_ql.report.worker
    from mmapf_ql.report.worker import main as run_worker

    run_worker()
