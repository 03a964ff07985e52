"""Speed-up of a study on a process pool and on a Dask LocalCluster against one process.

    python benchmarks/bench_study.py                    # 40 paper-s1-like samples (t_end 2 s)
    python benchmarks/bench_study.py --samples 8 --t-end 0.3    # a quick check that it works

A random study of paper-s1 (N_ini uniform in [0.05, 0.3] N, mu_g uniform in [0.05, 0.2]) runs
on three executors, side by side: -j 1, -j 2, and --dask local --workers 2. Each run is a fresh
process of the command a user types,

    softslip sweep paper-s1 --random controller.N_ini=uniform:0.05:0.3 \
        --random ground.mu=uniform:0.05:0.2 --samples 40 --seed 2019 --t-end 2 \
        --no-figures --quiet --out DIR [-j N | --dask local --workers N]

and its wall time is the whole command's: Python's start, the imports and the compiled kernels'
load, starting and stopping the pool or the cluster, every sample, the table. (Timing -j 1
inside an already warm benchmark process instead would hand it a start-up the worker
processes of -j 2 still pay.) With ``--rounds R`` (default 3) the three run R times each, in a
rotated order (round k starts with the k-th executor), and each executor's best wall time is
kept: the machine is shared, and the best of several side-by-side runs is the least disturbed
estimate of each. The 1-minute load average before each run is kept too: on a 2-core machine
that other jobs share, a parallel run cannot reach its speed-up, and the load says how far from
idle the machine was. The tables of all runs are compared (every column but wall_time_s must be
equal) so the speed-up is of the same work. Prints one JSON object; --json FILE also writes it.
The acceptance targets on a 2-core machine are -j 2 >= 1.8x and LocalCluster >= 1.7x; measure
on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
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

    from softslip.study import NOT_REPRODUCIBLE, read_table

    if args.rounds < 1:
        ap.error(f"--rounds {args.rounds}: must be >= 1")
    study = [
        sys.executable, "-m", "softslip", "sweep", "paper-s1",
        "--random", "controller.N_ini=uniform:0.05:0.3", "--random", "ground.mu=uniform:0.05:0.2",
        "--samples", str(args.samples), "--seed", "2019", "--t-end", repr(args.t_end),
        "--no-figures", "--quiet",
    ]
    configs = [("j1", ["-j", "1"]), (f"j{args.workers}", ["-j", str(args.workers)])]
    if not args.no_dask:
        configs.append(
            (f"dask-local-{args.workers}", ["--dask", "local", "--workers", str(args.workers)])
        )
    out: dict = {
        "samples": args.samples,
        "t_end_s": args.t_end,
        "command": " ".join(study[1:]) + " --out DIR [-j N | --dask local --workers N]",
        "cpu_count": os.cpu_count(),
        "load_average_before": os.getloadavg(),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "not set"),
        "python": platform.python_version(),
        "wall_s": {},
    }
    tables = []
    runs: dict[str, list[float]] = {name: [] for name, _ in configs}
    load: dict[str, list[float]] = {name: [] for name, _ in configs}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for name, extra in configs[r % len(configs):] + configs[: r % len(configs)]:
                folder = Path(tmp) / f"{name}-{r}"
                load[name].append(round(os.getloadavg()[0], 2))
                t0 = time.perf_counter()
                done = subprocess.run([*study, "--out", str(folder), *extra],
                                      capture_output=True, text=True)
                wall = time.perf_counter() - t0
                if done.returncode not in (0, 3):  # 3: some samples stopped (their rows exist)
                    sys.stderr.write(done.stdout + done.stderr)
                    raise SystemExit(f"{name}: softslip sweep exited {done.returncode}")
                runs[name].append(wall)
                table = read_table(folder)
                out.setdefault("counts", table["status"].value_counts().to_dict())
                tables.append(table.drop(columns=list(NOT_REPRODUCIBLE)))
                print(f"round {r + 1} {name}: {wall:.2f} s (load before {load[name][-1]:.2f})",
                      file=sys.stderr)
    for t in tables[1:]:
        pd.testing.assert_frame_equal(tables[0], t, check_exact=True)
    out["tables_identical"] = True
    out["runs_s"] = runs
    out["load_average_1min_before_run"] = load
    out["wall_s"] = {name: min(ws) for name, ws in runs.items()}
    base = out["wall_s"]["j1"]
    out["speedup"] = {k: base / v for k, v in out["wall_s"].items() if k != "j1"}
    out["load_average_after"] = os.getloadavg()
    text = json.dumps(out, indent=2)
    print(text)
    if args.json:
        args.json.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
