"""The robust controller in the MuJoCo twin (softslip.mujoco.twin, control/robust.py).

The twin's tip is a rigid sphere whose d comes from the measured force (d = d(N_c), Eq. 8/25)
and whose d' is the sphere's own vertical speed. Eq. 14 on that pair would be the measured force
plus a fictitious damper C_eq d'. Cancelling it in Eq. 18 puts an anti-damper of 300 N s/m on
the finger, which lost the contact within 0.05 s. The twin therefore reads N_c from the sensor
(normal_force = "sensor"). Physical facts asserted: the contact is held for the whole run, the
path is followed, and the integral force loop holds the mean normal force at N_des. The paper's
position-based normal loop misses N_des by about 20 % on the same stand-in.
"""

from __future__ import annotations

import numpy as np
import pytest

from softslip.build import build
from softslip.errors import ParameterError
from softslip.mujoco.twin import run_twin
from softslip.scenario import load_scenario


def test_robust_controller_holds_the_contact_in_the_twin():
    out = run_twin(load_scenario("paper-s1-robust"))
    s, a = out.summary, out.result.arrays
    assert s["status"] == "ok", s["status"]
    assert s["metrics"]["max_tracking_error_m"] < 0.01
    t, N, N_des = a["t"], a["F_c"][:, 3], a["N_des"]
    assert N_des[-1] > 20 * s["parameters"]["controller"]["N_ini"]  # the grip law raised N_des
    late = t > 1.5
    # integral action: the mean normal force over the last 0.5 s sits on N_des (within 5 %)
    assert abs(N[late].mean() - N_des[late].mean()) <= 0.05 * N_des[late].mean()


def test_sensor_normal_force_is_the_held_reading_and_needs_the_delayed_reading():
    ctrl = build(load_scenario("paper-s1-robust").with_overrides(
        {"controller.reading": "delayed"})).controller
    ctrl.normal_force = "sensor"
    ctrl.F_prev = np.array([0.1, -0.2, 1e-3, 1.7])
    tip = ctrl.model.tip
    # whatever d, d' say (Eq. 14 would give N_el(d) - C_eq d'), the sensor's N_c is used
    d = tip.d_of_N(0.5)
    assert ctrl._normal_force(d, -0.01) == 1.7
    assert tip.N_el(d) - tip.C_eq * -0.01 == pytest.approx(3.5)
    with pytest.raises(ParameterError, match="normal_force"):
        type(ctrl)(path=ctrl.path, N_ini=0.05, normal_force="sensor")  # same-step default
    with pytest.raises(ParameterError, match="normal_force"):
        type(ctrl)(path=ctrl.path, N_ini=0.05, reading="delayed", normal_force="strain")
