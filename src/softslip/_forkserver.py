"""The fork server that starts a study's worker processes, started as early as a command can.

``-j N`` (:class:`softslip.study.executors.PoolExecutor`) and ``--dask local`` (the nannies of
:class:`softslip.study.executors.dask_cluster.DaskExecutor`) start their workers with the
``forkserver`` method of :mod:`multiprocessing`. The fork server is a fresh Python process
(started with fork + exec, so it holds no thread, lock or model of its parent) that imports
:mod:`softslip.study.executors.preload` once, which imports the simulation stack and warms the
compiled kernels; each worker is then a fork of that warm, single-threaded process and starts in
milliseconds instead of paying Python's start, the imports and the kernels' load itself.

``softslip sweep`` calls :func:`start` before it imports the study machinery, so the server's
warm-up (about 1.5-2 s of one core) runs while the parent process parses and validates the study
on the other core. This module imports nothing of softslip so that it can be called that early.

The server is one per parent process (:mod:`multiprocessing.forkserver` keeps one), exits when
its parent exits, ignores Ctrl-C itself (its workers do not), and shares the parent's process
group, so a ``kill`` of the group reaches every worker.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.forkserver
from multiprocessing.context import BaseContext

PRELOAD = "softslip.study.executors.preload"
"""The module the fork server imports before it forks a worker."""


def preload_modules(dask: bool = False) -> list[str]:
    """The fork server's preload: distributed first for a Dask cluster's workers, then
    :data:`PRELOAD`."""
    return (["distributed"] if dask else []) + [PRELOAD]


METHOD = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
"""The start method of the workers: ``forkserver`` where the platform has it (Linux, macOS),
else ``spawn`` (every worker then imports and warms up by itself)."""


def start(dask: bool = False) -> BaseContext:
    """Start the fork server (if it is not running) and return the ``forkserver`` context.

    ``dask``: also preload :mod:`distributed` (the workers of ``--dask local``). The preload
    list is read when the server starts: a server already running keeps its own (a Dask
    worker forked from a server started for a pool imports distributed itself). Returns at
    once; the server imports its preload in the background, and the first worker's start waits
    for it.
    """
    if METHOD != "forkserver":
        return multiprocessing.get_context(METHOD)
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(preload_modules(dask))  # ignored by a server already running
    multiprocessing.forkserver.ensure_running()
    return ctx
