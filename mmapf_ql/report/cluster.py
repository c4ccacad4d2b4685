"""The report's workers as Ray actors: each actor runs a worker process (report/worker.py) on
its node, warm for the job, which Ray ships once (``ray.put``) to every node that hosts one.

The actor does not fork itself (a Ray worker has many threads); its worker process does. Ray
does not restart a dead actor here: the runner replaces it and asks its question again.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from mmapf_ql.errors import InputError
from mmapf_ql.report.local import LocalWorker, WorkerLost
from mmapf_ql.report.worker import Job, Result

INSTALL = "pip install 'mmapf-ql[cluster]'"


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise InputError(f"--ray needs Ray, which is not installed: {INSTALL}") from None
    return ray


class _Host:
    """The actor's body: a local worker process, and its answers relayed."""

    def __init__(self, job: Job):
        self.worker: LocalWorker | None = None
        self.refused = ""
        try:
            self.worker = LocalWorker(job)
        except InputError as exc:
            self.refused = str(exc)

    def ready(self) -> tuple[str, int | str]:
        return ("failed", self.refused) if self.worker is None else ("ready", self.worker.pid)

    def answer(self, index: int) -> Result:
        assert self.worker is not None
        return self.worker.answer(index)


class RayWorker:
    def __init__(self, host: Any, job_ref: Any):
        self.ray = _ray()
        self.actor = host.remote(job_ref)
        kind, detail = self._get(self.actor.ready.remote())
        if kind == "failed":
            self.kill()
            raise InputError(str(detail))
        self.pid = detail

    def _get(self, ref: Any) -> Any:
        try:
            return self.ray.get(ref)
        except self.ray.exceptions.RayError as exc:
            self.kill()
            raise WorkerLost(f"actor lost: {exc}") from None

    def answer(self, index: int) -> Result:
        return self._get(self.actor.answer.remote(index))

    def kill(self) -> None:
        with contextlib.suppress(self.ray.exceptions.RayError):  # already gone
            self.ray.kill(self.actor, no_restart=True)

    close = kill


@dataclass
class Cluster:
    """A connection to a Ray cluster (``local``: a private one on this machine)."""

    address: str
    cpus: int | None = None  # for a local cluster: how many CPUs it has

    def __enter__(self) -> Cluster:
        ray = _ray()
        try:
            if self.address == "local":
                ray.init(num_cpus=self.cpus, include_dashboard=False, logging_level=logging.WARNING)
            else:
                ray.init(address=self.address, logging_level=logging.WARNING)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise InputError(f"--ray {self.address}: cannot connect to a Ray cluster: {exc}") from None
        self.ray = ray
        return self

    def __exit__(self, *exc: object) -> None:
        self.ray.shutdown()

    def size(self) -> int:
        return max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def starter(self, job: Job) -> Callable[[], RayWorker]:
        """Actors for ``job``, shipped once to the object store."""
        job_ref = self.ray.put(job)
        host = self.ray.remote(num_cpus=1, max_restarts=0)(_Host)
        return lambda: RayWorker(host, job_ref)
