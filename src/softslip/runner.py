"""Run a scenario (or a scenario's uncertainty study) and write the output contract."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .build import Setup, build
from .errors import ParameterError, SoftslipError
from .guards import MAX_MEMORY_DEFAULT, bounds_of, format_bytes, n_grid_samples, record_bytes
from .provenance import provenance
from .results import (
    RunEncoding,
    compute_metrics,
    filtered_peaks,
    software_versions,
    write_run,
)
from .runfolder import RunFolder
from .scenario import Scenario
from .simulator import RunResult, Simulator


@dataclass
class RunOutput:
    """A finished run: the setup, the raw result and the summary that was written."""

    setup: Setup
    result: RunResult
    summary: dict[str, Any]
    out_dir: Path | None


def scene_block(setup: Setup) -> dict[str, Any]:
    """What a viewer needs to draw the run (summary.json "scene")."""
    f = setup.plant
    P = setup.scenario.params
    return {
        "finger": {
            "urdf": str(f.urdf_path) if f.urdf_path is not None else None,
            "package_dirs": list(f.package_dirs),
            "tip_frame": f.tip_frame,
            "base_xyz": list(f.base_xyz),
            "base_rpy": list(f.base_rpy),
            "joint_names": list(f.joint_names),
            "locked_joints": dict(f.locked_joints),
        },
        "tip": {"R": f.tip.R},
        "object": {"a": setup.system.obj.a, "b": setup.system.obj.b, "W": setup.system.obj.W},
        "ground": {"mu": P["ground"]["mu"], "regions": P["ground"]["regions"]},
        "path_xy": setup.path.sample(setup.t_end, 401).tolist(),
    }


def limit_report(setup: Setup, arrays: dict) -> dict[str, Any]:
    """Joint-position and torque limit violations of a run (URDF <limit>), per joint.

    Decision: limits are recorded, not enforced. A joint past its position limit is reported
    with the largest excursion [rad or m] and the first time; a torque beyond the URDF effort is
    reported the same way (the scenario's controller.torque_limits = "stop" stops the run instead).
    Saturating the torque would break the same-step solve of Eq. 18-19.
    """
    f = setup.plant
    model = f.model
    t = arrays["t"]
    q = arrays["q"][:, : f.n]
    tau = arrays["tau"]
    out: dict[str, Any] = {"joint_limits": {}, "torque_limits": {}}
    for j, name in enumerate(f.joint_names):
        lo, hi = float(model.lowerPositionLimit[j]), float(model.upperPositionLimit[j])
        excess = np.maximum(q[:, j] - hi, lo - q[:, j])
        bad = np.flatnonzero(excess > 0)
        out["joint_limits"][name] = {
            "lower": lo, "upper": hi, "n_samples_outside": int(bad.size),
            "max_excursion": float(excess.max()) if bad.size else 0.0,
            "first_time_s": float(t[bad[0]]) if bad.size else None,
        }
        effort = float(model.effortLimit[j])
        over = np.flatnonzero(np.abs(tau[:, j]) > effort) if tau.size else np.array([], int)
        out["torque_limits"][name] = {
            "effort": effort, "n_samples_over": int(over.size),
            "peak_abs_tau": float(np.abs(tau[:, j]).max()) if tau.size else 0.0,
            "first_time_s": float(t[over[0]]) if over.size else None,
        }
    return out


def check_memory(setup: Setup, max_memory: int | None = None) -> int:
    """Estimated bytes of the run's records (:func:`softslip.guards.record_bytes`); raises
    ParameterError, with the estimate, when it exceeds ``max_memory`` (default
    :data:`~softslip.guards.MAX_MEMORY_DEFAULT`, 2 GiB; ``--max-memory`` raises it)."""
    limit = MAX_MEMORY_DEFAULT if max_memory is None else int(max_memory)
    n = setup.system.finger.n if setup.system.finger is not None else 0
    samples = n_grid_samples(setup.dt, setup.t_end)
    need = record_bytes(n, samples)
    if need > limit:
        raise ParameterError(
            f"{setup.scenario.source}: the run's records need about {format_bytes(need)} "
            f"({samples} samples of t_end / dt), beyond the limit {format_bytes(limit)}; "
            "raise it with --max-memory, or shorten sim.t_end or enlarge sim.dt"
        )
    return need


def run_setup(
    setup: Setup,
    out_dir: Path | None = None,
    progress: bool = False,
    *,
    overwrite: bool = False,
    folder: RunFolder | None = None,
    figures: bool | str = False,
    max_memory: int | None = None,
) -> RunOutput:
    """Simulate a built setup; write result.npz, diagnostics.npz and summary.json to out_dir.

    The output folder is checked and locked before the simulation (:class:`RunFolder`; pass an
    open one as ``folder``) and appears whole with one rename after it (docs/conventions.md,
    "Run-folder protocol"); ``figures`` (True, or a file format "png", "svg" or "pdf") also draws the run's
    figures into it before the rename.
    ``overwrite`` replaces an existing run folder whole. Raises ParameterError when the records
    would exceed ``max_memory`` bytes (:func:`check_memory`), OutputError when out_dir cannot be
    written (before the run when it can be told then).
    """
    check_memory(setup, max_memory)
    if folder is None and out_dir is not None:
        folder = RunFolder(out_dir, overwrite=overwrite)
    try:
        return _run_setup(setup, folder, progress, figures)
    finally:
        if folder is not None:
            folder.abort()


def _run_setup(
    setup: Setup, folder: RunFolder | None, progress: bool, figures: bool | str
) -> RunOutput:
    stop = setup.scenario.params["controller"]["torque_limits"] == "stop"
    sim = Simulator(setup.system, setup.controller, stop_on_torque_limit=stop)
    sim.bounds = bounds_of(setup.scenario.params)
    start = time.perf_counter()
    result = sim.run(setup.x0, setup.dt, setup.t_end, progress=progress)
    wall = time.perf_counter() - start
    arrays = result.arrays
    # a contact at zero velocity has zero slip by its constraint; drop the round-off residual
    stuck_c = arrays["state_c"] == 0
    if not setup.system.tip.law.hybrid:  # a LuGre tip is never held at zero slip (s2-15l)
        stuck_c = np.zeros_like(stuck_c)
    residual = float(np.abs(arrays["delta_s"][stuck_c]).max()) if stuck_c.any() else 0.0
    arrays["delta_s"][stuck_c] = 0.0
    # the arrays are final: their npz files compress in the background from here
    encoding = RunEncoding(arrays, folder.run_id) if folder is not None else None
    metrics = (
        compute_metrics(arrays, setup.path, setup.t_end, setup.plant.tip.R)
        if arrays["t"].size >= 2
        else {}
    )
    summary = {
        "run_id": folder.run_id if folder is not None else None,
        "scenario": setup.scenario.name,
        "description": setup.scenario.params.get("description", ""),
        "source": setup.scenario.source,
        "status": result.status,
        "dt": setup.dt,
        "t_end": setup.t_end,
        "t_reached": float(arrays["t"][-1]) if arrays["t"].size else 0.0,
        "wall_time_s": wall,
        "parameters": setup.scenario.params,
        "metrics": metrics,
        "integrator": {
            "scheme": "RK4, fixed step, located slip-to-stick events",
            "n_steps": result.n_steps,
            "n_slip_to_stick_events": result.n_events,
            "n_regularised_solves": result.n_regularised,
            "stationary_slip_residual_max": residual,
            **result.extra_counts(),
        },
        "diagnostics": filtered_peaks(arrays) if arrays["t"].size >= 2 else {},
        "limits": limit_report(setup, arrays),
        "model_repairs": list(setup.plant.repairs),
        "versions": software_versions(),
        "provenance": provenance(setup.scenario.params),
        "scene": scene_block(setup),
    }
    if folder is None:
        return RunOutput(setup, result, summary, None)
    write_run(folder.path, arrays, summary, folder=folder, encoding=encoding)
    if figures and arrays["t"].size >= 2:
        from .figures import run_figures

        fmt = figures if isinstance(figures, str) else "png"
        run_figures(folder.tmp, folder.tmp / "figures", format=fmt)
    return RunOutput(setup, result, summary, folder.commit())


def build_checked(scenario: Scenario) -> Setup:
    """:func:`build`, with every failure as a one-line SoftslipError naming the scenario.

    build() raises SoftslipError for the inputs it checks; any other exception (an arithmetic
    error in a path of extreme parameters, a Pinocchio RuntimeError for a scaled model, ...) is
    still a property of the input, so it becomes a ParameterError with its type and message.
    """
    try:
        return build(scenario)
    except SoftslipError:
        raise
    except Exception as exc:
        msg = " ".join(str(exc).split())[:300]
        raise ParameterError(
            f"{scenario.source}: scenario {scenario.name!r} cannot be built: "
            f"{type(exc).__name__}: {msg}"
        ) from exc


def run_scenario(
    scenario: Scenario,
    out_dir: Path | None = None,
    progress: bool = False,
    *,
    overwrite: bool = False,
    figures: bool | str = False,
    max_memory: int | None = None,
) -> RunOutput:
    """Build and run one scenario (out_dir is checked and locked before the build)."""
    folder = RunFolder(out_dir, overwrite=overwrite) if out_dir is not None else None
    try:
        setup = build_checked(scenario)
        return run_setup(setup, progress=progress, folder=folder, figures=figures,
                         max_memory=max_memory)
    finally:
        if folder is not None:
            folder.abort()


# ---------------------------------------------------------------------------- study (scenario 3)
def study_samples(scenario: Scenario) -> list[dict[str, Any]]:
    """The plant perturbations of an uncertainty study (a thin view of softslip.study).

    Each sample scales every link length and mass of the plant finger and the object's mass by a
    factor drawn uniformly in [1 - range, 1 + range]; the one-at-a-time samples set one parameter
    to 1 - range and 1 + range with the others nominal. The controller keeps the nominal model.
    Sample i's draws follow from (seed, i) alone (softslip.study.samples).
    """
    from .study import from_scenario, iter_samples

    out = []
    for s in iter_samples(from_scenario(scenario)):
        out.append(
            {
                "label": s.label,
                "link_length_scale": s.values["plant.link_length_scale"],
                "link_mass_scale": s.values["plant.link_mass_scale"],
                "object_mass_scale": s.values["plant.object_mass_scale"],
            }
        )
    return out


def run_study(
    scenario: Scenario, out_dir: Path, progress: bool = False, *, overwrite: bool = True
) -> dict[str, Any]:
    """Run every sample of the scenario's study in this process (softslip.study.run_study).

    Kept for callers of the earlier API (``softslip paper``): starts again from zero
    (``restart``), writes samples.csv, samples.parquet (with the cluster extra), study.json and
    the figures into out_dir, and returns study.json's content plus ``"samples"``: the rows.
    ``overwrite`` is accepted for the earlier API's callers; the study always restarts.
    """
    from .study import from_scenario
    from .study import run_study as _run_study

    result = _run_study(
        from_scenario(scenario), Path(out_dir), progress=progress, restart=True
    )
    return {**result.study, "samples": result.rows}
