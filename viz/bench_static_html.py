"""Size and write time of the static HTML replay.

    PYTHONPATH=src:viz python viz/bench_static_html.py [RUN_DIR] [--fps F] [--repeat N]

Without RUN_DIR it replays a synthetic 2 s run (``tests/viz/synthetic_run.py``). Prints the file
size and the wall time of ``write_static_html`` (server start, scene, animation, file), best of N.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import tempfile
import time
from pathlib import Path

from softslip_viz import DEFAULT_FPS, load_run, write_static_html
from softslip_viz.scene import frame_times

REPO = Path(__file__).resolve().parents[1]


def _synthetic(out: Path, t_end: float) -> Path:
    path = REPO / "tests" / "viz" / "synthetic_run.py"
    spec = importlib.util.spec_from_file_location("synthetic_run", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.write_synthetic_run(out, t_end=t_end)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", nargs="?", help="run folder (default: a synthetic 2 s run)")
    parser.add_argument("--fps", type=float, default=DEFAULT_FPS)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(args.run_dir) if args.run_dir else _synthetic(Path(tmp) / "run", 2.0)
        run = load_run(run_dir)
        times = []
        for _ in range(max(args.repeat, 1)):
            start = time.perf_counter()
            html = write_static_html(run_dir, Path(tmp) / "replay.html", fps=args.fps)
            times.append(time.perf_counter() - start)
        size = html.stat().st_size
        frames = frame_times(run, args.fps).size
        print(
            f"run: {run_dir if args.run_dir else 'synthetic'} ({run.duration:g} s, {run.n} samples)"
        )
        print(f"frames: {frames} at {args.fps:g} frames/s")
        print(f"size: {size} bytes ({size / 1e6:.3f} MB)")
        print(
            f"write time: {min(times):.3f} s (best of {len(times)}; all: "
            + ", ".join(f"{t:.3f}" for t in times)
            + ")"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
