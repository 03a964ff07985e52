"""What users meet with their own fingers: each failure or event names its cause."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from softslip.build import build
from softslip.cli import main
from softslip.control import EllipsePath, SlipController
from softslip.errors import KinematicsError, ModelError
from softslip.models import model_path
from softslip.robot import load_finger
from softslip.scenario import load_scenario

URDF = model_path("three_link_soft_finger.urdf")


def _with_limits(tmp_path, joint: str, lower: float, upper: float, effort: float = 100.0):
    text = URDF.read_text()
    pattern = (rf'(<joint name="{joint}" type="revolute">.*?<limit )lower="[^"]*" upper="[^"]*" '
               r'effort="[^"]*"')
    text, n = re.subn(pattern, rf'\g<1>lower="{lower}" upper="{upper}" effort="{effort}"', text,
                      flags=re.S)
    assert n == 1
    path = tmp_path / "finger.urdf"
    path.write_text(text)
    return path


def test_unreachable_start_gives_the_distance_to_the_workspace():
    sc = load_scenario("paper-s1").with_overrides({"finger.base_xyz": [-0.6, 0.0, 0.0]})
    with pytest.raises(KinematicsError, match=r"out of reach.* ([0-9.]+) m away \(distance to the"):
        build(sc)


def test_tip_that_never_reaches_the_plane():
    sc = load_scenario("paper-s1").with_overrides({"finger.base_xyz": [0.0, 0.0, 0.6]})
    with pytest.raises(KinematicsError, match="never reaches the object's top plane") as info:
        build(sc)
    assert "lowest it reaches is z = " in str(info.value)


def test_near_singular_tip_jacobian_is_damped_and_counted():
    finger = load_finger(URDF, tip_frame="tip")
    ctrl = SlipController(path=EllipsePath(), N_ini=0.05)
    ctrl.bind(finger)
    q = np.array([0.0, 0.0, 0.0])  # straight up: J_t has rank 2
    v = np.zeros(3)
    terms = finger.compute(q, v, plane_z=0.02)
    assert np.linalg.svd(terms.J_t, compute_uv=False)[-1] < 1e-12
    out = ctrl.output(0.0, q, v, np.array([0.14, -0.08, 0.0]), np.zeros(3), terms, 0.02,
                      (np.zeros(3), 0.007))
    assert ctrl.n_damped == 1
    assert np.all(np.isfinite(out.tau0))


def test_joint_limit_violations_are_recorded(tmp_path):
    # the start needs q1 = -0.524 rad; the path turns q1 towards 0, past the upper limit -0.45
    urdf = _with_limits(tmp_path, "joint1", -0.6, -0.45)
    out = tmp_path / "run"
    assert main(["run", "paper-s1", "--quiet", "--t-end", "0.5", "--out", str(out),
                 "--set", f'finger.urdf="{urdf}"']) == 0
    rec = json.loads((out / "summary.json").read_text())["limits"]["joint_limits"]["joint1"]
    assert rec["n_samples_outside"] > 0 and rec["max_excursion"] > 0.0
    assert 0.0 < rec["first_time_s"] < 0.5 and rec["upper"] == -0.45


def test_torque_limits_are_recorded_or_stop_the_run(tmp_path, capsys):
    urdf = _with_limits(tmp_path, "joint2", -3.14159265, 3.14159265, effort=0.2)
    out = tmp_path / "run"
    assert main(["run", "paper-s1", "--quiet", "--t-end", "0.3", "--out", str(out),
                 "--set", f'finger.urdf="{urdf}"']) == 0
    rec = json.loads((out / "summary.json").read_text())["limits"]["torque_limits"]["joint2"]
    assert rec["effort"] == 0.2 and rec["n_samples_over"] > 0 and rec["peak_abs_tau"] > 0.2
    code = main(["run", "paper-s1", "--quiet", "--t-end", "0.3", "--out", str(tmp_path / "s"),
                 "--set", f'finger.urdf="{urdf}"', "--set", 'controller.torque_limits="stop"'])
    assert code == 1
    assert "joint 'joint2' needs torque" in capsys.readouterr().err


def test_missing_mesh_names_the_package_path(tmp_path):
    text = URDF.read_text().replace(
        '<geometry><sphere radius="0.02"/></geometry><material name="tip_orange"/>',
        '<geometry><mesh filename="package://my_finger/meshes/tip.stl"/></geometry>'
        '<material name="tip_orange"/>', 1)
    path = tmp_path / "finger.urdf"
    path.write_text(text)
    with pytest.raises(ModelError, match=r"mesh 'package://my_finger/meshes/tip.stl' not found"):
        load_finger(path, tip_frame="tip")


def test_damping_switches_on_the_smallest_singular_value():
    """sigma_min of J_t, not its determinant, decides (near a straight elbow here)."""
    finger = load_finger(URDF, tip_frame="tip")
    ctrl = SlipController(path=EllipsePath(), N_ini=0.05)
    ctrl.bind(finger)
    q, v = np.array([0.2, 0.5, 0.001]), np.zeros(3)
    terms = finger.compute(q, v, plane_z=0.02)
    sv = np.linalg.svd(terms.J_t, compute_uv=False)
    assert sv[-1] < ctrl.sigma_min < sv[0] and abs(np.linalg.det(terms.J_t)) > ctrl.sigma_min**3
    ctrl.output(0.0, q, v, np.array([0.14, -0.08, 0.0]), np.zeros(3), terms, 0.02,
                (np.zeros(3), 0.007))
    assert ctrl.n_damped == 1


def test_a_desired_force_beyond_the_tip_stops_with_a_status(tmp_path, capsys):
    """N_des past what the power law can carry (Eq. 25) ends the run cleanly, records kept."""
    out = tmp_path / "run"
    code = main(["run", "paper-s1", "--quiet", "--t-end", "0.5", "--out", str(out),
                 "--set", "tip.gamma=0.3", "--set", "controller.K_s=2000"])
    assert code == 1
    s = json.loads((out / "summary.json").read_text())
    assert "largest force this tip can carry" in s["status"]
    assert s["status"].startswith("stopped at t = ") and s["t_reached"] > 0.0
