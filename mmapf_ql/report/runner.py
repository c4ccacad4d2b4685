"""Answer a report's questions on N workers (local processes or Ray actors), each answer handed
to ``deliver`` in the command's thread as it arrives.

One thread per worker takes the next question, asks its worker and queues the result. A worker
that dies is replaced and its question asked again, up to ``MAX_ATTEMPTS`` times (then the
question gets an error record): every question gets exactly one result. Ctrl-C kills every
worker; what was delivered stays delivered.
"""

from __future__ import annotations

import os
import queue
import threading
from collections import Counter, deque
from collections.abc import Callable, Sequence
from typing import Protocol

from mmapf_ql.report.local import LocalWorker, WorkerLost
from mmapf_ql.report.worker import Job, Result, error_line

MAX_ATTEMPTS = 3


class Worker(Protocol):
    def answer(self, index: int) -> Result: ...
    def kill(self) -> None: ...
    def close(self) -> None: ...


class _Work:
    """The questions not yet taken, and who holds which worker (for Ctrl-C)."""

    def __init__(self, todo: Sequence[int]):
        self.todo = deque(todo)
        self.attempts: Counter[int] = Counter()
        self.live: set[Worker] = set()
        self.lock = threading.Lock()
        self.stop = threading.Event()

    def take(self) -> int | None:
        with self.lock:
            return None if self.stop.is_set() or not self.todo else self.todo.popleft()

    def retry(self, index: int) -> bool:
        """Put a lost question back first in line; False when it has been lost too often."""
        with self.lock:
            self.attempts[index] += 1
            if self.attempts[index] >= MAX_ATTEMPTS:
                return False
            self.todo.appendleft(index)
            return True


def answer_all(
    todo: Sequence[int],
    start: Callable[[], Worker],
    workers: int,
    deliver: Callable[[Result], None],
    describe: Callable[[int, str], str],
) -> None:
    """``start`` makes a warm worker; ``describe(index, message)`` the error record of a question
    no worker survived. Raises what a worker's start raised (a refused warm-up), and
    KeyboardInterrupt after stopping every worker."""
    work = _Work(todo)
    results: queue.Queue[Result | BaseException] = queue.Queue()
    threads = [
        threading.Thread(target=_slot, args=(work, start, results, describe), daemon=True)
        for _ in range(max(1, min(workers, len(todo))))
    ]
    for thread in threads:
        thread.start()
    delivered = 0
    try:
        while delivered < len(todo):
            try:
                item = results.get(timeout=0.2)
            except queue.Empty:
                if not any(t.is_alive() for t in threads) and results.empty():
                    raise RuntimeError("every worker stopped before the questions were answered") from None
                continue
            if isinstance(item, BaseException):
                raise item
            deliver(item)
            delivered += 1
    except BaseException:
        work.stop.set()
        with work.lock:
            doomed = list(work.live)
        for worker in doomed:
            worker.kill()
        raise
    finally:
        work.stop.set()
        for thread in threads:
            thread.join()


def run_job(
    job: Job, todo: Sequence[int], workers: int | None, ray: str | None, deliver: Callable[[Result], None]
) -> None:
    """``todo`` of the job's questions on local worker processes (default: one per core), or on
    Ray actors at ``ray`` (an address, ``auto``, or ``local``; default: one per CPU of the cluster)."""

    def describe(index: int, message: str) -> str:
        return error_line(job.questions[index], message)

    if ray:
        from mmapf_ql.report.cluster import Cluster

        with Cluster(ray, workers) as cluster:
            answer_all(todo, cluster.starter(job), workers or cluster.size(), deliver, describe)
    else:
        answer_all(todo, lambda: LocalWorker(job), workers or os.cpu_count() or 1, deliver, describe)


def _slot(work: _Work, start: Callable[[], Worker], results: queue.Queue, describe) -> None:
    worker: Worker | None = None
    try:
        while (index := work.take()) is not None:
            try:
                if worker is None:
                    worker = start()
                    with work.lock:
                        work.live.add(worker)
                    if work.stop.is_set():
                        return
                results.put(worker.answer(index))
            except WorkerLost as lost:
                if worker is not None:
                    with work.lock:
                        work.live.discard(worker)
                    worker = None
                if work.stop.is_set():
                    return
                if not work.retry(index):
                    results.put(Result(index, describe(index, f"no worker survived it ({lost})")))
    except BaseException as exc:  # a refused warm-up, a bug: the command reports it
        results.put(exc)
    finally:
        if worker is not None:
            with work.lock:
                work.live.discard(worker)
            if work.stop.is_set():
                worker.kill()
            else:
                worker.close()
