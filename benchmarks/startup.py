"""Process start-up of the CLI: wall time of whole processes, best of N, and where it goes.

Times ``softslip --help``, ``softslip list`` and ``softslip run paper-s1 --quiet`` (a whole
process: imports, build, the 2 s simulation, metrics and the three files), alternating the
commands round by round so that a slow spell of this shared machine hits all of them, and prints
the best and the median of each. Then runs the last command once under ``python -X importtime``
and prints the imports that cost most (cumulative, with their own time), and says whether
``OPENBLAS_CORETYPE`` is set and which kernels ran (softslip._aot: ahead of time or JIT).

    python benchmarks/startup.py [--rounds 5] [--top 15] [--json FILE]

Byte-compiled modules: a wheel install compiles them; an editable checkout run with
``PYTHONDONTWRITEBYTECODE=1`` (this machine's default) compiles every changed source in every
process. The script byte-compiles ``src/`` first (``compileall``) so that it times what an
installed softslip does, and says so.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "softslip"]


def _commands(out: Path) -> dict[str, list[str]]:
    return {
        "softslip --help": [*CLI, "--help"],
        "softslip list": [*CLI, "list"],
        "softslip run paper-s1 --quiet": [
            *CLI, "run", "paper-s1", "--quiet", "--overwrite", "--out", str(out / "paper-s1")],
    }


def _time(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _importtime(cmd: list[str], top: int) -> list[tuple[str, float, float]]:
    """The ``top`` imports by cumulative time [s]: (module, cumulative, self)."""
    res = subprocess.run(
        [sys.executable, "-X", "importtime", *cmd[1:]], capture_output=True, text=True, check=True)
    rows = []
    for line in res.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            own, cum, name = line[len("import time:"):].split("|")
            if own.strip().isdigit():
                rows.append((name.rstrip(), int(cum) * 1e-6, int(own) * 1e-6))
    rows.sort(key=lambda r: -r[1])
    return rows[:top]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5, help="timed rounds (default 5)")
    ap.add_argument("--top", type=int, default=15, help="imports listed (default 15)")
    ap.add_argument("--json", type=Path, help="also write the numbers to this file")
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(REPO / "src")], check=True,
                   stdout=subprocess.DEVNULL)
    mode = subprocess.run(
        [sys.executable, "-c", "from softslip import _aot; print(_aot.status())"],
        capture_output=True, text=True, check=True).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="softslip-startup-") as tmp:
        cmds = _commands(Path(tmp))
        for cmd in cmds.values():  # warm: the OS file cache, any first build
            _time(cmd)
        times: dict[str, list[float]] = {name: [] for name in cmds}
        for _ in range(args.rounds):
            for name, cmd in cmds.items():
                times[name].append(_time(cmd))
        imports = _importtime(cmds["softslip run paper-s1 --quiet"], args.top)
    print(f"softslip start-up, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
          f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; "
          f"OPENBLAS_CORETYPE {os.environ.get('OPENBLAS_CORETYPE', 'not set')}; "
          f"src/ byte-compiled; kernels: {mode}")
    print(f"\nprocess wall time over {args.rounds} rounds [s]:")
    print(f"  {'command':34s} {'best':>6s} {'median':>7s}")
    for name, ts in times.items():
        print(f"  {name:34s} {min(ts):6.3f} {statistics.median(ts):7.3f}")
    print("\nlargest imports of `softslip run paper-s1 --quiet` (python -X importtime) [ms]:")
    print(f"  {'module':40s} {'cumulative':>10s} {'self':>7s}")
    for name, cum, own in imports:
        print(f"  {name.strip():40s} {cum * 1e3:10.1f} {own * 1e3:7.1f}")
    if args.json:
        args.json.write_text(json.dumps(
            {"times_s": times, "kernels": mode, "imports": imports,
             "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE")}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
