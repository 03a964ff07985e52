"""What a study's fork server loads once, so that every worker it forks starts warm.

``-j N`` and ``--dask local`` start their worker processes from a ``forkserver``
(:mod:`softslip.study.executors.server`). The server imports this module before it forks any
worker: it imports the simulation stack (numpy, Pinocchio, numba, softslip's runner and study
worker) and steps the built-in paper-s1 scenario in memory for a few steps (nothing written),
which loads the compiled kernels (softslip._aot), and fills the per-process caches a first run fills (the git
state and dependency versions of the provenance block, the URDF verdicts).
A forked worker inherits all of it, so its first sample costs what its later samples cost, and
the server does this work while the parent process is still parsing and validating the study.

Nothing here can change a sample's result: a worker process already runs many samples one after
the other, and a sample's row depends on its job alone (tests/study/test_executors.py compares
the tables of one process, a pool and a Dask cluster bit for bit). A failure of the warm-up is
swallowed: the worker then loads what it needs on its first sample, as a cold process does.
"""

from __future__ import annotations

import numpy as np

WARM_T_END_S = 2e-3
"""Duration of the warm-up run [s]: a few steps of paper-s1 (the kernels load on first call)."""


def warm() -> bool:
    """Import the simulation stack and run the warm-up; False if anything failed.

    The warm-up builds paper-s1 and steps it for :data:`WARM_T_END_S` (the compiled kernels load
    on their first call), computes the provenance block once (its git state and dependency
    versions are cached per process) and loads the metrics' nearest-distance kernel. It skips
    the run's summary: the metrics' dense path samples are per-sample work, not a one-off.
    """
    try:
        import io
        import warnings
        from contextlib import redirect_stderr, redirect_stdout

        from ...provenance import provenance
        from ...runner import build_checked
        from ...scenario import load_scenario
        from ...simulator import Simulator
        from .. import worker  # noqa: F401 (what a job's unpickling imports)

        scenario = load_scenario("paper-s1")
        dt = scenario.params["sim"]["dt"]
        scenario = scenario.with_overrides({"sim.t_end": max(WARM_T_END_S, 2 * dt)})
        with warnings.catch_warnings(), redirect_stdout(io.StringIO()), redirect_stderr(
            io.StringIO()
        ):
            warnings.simplefilter("ignore")
            setup = build_checked(scenario)
            Simulator(setup.system, setup.controller).run(setup.x0, setup.dt, setup.t_end)
            provenance(setup.scenario.params)
            from ...results import nearest_distances

            nearest_distances(np.zeros((1, 2)), np.zeros((1, 2)))
    except Exception:  # a cold worker is slower, never wrong
        return False
    return True


WARM = warm()
