"""A local process pool (``-j N``): :class:`concurrent.futures.ProcessPoolExecutor`.

Worker processes are forks of a ``forkserver`` (:mod:`softslip._forkserver`): a fresh Python
process, started with fork + exec, that imported the simulation stack and warmed the compiled
kernels once (:mod:`softslip.study.executors.preload`). A worker therefore starts warm in
milliseconds, and never is a fork of the parent, which may hold threads (tqdm's monitor, a Dask
client's loop) whose locks a fork would copy in whatever state they are. ``softslip sweep``
starts the server before it imports the study machinery, so the warm-up overlaps the parent's
own start; jobs are submitted a few per worker at a time. A worker process that dies (a segfault, the OOM killer) breaks the pool: the study stops
with :class:`WorkerLost` and the stored rows are kept for a resume, because marking the samples
that happened to be in flight as failed would make the table depend on scheduling.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from ..._forkserver import start as start_fork_server
from .base import Executor, WorkerLost

IN_FLIGHT_PER_WORKER = 2


class PoolExecutor(Executor):
    """Runs jobs on ``workers`` local processes."""

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"workers = {workers}: must be >= 1")
        self.workers = int(workers)
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> PoolExecutor:
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=start_fork_server())
        return self

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._pool is not None and exc_type is not None:
            # Ctrl-C or an error: do not wait for queued samples; the running ones are
            # interrupted by the same SIGINT (same process group) or finish on their own
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
        self.close()

    def imap_unordered(
        self, fn: Callable[[Any], Any], jobs: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        if self._pool is None:
            raise RuntimeError("PoolExecutor used outside its 'with' block")
        it = iter(jobs)
        pending: dict[Future, Any] = {}
        limit = IN_FLIGHT_PER_WORKER * self.workers

        def fill() -> None:
            while len(pending) < limit:
                job = next(it, None)
                if job is None:
                    return
                pending[self._pool.submit(fn, job)] = job

        fill()
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                job = pending.pop(fut)
                try:
                    result = fut.result()
                except BrokenProcessPool as exc:
                    raise WorkerLost(
                        f"a worker process died ({exc}); the finished rows are stored, "
                        "run the same command again to resume"
                    ) from None
                except Exception as exc:  # e.g. a job that cannot be pickled
                    result = exc
                yield job, result
            fill()
