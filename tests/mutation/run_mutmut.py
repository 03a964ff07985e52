"""Sampled mutation testing of softslip's core modules with mutmut 3 (issue 16, item 2).

NOT part of the test suite and not run in CI (pytest does not collect this folder's scripts:
their names do not start with ``test_``). It never writes into the checkout: every module is
mutated in its own copy of the committed tree (``git archive HEAD``) under ``--out``, which must
lie outside the checkout, with its own ``[tool.mutmut]`` block (the files to mutate and a fast
test selection) appended to the copy's pyproject.toml.

Install and run (docs/testing.md, "Mutation testing")::

    .venv/bin/pip install -e '.[test,mutation]'          # mutmut==3.8.1
    .venv/bin/python tests/mutation/run_mutmut.py --total 400 --seed 16 --out /tmp/softslip-mut
    .venv/bin/python tests/mutation/run_mutmut.py --out /tmp/softslip-mut tip results   # some modules
    # re-run named mutants (e.g. after adding a test), in a fresh copy of HEAD (--worktree: of
    # the working tree), optionally with more test files than the module's fast selection:
    .venv/bin/python tests/mutation/run_mutmut.py --out /tmp/softslip-mut2 tip --mutants NAME ...
    .venv/bin/python tests/mutation/run_mutmut.py --out /tmp/softslip-mut3 results \
        --tests tests/test_runfolder.py --mutants softslip.results.x__kill_hook__mutmut_8

What it does:

1. Counts every mutant of the core modules (mutmut generates them in a copy, ``count/``).
2. Splits ``--total`` over the core modules in proportion to their mutant counts (at least
   ``--min-per-module`` each, never more than a module has) and draws each module's sample with
   ``random.Random(SEED)`` from the sorted mutant names. Names depend only on the source, so
   the same commit and seed give the same sample.
3. Per module: mutmut runs the module's test selection once to learn which tests reach which
   function (and how long they take: the per-mutant CPU limit is mutmut's own,
   ``(t_tests + 1 s) * timeout_multiplier * 2`` with ``timeout_multiplier = 4``), then runs each sampled mutant against the tests that reach it.
4. Writes ``OUT/summary.tsv`` and ``OUT/summary.md`` (per module: sampled, killed, survived,
   timeout, no test, other, kill rate), ``OUT/MODULE.tsv`` (every sampled mutant and its
   status), ``OUT/survivors.md`` (the diff of each surviving or unreached mutant, to triage)
   and ``OUT/commit.txt`` (the commit at the start; ``OUT/commit-MODULE.txt``: the commit each
   module's copy was taken from).

Kill rate = (killed + timeout) / sampled. A timeout counts as a kill (mutmut's own score does
the same: the mutant made the tests hang, which the suite's CPU limit reports as a failure).
A mutant that no selected test reaches ("no test") counts as a survivor.

The process lowers its own priority (``--nice``, default 15): the machine is shared.
"""

from __future__ import annotations

import argparse
import collections
import io
import os
import random
import re
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

# module -> (files to mutate, fast test selection). The selection holds the tests that check
# the module's physics directly; the slowest ones (the 10-sample robust study) are left out.
_SLOW = "--deselect=tests/control/test_robust_controller.py::test_ten_sample_robust_study"
MODULES: dict[str, tuple[list[str], list[str]]] = {
    "tip": (["src/softslip/tip.py"],
            ["tests/test_tip_law.py", "tests/test_object_and_constants.py",
             "tests/test_paper_defaults.py", "tests/test_contact_layer.py",
             "tests/test_coupled_system.py"]),
    "limit_surface": (["src/softslip/limit_surface.py"],
                      ["tests/test_object_and_constants.py", "tests/test_paper_defaults.py",
                       "tests/test_contact_layer.py", "tests/test_paper_s2_band.py",
                       "tests/test_coupled_system.py"]),
    "planar_object": (["src/softslip/planar_object.py"],
                      ["tests/test_object_and_constants.py", "tests/test_slide.py",
                       "tests/test_paper_defaults.py", "tests/robot/test_urdf_limits.py"]),
    "results": (["src/softslip/results.py"],
                ["tests/test_results_metrics.py", "tests/test_results_atomic.py",
                 "tests/test_result.py", "tests/test_guards.py"]),
    "perturb": (["src/softslip/robot/perturb.py"],
                ["tests/test_paper_defaults.py", "tests/control/test_robust_controller.py", _SLOW]),
    "contact": (["src/softslip/contact/*"],
                ["tests/test_contact_layer.py", "tests/test_coupled_system.py",
                 "tests/test_patch_law.py", "tests/test_lugre.py",
                 "tests/test_law_kernels.py",  # the kernels against the numpy reference
                 "tests/test_paper_s2_band.py", "tests/test_simulator_branches.py",
                 "tests/test_guards.py"]),
    "control": (["src/softslip/control/*"],
                ["tests/test_damped_inverse.py", "tests/test_paths.py",
                 "tests/test_paper_defaults.py", "tests/test_users_meet.py",
                 "tests/test_simulator_branches.py", "tests/test_contact_layer.py",
                 "tests/control/test_robust_controller.py", _SLOW]),
    "finger": (["src/softslip/robot/finger.py"],
               ["tests/robot/test_closed_form_dynamics.py", "tests/robot/test_loader.py",
                "tests/test_kernels.py",
                "tests/test_paper_defaults.py", "tests/test_damped_inverse.py",
                "tests/test_users_meet.py", "tests/test_coupled_system.py"]),
    "system": (["src/softslip/system.py"],
               ["tests/test_coupled_system.py", "tests/test_contact_layer.py",
                "tests/test_kernels.py", "tests/test_patch_law.py",  # the Python-row law path
                "tests/test_law_kernels.py",  # compiled stage against the solution path, per law
                "tests/test_paper_defaults.py", "tests/test_simulator_branches.py",
                "tests/test_guards.py", "tests/test_slide.py"]),
    # the simulator's own tests (branches, stops, the slide closed forms, the contact layer's
    # stick/slip runs) and paper-s2's friction band (the only run that crosses a band edge)
    "simulator": (["src/softslip/simulator.py"],
                  ["tests/test_simulator_branches.py", "tests/test_guards.py",
                   "tests/test_kernels.py", "tests/test_lugre.py",
                   "tests/test_slide.py", "tests/test_contact_layer.py",
                   "tests/test_paper_s2_band.py"]),
    # not in issue 16's list of core modules; run it by name
    "guards": (["src/softslip/guards.py"],
               ["tests/test_guards.py", "tests/test_simulator_branches.py"]),
}
CORE = ["tip", "limit_surface", "planar_object", "results", "perturb", "contact", "control",
        "finger", "system", "simulator"]

_RESULT = re.compile(r"^\s*(\S+): (.+)$")
_DIFFS: dict[str, str] = {}


def _mutmut() -> str:
    exe = Path(sys.executable).with_name("mutmut")
    if not exe.exists():
        sys.exit("mutmut is not installed next to this Python: pip install -e '.[mutation]'")
    return str(exe)


def _copy_tree(dest: Path, worktree: bool) -> None:
    """The committed tree (or, with ``worktree``, the tracked and untracked-not-ignored files)."""
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    if not worktree:
        data = subprocess.run(["git", "-C", str(REPO), "archive", "HEAD"], check=True,
                              capture_output=True).stdout
        with tarfile.open(fileobj=io.BytesIO(data)) as tar:
            tar.extractall(dest, filter="data")
        return
    files = subprocess.run(["git", "-C", str(REPO), "ls-files", "-co", "--exclude-standard", "-z"],
                           check=True, capture_output=True, text=True).stdout.split("\0")
    for name in filter(None, files):
        src = REPO / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def _commit(worktree: bool) -> str:
    head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], check=True,
                          capture_output=True, text=True).stdout.strip()
    return head + (" + working tree" if worktree else "")


def _configure(work: Path, files: list[str], tests: list[str]) -> None:
    def arr(items: list[str]) -> str:
        return "[" + ", ".join(f'"{s}"' for s in items) + "]"

    with open(work / "pyproject.toml", "a", encoding="utf-8") as f:
        f.write("\n[tool.mutmut]\n")
        f.write('source_paths = ["src/softslip/"]\n')
        f.write(f"only_mutate = {arr(files)}\n")
        f.write(f"pytest_add_cli_args_test_selection = {arr(tests)}\n")
        f.write('pytest_add_cli_args = ["-p", "no:cacheprovider", "-q"]\n')
        f.write("use_git_change_detection = false\n")
        # tests find the URDFs next to them (tests/../models): mutmut runs them in mutants/
        f.write('also_copy = ["models"]\n')
        # CPU limit per mutant (t_tests + 1 s) * 4 * 2: a mutant that loops forever costs
        # seconds, not mutmut's default (t + 1) * 30
        f.write("timeout_multiplier = 4.0\n")


def _mm(work: Path, *args: str, log: str | None = None) -> str:
    # PYTHONPATH: a test that starts `python -m softslip` in a child process must import the
    # mutated copy too (the editable install points at the checkout); the child inherits
    # mutmut's MUTANT_UNDER_TEST, so the mutant is active there as well
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
               PYTHONPATH=str(work / "mutants" / "src"))
    proc = subprocess.run([_mutmut(), *args], cwd=work, env=env, capture_output=True, text=True)
    if log:
        (work / log).write_text(proc.stdout + proc.stderr, encoding="utf-8")
    return proc.stdout


def _results(work: Path) -> dict[str, str]:
    out = {}
    for line in _mm(work, "results", "--all", "true").splitlines():
        m = _RESULT.match(line)
        if m:
            out[m.group(1)] = m.group(2).strip()
    return out


def _module_of(name: str) -> str | None:
    path = name.split(".x_")[0].split(".xǁ")[0]  # softslip.contact.ellipsoid.x_f__mutmut_1
    for module, (files, _) in MODULES.items():
        for pattern in files:
            stem = pattern.removeprefix("src/").removesuffix(".py").removesuffix("/*")
            if path == stem.replace("/", ".") or path.startswith(stem.replace("/", ".") + "."):
                return module
    return None


def count_mutants(out: Path, modules: list[str], worktree: bool,
                  names_from: Path | None = None) -> dict[str, list[str]]:
    """Every mutant name of ``modules``, generated once in ``out/count`` (or read from the
    ``count`` folder of an earlier call on the same commit, ``names_from``)."""
    work = out / "count"
    if names_from is not None:
        work = names_from / "count"
    else:
        _copy_tree(work, worktree)
        files = [f for m in modules for f in MODULES[m][0]]
        _configure(work, files, ["tests/test_tip_law.py"])  # fast: only generation counts
        _mm(work, "run", "softslip.__none__.x__none__mutmut_0", log="generate.log")
    names: dict[str, list[str]] = {m: [] for m in modules}
    for name in _results(work):
        module = _module_of(name)
        if module in names:
            names[module].append(name)
    return {m: sorted(v) for m, v in names.items()}


def allocate(counts: dict[str, int], total: int, minimum: int) -> dict[str, int]:
    """``total`` split over the modules in proportion to ``counts``, >= ``minimum`` each."""
    grand = sum(counts.values())
    return {m: min(c, max(minimum, round(total * c / grand))) for m, c in counts.items()}


def run_module(out: Path, module: str, sample: list[str], children: int,
               worktree: bool, extra_tests: list[str] = ()) -> dict[str, str]:
    files, tests = MODULES[module]
    tests = [*tests, *extra_tests]
    work = out / f"work-{module}"
    _copy_tree(work, worktree)
    (out / f"commit-{module}.txt").write_text(_commit(worktree) + "\n", encoding="utf-8")
    _configure(work, files, tests)
    _mm(work, "run", "softslip.__none__.x__none__mutmut_0", log="generate.log")  # + test stats
    _mm(work, "run", "--max-children", str(children), *sample, log="run.log")
    status = _results(work)
    return {name: status.get(name, "not checked") for name in sample}


def summarise(module: str, rows: dict[str, str]) -> list:
    c = collections.Counter(rows.values())
    n = len(rows)
    killed, timeout = c["killed"], c["timeout"]
    survived, no_test = c["survived"], c["no tests"]
    other = n - killed - timeout - survived - no_test
    rate = (killed + timeout) / n if n else float("nan")
    return [module, n, killed, survived, timeout, no_test, other, rate]


def write_outputs(out: Path, table: list[list], rows_by_module: dict[str, dict[str, str]],
                  commit: str, seed: int) -> None:
    head = ["module", "sampled", "killed", "survived", "timeout", "no_test", "other", "kill_rate"]
    total = ["total"] + [sum(r[i] for r in table) for i in range(1, 7)]
    total.append((total[2] + total[4]) / total[1] if total[1] else float("nan"))
    lines = ["\t".join(head)]
    md = [f"commit {commit}, seed {seed}", "",
          "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in [*table, total]:
        cells = [str(x) for x in r[:-1]] + [f"{r[-1]:.3f}"]
        lines.append("\t".join(cells))
        md.append("| " + " | ".join(cells) + " |")
    (out / "summary.tsv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    (out / "summary.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    survivors = [f"# Survivors (commit {commit}, seed {seed})", ""]
    for module, rows in rows_by_module.items():
        (out / f"{module}.tsv").write_text(
            "".join(f"{k}\t{v}\n" for k, v in sorted(rows.items())), encoding="utf-8")
        for name, st in sorted(rows.items()):
            if st in ("killed", "timeout"):
                continue
            if name not in _DIFFS:
                _DIFFS[name] = _mm(out / f"work-{module}", "show", name)
            diff = _DIFFS[name]
            survivors += [f"## {module}: {name} ({st})", "", "```diff", diff.strip(), "```", ""]
    (out / "survivors.md").write_text("\n".join(survivors), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("modules", nargs="*", help=f"modules to run (default: {' '.join(CORE)})")
    p.add_argument("--total", type=int, default=400, help="mutants to sample over the modules")
    p.add_argument("--min-per-module", type=int, default=20)
    p.add_argument("--seed", type=int, default=16)
    p.add_argument("--out", type=Path, required=True, help="output folder, outside the checkout")
    p.add_argument("--children", type=int, default=1, help="mutants run in parallel")
    p.add_argument("--nice", type=int, default=15, help="niceness added to this process")
    p.add_argument("--mutants", nargs="+", help="run exactly these mutants (of one module)")
    p.add_argument("--tests", nargs="+", default=[],
                   help="test files added to the module's selection (e.g. to confirm that a "
                        "test outside the fast selection kills a survivor)")
    p.add_argument("--collect", action="store_true",
                   help="do not run: read the statuses of an earlier (or interrupted) run in OUT")
    p.add_argument("--names-from", type=Path,
                   help="reuse the mutant names counted by an earlier call (its --out) on the same "
                        "commit instead of generating every mutant again (another module set "
                        "run in parallel)")
    p.add_argument("--worktree", action="store_true",
                   help="copy the working tree instead of HEAD (to check tests not yet committed)")
    a = p.parse_args(argv)
    out = a.out.resolve()
    if out == REPO or REPO in out.parents:
        p.error(f"--out {out} lies inside the checkout {REPO}; pick a folder outside it")
    unknown = [m for m in a.modules if m not in MODULES]
    if unknown:
        p.error(f"unknown module(s) {unknown}; valid: {', '.join(MODULES)}")
    if a.nice:
        os.nice(a.nice)
    out.mkdir(parents=True, exist_ok=True)
    commit = _commit(a.worktree)
    (out / "commit.txt").write_text(commit + "\n", encoding="utf-8")
    modules = a.modules or CORE

    if a.mutants:
        if len(modules) != 1:
            p.error("--mutants needs exactly one module")
        samples = {modules[0]: sorted(a.mutants)}
    else:
        # the split is always over every core module (plus any extra named), so a module's
        # sample does not depend on which other modules this call runs
        pool_modules = list(dict.fromkeys([*CORE, *modules]))
        if a.names_from is not None:
            done = (a.names_from / "commit.txt").read_text(encoding="utf-8").strip()
            same = subprocess.run(["git", "-C", str(REPO), "diff", "--quiet", done.split()[0],
                                   "HEAD", "--", "src/"]).returncode == 0
            if a.worktree or " " in done or not same:
                p.error(f"--names-from {a.names_from} counted commit {done!r}, whose src/ is "
                        f"not that of {commit!r}")
        names = count_mutants(out, pool_modules, a.worktree, a.names_from)
        counts = {m: len(v) for m, v in names.items()}
        alloc = allocate(counts, a.total, a.min_per_module)
        samples = {}
        for m in modules:
            pool = list(names[m])
            random.Random(a.seed).shuffle(pool)
            samples[m] = sorted(pool[: alloc[m]])
        (out / "counts.tsv").write_text(
            "module\tmutants\tsampled\n"
            + "".join(f"{m}\t{counts[m]}\t{alloc[m]}\n" for m in pool_modules), encoding="utf-8")
        print("mutants per module:", counts, "sampled:", alloc, flush=True)

    table, rows_by_module = [], {}
    for m in modules:
        if a.collect:
            status = _results(out / f"work-{m}")
            rows = {name: status.get(name, "not checked") for name in samples[m]}
        else:
            rows = run_module(out, m, samples[m], a.children, a.worktree, a.tests)
        rows_by_module[m] = rows
        table.append(summarise(m, rows))
        write_outputs(out, table, rows_by_module, commit, a.seed)
        print("\t".join(str(x) for x in table[-1]), flush=True)
    print(f"summary: {out / 'summary.md'}; survivors: {out / 'survivors.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
