"""A synthetic, contract-conforming run folder for the replay tests (no simulator needed).

The box slides along a short arc of the paper's ellipse (Eq. 27, A = 0.32, B = -0.0905) while
turning a little; the finger is placed by the closed-form inverse kinematics of the paper's finger
(elbow up, q3 > 0) so that its tip centre sits over the box centre at height W + d, d = 0.0165 m.
The tip contact state cycles 2 (slippage) -> 1 (incipient slip) -> 0 (stationary), one third of
the run each. Run ``python tests/viz/synthetic_run.py OUT_DIR [T_END]`` to write one by hand.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
FINGER_URDF = REPO / "models" / "three_link_soft_finger.urdf"

L1, L2, L3 = 0.025, 0.2, 0.2
R_TIP = 0.02
D_TIP = 0.0165
A_BOX, B_BOX, W_BOX = 0.2, 0.15, 0.02
ELLIPSE_A, ELLIPSE_B = 0.32, -0.0905
Y_START, Y_END = -0.06, 0.06


def finger_ik(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Joint angles (n x 3) that put the tip centre at (x, y, z); elbow up (q3 > 0).

    x = rho cos q1, y = rho sin q1, z = l1 + l2 cos q2 + l3 cos(q2 + q3),
    rho = l2 sin q2 + l3 sin(q2 + q3); q2 is measured from the upward vertical.
    """
    q1 = np.arctan2(y, x)
    rho = np.hypot(x, y)
    h = z - L1
    cos_q3 = (rho**2 + h**2 - L2**2 - L3**2) / (2 * L2 * L3)
    if np.any(np.abs(cos_q3) > 1):
        raise ValueError("target outside the finger's workspace")
    q3 = np.arccos(cos_q3)
    q2 = np.arctan2(rho, h) - np.arctan2(L3 * np.sin(q3), L2 + L3 * np.cos(q3))
    return np.column_stack([q1, q2, q3])


def finger_fk(q: np.ndarray) -> np.ndarray:
    """Tip centre (n x 3) of the paper's finger for joint angles q (n x 3)."""
    q1, q2, q3 = q[:, 0], q[:, 1], q[:, 2]
    rho = L2 * np.sin(q2) + L3 * np.sin(q2 + q3)
    return np.column_stack(
        [rho * np.cos(q1), rho * np.sin(q1), L1 + L2 * np.cos(q2) + L3 * np.cos(q2 + q3)]
    )


def ellipse_x(y: np.ndarray) -> np.ndarray:
    """The paper's desired path (Eq. 27): x = A sqrt(1 - (y / B)^2)."""
    return ELLIPSE_A * np.sqrt(1.0 - (y / ELLIPSE_B) ** 2)


def state_cycle(t: np.ndarray) -> np.ndarray:
    """2 (slippage) for the first third of the run, then 1 (incipient slip), then 0 (stationary)."""
    frac = (t - t[0]) / max(t[-1] - t[0], 1e-12)
    return np.where(frac < 1 / 3, 2, np.where(frac < 2 / 3, 1, 0)).astype(np.int64)


def write_synthetic_run(out_dir: str | Path, t_end: float = 0.5, dt: float = 0.001) -> Path:
    """Write ``result.npz`` and ``summary.json`` of a synthetic run into ``out_dir``; return it."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = int(round(t_end / dt)) + 1
    t = np.linspace(0.0, (n - 1) * dt, n)
    s = t / t[-1]
    smooth = 3 * s**2 - 2 * s**3
    y_o = Y_START + (Y_END - Y_START) * smooth
    x_o = ellipse_x(y_o) - 0.004 * np.sin(math.pi * s)  # the box lags a little off the path
    th_o = 0.25 * np.sin(math.pi * s)
    q_o = np.column_stack([x_o, y_o, th_o])
    x_des = np.column_stack([ellipse_x(y_o), y_o])
    d = np.full(n, D_TIP) + 0.0005 * np.sin(2 * math.pi * s)
    joints = finger_ik(x_o, y_o, W_BOX + d)
    q = np.column_stack([joints, d])
    v = np.gradient(q, t, axis=0)
    v_o = np.gradient(q_o, t, axis=0)
    direction = v_o[:, :2] / np.maximum(np.linalg.norm(v_o[:, :2], axis=1, keepdims=True), 1e-9)
    f_t = 0.3 + 0.1 * np.sin(2 * math.pi * s)
    N_c = 0.5 + 1.5 * s
    F_c = np.column_stack([-f_t * direction[:, 0], -f_t * direction[:, 1], 0.002 * s, N_c])
    F_g = np.column_stack([0.1 * direction[:, 0], 0.1 * direction[:, 1], 0.0 * s, 0.98 + N_c])
    tau = np.column_stack([0.1 * np.sin(t), 0.2 * np.cos(t), 0.05 * s])
    state_c = state_cycle(t)
    np.savez(
        out / "result.npz",
        t=t,
        q=q,
        v=v,
        q_o=q_o,
        v_o=v_o,
        x_des=x_des,
        F_c=F_c,
        F_g=F_g,
        tau=tau,
        delta_s=np.where(state_c == 2, 0.5, 0.0),
        N_des=N_c + 0.1,
        state_c=state_c,
        state_g=np.full(n, 2, dtype=np.int64),
    )
    y_path = np.linspace(-0.0813, 0.0815, 81)
    summary = {
        "scenario": "synthetic",
        "status": "ok",
        "dt": dt,
        "t_end": float(t[-1]),
        "scene": {
            "finger": {
                "urdf": str(FINGER_URDF),
                "package_dirs": [str(FINGER_URDF.parent)],
                "tip_frame": "tip",
                "base_xyz": [0.0, 0.0, 0.0],
                "base_rpy": [0.0, 0.0, 0.0],
                "joint_names": ["joint1", "joint2", "joint3"],
                "locked_joints": {},
            },
            "tip": {"R": R_TIP},
            "object": {"a": A_BOX, "b": B_BOX, "W": W_BOX},
            "ground": {"mu": 0.1, "regions": [{"y_min": -0.02, "y_max": 0.02, "mu": 0.3}]},
            "path_xy": np.column_stack([ellipse_x(y_path), y_path]).tolist(),
        },
        "metrics": {"synthetic": True},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    return out


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: python tests/viz/synthetic_run.py OUT_DIR [T_END]")
    t_end_arg = float(sys.argv[2]) if len(sys.argv) == 3 else 0.5
    print(write_synthetic_run(sys.argv[1], t_end=t_end_arg))
