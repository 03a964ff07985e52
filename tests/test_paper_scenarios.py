"""The paper's controller on the paper's scenarios (issue: controller, scenarios, CLI).

Each test asserts a physical fact of the closed loop: Eq. 19 in the same-step solve, the
qualitative story of scenario 1, and convergence of every reported metric in dt.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softslip.build import build
from softslip.runner import run_scenario, study_samples
from softslip.scenario import load_scenario
from softslip.simulator import Simulator


@pytest.fixture(scope="module")
def s1_default():
    return run_scenario(load_scenario("paper-s1"))


@pytest.fixture(scope="module")
def s1_quarter():
    sc = load_scenario("paper-s1")
    return run_scenario(sc.with_overrides({"sim.dt": sc["sim"]["dt"] / 4}))


def test_eq19_tip_acceleration_equals_command_same_step():
    sc = load_scenario("paper-s1").with_overrides({"sim.t_end": 0.5})
    setup = build(sc)
    run = Simulator(setup.system, setup.controller).run(setup.x0, setup.dt, setup.t_end)
    assert run.ok, run.status
    a_cmd, tip_acc = run.arrays["a_cmd"], run.arrays["tip_acc"]
    assert np.all(np.isfinite(a_cmd)) and a_cmd.shape[0] == 501
    # Eq. 19: X_t'' = a at every step, to round-off
    assert np.max(np.abs(tip_acc - a_cmd)) <= 1e-9
    # and the commanded acceleration is far from trivial (the test could fail)
    assert np.max(np.abs(a_cmd)) > 0.1


def test_delayed_sensor_breaks_eq19_and_runs():
    sc = load_scenario("paper-s1").with_overrides(
        {"sim.t_end": 0.2, "sim.dt": 1e-4, "controller.reading": "delayed"}
    )
    setup = build(sc)
    run = Simulator(setup.system, setup.controller).run(setup.x0, setup.dt, setup.t_end)
    assert run.ok, run.status
    err = np.abs(run.arrays["tip_acc"] - run.arrays["a_cmd"]).max()
    assert err > 1e-6  # a one-step-old wrench does not cancel the contact force exactly


def test_paper_s1_end_to_end(s1_default):
    s = s1_default.summary
    m = s["metrics"]
    a = s1_default.result.arrays
    N_ini = s["parameters"]["controller"]["N_ini"]
    assert s["status"] == "ok"
    # the tip cannot hold the object with 0.05 N: incipient slip at the start, then slippage
    assert a["state_c"][0] == 1 and 2 in a["state_c"][:50]
    assert m["peak_delta_s"] > 0.01 and m["peak_delta_s_time_s"] < 0.5
    # the controller raises N_c (Eq. 22) ...
    assert m["final_N_c"] > 10 * N_ini
    assert np.all(np.diff(a["N_des"]) >= -1e-12)  # Phi is a running maximum
    # ... until the slip stops, well before t_end
    assert m["slip_stop_time_s"] < 0.5 * s["t_end"]
    assert m["final_delta_s"] == 0.0
    assert np.all(a["state_c"][a["t"] > m["slip_stop_time_s"] + 0.01] == 0)
    # the object follows the path: within a few millimetres of a 0.42 m path
    assert m["max_path_deviation_m"] < 0.005
    assert m["max_tracking_error_m"] < 0.01
    assert m["final_tracking_error_m"] < 0.001


def test_paper_s1_metrics_converge_in_dt(s1_default, s1_quarter):
    """Every physical metric at the default dt is within 2 % of the run at dt / 4."""
    a, b = s1_default.summary["metrics"], s1_quarter.summary["metrics"]
    assert s1_quarter.summary["status"] == "ok"
    checked = 0
    for key, va in a.items():
        vb = b[key]
        if key.startswith("n_state_switches"):
            assert va == vb, key
            continue
        for x, y in zip(np.atleast_1d(va), np.atleast_1d(vb)):
            if y == 0.0:
                assert x == 0.0, key
            else:
                assert abs(x - y) <= 0.02 * abs(y), f"{key}: {x} vs {y}"
            checked += 1
    assert checked >= 18


def test_uncertainty_study_samples_are_seeded_and_bounded():
    sc = load_scenario("paper-s3")
    a, b = study_samples(sc), study_samples(sc)
    assert a == b  # deterministic
    assert len(a) == 20 + 2 * 7
    for s in a:
        for f in s["link_length_scale"] + s["link_mass_scale"] + [s["object_mass_scale"]]:
            assert 0.9 - 1e-12 <= f <= 1.1 + 1e-12
    one = [s for s in a if not s["label"].startswith("random")]
    assert sum(1 for s in one if s["link_length_scale"] == [0.9, 1.0, 1.0]) == 1


def test_uncertainty_plant_differs_from_controller_model():
    sc = load_scenario("paper-s1").with_overrides(
        {"plant.link_length_scale": [1.0, 1.1, 1.0], "plant.link_mass_scale": [1.0, 1.0, 0.9]}
    )
    setup = build(sc)
    assert setup.controller.model is setup.nominal
    assert setup.plant is not setup.nominal
    q = setup.x0.q_r
    # the plant's tip sits where the IK put it; the model believes it elsewhere
    assert np.linalg.norm(setup.plant.tip_position(q) - setup.nominal.tip_position(q)) > 1e-3
    m_plant = sum(I.mass for I in setup.plant.model.inertias)
    m_model = sum(I.mass for I in setup.nominal.model.inertias)
    assert math.isclose(m_model - m_plant, 0.02, rel_tol=1e-9)


def test_setup_pickles_and_runs_are_deterministic():
    """A built setup survives pickling (worker processes, Dask) and gives bit-identical runs."""
    import pickle

    sc = load_scenario("paper-s2-mu0.3").with_overrides({"sim.t_end": 0.3})
    a = build(sc)
    b = pickle.loads(pickle.dumps(a))
    ra = Simulator(a.system, a.controller).run(a.x0, a.dt, a.t_end)
    rb = Simulator(b.system, b.controller).run(b.x0, b.dt, b.t_end)
    rc = Simulator(a.system, a.controller).run(a.x0, a.dt, a.t_end)  # the same objects again
    assert ra.ok and rb.ok
    for key in ("q", "v", "q_o", "F_c", "F_g", "tau", "state_c"):
        assert np.array_equal(ra.arrays[key], rb.arrays[key]), key
        assert np.array_equal(ra.arrays[key], rc.arrays[key]), key
