"""The robust slip controller (control/robust.py, controller.kind = "robust").

Physical facts asserted: the paper's qualitative claims of S1 and S2 (slip appears, N_c rises,
the slip is removed, the path is followed), robustness to +-10 % plant errors on a seed the
gains were not chosen on, agreement of two independent computations of the same law (with the
new gains at zero it is the paper's controller: the normal force from the tip law, Eq. 14,
against the force solved in Eq. 26), the information boundary (the controller never reads the
plant) and determinism of the seeded sensor noise.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from softslip.build import build
from softslip.control.robust import RobustSlipController
from softslip.errors import ScenarioError
from softslip.robot.perturb import perturb_finger
from softslip.runner import run_scenario, run_setup, run_study
from softslip.scenario import load_scenario, strip_none, validate

BAND = (-0.02, 0.02)  # Eq. 28's rough band of scenario 2 [m]


def _run(name: str, **overrides):
    sc = load_scenario(name)
    if overrides:
        sc = sc.with_overrides(overrides)
    out = run_scenario(sc, None)
    return out.summary, out.result.arrays


@pytest.fixture(scope="module")
def s1_robust():
    return _run("paper-s1-robust")


def _model_fingerprint(finger) -> list[np.ndarray]:
    m = finger.model
    out = []
    for j in range(1, m.njoints):
        inertia = m.inertias[j]
        out += [np.array([inertia.mass]), np.array(inertia.lever), np.array(inertia.inertia)]
        out.append(np.array(m.jointPlacements[j].translation))
    for f in m.frames:
        out.append(np.array(f.placement.translation))
    return out


def test_builtin_robust_scenarios_select_the_robust_controller():
    for name in ("paper-s1-robust", "paper-s2-mu0.3-robust", "paper-s3-robust"):
        setup = build(load_scenario(name))
        assert isinstance(setup.controller, RobustSlipController), name
    st = load_scenario("paper-s3-robust")["study"]
    assert set(st) >= {"samples", "seed", "range", "one_at_a_time"}
    assert st == load_scenario("paper-s3")["study"]


def test_controller_never_reads_the_plant():
    """Built from the nominal model; the plant changes; the model and the law do not."""
    sc = load_scenario("paper-s3-robust")
    raw = {k: copy.deepcopy(v) for k, v in sc.params.items() if k != "study"}
    raw["plant"] = {"link_length_scale": [1.08, 0.93, 1.06], "link_mass_scale": [0.9, 1.1, 0.92],
                    "object_mass_scale": 1.05}
    setup = build(validate(strip_none(raw), sc.source))
    ctrl = setup.controller
    assert ctrl.model is setup.nominal and setup.plant is not setup.nominal
    before = _model_fingerprint(ctrl.model)
    nominal_fresh = build(load_scenario("paper-s1-robust")).nominal
    for a, b in zip(before, _model_fingerprint(nominal_fresh), strict=True):
        np.testing.assert_array_equal(a, b)
    # run on the perturbed plant, then change the plant further: the model is untouched
    run = run_setup(_short(setup, 0.05))
    assert run.summary["status"] == "ok"
    other = perturb_finger(setup.plant, [1.1, 1.1, 0.9], [1.1, 0.9, 1.1])
    for a, b in zip(before, _model_fingerprint(ctrl.model), strict=True):
        np.testing.assert_array_equal(a, b)
    # the law: the same measurements through two different plants' terms give the same torque
    rng = np.random.default_rng(3)
    ctrl.reset()
    ctrl.bind(setup.plant)
    q = setup.x0.q_r + rng.normal(0, 0.01, 3)
    v = rng.normal(0, 0.1, 3)
    d, d_dot = 0.0164, -1e-4
    s = (np.array([1e-3, -2e-3, 0.1]), 0.007)
    qo, vo = np.array([0.0, 0.001, 0.0]), np.array([0.01, 0.0, 0.0])
    outs = []
    for plant in (setup.plant, other):
        terms = copy.deepcopy(plant.compute(q, v, d, d_dot))
        outs.append(ctrl.output(0.1, q, v, qo, vo, terms, 0.02, s))
    np.testing.assert_array_equal(outs[0].tau0, outs[1].tau0)
    np.testing.assert_array_equal(outs[0].K, outs[1].K)
    np.testing.assert_array_equal(outs[0].a, outs[1].a)


def _short(setup, t_end: float):
    s = copy.copy(setup)
    s.t_end = t_end
    return s


def test_with_new_gains_at_zero_it_is_the_paper_controller():
    """Two computations of N_c: the tip law Eq. 14 on the measured d, d' vs Eq. 26's solve."""
    paper, pa = _run("paper-s1", **{"sim.t_end": 0.4})
    robust, ra = _run(
        "paper-s1-robust",
        **{"sim.t_end": 0.4, "controller.K_Fp": 0.0, "controller.K_Fi": 0.0,
           "controller.dob_bandwidth": 0.0},
    )
    assert paper["status"] == robust["status"] == "ok"
    scale = np.abs(pa["F_c"][:, 3]).max()
    assert np.abs(pa["F_c"][:, 3] - ra["F_c"][:, 3]).max() <= 1e-6 * scale
    assert np.abs(pa["q_o"] - ra["q_o"]).max() <= 1e-9


def test_s1_claims(s1_robust):
    """S1: slip appears, N_c rises, the slip is removed, the path is followed within 7 mm."""
    summary, a = s1_robust
    m = summary["metrics"]
    assert summary["status"] == "ok"
    N_ini = summary["parameters"]["controller"]["N_ini"]
    early = a["t"] <= 0.2
    assert a["delta_s"][early].max() > 0.05  # m/s: the tip slips at the start
    assert (a["state_c"][early] != 0).any()
    assert m["final_N_c"] > 20 * N_ini  # the grip law raised the normal force
    assert m["final_delta_s"] <= 1e-6
    assert m["slip_stop_time_s"] < 1.0
    assert m["max_tracking_error_m"] <= 7e-3


def test_s2_mu03_claims():
    """S2 at mu_o2 = 0.3: slip returns in the band, N_c rises again, the slip is removed."""
    summary, a = _run("paper-s2-mu0.3-robust")
    assert summary["status"] == "ok"
    t, y, state, N = a["t"], a["q_o"][:, 1], a["state_c"], a["F_c"][:, 3]
    in_band = (y > BAND[0]) & (y < BAND[1])
    entry = int(np.argmax(in_band & (t > 0.5)))
    assert entry > 0
    moving = state != 0
    assert moving[:entry].any()  # the first slip
    assert not moving[entry - 1]  # ... was removed before the band
    returns = moving & in_band & (t > t[entry] - 1e-9)
    assert returns.any()  # the slip returns in the band
    assert a["delta_s"][returns].max() > 0.05
    N_before = N[entry - 1]
    assert N[-1] > N_before + 0.3  # N_c rises again [N]
    assert summary["metrics"]["final_delta_s"] <= 1e-6


def _within(a, b, rel: float, key: str) -> None:
    """a within rel of b (elementwise for lists); zero-valued metrics within 1e-6 absolute."""
    a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
    assert a.shape == b.shape, key
    tol = np.maximum(rel * np.abs(b), 1e-6 if key.endswith("delta_s") else 0.0)
    assert (np.abs(a - b) <= tol).all(), (key, a, b)


def test_delayed_reading_at_1ms_agrees_with_same_step_on_every_metric(s1_robust):
    """Issue 11: paper-s1-robust with the wrench read one grid step late (dt = 1 ms) finishes ok
    and every metric of summary.json is within 20 % of the same-step run (the paper's
    controller lifts off here, docs/paper-reproduction.md). The mechanism, asserted below with
    the predictor switched off: at the end of the slip the friction wrench is a damper of
    coefficient mu N / |s'| on the tip's own motion, far faster than the 1 ms sample."""
    summary, _ = _run("paper-s1-robust", **{"controller.reading": "delayed"})
    assert summary["status"] == "ok"
    same, m = s1_robust[0]["metrics"], summary["metrics"]
    assert set(m) == set(same)
    for key, value in same.items():
        _within(m[key], value, 0.2, key)
    for key, value in s1_robust[0]["diagnostics"].items():
        _within(summary["diagnostics"][key], value, 0.2, key)


def test_delayed_reading_without_the_predictor_leaves_the_path():
    """Ablation: the held reading alone (no model increment) cancels the end-of-slip friction
    a step late; the object leaves the path by several times the same-step deviation."""
    sc = load_scenario("paper-s1-robust").with_overrides({"sim.t_end": 0.5})
    same = run_setup(build(sc)).summary["metrics"]
    setup = build(sc.with_overrides({"controller.reading": "delayed"}))
    with_pred = run_setup(setup).summary["metrics"]
    setup.controller.friction = None
    without = run_setup(setup).summary["metrics"]
    dev = "max_path_deviation_m"
    assert abs(with_pred[dev] - same[dev]) <= 0.2 * same[dev]
    assert without[dev] > 2.0 * same[dev]


def test_wrench_predictor_is_the_friction_law_in_slippage_and_the_reading_in_stick():
    """With the nominal law equal to the plant's, the estimate of a held slippage reading is the
    friction wrench of the current twist (Eq. 5); a stationary tip (round-off twist) keeps the
    held reading (a constraint wrench the law does not give)."""
    ctrl = build(load_scenario("paper-s1-robust").with_overrides(
        {"controller.reading": "delayed"})).controller
    fr = ctrl.friction
    d = 0.0165
    lam = fr.lam_of(d)
    s_h, N_h = np.array([1e-3, -2e-4, 0.4]), 1.3
    s_n, N_n = np.array([-5e-4, 3e-4, 0.2]), 1.45
    ctrl.F_prev = np.r_[fr.law.wrench(s_h, N_h, fr.mu, lam), N_h]
    ctrl._held = (s_h, N_h, d)
    est = ctrl._wrench_estimate(s_n, N_n, d)
    expect = -fr.mu * N_n * np.array([s_n[0], s_n[1], lam**2 * s_n[2]]) / np.sqrt(
        s_n[0] ** 2 + s_n[1] ** 2 + (lam * s_n[2]) ** 2
    )
    np.testing.assert_allclose(est, expect, rtol=1e-12, atol=1e-15)
    assert np.hypot(est[0], est[1]) ** 2 + (est[2] / lam) ** 2 == pytest.approx((fr.mu * N_n) ** 2)
    stuck = np.array([0.0, 1.4e-17, 0.0])
    np.testing.assert_array_equal(ctrl._wrench_estimate(stuck, N_n, d), ctrl.F_prev[:3])


def test_sensor_noise_is_seeded_and_deterministic():
    base = {"sim.t_end": 0.15, "controller.noise_force_std": 0.0025,
            "controller.noise_moment_std": 2e-5}
    a1 = _run("paper-s1-robust", **base, **{"controller.noise_seed": 4})[1]
    a2 = _run("paper-s1-robust", **base, **{"controller.noise_seed": 4})[1]
    a3 = _run("paper-s1-robust", **base, **{"controller.noise_seed": 5})[1]
    a0 = _run("paper-s1-robust", **{"sim.t_end": 0.15})[1]
    np.testing.assert_array_equal(a1["tau"], a2["tau"])
    assert np.abs(a1["tau"] - a3["tau"]).max() > 0
    assert np.abs(a1["tau"] - a0["tau"]).max() > 0
    # noise of 5 % of N_ini moves the normal force by far less than N_ini
    assert np.abs(a1["F_c"][:, 3] - a0["F_c"][:, 3]).max() < 0.05


def test_robust_keys_do_not_touch_the_paper_controller():
    a = _run("paper-s1", **{"sim.t_end": 0.2})[1]
    b = _run("paper-s1", **{"sim.t_end": 0.2, "controller.K_Fp": 7.0, "controller.K_Fi": 3.0,
                            "controller.dob_bandwidth": 50.0})[1]
    for key in ("q", "v", "q_o", "F_c", "tau"):
        np.testing.assert_array_equal(a[key], b[key])


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("controller.kind", "fast", "'paper' or 'robust'"),
        ("controller.K_Fi", -1.0, "K_Fi"),
        ("controller.dob_bandwidth", float("inf"), "dob_bandwidth"),
        ("controller.noise_force_std", 0.01, "kind = 'robust'"),
    ],
)
def test_bad_robust_keys_are_named(key, value, needle):
    with pytest.raises(ScenarioError, match="controller") as exc:
        load_scenario("paper-s1").with_overrides({key: value})
    assert needle in str(exc.value)


def test_ten_sample_robust_study(tmp_path):
    """+-10 % on every link length and mass and the object mass, seed 3 (the gains were chosen
    on nominal S1 and on seed 1): at least 9 of 10 plants finish. t_end = 1 s covers the start
    (lift-off at 1 ms under the paper's controller), the slip and the load rise at ~0.8 s."""
    sc = load_scenario("paper-s3-robust").with_overrides(
        {"study.samples": 10, "study.seed": 3, "study.one_at_a_time": False, "sim.t_end": 1.0}
    )
    study = run_study(sc, tmp_path)
    rows = study["samples"]
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(rows) == 10
    assert len(ok) >= 9, [r["status"] for r in rows]
    for r in ok:
        assert r["max_tracking_error_m"] <= 0.01
        assert r["peak_N_c"] <= 10.0


def test_robust_setup_pickles_and_reruns_identically():
    import pickle

    setup = build(load_scenario("paper-s1-robust").with_overrides({"sim.t_end": 0.03}))
    clone = pickle.loads(pickle.dumps(setup))
    a = run_setup(setup).result.arrays
    b = run_setup(clone).result.arrays
    c = run_setup(setup).result.arrays  # reset() restores the controller's memory
    for key in ("q", "F_c", "tau"):
        np.testing.assert_array_equal(a[key], b[key])
        np.testing.assert_array_equal(a[key], c[key])


# ---------------------------------------------------------------- survivors of the seed-19 run
def test_force_gains_refuse_negative_and_non_finite_values_by_name():
    """ForceGains checks its own numbers (the scenario layer checks them too, so a direct
    construction is the only way to reach this check)."""
    from softslip.control.robust import ForceGains
    from softslip.errors import ParameterError

    for key, bad in (("K_Fp", -1.0), ("K_Fi", float("nan")), ("dob_bandwidth", float("inf")),
                     ("K_Fp", "1")):
        with pytest.raises(ParameterError, match=f"controller.{key} must be a finite number >= 0"):
            ForceGains(**{key: bad})
    assert ForceGains(K_Fp=0, K_Fi=0.0, dob_bandwidth=0).K_Fp == 0


def test_the_sensor_normal_force_needs_the_delayed_reading():
    from softslip.errors import ParameterError

    ctrl = build(load_scenario("paper-s1-robust")).controller
    with pytest.raises(ParameterError, match="normal_force = 'sensor' needs reading = 'delayed'"):
        type(ctrl)(path=ctrl.path, N_ini=0.05, normal_force="sensor", reading="same-step")
    ok = type(ctrl)(path=ctrl.path, N_ini=0.05, normal_force="sensor", reading="delayed")
    assert ok.normal_force == "sensor"


def test_with_the_sensor_the_held_normal_force_is_the_solved_N_c():
    """normal_force = "sensor": at each step end the controller holds the wrench sensor's N_c,
    i.e. the solved F_c[3] of the grid state, not Eq. 14 on the measured deformation."""
    from softslip.simulator import Simulator

    setup = build(load_scenario("paper-s1-robust").with_overrides(
        {"controller.reading": "delayed", "sim.t_end": 0.02}))
    ctrl = setup.controller
    ctrl.normal_force = "sensor"
    seen = []
    step_end = type(ctrl).step_end

    def spy(self, t, sol):
        step_end(self, t, sol)
        seen.append((self._held[1], float(sol.F_c[3])))

    ctrl.step_end = spy.__get__(ctrl)
    run = Simulator(setup.system, ctrl).run(setup.x0, setup.dt, setup.t_end)
    assert run.ok, run.status
    assert len(seen) >= 20
    assert all(held == N for held, N in seen)


def _seen_sol(ctrl):
    """A grid solution at the (d, d') of the controller's first seen call."""
    from types import SimpleNamespace

    return SimpleNamespace(d=ctrl._seen[0][3], d_dot=ctrl._seen[0][4], terms=None,
                           s_c=np.zeros(3), lam_c=0.007)


def test_the_model_terms_of_a_grid_state_are_those_of_that_state():
    """_model_terms finds the grid state among output()'s calls by its time and (d, d'); two
    calls with the same d' at other times must not be taken for it (the nominal model's terms
    are then recomputed at the matched call's q, v)."""
    sc = load_scenario("paper-s3-robust")
    raw = {k: copy.deepcopy(v) for k, v in sc.params.items() if k != "study"}
    raw["plant"] = {"link_length_scale": [1.08, 0.93, 1.06]}
    setup = build(validate(strip_none(raw), sc.source))
    ctrl = setup.controller
    assert ctrl.model is not setup.plant
    q0 = setup.x0.q_r
    qA, qB = q0 + 0.01, q0 - 0.02
    v = np.zeros(3)
    d = ctrl.model.tip.d_of_N(0.05)
    ctrl._seen = [(0.0, qA, v, d, 0.0), (0.001, qB, v, d + 1e-4, 0.0)]
    found = ctrl._model_terms(0.0, _seen_sol(ctrl)).M.copy()  # compute() reuses its terms
    M_A = ctrl.model.compute(qA, v, d, 0.0).M.copy()
    M_B = ctrl.model.compute(qB, v, d + 1e-4, 0.0).M.copy()
    assert not np.array_equal(M_A, M_B)
    np.testing.assert_array_equal(found, M_A)
    assert ctrl._model_terms(0.5, _seen_sol(ctrl)) is None


def test_every_grid_state_the_observer_cannot_use_is_counted():
    ctrl = build(load_scenario("paper-s1-robust")).controller
    assert ctrl.force.dob_bandwidth > 0
    ctrl._seen = [(0.0, np.zeros(3), np.zeros(3), 0.016, 0.0)]
    before = ctrl.n_dob_skipped
    for t in (0.5, 0.6, 0.7):  # never seen by output()
        ctrl.step_start(t, _seen_sol(ctrl))
    assert ctrl.n_dob_skipped == before + 3


def test_a_four_joint_finger_without_a_posture_holds_the_zero_posture():
    """n > 3: the null-space posture term pulls toward q_post; None means the zero posture, so
    the output equals the one with q_post = 0 exactly (and differs from another posture)."""
    setup = build(load_scenario("four-link").with_overrides({"controller.kind": "robust"}))
    ctrl, fin = setup.controller, setup.system.finger
    assert fin.n == 4
    q, v = setup.x0.q_r, np.zeros(4)
    terms = copy.deepcopy(fin.compute(q, v, None, None, setup.system.plane_z))
    slip = (np.zeros(3), fin.tip.lambda_c(terms.d))
    outs = {}
    for name, post in (("none", None), ("zero", np.zeros(4)), ("start", q.copy())):
        ctrl.q_post = post
        ctrl.reset()
        ctrl.bind(fin)
        outs[name] = ctrl.output(0.0, q, v, setup.x0.q_o, np.zeros(3), terms,
                                 setup.system.plane_z, slip)
    np.testing.assert_array_equal(outs["none"].tau0, outs["zero"].tau0)
    assert not np.array_equal(outs["none"].tau0, outs["start"].tau0)
