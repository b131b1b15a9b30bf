"""Where tasks run: a local process pool (spawned workers, all cores by default) or Ray.

Both run the same `execute(task)`; a task is a pure function of its study, parameters, seed
and id, so results do not depend on the backend, the number of workers or the order in
which tasks finish. Ray is optional (`pip install .[cluster]`): `address` joins a running
cluster (its nodes need this package installed), otherwise a local Ray with `workers` CPUs.
Ray runs its workers at nice 15 by default, which starves them on a busy machine (7x slower
than the pool here with other jobs running); a local Ray started here runs them at nice 0.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Protocol

from sim.study.names import BACKENDS
from sim.study.registry import execute
from sim.study.tasks import Task, TaskResult

WORKER_NICENESS = "RAY_worker_niceness"  # read by the raylet Ray starts


class Backend(Protocol):
    """Runs tasks, yielding results as they finish."""

    workers: int

    def run(self, tasks: Sequence[Task]) -> Iterator[TaskResult]:
        """Results in completion order."""
        ...

    def close(self) -> None:
        """Release workers."""
        ...


def default_workers() -> int:
    """All cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


class LocalBackend:
    """A pool of spawned worker processes on this machine."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers if workers is not None else default_workers()
        if self.workers < 1:
            raise ValueError(f"local backend: workers must be >= 1, got {self.workers}")
        self._pool: ProcessPoolExecutor | None = None

    def run(self, tasks: Sequence[Task]) -> Iterator[TaskResult]:
        """Submit everything, yield as tasks finish (at most `workers` run at once)."""
        if not tasks:
            return
        if self._pool is None:
            context = multiprocessing.get_context("spawn")
            self._pool = ProcessPoolExecutor(self.workers, mp_context=context)
        pending: set[Future[TaskResult]] = {self._pool.submit(execute, t) for t in tasks}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
        finally:
            for future in pending:
                future.cancel()

    def close(self) -> None:
        """Stop the pool."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class RayBackend:
    """Ray tasks (one CPU each) on a cluster at `address` or on a local Ray instance."""

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise ValueError("the ray backend needs Ray: pip install -e '.[cluster]'") from None
        self._ray: Any = ray
        self._started = not ray.is_initialized()
        if self._started:
            if address is not None:
                ray.init(address=address, log_to_driver=False)
            else:
                count = workers if workers is not None else default_workers()
                os.environ.setdefault(WORKER_NICENESS, "0")
                ray.init(num_cpus=count, include_dashboard=False, log_to_driver=False)
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote: Any = ray.remote(num_cpus=1)(execute)

    def run(self, tasks: Sequence[Task]) -> Iterator[TaskResult]:
        """Submit everything, yield as tasks finish."""
        ray = self._ray
        pending = [self._remote.remote(t) for t in tasks]
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    result: TaskResult = ray.get(ref)
                    yield result
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)

    def close(self) -> None:
        """Shut Ray down if this backend started it."""
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()


def make_backend(name: str, workers: int | None = None, address: str | None = None) -> Backend:
    """A backend by name."""
    if name == "local":
        if address is not None:
            raise ValueError("--address is for the ray backend")
        return LocalBackend(workers)
    if name == "ray":
        return RayBackend(workers, address)
    raise ValueError(f"backend {name!r} is not one of {', '.join(BACKENDS)}")
