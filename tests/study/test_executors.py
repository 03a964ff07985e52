"""The same study gives the same table on one process, a pool of two and a Dask LocalCluster of
two worker processes: the rows are a function of the definition alone."""

from __future__ import annotations

import os
import time

import pandas as pd
import pytest
from study_helpers import csv_without_wall, grid_study, random_study, table

from softslip.study import PoolExecutor, SerialExecutor, run_study
from softslip.study.executors.dask_cluster import DaskExecutor

pytest.importorskip("distributed")


def _run(defn, out, executor):
    return run_study(defn, out, executor, progress=False, figures=False)


@pytest.mark.parametrize("make", [grid_study, random_study], ids=["grid", "random"])
def test_serial_pool_and_local_cluster_give_identical_tables(tmp_path, make):
    defn = make()
    serial = _run(defn, tmp_path / "j1", SerialExecutor())
    assert serial.exit_code == 0 and len(serial.rows) == len(defn) == 4
    _run(defn, tmp_path / "j2", PoolExecutor(2))
    dask = DaskExecutor("local", workers=2, timeout_s=60)
    pids, profiling, saturation, stealing = [], [], [], []

    class Spy(DaskExecutor):  # record the worker processes to check the teardown
        def __enter__(self):
            super().__enter__()
            pids.extend(self._client.run(os.getpid).values())
            profiling.extend(self._client.run(_profiler_running).values())
            saturation.append(self._client.run_on_scheduler(_worker_saturation))
            stealing.append(self._client.run_on_scheduler(_stealing))
            return self

    dask.__class__ = Spy
    _run(defn, tmp_path / "dask", dask)
    ref = table(tmp_path / "j1")
    for other in ("j2", "dask"):
        pd.testing.assert_frame_equal(ref, table(tmp_path / other), check_exact=True)
        assert csv_without_wall(tmp_path / "j1") == csv_without_wall(tmp_path / other)
    # the local cluster's configuration (executors/dask_cluster.py): no statistical profiler in
    # the workers, and a scheduler that sends a one-thread worker one sample at a time
    assert profiling == [False, False] and saturation == [1.0] and stealing == [False]
    # the LocalCluster's two worker processes are gone after the study
    assert len(set(pids)) == 2 and os.getpid() not in pids
    deadline = time.monotonic() + 30
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(_alive(p) for p in pids)


def _profiler_running(dask_worker) -> bool:
    return "profile" in dask_worker.periodic_callbacks


def _worker_saturation(dask_scheduler) -> float:
    return dask_scheduler.WORKER_SATURATION


def _stealing(dask_scheduler) -> bool:
    return "stealing" in dask_scheduler.extensions


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie child of a dead nanny counts as gone
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split()[2] != "Z"
    except OSError:
        return False


def test_a_row_equals_a_direct_run_of_the_same_scenario(tmp_path):
    """Agreement of two independent paths: the study's worker and a plain run with --set."""
    from study_helpers import short_scenario

    from softslip.runner import run_scenario
    from softslip.study import sample_at
    from softslip.study.worker import flatten

    defn = random_study(samples=2)
    res = _run(defn, tmp_path / "s", SerialExecutor())
    s = sample_at(defn, 1)
    direct = run_scenario(short_scenario().with_overrides(s.values)).summary
    row = res.rows[1]
    want: dict = {}
    for k, v in direct["metrics"].items():
        flatten(k, v, want)
    assert {k: row[k] for k in want} == want
    assert row["status"] == direct["status"] and row["t_reached"] == direct["t_reached"]


def test_an_unreachable_scheduler_is_a_clear_error():
    import socket

    from softslip.study import StudyError

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    ex = DaskExecutor(f"tcp://127.0.0.1:{port}", timeout_s=2)
    with pytest.raises(StudyError, match="no scheduler answered"):
        with ex:
            pass
    assert ex._client is None and ex._cluster is None


def _worker_state(_job) -> dict:
    import sys

    from softslip import _kernels
    from softslip.study.executors import preload

    loaded = [name for name in dir(_kernels)
              if getattr(getattr(_kernels, name), "signatures", None)]
    native = sys.modules.get("softslip._native_kernels")  # with the native Pinocchio pass
    if native is not None:
        loaded += [name for name in dir(native) if getattr(getattr(native, name), "signatures", None)]
    return {"pid": os.getpid(), "ppid": os.getppid(), "warm": preload.WARM,
            "pinocchio": "pinocchio" in sys.modules, "kernels": loaded}


def test_pool_workers_are_forks_of_the_warm_fork_server():
    """-j N's workers are children of the fork server, not of the study's process (no fork of a
    process with threads), and start with the simulation stack imported and the compiled kernels
    loaded by the server's warm-up run (executors/preload.py)."""
    import multiprocessing.forkserver

    from softslip._forkserver import METHOD, PRELOAD, preload_modules

    if METHOD != "forkserver":
        pytest.skip("no forkserver start method on this platform (workers are spawned)")

    assert preload_modules() == [PRELOAD] and preload_modules(dask=True) == ["distributed", PRELOAD]
    with PoolExecutor(2) as ex:
        states = [state for _, state in ex.imap_unordered(_worker_state, range(6))]
    server = multiprocessing.forkserver._forkserver._forkserver_pid
    assert server is not None and server != os.getpid()
    for state in states:
        assert state["ppid"] == server and state["pid"] != os.getpid()
        assert state["warm"] is True and state["pinocchio"] is True
        # the kernels of a paper-s1 step: the step's rates and the finger's rows at least
        # (with the native Pinocchio pass: the pass, a whole RK4 step and the frozen solve)
        from softslip.robot import native

        expected = (
            {"finger_pass", "paper_rk4", "paper_stage"}
            if native.load() is not None
            else {"finger_rows", "paper_stage_rates"}
        )
        assert expected <= set(state["kernels"])
