"""A worker process on this machine, seen from the command: start it, ask it, stop it."""

from __future__ import annotations

import contextlib
import pickle
import subprocess
import sys

from mmapf_ql.errors import InputError
from mmapf_ql.report.worker import Job, Result


class WorkerLost(Exception):
    """The worker died (killed, out of memory) before it answered: ask another one."""


class LocalWorker:
    def __init__(self, job: Job):
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "mmapf_ql.report.worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE
        )
        self.pid = self.proc.pid
        kind, detail = self._exchange(job)
        if kind == "failed":
            self.close()
            raise InputError(detail)

    def _exchange(self, message: object):
        try:
            assert self.proc.stdin is not None and self.proc.stdout is not None
            self.proc.stdin.write(pickle.dumps(message))
            self.proc.stdin.flush()
            return pickle.load(self.proc.stdout)
        except (EOFError, OSError, pickle.UnpicklingError) as exc:
            self.kill()
            raise WorkerLost(f"worker {self.pid} died ({self.proc.poll()}): {exc}") from None

    def answer(self, index: int) -> Result:
        return self._exchange(index)

    def kill(self) -> None:
        """Stop it now (Ctrl-C, a lost worker); its forked child dies with it."""
        self.proc.kill()
        self.proc.wait()
        self._close_pipes()

    def close(self) -> None:
        """End of input: the worker leaves when it has read everything."""
        self._close_pipes()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.kill()

    def _close_pipes(self) -> None:
        for stream in (self.proc.stdin, self.proc.stdout):
            if stream is not None and not stream.closed:
                with contextlib.suppress(OSError):  # a broken pipe: the worker is gone
                    stream.close()
