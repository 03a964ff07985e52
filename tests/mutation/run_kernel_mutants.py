"""Sampled mutation testing of the compiled kernels (src/softslip/_kernels.py), issue 16.

mutmut 3 cannot test these: it never mutates a decorated function (mutmut/mutation/
file_mutation.py, ``_skip_node_and_children``: any decorator other than @staticmethod /
@classmethod), so every ``@njit`` kernel gives no mutant; and its trampolines (a Python
dispatch on ``MUTANT_UNDER_TEST`` inside each function) could not run in nopython code anyway.

This script uses mutmut's own mutation operators on the kernels and runs each mutant the plain
way, one compiled module per mutant:

1. ``_kernels.py`` of the committed tree with its ``@njit(cache=True)`` lines removed is handed
   to ``mutmut.mutation.file_mutation.create_mutations`` (the operators ``mutmut run`` uses).
   Mutations outside a function (module constants) are dropped, as mutmut's trampolines drop
   them. Each mutant is named like mutmut's: ``softslip._kernels.x_FUNC__mutmut_K`` (K counts
   from 1 in source order within each function).
2. ``--n`` mutants are drawn with ``random.Random(SEED)`` from the sorted names and run in the
   drawn order, so that a run cut short is still a random subsample.
3. Per mutant: the single-mutant source, with every decorator put back on its function, is
   written into one ``git archive HEAD`` copy of the tree under ``--out`` (outside the checkout),
   and the fast test selection runs there (``pytest -x``, PYTHONPATH on the copy's src/,
   ``NUMBA_CACHE_DIR`` a fresh folder, no bytecode files) so numba compiles the mutant afresh.
   Every mutant pays numba's compile of the kernels the tests call (about a minute).
4. Status: ``killed`` (a test failed), ``killed (compile)`` (a test failed and the output names
   a numba typing/lowering error: the mutant is not valid nopython code; it counts as killed
   because a test does fail, at the first call of the kernel, which is what a user would
   see), ``killed (crash, signal N)`` (the test process died: nopython code does not check
   array bounds, so a mutated index can abort or segfault it; the suite fails), ``timeout`` (the selection ran longer than ``--timeout`` s; counted as killed, as
   mutmut does) or ``survived``. First the unmutated tree runs once: it must pass.

Outputs under ``--out``: ``kernels.tsv`` (name, status, seconds), ``kernels-survivors.md``
(each survivor's diff), ``kernels-summary.md``, ``commit.txt``.

    .venv/bin/python tests/mutation/run_kernel_mutants.py --n 40 --seed 19 --out /tmp/k-mut
    .venv/bin/python tests/mutation/run_kernel_mutants.py --out /tmp/k2 --mutants NAME ...
"""

from __future__ import annotations

import argparse
import collections
import difflib
import io
import os
import random
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
KERNELS = "src/softslip/_kernels.py"
DECORATOR = re.compile(r"^(@njit\(cache=True\))\n(def (\w+)\()", re.M)
# the tests that call every kernel against an independent computation (test_kernels), and the
# step-path runs: Table 1 / Eq. 26 (coupled system) and the simulator's branches (projection
# at stick events, the paper controller's stage); and the finger's terms against the Lagrange
# closed form (J' q' by finite differences: finger_rows), added after the seed-19 run
TESTS = ["tests/test_kernels.py", "tests/robot/test_closed_form_dynamics.py",
         "tests/test_coupled_system.py", "tests/test_simulator_branches.py"]
_COMPILE_ERR = re.compile(r"numba\.core\.errors\.(TypingError|LoweringError|UnsupportedError)"
                          r"|NumbaError|Failed in nopython mode pipeline")


def _source() -> str:
    return subprocess.run(["git", "-C", str(REPO), "show", f"HEAD:{KERNELS}"], check=True,
                          capture_output=True, text=True).stdout


class Mutants(dict):
    """name -> single-mutant source of the kernels, decorators restored; built on first use."""

    def __init__(self, items: dict, module, decorated: set[str]) -> None:
        super().__init__(items)
        self._module, self._decorated = module, decorated

    def code(self, name: str) -> str:
        m = self[name]
        code = self._module.deep_replace(m.original_node, m.mutated_node).code
        return re.sub(r"^def (\w+)\(",
                      lambda d: ("@njit(cache=True)\n" if d.group(1) in self._decorated else "")
                      + d.group(0), code, flags=re.M)


def mutants(source: str) -> Mutants:
    """Every mutant of the kernels, by mutmut-style name (``.code(name)``: its source)."""
    decorated = {m.group(3) for m in DECORATOR.finditer(source)}
    if source.count("@") != len(decorated):
        raise SystemExit(f"{KERNELS}: a decorator other than @njit(cache=True) found; "
                         "teach this script to strip and restore it")
    stripped = DECORATOR.sub(r"\2", source)
    # mutmut reads its [tool.mutmut] config (do_not_mutate patterns) from the current folder
    with tempfile.TemporaryDirectory(prefix="kmut-cfg-") as cfg:
        Path(cfg, "pyproject.toml").write_text('[tool.mutmut]\nsource_paths = ["src/"]\n',
                                               encoding="utf-8")
        old = os.getcwd()
        os.chdir(cfg)
        try:
            from mutmut.mutation.file_mutation import create_mutations
            module, muts, _, _ = create_mutations(KERNELS, stripped)
        finally:
            os.chdir(old)
    out = {}
    counter: collections.Counter = collections.Counter()
    for m in muts:
        fn = m.contained_by_top_level_function
        if fn is None:  # module constants: mutmut's trampolines drop these too
            continue
        name = fn.name.value
        counter[name] += 1
        out[f"softslip._kernels.x_{name}__mutmut_{counter[name]}"] = m
    return Mutants(out, module, decorated)


def _copy_head(dest: Path) -> None:
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    data = subprocess.run(["git", "-C", str(REPO), "archive", "HEAD"], check=True,
                          capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(dest, filter="data")


def run_one(work: Path, code: str, tests: list[str], timeout: float,
            boundscheck: bool = False) -> tuple[str, float, str]:
    (work / KERNELS).write_text(code, encoding="utf-8")
    for pyc in (work / "src" / "softslip").rglob("__pycache__"):
        shutil.rmtree(pyc, ignore_errors=True)
    with tempfile.TemporaryDirectory(prefix="kmut-numba-") as cache:
        env = dict(os.environ, PYTHONPATH=str(work / "src"), NUMBA_CACHE_DIR=cache,
                   SOFTSLIP_AOT="off",  # numba's JIT compiles the mutant (softslip._aot)
                   PYTHONDONTWRITEBYTECODE="1")
        if boundscheck:  # an index outside an array raises IndexError instead of reading on
            env["NUMBA_BOUNDSCHECK"] = "1"
        t0 = time.monotonic()
        try:
            proc = subprocess.run(
                [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                cwd=work, env=env, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return "timeout", time.monotonic() - t0, ""
        dt = time.monotonic() - t0
    log = proc.stdout + proc.stderr
    if proc.returncode == 0:
        return "survived", dt, log
    if proc.returncode < 0:  # the test process died on a signal (numba does not check bounds)
        return f"killed (crash, signal {-proc.returncode})", dt, log
    if proc.returncode not in (1, 2):
        return f"other (rc {proc.returncode})", dt, log
    return ("killed (compile)" if _COMPILE_ERR.search(log) else "killed"), dt, log


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n", type=int, default=40, help="kernel mutants to sample")
    p.add_argument("--seed", type=int, default=19)
    p.add_argument("--out", type=Path, required=True, help="output folder, outside the checkout")
    p.add_argument("--tests", nargs="+", default=TESTS)
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per mutant")
    p.add_argument("--nice", type=int, default=15)
    p.add_argument("--mutants", nargs="+", help="run exactly these mutants")
    p.add_argument("--list", action="store_true", help="print the mutant count per kernel, run nothing")
    p.add_argument("--boundscheck", action="store_true",
                   help="compile with NUMBA_BOUNDSCHECK=1 (an out-of-bounds index raises "
                        "IndexError; by default nopython code reads on, undefined behaviour)")
    p.add_argument("--grep", help="print the names of the mutants whose diff contains this text")
    a = p.parse_args(argv)
    out = a.out.resolve()
    if out == REPO or REPO in out.parents:
        p.error(f"--out {out} lies inside the checkout {REPO}; pick a folder outside it")
    if a.nice:
        os.nice(a.nice)
    source = _source()
    every = mutants(source)
    if a.grep:
        for name in sorted(every):
            diff = difflib.unified_diff(source.splitlines(True), every.code(name).splitlines(True))
            if any(line[0] == "+" and a.grep in line for line in diff):
                print(name)
        return 0
    if a.list:
        per = collections.Counter(n.split(".x_")[1].rsplit("__mutmut_", 1)[0] for n in every)
        print(len(every), dict(per))
        return 0
    if a.mutants:
        unknown = [n for n in a.mutants if n not in every]
        if unknown:
            p.error(f"unknown mutant(s) {unknown}; names look like {next(iter(every))}")
        sample = sorted(a.mutants)
    else:
        pool = sorted(every)
        random.Random(a.seed).shuffle(pool)
        sample = pool[: a.n]  # in the drawn order: a run cut short is still a random subsample
    out.mkdir(parents=True, exist_ok=True)
    head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], check=True,
                          capture_output=True, text=True).stdout.strip()
    (out / "commit.txt").write_text(head + "\n", encoding="utf-8")
    work = out / "work-kernels"
    _copy_head(work)
    print(f"{len(every)} kernel mutants, {len(sample)} sampled (seed {a.seed}); commit {head}",
          flush=True)
    status, dt, log = run_one(work, source, a.tests, a.timeout, a.boundscheck)
    if status != "survived":
        (out / "baseline.log").write_text(log, encoding="utf-8")
        sys.exit(f"the unmutated kernels fail the selection ({status}): see {out / 'baseline.log'}")
    print(f"baseline: the selection passes in {dt:.0f} s (with numba's compile)", flush=True)
    rows: list[tuple[str, str, float]] = []
    surv = [f"# Kernel survivors (commit {head}, seed {a.seed})", ""]
    for name in sample:
        status, dt, log = run_one(work, code := every.code(name), a.tests, a.timeout,
                                  a.boundscheck)
        rows.append((name, status, dt))
        print(f"{name}\t{status}\t{dt:.0f}", flush=True)
        (out / "kernels.tsv").write_text("".join(f"{n}\t{s}\t{t:.1f}\n" for n, s, t in rows),
                                         encoding="utf-8")
        if not status.startswith("killed") and status != "timeout":
            diff = "".join(difflib.unified_diff(source.splitlines(True), code.splitlines(True),
                                                KERNELS, KERNELS, n=1))
            surv += [f"## {name} ({status})", "", "```diff", diff.strip(), "```", ""]
            (out / "kernels-survivors.md").write_text("\n".join(surv), encoding="utf-8")
    (work / KERNELS).write_text(source, encoding="utf-8")
    c = collections.Counter(s for _, s, _ in rows)
    killed = sum(v for k, v in c.items() if k.startswith("killed") or k == "timeout")
    summary = (f"commit {head}, seed {a.seed}: {len(rows)} kernel mutants run, {killed} killed "
               f"({dict(c)}), kill rate {killed / max(len(rows), 1):.3f}, "
               f"{sum(t for *_, t in rows) / 60:.0f} min")
    (out / "kernels-summary.md").write_text(summary + "\n", encoding="utf-8")
    print(summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
