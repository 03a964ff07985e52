"""A Dask cluster (``--dask ADDRESS`` or ``--dask local --workers N``).

``--dask tcp://host:8786`` connects a :class:`distributed.Client` to a running scheduler (started
with ``dask scheduler``; workers with ``dask worker tcp://host:8786 --nthreads 1``); every worker
needs the same softslip installed. ``--dask local`` starts a :class:`distributed.LocalCluster` of
``--workers`` processes with one thread each and shuts it down when the study ends, Ctrl-C and
errors included (the cluster and the client are context managers).

The local cluster's workers run with Dask's statistical profiler off
(``distributed.worker.profile.enabled = False``): a sample is seconds of pure-Python CPU work, and
the profiler's thread would wake every 10 ms to walk the stack of the worker's compute thread,
taking the GIL from the simulation it measures. For a remote cluster, start the workers with
``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False`` in their environment for the same effect
(docs/studies.md). The local cluster's scheduler hands a worker its next sample only when the worker is free
(``distributed.scheduler.worker-saturation = 1.0``; Dask's default 1.1 rounds up to two samples
per one-thread worker, so near the end of a study one worker can hold a queued sample while the
other is idle); for a remote scheduler, set ``DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0``
where ``dask scheduler`` starts.

The local cluster's periodic housekeeping runs less often than Dask's defaults: the event-loop
latency probe of each server every 1 s (default 20 ms), the nanny's check of its worker's memory
every 1 s (100 ms), the dashboard's system monitor every 5 s (500 ms), and no work stealing (with
one task per one-thread worker there is nothing to steal). Each wake-up takes the GIL from the
simulation in a worker, and in the study's process (scheduler, nannies) it takes CPU from the two
workers on a 2-core machine: an idle local cluster of two used 13 % of a core with the defaults
and 3 % with these (``/proc`` CPU times over 10 s; benchmarks in docs/studies.md). For a remote
cluster the same settings are environment variables of ``dask scheduler`` and ``dask worker``
(docs/studies.md).

The local cluster's nannies start their worker processes with the ``forkserver`` method
(``distributed.worker.multiprocessing-method``) from softslip's fork server
(:mod:`softslip._forkserver`), which has imported distributed and the simulation stack and
warmed the compiled kernels once: a worker starts in a fraction of a second instead of paying
Python's start and those imports itself (Dask's default, ``spawn``).

A task whose worker dies is retried by Dask; a sample that kills workers repeatedly comes back as
``KilledWorker`` and becomes an ``error`` row. Any other failure of a task (a lost scheduler,
softslip missing on a worker) stops the study with :class:`WorkerLost` without storing a row, so
that a resume after the cluster is fixed runs those samples. Needs the ``cluster`` extra.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from ..._forkserver import METHOD as START_METHOD
from ..._forkserver import start as start_fork_server
from ..definition import StudyError
from .base import Executor, WorkerLost

IN_FLIGHT_PER_THREAD = 2
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.worker.multiprocessing-method": START_METHOD,
    # the servers' housekeeping, from the defaults' 13 % of a core (idle cluster of two) to 3 %
    "distributed.admin.tick.interval": "1s",  # event-loop latency probe (default 20 ms)
    "distributed.worker.memory.monitor-interval": "1s",  # nanny's memory check (100 ms)
    "distributed.admin.system-monitor.interval": "5s",  # dashboard's CPU/memory series (500 ms)
    "distributed.scheduler.work-stealing": False,  # nothing to steal: one queued task per worker
}


class DaskExecutor(Executor):
    """Runs jobs on a Dask cluster: ``address`` of a scheduler, or ``"local"``."""

    def __init__(self, address: str, workers: int | None = None, timeout_s: float = 30.0):
        try:
            import distributed  # noqa: F401
        except ImportError as exc:
            raise StudyError(
                f"--dask needs the cluster extra: pip install 'softslip[cluster]' ({exc})"
            ) from None
        if address != "local" and workers is not None:
            raise StudyError(
                "--workers applies to --dask local only; a remote cluster has the workers "
                "its 'dask worker' processes provide"
            )
        self.address = address
        self.n_local = 2 if workers is None else int(workers)
        if self.n_local < 1:
            raise StudyError(f"--workers {workers}: must be a whole number >= 1")
        self.timeout_s = timeout_s
        self.workers = self.n_local if address == "local" else 1
        self._cluster = None
        self._client = None

    def __enter__(self) -> DaskExecutor:
        import dask
        from distributed import Client, LocalCluster

        try:
            if self.address == "local":
                # the nannies fork their workers from softslip's warm fork server (started
                # early by `softslip sweep`, else here), which preloads distributed too
                start_fork_server(dask=True)
                # the scheduler reads it here, the nannies copy it into their workers
                with dask.config.set(LOCAL_CLUSTER_CONFIG):
                    self._cluster = LocalCluster(
                        n_workers=self.n_local,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                        silence_logs=logging.ERROR,
                    )
                self._client = Client(self._cluster, timeout=self.timeout_s)
            else:
                self._client = Client(self.address, timeout=self.timeout_s)
        except (OSError, TimeoutError) as exc:
            self.close()
            raise StudyError(
                f"--dask {self.address}: no scheduler answered within {self.timeout_s:g} s "
                f"({type(exc).__name__}: {exc}); start one with `dask scheduler` and workers with "
                "`dask worker ADDRESS --nthreads 1` (docs/studies.md)"
            ) from None
        except BaseException:
            self.close()
            raise
        nthreads = self._client.nthreads()
        self.workers = max(1, sum(nthreads.values()))
        return self

    def close(self) -> None:
        client, cluster = self._client, self._cluster
        self._client = self._cluster = None
        if client is not None:
            try:
                client.close(timeout=self.timeout_s)
            except Exception:  # closing must not hide the study's own outcome
                pass
        if cluster is not None:
            try:
                cluster.close(timeout=self.timeout_s)
            except Exception:
                pass

    def imap_unordered(
        self, fn: Callable[[Any], Any], jobs: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        from distributed import KilledWorker, as_completed

        if self._client is None:
            raise RuntimeError("DaskExecutor used outside its 'with' block")
        it = iter(jobs)
        pending: dict[Any, Any] = {}
        limit = IN_FLIGHT_PER_THREAD * self.workers
        ac = as_completed()

        def submit() -> bool:
            job = next(it, None)
            if job is None:
                return False
            fut = self._client.submit(fn, job, pure=False)
            pending[fut.key] = job
            ac.add(fut)
            return True

        while len(pending) < limit and submit():
            pass
        try:
            for fut in ac:
                job = pending.pop(fut.key)
                try:
                    result = fut.result()
                except KilledWorker as exc:  # the sample killed its workers: its row
                    result = exc
                except Exception as exc:  # a lost scheduler, softslip missing on a worker
                    raise WorkerLost(
                        f"the Dask cluster failed a sample ({type(exc).__name__}: {exc}); the "
                        "finished rows are stored, run the same command again to resume"
                    ) from None
                fut.release()
                yield job, result
                while len(pending) < limit and submit():
                    pass
        finally:
            for key in list(pending):
                pending.pop(key)
            ac.clear()

    def describe(self) -> dict[str, Any]:
        return {"executor": "dask", "address": self.address, "workers": self.workers}
