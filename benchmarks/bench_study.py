"""Speed-up of a study on a process pool and on a Dask LocalCluster against one process.

    python benchmarks/bench_study.py                    # 40 paper-s1-like samples (t_end 2 s)
    python benchmarks/bench_study.py --samples 8 --t-end 0.3    # a quick check that it works

A random study of paper-s1 (N_ini uniform in [0.05, 0.3] N, mu_g uniform in [0.05, 0.2]) runs
on three executors, side by side in one process: -j 1, -j 2, and --dask local --workers 2. With
``--rounds R`` (default 3) the three run R times each, in a rotated order (round k starts with
the k-th executor), and each executor's best wall time is kept: the machine is shared, and the
best of several side-by-side runs is the least disturbed estimate of each. The wall times
include starting and stopping the pool or the cluster (what a user waits for); the start-up and
shut-down are also reported on their own (``startup_s``, ``shutdown_s`` of the best run). The
tables of all runs are compared (every column but wall_time_s must be equal) so the speed-up is
of the same work. Prints one JSON object; --json FILE also writes it. The acceptance targets on a
2-core machine are -j 2 >= 1.8x and LocalCluster >= 1.7x; measure on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=40)
    ap.add_argument("--t-end", type=float, default=2.0, help="duration of each sample [s]")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3, help="runs of each executor (best kept)")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    import pandas as pd

    from softslip.scenario import load_scenario
    from softslip.study import NOT_REPRODUCIBLE, from_parts, make_executor, read_table, run_study

    scenario = load_scenario("paper-s1").with_overrides({"sim.t_end": args.t_end})
    defn = from_parts(scenario, {
        "kind": "random", "samples": args.samples, "seed": 2019, "random": {
            "controller.N_ini": {"dist": "uniform", "lo": 0.05, "hi": 0.3},
            "ground.mu": {"dist": "uniform", "lo": 0.05, "hi": 0.2}}})
    configs = [("j1", {"jobs": 1}), (f"j{args.workers}", {"jobs": args.workers})]
    if not args.no_dask:
        configs.append((f"dask-local-{args.workers}", {"dask": "local", "workers": args.workers}))
    out: dict = {
        "samples": args.samples,
        "t_end_s": args.t_end,
        "cpu_count": os.cpu_count(),
        "load_average_before": os.getloadavg(),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "not set"),
        "python": platform.python_version(),
        "wall_s": {},
    }
    if args.rounds < 1:
        ap.error(f"--rounds {args.rounds}: must be >= 1")
    tables = []
    runs: dict[str, list[dict]] = {name: [] for name, _ in configs}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for name, kw in configs[r % len(configs):] + configs[: r % len(configs)]:
                executor = _timed(make_executor(**kw))
                folder = Path(tmp) / f"{name}-{r}"
                t0 = time.perf_counter()
                res = run_study(defn, folder, executor, progress=False, figures=False)
                wall = time.perf_counter() - t0
                runs[name].append({"wall_s": wall, "startup_s": executor.startup_s,
                                   "shutdown_s": executor.shutdown_s})
                out.setdefault("counts", res.counts)
                tables.append(read_table(folder).drop(columns=list(NOT_REPRODUCIBLE)))
                print(f"round {r + 1} {name}: {wall:.2f} s (start-up {executor.startup_s:.2f} s, "
                      f"shut-down {executor.shutdown_s:.2f} s)", file=sys.stderr)
    for t in tables[1:]:
        pd.testing.assert_frame_equal(tables[0], t, check_exact=True)
    out["tables_identical"] = True
    out["runs"] = runs
    for name, rs in runs.items():
        best = min(rs, key=lambda x: x["wall_s"])
        out["wall_s"][name] = best["wall_s"]
        out.setdefault("startup_s", {})[name] = best["startup_s"]
        out.setdefault("shutdown_s", {})[name] = best["shutdown_s"]
    base = out["wall_s"]["j1"]
    out["speedup"] = {k: base / v for k, v in out["wall_s"].items() if k != "j1"}
    out["load_average_after"] = os.getloadavg()
    text = json.dumps(out, indent=2)
    print(text)
    if args.json:
        args.json.write_text(text)
    return 0


def _timed(executor):
    """The executor, with the seconds its ``__enter__`` and ``__exit__`` take recorded on it."""
    base = type(executor)

    class Timed(base):
        startup_s = shutdown_s = 0.0

        def __enter__(self):
            t0 = time.perf_counter()
            try:
                return super().__enter__()
            finally:
                self.startup_s = time.perf_counter() - t0

        def __exit__(self, *exc):
            t0 = time.perf_counter()
            try:
                return super().__exit__(*exc)
            finally:
                self.shutdown_s = time.perf_counter() - t0

    Timed.__name__ = base.__name__
    executor.__class__ = Timed
    return executor


if __name__ == "__main__":
    raise SystemExit(main())
