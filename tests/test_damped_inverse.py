"""The controller's inverse of J_t (Eq. 19), checked against independent formulas.

* well conditioned: J_t q'' = rhs to round-off;
* near-singular: the damped least-squares solution, which minimises |J x - r|^2 + rho^2 |x|^2,
  i.e. solves the normal equations (J^T J + rho^2 I) x = J^T r (computed here without an SVD);
* a redundant finger (n > 3): the task is still met exactly, and the posture term acts only in
  the null space of J_t: (I - J^+ J) q'' equals the null-space projection of the posture
  acceleration K_post (q_post - q) - 2 sqrt(K_post) q', and q'' - that part is the minimum-norm
  solution of J x = r (numpy's lstsq).

Tolerances: 1e-10 relative, round-off of a 3x3 / 3x5 solve with condition numbers below 1e4
(the damped case is conditioned by rho: cond <= (s_max^2 + rho^2) / rho^2 ~ 1e4 here).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softslip.control import EllipsePath, SlipController


def _rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q


def _controller(**kw) -> SlipController:
    return SlipController(path=EllipsePath(), N_ini=0.05, **kw)


def test_a_well_conditioned_J_t_is_inverted_exactly():
    ctrl = _controller()
    J = _rotation(1) @ np.diag([0.3, 0.2, 0.05]) @ _rotation(2).T  # s_min = 0.05 > 1e-3
    rhs = np.array([0.4, -1.0, 2.5])
    qdd = ctrl._damped_qdd(J, rhs, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(J @ qdd, rhs, rtol=1e-12, atol=1e-12)
    assert ctrl.n_damped == 0


def test_a_near_singular_J_t_gets_the_damped_least_squares_solution():
    ctrl = _controller()
    s_min = 0.1 * ctrl.sigma_min  # below the switch
    J = _rotation(3) @ np.diag([0.3, 0.2, s_min]) @ _rotation(4).T
    rhs = np.array([0.4, -1.0, 2.5])
    qdd = ctrl._damped_qdd(J, rhs, np.zeros(3), np.zeros(3))
    assert ctrl.n_damped == 1
    expected = np.linalg.solve(J.T @ J + ctrl.rho**2 * np.eye(3), J.T @ rhs)
    np.testing.assert_allclose(qdd, expected, rtol=1e-10, atol=1e-12)
    # the damping bounds the answer where the plain inverse blows up
    assert np.linalg.norm(qdd) < 0.1 * np.linalg.norm(np.linalg.solve(J, rhs))


def test_a_redundant_finger_meets_the_task_and_keeps_its_posture_in_the_null_space():
    ctrl = _controller(K_post=16.0)
    n = 5
    rng = np.random.default_rng(5)
    J = rng.normal(size=(3, n)) * 0.2  # full row rank, well conditioned
    rhs = np.array([0.4, -1.0, 2.5])
    q = rng.normal(size=n)
    v = rng.normal(size=n)
    ctrl.q_post = np.zeros(n)
    qdd = ctrl._damped_qdd(J, rhs, q, v)
    assert ctrl.n_damped == 0
    np.testing.assert_allclose(J @ qdd, rhs, rtol=1e-10, atol=1e-12)  # the task, exactly
    J_pinv = np.linalg.pinv(J)
    null = np.eye(n) - J_pinv @ J
    posture = 16.0 * (0.0 - q) - 2.0 * math.sqrt(16.0) * v  # critically damped, K_post = 16
    np.testing.assert_allclose(null @ qdd, null @ posture, rtol=1e-10, atol=1e-12)
    min_norm = np.linalg.lstsq(J, rhs, rcond=None)[0]
    np.testing.assert_allclose(qdd - null @ posture, min_norm, rtol=1e-10, atol=1e-12)
    # at the posture target and at rest only the minimum-norm task solution is left
    qdd0 = ctrl._damped_qdd(J, rhs, np.zeros(n), np.zeros(n))
    np.testing.assert_allclose(qdd0, min_norm, rtol=1e-10, atol=1e-12)


def test_the_quick_conditioning_test_never_overstates_sigma_min_and_is_tight_when_it_can_be():
    """``softslip._kernels.exact_torque`` takes the exact inverse only when
    sigma_3 >= 2 |det J_t| / |J_t|_F^2 proves sigma_3 >= sigma_min (docstring).

    The bound is exact up to 1 + sigma_3^2 / (2 sigma_1^2) when sigma_1 = sigma_2, so for
    J = R1 diag(1, 1, s3) R2 (random rotations, s3 = 1e-2):
    * sigma_min 0.1 % above s3: the true answer is "no", and the quick test must not say yes;
    * sigma_min 0.1 % below s3: 2 s3 / (2 + s3^2) = s3 (1 - 5e-5) > sigma_min, so the quick
      test is conclusive and says yes, and then q_r'' solves J_t q_r'' = rhs.
    """
    from softslip import _kernels

    s3 = 1e-2
    rhs = np.array([0.3, -0.2, 0.1])
    M, h, Jc = np.eye(4), np.zeros(4), np.zeros((4, 4))
    qdd, W, tau_ff, K = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty((3, 4))
    for seed in range(20):
        J = _rotation(10 + seed) @ np.diag([1.0, 1.0, s3]) @ _rotation(50 + seed).T
        assert np.linalg.svd(J, compute_uv=False)[-1] == pytest.approx(s3, rel=1e-12)
        assert not _kernels.exact_torque(J, rhs, M, h, Jc, s3 * 1.001, qdd, W, tau_ff, K)
        assert _kernels.exact_torque(J, rhs, M, h, Jc, s3 * 0.999, qdd, W, tau_ff, K)
        np.testing.assert_allclose(J @ qdd, rhs, rtol=0, atol=1e-9)


def test_a_controller_with_its_own_model_keeps_it_when_bound_to_another_plant():
    """Model mismatch (robustness studies): the controller computes with its own finger model.

    Bound to a perturbed plant, a controller that holds the nominal model keeps it; it reads
    the plant only through the measured terms (tip height and its rate). Its feedforward torque
    M q'' + h then differs from the one a controller of the plant's own model commands from the
    same measurement (the links differ by 7-10 %, so by far more than round-off: > 1 %).
    """
    from softslip.models import model_path
    from softslip.robot import load_finger
    from softslip.robot.perturb import perturb_finger
    from softslip.tip import SoftTip

    nominal = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip",
                          tip=SoftTip())
    plant = perturb_finger(nominal, [1.08, 0.93, 1.06], [0.9, 1.1, 0.92])
    q, v = np.array([0.3, 0.5, 1.8]), np.array([0.05, -0.1, 0.2])
    terms = plant.compute(q, v, 0.0164, -1e-4)
    slip = (np.array([1e-3, -2e-3, 0.1]), 0.007)
    q_o, v_o = np.array([0.0, 0.001, 0.0]), np.array([0.01, 0.0, 0.0])
    own = _controller(model=nominal)
    own.bind(plant)
    assert own.model is nominal
    plant_ctrl = _controller()
    plant_ctrl.bind(plant)
    assert plant_ctrl.model is plant
    out = own.output(0.1, q, v, q_o, v_o, terms, 0.02, slip)
    out_plant = plant_ctrl.output(0.1, q, v, q_o, v_o, terms, 0.02, slip)
    assert np.abs(out_plant.tau0 - out.tau0).max() > 1e-2 * np.abs(out.tau0).max()


def test_the_robust_controllers_task_inverse_is_the_pseudo_inverse_or_the_damped_one():
    """robust._task_inverse against independent formulas (numpy's pinv, the normal equations):

    * 3 joints, well conditioned: None (the caller solves exactly), not damped;
    * 2 or 5 joints, well conditioned: the Moore-Penrose pseudo-inverse (pinv), not damped;
    * 3 joints with s_min = 1e-4 < sigma_min = 1e-3: (J^T J + rho^2 I)^-1 J^T, damped.
    """
    from softslip.control.robust import _task_inverse

    rng = np.random.default_rng(7)
    J3 = _rotation(3) @ np.diag([0.3, 0.2, 0.05]) @ _rotation(4).T
    assert _task_inverse(J3, 1e-3, 1e-2) == (None, False)
    for n in (2, 5):
        J = rng.normal(size=(3, n)) * 0.2
        inv, damped = _task_inverse(J, 1e-3, 1e-2)
        assert not damped
        np.testing.assert_allclose(inv, np.linalg.pinv(J), rtol=1e-10, atol=1e-12)
    Js = _rotation(5) @ np.diag([0.3, 0.2, 1e-4]) @ _rotation(6).T
    inv, damped = _task_inverse(Js, 1e-3, 1e-2)
    assert damped
    normal = np.linalg.solve(Js.T @ Js + 1e-4 * np.eye(3), Js.T)
    np.testing.assert_allclose(inv, normal, rtol=1e-9, atol=1e-12)


def test_the_robust_controller_damps_and_counts_a_near_singular_tip_jacobian():
    """Straight up, the paper's finger has a rank-2 J_t (s_min < 1e-12 < sigma_min): the robust
    controller takes the damped inverse once per output, counts it once, and stays finite."""
    from softslip.control import RobustSlipController
    from softslip.models import model_path
    from softslip.robot import load_finger

    finger = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    ctrl = RobustSlipController(path=EllipsePath(), N_ini=0.05)
    ctrl.bind(finger)
    q, v = np.zeros(3), np.zeros(3)
    terms = finger.compute(q, v, plane_z=0.02)
    assert np.linalg.svd(terms.J_t, compute_uv=False)[-1] < 1e-12
    out = ctrl.output(0.0, q, v, np.array([0.14, -0.08, 0.0]), np.zeros(3), terms, 0.02,
                      (np.zeros(3), 0.007))
    assert ctrl.n_damped == 1
    assert np.all(np.isfinite(out.tau0))


@pytest.mark.parametrize("reading", ["same-step", "delayed"])
def test_a_four_joint_finger_gets_the_exact_model_torque_through_the_svd_path(reading):
    """n = 4: J_t is 3 x 4, so the compiled exact inverse declines and the SVD path runs. Its
    torque must still be the exact-model law (Eq. 18-19): tau = M q'' + h - J_c^T F_c with
    J_t q'' = rhs, i.e. K = -J_c^T in the same-step reading and tau0 + K F_prev, K = 0, in
    the delayed one."""
    import copy

    from softslip.build import build
    from softslip.scenario import load_scenario

    setup = build(load_scenario("four-link").with_overrides({"controller.reading": reading}))
    ctrl, fin, plane_z = setup.controller, setup.system.finger, setup.system.plane_z
    assert fin.n == 4
    ctrl.reset()
    ctrl.bind(fin)
    ctrl.F_prev = np.array([0.01, -0.02, 1e-4, 0.3])
    q, v = setup.x0.q_r, np.array([0.1, -0.2, 0.05, 0.3])
    terms = copy.deepcopy(fin.compute(q, v, None, None, plane_z))
    out = ctrl.output(0.0, q, v, setup.x0.q_o, np.zeros(3), terms, plane_z,
                      (np.zeros(3), fin.tip.lambda_c(terms.d)))
    Jc_T = terms.J[:, :4].T
    if reading == "same-step":
        np.testing.assert_array_equal(out.K, -Jc_T)
        tau_ff = out.tau0
    else:
        np.testing.assert_array_equal(out.K, np.zeros((4, 4)))
        tau_ff = out.tau0 + Jc_T @ ctrl.F_prev
    # tau_ff = M q'' + h with J_t q'' + J_t' q' = a (Eq. 19)
    qdd = np.linalg.solve(terms.M[:4, :4], tau_ff - terms.h[:4])
    np.testing.assert_allclose(terms.J_t @ qdd + terms.Jt_dot_v, out.a, rtol=1e-9,
                               atol=1e-9 * np.abs(out.a).max())
