"""Swap in your own finger: load a URDF from anywhere on disk, look at its terms, run a scenario.

python examples/swap_finger.py [--out results/my-finger]

The "user's" URDF here is a copy of models/four_link_finger.urdf in a temporary folder. Your own
file needs a frame at the centre of the soft hemisphere (here ``tip``) and 1-DOF joints on the
chain to it; see docs/linkages.md.
"""

import argparse
import shutil
import tempfile
from pathlib import Path

import numpy as np

from softslip.models import model_path
from softslip.robot import load_finger
from softslip.runner import run_scenario
from softslip.scenario import load_scenario

parser = argparse.ArgumentParser()
parser.add_argument("--out", type=Path, default=None, help="write the run folder here")
args = parser.parse_args()
np.set_printoptions(precision=5, suppress=True, linewidth=110)

with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "my_finger.urdf"
    shutil.copyfile(model_path("four_link_finger.urdf"), path)

    # 1. the finger on its own: the paper's soft tip (Table 2) unless you pass tip=SoftTip(...)
    finger = load_finger(path, tip_frame="tip")
    print(f"{path.name}: {finger.n} actuated joints {finger.joint_names}")
    q_r = np.array([0.0, 0.3, 1.0, 1.0])  # rad
    d = 0.016  # m, tip centre to the contact plane
    q = np.append(q_r, d)
    print(f"tip centre o_tip at q_r = {q_r}: {finger.tip_position(q_r)} m")
    print("\nM (zero last row/column: the tip is massless) [kg m^2]:\n", finger.mass_matrix(q))
    print("\nJ (rows v_x, v_y, omega_z, v_z; columns q_r', d'):\n", finger.contact_jacobian(q))
    s = np.linalg.svd(finger.tip_jacobian(q_r), compute_uv=False)
    print(f"\nJ_t singular values {s} m/rad: 4 joints, 3 task rows -> redundant")

    # 2. a whole run: the four-link scenario with its finger swapped for the user's file
    scenario = load_scenario("four-link").with_overrides({"finger.urdf": str(path)})
    run = run_scenario(scenario, args.out, progress=True)
    m = run.summary["metrics"]
    print(f"\nstatus: {run.summary['status']} (wall {run.summary['wall_time_s']:.2f} s)")
    print(f"tracking: max |X_des - X_o| = {m['max_tracking_error_m'] * 1e3:.2f} mm")
    print(
        f"slip: peak delta_s {m['peak_delta_s']:.4f} m/s, stops at {m['slip_stop_time_s']:.3f} s; "
        f"normal force 0.05 N -> {m['final_N_c']:.3f} N"
    )
