"""``softslip bench``: the project's benchmark of the step loop (docs/performance.md).

For every built-in scenario (paper-s3: the nominal plant; its study's samples perturb it, and
the first sample stops at 1 ms) it builds the setup once, then
times :meth:`softslip.simulator.Simulator.run` alone (best of ``repeat``) and reports:

* ``wall_s``: the simulation's wall time [s] (the best run; no build, no writing);
* ``us_per_step``: wall time per grid step [us];
* ``solves_per_step``: solves of Eq. 26 per grid step (System.n_solves);
* ``computes_per_step``: Pinocchio passes of the plant finger per grid step (Finger.n_compute);
* ``substeps_per_step``: RK4 trial steps per grid step (1.0 when no step is split);
* ``rtf``: real-time factor, simulated time / wall time (above 1: faster than real time).

Then how the cost grows with the work: us per step against the number of finger joints (the
table's rows, one per joint count: the scenario files name the fingers), the run time against
t_end (1, 2, 4, 8 s; the built-in scenario with a line path and the fewest joints, since a line
path is defined at any time while the paper's Eq. 27 path is not beyond about 2.2 s) and
against dt (2, 1, 0.5, 0.25 ms; paper-s1), and the cost of each friction law: paper-s1 with
each registered law (softslip.contact.law_names: ellipsoid, patch, lugre) at the tip and at the
ground, the other contact keeping the ellipsoid, with the ratio of its us per step to the
ellipsoid's and how its Table-1 rows are computed (``compiled (stage kernel)``: the
ellipsoid's, inside the step's kernel; ``compiled (law kernel)``: the law's own compiled
``table1_numbers``, softslip._law_kernels; ``Python``: its Table-1 methods; docs/friction-laws.md).

When the MuJoCo twin is installed (``softslip.mujoco.run_twin``), each scenario is also run in
MuJoCo in the same process at the same dt, and the ratio softslip / MuJoCo of the simulation
wall times is printed. The machine, the library versions, whether OPENBLAS_CORETYPE was set,
the load average and the date go into the output. Only ratios measured in one sitting compare;
absolute numbers depend on the machine and its load.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import time
from pathlib import Path
from typing import Any

SCALING_T_END = (1.0, 2.0, 4.0, 8.0)
SCALING_DT = (2e-3, 1e-3, 5e-4, 2.5e-4)
DT_SCENARIO = "paper-s1"
LAW_SCENARIO = "paper-s1"


def t_end_scenario() -> str:
    """The built-in scenario for the t_end scaling: a line path (defined at any time), no
    study, fewest finger joints (then by name)."""
    from .scenario import builtin_names, load_scenario

    cands = []
    for name in builtin_names():
        p = load_scenario(name).params
        if p["path"]["kind"] == "line" and "study" not in p:
            cands.append((len(p["finger"]["ik_seed"]), name))
    if not cands:
        raise ValueError("no built-in scenario with a line path for the t_end scaling")
    return min(cands)[1]


def machine_info() -> dict[str, Any]:
    """Machine, versions and load: what a benchmark's numbers depend on."""
    from .results import software_versions

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = list(os.getloadavg())
    except OSError:
        load = None
    versions = software_versions()
    try:
        from importlib import metadata

        versions["mujoco"] = metadata.version("mujoco")
    except Exception:
        versions["mujoco"] = "not installed"
    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "platform": platform.platform(),
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "load_average": load,
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "not set"),
        "versions": versions,
        "pinocchio_pass": _pinocchio_pass(),
        "kernels": _kernels_mode(),
    }


def _kernels_mode() -> str:
    """Where the step kernels' machine code comes from (softslip._aot.status): ahead of time,
    or numba's JIT and why."""
    from . import _aot

    return _aot.status()


def _pinocchio_pass() -> str:
    """How the finger's Pinocchio pass runs (softslip.robot.native.status)."""
    from .robot import native

    return native.status()


def _scenario(name: str, overrides: dict[str, Any] | None = None):
    """A built-in scenario (a study scenario with its nominal plant, as a run of it builds)."""
    from .scenario import load_scenario

    sc = load_scenario(name)
    if overrides:
        sc = sc.with_overrides(overrides)
    return sc


def law_rows(law) -> str:
    """How a friction law's Table-1 rows are computed in a step: ``compiled (stage kernel)`` (the
    ellipsoid: inside softslip._kernels' stage), ``compiled (law kernel)`` (the law's own
    FrictionLaw.table1_numbers, e.g. patch and LuGre: softslip._law_kernels) or ``Python`` (the
    law's Table-1 methods)."""
    from .contact.base import FrictionLaw

    if getattr(law, "compiled_rows", False):
        return "compiled (stage kernel)"
    own = getattr(type(law), "table1_numbers", FrictionLaw.table1_numbers)
    return "Python" if own is FrictionLaw.table1_numbers else "compiled (law kernel)"


def time_scenario(scenario, repeat: int = 3) -> dict[str, Any]:
    """Time Simulator.run of one scenario, best of ``repeat`` (counts from the best run)."""
    from .build import build
    from .simulator import Simulator

    setup = build(scenario)
    stop = setup.scenario.params["controller"]["torque_limits"] == "stop"
    finger, system = setup.system.finger, setup.system
    best: dict[str, Any] | None = None
    for _ in range(max(1, repeat)):
        sim = Simulator(system, setup.controller, stop_on_torque_limit=stop)
        s0, c0 = system.n_solves, finger.n_compute
        t0 = time.perf_counter()
        run = sim.run(setup.x0, setup.dt, setup.t_end)
        wall = time.perf_counter() - t0
        if best is None or wall < best["wall_s"]:
            steps = max(run.n_steps, 1)
            best = {
                "scenario": scenario.name,
                "n_joints": finger.n,
                "dt": setup.dt,
                "t_end": setup.t_end,
                "status": run.status,
                "n_steps": run.n_steps,
                "wall_s": wall,
                "us_per_step": 1e6 * wall / steps,
                "solves_per_step": (system.n_solves - s0) / steps,
                "computes_per_step": (finger.n_compute - c0) / steps,
                "substeps_per_step": 1.0 + run.extra.get("n_substeps", 0) / steps,
                "rtf": run.n_steps * setup.dt / wall,
                "law_rows": [law_rows(c.law) for c in (system.tip, system.ground)],
            }
    assert best is not None
    return best


def time_mujoco(scenario) -> dict[str, Any] | None:
    """The MuJoCo twin's simulation wall time for the scenario, or None if not installed."""
    try:
        import softslip.mujoco as twin

        run_twin = twin.run_twin
    except (ImportError, AttributeError):
        return None
    try:
        out = run_twin(scenario, out_dir=None, progress=False)
        s = out.summary
        return {"wall_s": float(s["wall_time_s"]), "status": s.get("status")}
    except Exception as exc:  # a twin that cannot run this scenario is reported, not fatal
        return {"wall_s": None, "status": f"not run: {type(exc).__name__}: {exc}"}


def run_bench(
    names: list[str] | None = None,
    repeat: int = 3,
    scaling: bool = True,
    mujoco: bool = True,
    progress: bool = False,
) -> dict[str, Any]:
    """Benchmark the built-in scenarios (or ``names``); see the module docstring."""
    from .scenario import builtin_names

    names = list(names) if names else builtin_names()
    out: dict[str, Any] = {"machine": machine_info(), "repeat": repeat, "scenarios": []}
    twin_found = None
    for name in names:
        if progress:
            print(f"  timing {name} ...", flush=True)
        sc = _scenario(name)
        row = time_scenario(sc, repeat)
        row["name"] = name
        if mujoco:
            mj = time_mujoco(sc)
            twin_found = mj is not None if twin_found is None else twin_found
            if mj is not None:
                row["mujoco_wall_s"] = mj["wall_s"]
                row["mujoco_status"] = mj["status"]
                row["ratio_to_mujoco"] = row["wall_s"] / mj["wall_s"] if mj["wall_s"] else None
        out["scenarios"].append(row)
    out["mujoco"] = "installed" if twin_found else "MuJoCo twin not installed"
    if scaling:
        rows = sorted(out["scenarios"], key=lambda r: (r["n_joints"], r["name"]))
        out["joints"] = [
            {"scenario": r["name"], "n_joints": r["n_joints"], "us_per_step": r["us_per_step"]}
            for r in rows
        ]
        t_name = t_end_scenario()
        out["t_end_scenario"] = t_name
        out["t_end"] = []
        for T in SCALING_T_END:
            if progress:
                print(f"  timing {t_name} t_end = {T} s ...", flush=True)
            row = time_scenario(_scenario(t_name, {"sim.t_end": T}), repeat)
            out["t_end"].append({k: row[k] for k in ("t_end", "wall_s", "us_per_step", "status")})
        out["dt"] = []
        for dt in SCALING_DT:
            if progress:
                print(f"  timing {DT_SCENARIO} dt = {dt * 1e3:g} ms ...", flush=True)
            row = time_scenario(_scenario(DT_SCENARIO, {"sim.dt": dt}), repeat)
            out["dt"].append(
                {k: row[k] for k in ("dt", "wall_s", "us_per_step", "substeps_per_step", "status")}
            )
        out["laws"] = time_laws(repeat, progress)
    return out


def time_laws(repeat: int = 3, progress: bool = False) -> list[dict[str, Any]]:
    """us per step of LAW_SCENARIO with each registered friction law at each contact."""
    from .contact import law_names

    rows: list[dict[str, Any]] = []
    base: dict[str, float] = {}  # the ellipsoid's us per step, timed beside the others
    for where in ("tip", "ground"):
        for law in law_names():
            if progress:
                print(f"  timing {LAW_SCENARIO} with [{where}] law = {law} ...", flush=True)
            row = time_scenario(_scenario(LAW_SCENARIO, {f"{where}.law": law}), repeat)
            if law == "ellipsoid":
                base[where] = row["us_per_step"]
            rows.append({"where": where, "law": law, **{
                k: row[k] for k in ("wall_s", "us_per_step", "solves_per_step", "status")},
                "rows": row["law_rows"][0 if where == "tip" else 1]})
    for r in rows:
        b = base.get(r["where"])
        r["ratio_to_ellipsoid"] = r["us_per_step"] / b if b else None
    return rows


def _short(status: str) -> str:
    return "ok" if status == "ok" else "STOP: " + status[:40]


def format_bench(res: dict[str, Any]) -> str:
    """The human-readable tables of :func:`run_bench`'s result."""
    m = res["machine"]
    v = m["versions"]
    lines = [
        f"softslip bench, {m['date']}; {m['cpu']} ({m['cpu_count']} cores), {m['platform']}",
        f"python {v.get('python')}, softslip {v.get('softslip')}, pin {v.get('pin')}, "
        f"numpy {v.get('numpy')}, mujoco {v.get('mujoco')}; OPENBLAS_CORETYPE "
        f"{m['OPENBLAS_CORETYPE']}; load average {m['load_average']}",
        f"Pinocchio pass: {m.get('pinocchio_pass', 'not recorded')}",
        f"step kernels: {m.get('kernels', 'not recorded')}",
        f"best of {res['repeat']}; simulation only (no build, no writing)",
        "",
        f"{'scenario':24s} {'n':>2s} {'wall [s]':>9s} {'us/step':>9s} {'solves':>7s} "
        f"{'computes':>8s} {'substeps':>8s} {'RTF':>7s}  status",
    ]
    for r in res["scenarios"]:
        lines.append(
            f"{r['name']:24s} {r['n_joints']:2d} {r['wall_s']:9.3f} {r['us_per_step']:9.1f} "
            f"{r['solves_per_step']:7.2f} {r['computes_per_step']:8.2f} "
            f"{r['substeps_per_step']:8.3f} {r['rtf']:7.2f}  {_short(r['status'])}"
        )
    lines.append("")
    if res.get("mujoco") == "installed":
        lines.append(f"{'scenario':24s} {'softslip [s]':>12s} {'MuJoCo [s]':>11s} {'ratio':>7s}")
        for r in res["scenarios"]:
            mj = r.get("mujoco_wall_s")
            ratio = r.get("ratio_to_mujoco")
            lines.append(
                f"{r['name']:24s} {r['wall_s']:12.3f} "
                f"{(f'{mj:11.4f}' if mj else '        n/a')} "
                f"{(f'{ratio:7.1f}' if ratio else '    n/a')}"
                + ("" if r.get("mujoco_status") == "ok" else f"  ({r.get('mujoco_status')})")
            )
    else:
        lines.append("MuJoCo twin not installed")
    if "joints" in res:
        lines += ["", "us per step against finger joints:"]
        for r in res["joints"]:
            lines.append(f"  {r['scenario']:16s} n = {r['n_joints']}  {r['us_per_step']:9.1f} us")
        lines += ["", f"run time against t_end ({res['t_end_scenario']}):"]
        for r in res["t_end"]:
            lines.append(
                f"  t_end = {r['t_end']:4g} s  {r['wall_s']:8.3f} s  {r['us_per_step']:8.1f} us/step"
                f"  {_short(r['status'])}"
            )
        lines += ["", f"run time against dt ({DT_SCENARIO}):"]
        for r in res["dt"]:
            lines.append(
                f"  dt = {r['dt'] * 1e3:5g} ms  {r['wall_s']:8.3f} s  {r['us_per_step']:8.1f} us/step"
                f"  {r['substeps_per_step']:6.3f} substeps/step  {_short(r['status'])}"
            )
    if res.get("laws"):
        lines += ["", f"friction laws ({LAW_SCENARIO}; the other contact: ellipsoid):"]
        for r in res["laws"]:
            ratio = r["ratio_to_ellipsoid"]
            lines.append(
                f"  {'[' + r['where'] + ']':>8s} law = {r['law']:10s} {r['wall_s']:8.3f} s"
                f"  {r['us_per_step']:9.1f} us/step"
                + (f"  {ratio:5.2f}x the ellipsoid" if ratio else "")
                + f"  {r.get('rows', ''):23s}  {_short(r['status'])}"
            )
    return "\n".join(lines)


def main(
    names: list[str] | None = None,
    repeat: int = 3,
    scaling: bool = True,
    json_path: Path | None = None,
    mujoco: bool = True,
) -> int:
    """``softslip bench``: print the tables; write the JSON (atomically) when asked."""
    from .results import atomic_write_text

    res = run_bench(names, repeat=repeat, scaling=scaling, mujoco=mujoco)
    print(format_bench(res))
    if json_path is not None:
        atomic_write_text(Path(json_path), json.dumps(res, indent=2))
    return 0
