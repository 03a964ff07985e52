"""Run every built-in scenario at two source trees and compare every summary.json metric.

A refactor for speed must not change results (docs/performance.md). This script exports the base
commit with ``git archive`` into a temporary folder, runs the same scenarios there and in the
working tree, each in its own subprocess with that tree's ``src/`` first on ``PYTHONPATH`` (the
subprocess checks that ``softslip`` really came from that tree and fails otherwise), and prints
one row per number: base value, head value, relative difference and whether it is within the
tolerance (relative 1e-6, or absolute 1e-9 for values near zero). Status strings must be
identical. Exit code 0 when everything agrees, 1 otherwise.

    python benchmarks/compare_commits.py [--base 99d3309] [--s3-samples 5] [--only NAME ...]
        [--ulp-probe] [--set KEY=VALUE ...]

``--set KEY=VALUE`` overrides a scenario key in every run and timing of both trees (e.g.
``--set tip.law=patch``: a friction law at one contact).

``--ulp-probe`` runs the base twice more, with the tip's and then the ground's friction
coefficient one ulp higher (about 2e-16 relative), and prints, for every quantity outside the
tolerance, how far the base itself moves under such a round-off-sized change (the larger of the
two). Some scenarios (a slowly sliding contact that RK4 with
the stiff friction direction resolves only at dt/256, then sticks) amplify round-off to 1e-5:
there no reordering of floating-point sums can stay within 1e-6, and the probe shows it. The exit
code stays strict (1 when any quantity is outside the tolerance).

Compared per run: ``status``, ``t_reached``, every entry of ``metrics`` and the integrator's
counters (events, sub-steps, regularised solves).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
REL_TOL = 1e-6
ABS_TOL = 1e-9

# runs in the subprocess: argv = [tree, names...]; prints one JSON object on the last line
_WORKER = r"""
import copy, json, os, sys, time
from pathlib import Path
tree = Path(sys.argv[1]).resolve()
NUDGE = os.environ.get("SOFTSLIP_COMPARE_NUDGE", "")
SET = json.loads(os.environ.get("SOFTSLIP_COMPARE_SET", "{}"))
import softslip
src = Path(softslip.__file__).resolve()
if tree not in src.parents:
    raise SystemExit(f"softslip was imported from {src}, not from {tree}")
from softslip.runner import run_scenario, study_samples
from softslip.scenario import load_scenario, strip_none, validate
n_s3 = int(sys.argv[2])
out = {"_softslip_file": str(src)}
for name in sys.argv[3:]:
    sc = load_scenario(name)
    jobs = []
    if "study" in sc.params:
        base = {k: copy.deepcopy(v) for k, v in sc.params.items() if k != "study"}
        for sample in study_samples(sc)[:n_s3]:
            raw = copy.deepcopy(base)
            raw["name"] = f"{sc.name}/{sample['label']}"
            raw["plant"] = {k: sample[k] for k in
                            ("link_length_scale", "link_mass_scale", "object_mass_scale")}
            jobs.append((raw["name"], validate(strip_none(raw), sc.source)))
    else:
        jobs.append((name, sc))
    for label, job in jobs:
        if SET:  # --set KEY=VALUE: the same overrides in both trees
            job = job.with_overrides(SET)
        if NUDGE:  # --ulp-probe: the tip's (or the ground's) mu one ulp up
            import math
            key = NUDGE if job.params.get("finger") else "ground"
            job = job.with_overrides({f"{key}.mu": math.nextafter(job.params[key]["mu"], math.inf)})
        t0 = time.perf_counter()
        run = run_scenario(job)
        s = run.summary
        out[label] = {
            "status": s["status"],
            "t_reached": s["t_reached"],
            "metrics": s["metrics"],
            "integrator": {k: v for k, v in s["integrator"].items()
                           if isinstance(v, (int, float)) and k != "scheme"},
            "_wall_s": s["wall_time_s"],
            "_process_s": time.perf_counter() - t0,
        }
print(json.dumps(out))
"""


# runs in the subprocess: argv = [tree, name, repeat]; best-of-repeat Simulator.run wall time
# after a 10-step warm-up run
_TIMER = r"""
import sys, time
from pathlib import Path
tree = Path(sys.argv[1]).resolve()
import softslip
assert tree in Path(softslip.__file__).resolve().parents, softslip.__file__
from softslip.build import build
from softslip.scenario import load_scenario
from softslip.simulator import Simulator
import json, os
SET = json.loads(os.environ.get("SOFTSLIP_COMPARE_SET", "{}"))
sc = load_scenario(sys.argv[2]).with_overrides(SET) if SET else load_scenario(sys.argv[2])
setup = build(sc)
# warm-up: 10 steps, so that one-off costs (loading compiled kernels from their cache, first
# calls) stay out of the per-step figure; both trees get the same
warm = build(sc.with_overrides({"sim.t_end": 10 * setup.dt}))
Simulator(warm.system, warm.controller).run(warm.x0, warm.dt, warm.t_end)
best = float("inf")
for _ in range(int(sys.argv[3])):
    sim = Simulator(setup.system, setup.controller)
    t0 = time.perf_counter()
    run = sim.run(setup.x0, setup.dt, setup.t_end)
    best = min(best, time.perf_counter() - t0)
print(best, run.n_steps)
"""


_OVERRIDES: dict = {}  # --set KEY=VALUE, for every run and timing of both trees


def _env(tree: Path) -> dict:
    env = dict(os.environ)
    if _OVERRIDES:
        env["SOFTSLIP_COMPARE_SET"] = json.dumps(_OVERRIDES)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(tree / "src"), str(tree / "viz")] + ([env["PYTHONPATH"]] if "PYTHONPATH" in env else [])
    )
    return env


def time_side_by_side(base: Path, head: Path, names: list[str], rounds: int) -> list[tuple]:
    """Best Simulator.run wall time per tree, base and head alternating ``rounds`` times."""
    out = []
    for name in names:
        best = {"base": math.inf, "head": math.inf}
        steps = 0
        for _ in range(rounds):
            for key, tree in (("base", base), ("head", head)):
                proc = subprocess.run(
                    [sys.executable, "-c", _TIMER, str(tree), name, "1"],
                    env=_env(tree), cwd=tempfile.gettempdir(), capture_output=True, text=True,
                )
                if proc.returncode != 0:
                    raise SystemExit(f"timing {name} at {tree} failed:\n{proc.stderr[-2000:]}")
                wall, steps = proc.stdout.split()
                best[key] = min(best[key], float(wall))
        out.append((name, best["base"], best["head"], int(steps)))
    return out


def builtin_names(tree: Path) -> list[str]:
    return sorted(p.stem for p in (tree / "src/softslip/scenarios").glob("*.toml"))


def run_tree(tree: Path, names: list[str], n_s3: int, nudge: str = "") -> dict:
    """Run the scenarios with ``tree/src`` first on the path; return the worker's JSON.

    nudge: "tip" or "ground": run each scenario with that contact's mu one ulp higher
    (``math.nextafter``; the ground's for a scenario without a finger): the base's own
    sensitivity to a round-off-sized change (--ulp-probe).
    """
    env = _env(tree)
    if nudge:
        env["SOFTSLIP_COMPARE_NUDGE"] = nudge
    proc = subprocess.run(
        [sys.executable, "-c", _WORKER, str(tree), str(n_s3), *names],
        env=env,
        cwd=tempfile.gettempdir(),  # not the repo: nothing is imported from the current folder
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        raise SystemExit(f"run at {tree} failed:\n{proc.stderr[-4000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def export_commit(commit: str, dest: Path) -> Path:
    """``git archive`` of commit into dest (a plain folder: no git state is touched)."""
    archive = subprocess.run(
        ["git", "-C", str(REPO), "archive", "--format=tar", commit],
        check=True,
        capture_output=True,
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return dest


def _flatten(prefix: str, value, out: dict) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else k, v, out)
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _flatten(f"{prefix}[{i}]", v, out)
    else:
        out[prefix] = value


def compare(base: dict, head: dict) -> list[dict]:
    """One row per compared quantity: label, key, base, head, rel, ok."""
    rows = []
    for label in sorted(k for k in base if not k.startswith("_")):
        b_flat: dict = {}
        h_flat: dict = {}
        _flatten("", {k: v for k, v in base[label].items() if not k.startswith("_")}, b_flat)
        _flatten("", {k: v for k, v in head.get(label, {}).items() if not k.startswith("_")}, h_flat)
        for key in sorted(set(b_flat) | set(h_flat)):
            bv, hv = b_flat.get(key, "<missing>"), h_flat.get(key, "<missing>")
            rel = None
            if isinstance(bv, (int, float)) and isinstance(hv, (int, float)) and not (
                isinstance(bv, bool) or isinstance(hv, bool)
            ):
                bf, hf = float(bv), float(hv)
                if math.isnan(bf) or math.isnan(hf):
                    ok = math.isnan(bf) and math.isnan(hf)
                elif math.isinf(bf) or math.isinf(hf):
                    ok = bf == hf
                else:
                    diff = abs(hf - bf)
                    scale = max(abs(bf), abs(hf))
                    rel = diff / scale if scale > 0 else 0.0
                    ok = diff <= ABS_TOL or rel <= REL_TOL
            else:
                ok = bv == hv
            rows.append({"run": label, "key": key, "base": bv, "head": hv, "rel": rel, "ok": ok})
    return rows


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.10g}"
    s = str(v)
    return s if len(s) <= 38 else s[:35] + "..."


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="99d3309", help="base commit (default: 99d3309)")
    ap.add_argument("--head", type=Path, default=REPO, help="tree to compare (default: this one)")
    ap.add_argument("--s3-samples", type=int, default=5, help="paper-s3 samples to run")
    ap.add_argument("--only", nargs="*", default=None, help="scenario names (default: all)")
    ap.add_argument("--json", type=Path, default=None, help="write the rows as JSON")
    ap.add_argument(
        "--speed", nargs="*", default=None, metavar="NAME",
        help="also time these scenarios side by side, base and head alternating (best of rounds)",
    )
    ap.add_argument("--rounds", type=int, default=3, help="rounds for --speed (default 3)")
    ap.add_argument("--speed-only", action="store_true", help="skip the metric comparison")
    ap.add_argument(
        "--ulp-probe", action="store_true",
        help="also run the base with mu one ulp higher and show, for each quantity outside the "
        "tolerance, how far the base itself moves under that round-off-sized change",
    )
    ap.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="override a scenario key in every run of both trees (e.g. tip.law=patch; VALUE is "
        "read as JSON if it parses, else as a string); repeatable",
    )
    args = ap.parse_args(argv)
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            ap.error(f"--set takes KEY=VALUE, got {item!r}")
        try:
            _OVERRIDES[key] = json.loads(value)
        except json.JSONDecodeError:
            _OVERRIDES[key] = value
    head = args.head.resolve()
    names = args.only or builtin_names(head)
    with tempfile.TemporaryDirectory(prefix="softslip-base-") as tmp:
        base_tree = export_commit(args.base, Path(tmp))
        speed_rows = (
            time_side_by_side(base_tree, head, args.speed or ["paper-s1"], args.rounds)
            if args.speed is not None or args.speed_only
            else []
        )
        if speed_rows:
            print(f"side-by-side Simulator.run, best of {args.rounds} alternating rounds:")
            for name, tb, th, steps in speed_rows:
                print(
                    f"  {name:16s} base {tb:7.3f} s ({1e6 * tb / steps:6.0f} us/step)  head "
                    f"{th:7.3f} s ({1e6 * th / steps:6.0f} us/step)  speed-up {tb / th:5.2f}x"
                )
            print()
        if args.speed_only:
            return 0
        if not args.only:  # scenarios added since the base have nothing to compare with
            added = sorted(set(names) - set(builtin_names(base_tree)))
            if added:
                print(f"not in the base (skipped): {', '.join(added)}")
            names = [n for n in names if n not in added]
        base = run_tree(base_tree, names, args.s3_samples)
        new = run_tree(head, names, args.s3_samples)
        probes = (
            [run_tree(base_tree, names, args.s3_samples, nudge=c) for c in ("tip", "ground")]
            if args.ulp_probe
            else []
        )
    if _OVERRIDES:
        print(f"overrides (both trees): {_OVERRIDES}")
    print(f"base: {args.base} ({base['_softslip_file']})")
    print(f"head: {head} ({new['_softslip_file']})")
    rows = compare(base, new)
    w = max(len(r["run"]) for r in rows)
    k = max(len(r["key"]) for r in rows)
    print(f"{'run':{w}s}  {'quantity':{k}s}  {'base':>18s}  {'head':>18s}  {'rel diff':>9s}  ok")
    for r in rows:
        rel = "" if r["rel"] is None else f"{r['rel']:.1e}"
        print(
            f"{r['run']:{w}s}  {r['key']:{k}s}  {_fmt(r['base']):>18s}  {_fmt(r['head']):>18s}"
            f"  {rel:>9s}  {'yes' if r['ok'] else 'NO'}"
        )
    bad = [r for r in rows if not r["ok"]]
    if probes and bad:
        spread: dict = {}
        for probe in probes:  # the larger of the two probes' changes, per quantity
            for r in compare(base, probe):
                key = (r["run"], r["key"])
                if r["rel"] is not None and (key not in spread or r["rel"] > spread[key]["rel"]):
                    spread[key] = r
        print(
            "\n--ulp-probe: quantities outside the tolerance, and the base's own largest change "
            "when the tip's or the ground's mu moves one ulp (round-off: the head's difference "
            "is at most 10 times that change)"
        )
        print(f"{'run':{w}s}  {'quantity':{k}s}  {'head rel diff':>13s}  {'base 1-ulp rel':>14s}  verdict")
        for r in bad:
            p = spread.get((r["run"], r["key"]))
            prel = p["rel"] if p is not None else None
            verdict = (
                "round-off" if r["rel"] is not None and prel is not None and r["rel"] <= 10 * prel
                else "NO"
            )
            r["base_ulp_rel"], r["verdict"] = prel, verdict
            prs = "" if prel is None else f"{prel:.1e}"
            rs = "" if r["rel"] is None else f"{r['rel']:.1e}"
            print(f"{r['run']:{w}s}  {r['key']:{k}s}  {rs:>13s}  {prs:>14s}  {verdict}")
    worst = max((r["rel"] for r in rows if r["rel"] is not None), default=0.0)
    print(
        f"\n{len(rows)} quantities over {len({r['run'] for r in rows})} runs; "
        f"largest relative difference {worst:.2e}; {len(bad)} outside rel {REL_TOL:g} / "
        f"abs {ABS_TOL:g} or not identical"
    )
    speed = [
        (lbl, base[lbl]["_wall_s"], new[lbl]["_wall_s"])
        for lbl in sorted(base)
        if not lbl.startswith("_") and lbl in new
    ]
    print("\nsimulation wall time (one run each, same sitting; ratios only):")
    for lbl, tb, th in speed:
        print(f"  {lbl:{w}s}  base {tb:8.3f} s  head {th:8.3f} s  speed-up {tb / th:6.2f}x")
    if args.json is not None:
        args.json.write_text(json.dumps({"rows": rows, "wall": speed}, indent=1, default=str))
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
