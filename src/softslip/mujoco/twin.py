"""The MuJoCo twin of a scenario: the scenario's own controller drives MuJoCo's state.

Data flow (the same as softslip.runner's): scenario -> softslip.build (finger, object, controller,
start state) -> MJCF (softslip.mujoco.mjcf) -> this loop -> the result contract (result.npz,
diagnostics.npz, summary.json via softslip.results.write_run) plus ``model.xml``, the generated
MJCF, which MuJoCo's viewer opens (``python -m mujoco.viewer --mjcf=DIR/model.xml``).

One grid step t_k -> t_k+1 (dt = the scenario's sim.dt unless [mujoco] dt is set):

1. read q_r, q_r', the object's pose (x, y, theta) and twist from MuJoCo; the contact wrenches
   from ``mj_contactForce`` (those of the step that ended at t_k: the "delayed" reading);
2. the soft-tip stand-in (docs/mujoco.md): MuJoCo's tip is a rigid sphere of radius d(tip_N);
   the controller's d is inferred from the measured normal force through the tip's power law,
   ``d = d(N_c)`` (Eq. 8, 25), and it sees the contact plane at ``z_t - d``, so its normal loop
   ``K_Np (z_c + d_des - z_t)`` becomes ``K_Np (d_des - d(N_c))``: the paper's loop on a soft
   tip, with MuJoCo's penetration in place of the tip's compression. Without a tip contact
   (N_c = 0) d is the geometric ``z_t - z_top``;
3. ``terms = finger.compute(q_r, v_r, d, d', plane_z)`` on the plant's Pinocchio model, the slip
   twist and lambda_c(d) (Eq. 13) as softslip computes them, and the controller's
   ``output(t, q_r, v_r, q_o, v_o, terms, plane_z, slip)`` with ``reading = "delayed"`` (MuJoCo
   cannot solve the controller in the same step as its contacts): tau = tau_0 - J_c^T F_c(t_k);
4. ``qfrc_applied = tau`` on the finger's joints, ``mj_step``; the controller's ``step_end``
   takes the wrench of the step just taken.

Start: the scenario's start state (build.py: the finger by IK over the path's start, at rest).
The object first settles on the ground for 0.05 s with the finger held, then the tip is lowered
by IK onto the settled top face: it touches with zero force, where softslip's tip starts pressing
with N_ini (a search for the penetration that gives N_ini was tried and dropped: with the finger
held kinematically, MuJoCo's squeezed object jumps between 0 and ~1.7 N over 1e-15 m of
penetration). The delayed sensor's first reading is therefore zero.

Contact states: MuJoCo's soft friction creeps, so a contact is recorded as stationary (state 0)
while its slip speed in the limit-surface metric is below STICK_SPEED, else as slipping (2).

Stops, with the records kept and the cause in ``status``: a non-finite state; the soft tip
lifting off (no tip contact and the gap beyond what the soft tip of radius R would bridge); the
contact point leaving the object's top face; N_des beyond what the tip can carry; a joint
torque beyond the URDF effort with ``controller.torque_limits = "stop"``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from types import SimpleNamespace

import mujoco
import numpy as np

from ..build import build
from ..control.robust import RobustSlipController
from ..errors import ParameterError
from ..results import (
    RESULT_KEYS,
    atomic_write_text,
    compute_metrics,
    contract_records,
    filtered_peaks,
    software_versions,
    write_run,
)
from ..runfolder import RunFolder
from ..runner import RunOutput, limit_report, scene_block
from ..scenario import Scenario
from ..simulator import RunResult
from .mjcf import build_mjcf
from .params import friction_vector, options_from_scenario
from .wrench import contact_wrenches

STICK_SPEED = 1e-3  # m/s: slip speed below which a MuJoCo contact is recorded as stationary


class _Stop(Exception):
    pass


def run_twin(
    scenario: Scenario,
    out_dir: Path | None = None,
    progress: bool = False,
    *,
    overwrite: bool = False,
    **overrides,
) -> RunOutput:
    """Run a scenario in MuJoCo with the scenario's own controller; write the result contract.

    Args:
        scenario: a validated scenario (its [mujoco] section sets the MuJoCo options).
        out_dir: run folder (result.npz, diagnostics.npz, summary.json, model.xml), or None.
        progress: show a progress bar.
        overwrite: replace an existing run folder whole (the run-folder protocol of
            docs/conventions.md: the folder is checked and locked before the simulation and
            appears, model.xml included, with one rename after it).
        overrides: [mujoco] keys that win over the scenario's (e.g. ``impratio=1``).

    Returns:
        softslip.runner.RunOutput; ``summary["wall_time_s"]`` is the time of the simulation
        loop only (the MJCF compile and the result writing are not counted).
    """
    folder = RunFolder(out_dir, overwrite=overwrite) if out_dir is not None else None
    try:
        return _run_twin(scenario, folder, progress, overrides)
    finally:
        if folder is not None:
            folder.abort()


def _run_twin(
    scenario: Scenario, folder: RunFolder | None, progress: bool, overrides: dict
) -> RunOutput:
    setup = build(scenario)
    P = scenario.params
    opts = options_from_scenario(scenario, **overrides)
    plant = setup.plant
    tip = plant.tip
    obj = setup.system.obj
    ground = setup.system.ground
    lam_c0 = tip.lambda_c(tip.d_of_N(opts.tip_N))
    R_mj = tip.d_of_N(opts.tip_N)  # the tip sphere: d at tip_N (Eq. 25)
    twin = build_mjcf(
        obj,
        opts,
        mu_g=P["ground"]["mu"],
        lam_g=obj.lambda_g,
        g=P["sim"]["g"],
        finger=plant,
        mu_c=P["tip"]["mu"],
        lam_c=lam_c0,
        tip_radius=R_mj,
        tip_solref=opts.tip_solref,
        name=f"softslip-twin {scenario.name}",
    )
    dt = opts.dt
    model = mujoco.MjModel.from_xml_string(twin.xml)
    data = mujoco.MjData(model)
    qa = np.array([model.joint(j).qposadr[0] for j in twin.finger_joints], dtype=int)
    va = np.array([model.joint(j).dofadr[0] for j in twin.finger_joints], dtype=int)
    oq = [model.joint(j).qposadr[0] for j in twin.object_joints]
    ov = [model.joint(j).dofadr[0] for j in twin.object_joints]
    oq3, ov3 = [oq[0], oq[1], oq[3]], [ov[0], ov[1], ov[3]]
    site = model.site("tip_centre").id
    n = plant.n
    tip_geom = model.geom("tip").id
    ground_geom = model.geom("ground").id
    pair_g = 0  # the ground pair is written first (mjcf.build_mjcf)

    # start: the scenario's start state; the object settles on the ground with the finger held
    for _ in range(int(math.ceil(0.05 / dt))):
        data.qpos[qa] = setup.x0.q_r
        data.qvel[:] = 0.0
        data.qpos[oq3] = setup.x0.q_o
        mujoco.mj_step(model, data)
    # the object sank by its ground penetration: lower the tip onto the settled top face
    from ..ik import solve_tip_position

    p0 = setup.x0.q_o
    q_start = solve_tip_position(
        plant, np.array([p0[0], p0[1], obj.W + float(data.qpos[oq[2]]) + R_mj]), setup.x0.q_r
    )
    data.qvel[:] = 0.0
    data.qpos[qa] = q_start
    data.qpos[oq3] = setup.x0.q_o
    data.time = 0.0
    mujoco.mj_forward(model, data)

    ctrl = setup.controller
    ctrl.reading = "delayed"
    if isinstance(ctrl, RobustSlipController):
        # the stand-in's d comes from the measured force and its d' is the rigid sphere's:
        # Eq. 14 on them would cancel a fictitious damper C_eq d' (an anti-damper of 300 N s/m
        # on the finger); read N_c from the sensor, and MuJoCo's creeping stiction as stuck
        ctrl.normal_force = "sensor"
        ctrl.slip_tol = STICK_SPEED
    ctrl.reset()
    ctrl.bind(plant)
    t_end = setup.t_end
    n_steps = int(round(t_end / dt))
    N = n_steps + 1
    rec = {
        **contract_records(N, n),
        "s_c": np.zeros((N, 3)),
        "lam_c": np.full(N, np.nan),
        "a_cmd": np.full((N, 3), np.nan),
        "p_tip": np.zeros((N, 3)),
        "penetration_tip": np.zeros(N),
        "object_z": np.zeros(N),
        "n_ground_contacts": np.zeros(N, dtype=np.int16),
    }
    effort = np.asarray(plant.model.effortLimit, dtype=float)
    stop_on_torque = P["controller"]["torque_limits"] == "stop"
    buf = np.zeros(6)
    status = "ok"
    k_done = -1
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, unit="step", desc="mujoco", leave=False)
    a2, b2 = 0.5 * obj.a, 0.5 * obj.b
    start = time.perf_counter()
    t = 0.0
    try:
        for k in range(N):
            t = k * dt
            q_r = data.qpos[qa].copy()
            v_r = data.qvel[va].copy()
            q_o = data.qpos[oq3].copy()
            v_o = data.qvel[ov3].copy()
            z_o = float(data.qpos[oq[2]])
            if not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
                raise _Stop(f"diverged near t = {t:.6g} s: non-finite MuJoCo state")
            plane_true = obj.W + z_o
            F_c, F_g, n_g = contact_wrenches(model, data, tip_geom, ground_geom, q_o[:2], buf)
            z_t = float(data.site_xpos[site][2])
            gap = z_t - plane_true - R_mj  # > 0: the rigid sphere is off the object
            if F_c[3] > 0.0:
                d = tip.d_of_N(F_c[3])  # the stand-in (module docstring, 2.)
            else:
                d = z_t - plane_true
                if d >= tip.R:
                    raise _Stop(
                        f"stopped near t = {t:.6g} s: the tip lifted off the object: no contact, "
                        f"d = {d:.6g} m >= R = {tip.R} m"
                    )
            plane_z = z_t - d
            terms = plant.compute(q_r, v_r, None, None, plane_z)  # d = z_t - plane_z
            s_c = setup.system.tip_slip(terms, v_r, q_o, v_o)
            lam_c = tip.lambda_c(d)
            # the object's top face must hold the contact point
            c, s = math.cos(q_o[2]), math.sin(q_o[2])
            dx, dy = terms.p_tip[0] - q_o[0], terms.p_tip[1] - q_o[1]
            if abs(c * dx + s * dy) > a2 or abs(-s * dx + c * dy) > b2:
                raise _Stop(
                    f"stopped near t = {t:.6g} s: the contact centre left the object's top face"
                )
            if not ctrl.step_start_keeps_output:
                # softslip's simulator evaluates the drive at the grid state before step_start
                # (a drive with an observer, e.g. the robust controller, looks that call up)
                ctrl.output(t, q_r, v_r, q_o, v_o, terms, plane_z, (s_c, lam_c))
            # the grid "solution" a drive's step_start reads; q'' and tau are MuJoCo's of the
            # step just taken (a measured acceleration one step old; docs/mujoco.md)
            sol = SimpleNamespace(
                s_c=s_c, lam_c=lam_c, F_c=F_c, d=terms.d, d_dot=terms.d_dot, terms=terms,
                qdd=data.qacc[va].copy(), tau=data.qfrc_applied[va].copy(),
            )
            ctrl.step_start(t, sol)
            out = ctrl.output(t, q_r, v_r, q_o, v_o, terms, plane_z, (s_c, lam_c))
            tau = out.tau0 + out.K @ F_c
            delta = math.sqrt(s_c[0] ** 2 + s_c[1] ** 2 + (lam_c * s_c[2]) ** 2)
            s_g = math.sqrt(v_o[0] ** 2 + v_o[1] ** 2 + (obj.lambda_g * v_o[2]) ** 2)
            rec["t"][k] = t
            rec["q"][k, :n] = q_r
            rec["q"][k, n] = d
            rec["v"][k, :n] = v_r
            rec["v"][k, n] = terms.d_dot
            rec["q_o"][k] = q_o
            rec["v_o"][k] = v_o
            rec["x_des"][k] = out.x_des
            rec["F_c"][k] = F_c
            rec["F_g"][k] = F_g
            rec["tau"][k] = tau
            rec["delta_s"][k] = delta
            rec["N_des"][k] = out.N_des
            rec["state_c"][k] = 2 if delta > STICK_SPEED else 0
            rec["state_g"][k] = 2 if s_g > STICK_SPEED else 0
            rec["s_c"][k] = s_c
            rec["lam_c"][k] = lam_c
            rec["a_cmd"][k] = out.a
            rec["p_tip"][k] = terms.p_tip
            rec["penetration_tip"][k] = -gap
            rec["object_z"][k] = z_o
            rec["n_ground_contacts"][k] = n_g
            k_done = k
            if not np.all(np.isfinite(tau)):
                raise _Stop(f"diverged near t = {t:.6g} s: non-finite joint torque")
            if stop_on_torque and np.any(np.abs(tau) > effort):
                j = int(np.argmax(np.abs(tau) - effort))
                raise _Stop(
                    f"stopped at t = {t:.6g} s: torque of joint {plant.joint_names[j]!r} "
                    f"|tau| = {abs(tau[j]):.6g} N m beyond the URDF effort {effort[j]:.6g} N m"
                )
            if k == n_steps:
                break
            if ground.regions:
                model.pair_friction[pair_g] = friction_vector(ground.mu_at(q_o[1]), obj.lambda_g)
            data.qfrc_applied[va] = tau
            mujoco.mj_step(model, data)
            F_next, _, _ = contact_wrenches(model, data, tip_geom, ground_geom, q_o[:2], buf)
            ctrl.step_end(t, SimpleNamespace(
                F_c=F_next, s_c=s_c, lam_c=lam_c, d=terms.d, d_dot=terms.d_dot, terms=terms
            ))
            if bar is not None:
                bar.update(1)
    except _Stop as stop:
        status = str(stop)
    except (ParameterError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        status = f"stopped at t = {t:.6g} s: {exc}"
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    m = k_done + 1
    arrays = {key: val[:m] for key, val in rec.items()}
    metrics = (
        compute_metrics(arrays, setup.path, t_end, tip.R) if arrays["t"].size >= 2 else {}
    )
    if metrics:
        metrics.update(creep_metrics(arrays))
    result = RunResult(arrays, status, max(m - 1, 0), 0, 0, wall, dt, t_end, {})
    versions = software_versions()
    versions["mujoco"] = mujoco.__version__
    summary = {
        "scenario": scenario.name,
        "description": P.get("description", ""),
        "source": scenario.source,
        "engine": "mujoco",
        "status": status,
        "dt": dt,
        "t_end": t_end,
        "t_reached": float(arrays["t"][-1]) if arrays["t"].size else 0.0,
        "wall_time_s": wall,
        "parameters": P,
        "metrics": metrics,
        "integrator": {
            "scheme": f"MuJoCo {mujoco.__version__} mj_step, {opts.integrator}, fixed step",
            "n_steps": max(m - 1, 0),
        },
        "mujoco": {
            "options": {
                "dt": opts.dt,
                "solref": list(opts.solref),
                "tip_solref": list(opts.tip_solref),
                "solimp": list(opts.solimp),
                "impratio": opts.impratio,
                "integrator": opts.integrator,
                "noslip_iterations": opts.noslip_iterations,
                "ground": opts.ground,
                "tip_N": opts.tip_N,
                "cone": "elliptic",
            },
            "tip_sphere_radius_m": twin.tip_radius,
            "lambda_c_at_tip_N_m": lam_c0,
            "friction_tip": list(friction_vector(P["tip"]["mu"], lam_c0)),
            "friction_ground": list(friction_vector(P["ground"]["mu"], obj.lambda_g)),
            "controller_reading": "delayed",
            "d_stand_in": "d = d(N_c measured) by Eq. 8/25; geometric z_tip - z_top without contact",
            "stick_speed_m_s": STICK_SPEED,
            "max_tip_penetration_m": float(arrays["penetration_tip"].max()) if m else 0.0,
        },
        "diagnostics": filtered_peaks(arrays) if arrays["t"].size >= 2 else {},
        "limits": limit_report(setup, arrays),
        "model_repairs": list(plant.repairs),
        "versions": versions,
        "scene": scene_block(setup),
    }
    if folder is None:
        return RunOutput(setup, result, summary, None)
    assert all(key in arrays for key in RESULT_KEYS)
    write_run(folder.path, arrays, summary, folder=folder)
    atomic_write_text(folder.tmp / "model.xml", twin.xml)
    return RunOutput(setup, result, summary, folder.commit())


def creep_metrics(arrays: dict) -> dict:
    """Slip-stop time at STICK_SPEED (MuJoCo's stiction creeps above the contract's 1e-6 m/s)."""
    ds = arrays["delta_s"]
    t = arrays["t"]
    slipping = np.flatnonzero(ds > STICK_SPEED)
    return {"slip_stop_time_stick_speed_s": float(t[slipping[-1]]) if slipping.size else 0.0}
