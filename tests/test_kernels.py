"""The compiled kernels of the step loop (softslip._kernels) against independent computations.

Each kernel is checked against numpy (LAPACK solves and least squares), the friction law's own
Python methods, or the physics it encodes (the plastic impulse leaves the stuck contacts exactly
at rest and never adds energy; Eq. 19 holds after the controller's inverse).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softslip import _kernels as K
from softslip.build import build
from softslip.contact.ellipsoid import EllipsoidLaw
from softslip.scenario import load_scenario
from softslip.simulator import Simulator
from softslip.system import INCIPIENT, SLIPPAGE, STATIONARY, _continued


@pytest.fixture(scope="module")
def setup():
    return build(load_scenario("paper-s1").with_overrides({"sim.t_end": 0.05}))


def test_gaussian_elimination_agrees_with_lapack_and_reports_a_zero_pivot() -> None:
    rng = np.random.default_rng(0)
    for m in (3, 8, 18):
        for _ in range(20):
            A = rng.standard_normal((m, m)) + m * np.eye(m) * rng.uniform(0.0, 1.0)
            b = rng.standard_normal(m)
            x, W = np.empty(m), np.empty((m, m))
            assert K._gauss(A, b, x, W)
            ref = np.linalg.solve(A, b)
            # backward-stable solves of a system of condition c agree to ~ c eps
            c = np.linalg.cond(A)
            np.testing.assert_allclose(x, ref, rtol=0, atol=1e3 * c * 2.2e-16 * np.abs(ref).max())
    A = np.ones((3, 3))  # rank 1: an exactly zero pivot
    assert not K._gauss(A, np.ones(3), np.empty(3), np.empty((3, 3)))


def test_symmetric_pseudo_inverse_solve_is_numpys_minimum_norm_least_squares() -> None:
    rng = np.random.default_rng(1)
    for m, rank in ((3, 3), (3, 2), (6, 4), (6, 5), (6, 6)):
        for _ in range(10):
            B = rng.standard_normal((m, rank))
            S = B @ B.T  # symmetric positive semi-definite of the given rank
            r = rng.standard_normal(m)
            x = K._sym_pinv_solve(S, r, 1e-12)
            ref = np.linalg.lstsq(S, r, rcond=1e-12)[0]
            np.testing.assert_allclose(x, ref, rtol=0, atol=1e-8 * max(1.0, np.abs(ref).max()))


def _fresh_state(sim, setup, rng):
    n = sim.n
    y = np.zeros(sim.size)
    y[:n] = setup.x0.q_r + 0.002 * rng.standard_normal(n)  # the tip stays pressed
    y[n : 2 * n] = 0.3 * rng.standard_normal(n)
    y[2 * n : 2 * n + 3] = setup.x0.q_o + 0.01 * rng.standard_normal(3)
    y[2 * n + 3 : 2 * n + 6] = 0.05 * rng.standard_normal(3)
    return y


@pytest.mark.parametrize("stuck", [(True, False), (False, True), (True, True)])
def test_projection_stops_the_stuck_contacts_and_removes_the_kinetic_energy_it_reports(
    setup, stuck
) -> None:
    """The plastic impulse (dv = -M^-1 S^T (S M^-1 S^T)^+ S v) against numpy, and its physics:
    the stuck contacts' sliding twist is zero after it, and the reported loss is the drop of
    the kinetic energy 1/2 v^T diag(M_r, M_o) v, never negative."""
    sim = Simulator(setup.system, setup.controller)
    system, n = setup.system, sim.n
    rng = np.random.default_rng(2)
    for _ in range(5):
        y = _fresh_state(sim, setup, rng)
        terms = sim._terms_at(y[:n], y[n : 2 * n])
        M, J = terms.M[:n, :n].copy(), terms.J[:3, :n].copy()
        G = system.G(y[2 * n : 2 * n + 3], terms.p_tip.copy())
        Mbar = np.zeros((n + 3, n + 3))
        Mbar[:n, :n], Mbar[n:, n:] = M, system.obj._M3
        rows = []
        if stuck[0]:
            rows.append(np.hstack([J, -G]))
        if stuck[1]:
            rows.append(np.hstack([np.zeros((3, n)), np.eye(3)]))
        S = np.vstack(rows)
        v = np.concatenate([y[n : 2 * n], y[2 * n + 3 : 2 * n + 6]])
        Minv_St = np.linalg.solve(Mbar, S.T)
        v_ref = v - Minv_St @ np.linalg.lstsq(S @ Minv_St, S @ v, rcond=1e-12)[0]
        y_new = y.copy()
        loss = sim._project(y_new, list(stuck))
        v_new = np.concatenate([y_new[n : 2 * n], y_new[2 * n + 3 : 2 * n + 6]])
        np.testing.assert_allclose(v_new, v_ref, rtol=0, atol=1e-10 * np.abs(v).max())
        assert np.abs(S @ v_new).max() <= 1e-12 * np.abs(v).max()
        ke = 0.5 * v @ Mbar @ v - 0.5 * v_new @ Mbar @ v_new
        assert loss >= 0.0
        assert math.isclose(loss, ke, rel_tol=1e-9, abs_tol=1e-15)
        # the position part and the energy integrals are untouched
        np.testing.assert_array_equal(y_new[:n], y[:n])
        np.testing.assert_array_equal(y_new[2 * n : 2 * n + 3], y[2 * n : 2 * n + 3])


def test_compiled_ellipsoid_rows_are_the_laws_own_rows() -> None:
    law = EllipsoidLaw()
    rng = np.random.default_rng(4)
    out = np.empty(5)
    for _ in range(50):
        mu, lam = rng.uniform(0.05, 1.0), rng.uniform(1e-3, 0.05)
        s, ref = rng.standard_normal(3), rng.standard_normal(3)
        assert K.ellipsoid_row(int(STATIONARY), ref, s, mu, lam, out)
        row = law.stationary()
        np.testing.assert_array_equal(out, [row.beta_1, row.beta_21, *row.beta_22])
        assert K.ellipsoid_row(int(INCIPIENT), ref, s, mu, lam, out)
        row = law.incipient(ref, mu, lam)
        np.testing.assert_allclose(out, [row.beta_1, row.beta_21, *row.beta_22], rtol=1e-15)
        # slippage continued through a reversal against the step's start twist
        assert K.ellipsoid_row(int(SLIPPAGE), ref, s, mu, lam, out)
        row = law.slippage(_continued(s, ref, lam), mu, lam)
        np.testing.assert_allclose(out, [row.beta_1, row.beta_21, *row.beta_22], rtol=1e-15)
        # the row lies on the limit surface: |beta_22|, scaled like a wrench, has size mu
        f = out[2:]
        assert math.isclose(math.hypot(f[0], f[1], f[2] / lam), mu, rel_tol=1e-12)
    # where the law raises (zero twist, zero wrench) the compiled rows give up
    assert not K.ellipsoid_row(int(SLIPPAGE), np.zeros(3), np.zeros(3), 0.5, 0.01, out)
    assert not K.ellipsoid_row(int(INCIPIENT), np.zeros(3), np.ones(3), 0.5, 0.01, out)


def test_compiled_stage_rates_equal_the_full_solve_and_its_rates(setup) -> None:
    """System.stage_rates (one kernel call) against System.solve + Simulator._rates (the
    Solution path) under the same frozen hypotheses, at random sliding states."""
    sim = Simulator(setup.system, setup.controller)
    sim.drive.reset()
    sim.drive.bind(setup.system.finger)
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(10):
        y = _fresh_state(sim, setup, rng)
        sim._from_cache = False
        sol, modes, fbars, _ = sim._eval(0.01, y, [False, False])
        frozen = (modes, fbars, setup.system.ground.mu_at(y[2 * sim.n + 1]))
        _, _, _, _, terms, kin, out = sim._drive_at(0.01, y)
        fast = setup.system.stage_rates(y, terms, kin, out.tau0, out.K, frozen)
        assert fast is not None
        full = sim._rates(y, sim._eval(0.01, y, (False, False), frozen)[0])
        np.testing.assert_allclose(fast, full, rtol=1e-10, atol=1e-12 * np.abs(full).max())
        checked += 1
    assert checked == 10


def test_exact_torque_satisfies_eq_19_and_declines_a_near_singular_jacobian() -> None:
    rng = np.random.default_rng(6)
    qdd, W, tau, Km = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty((3, 4))
    for _ in range(20):
        J_t = rng.standard_normal((3, 3))
        rhs = rng.standard_normal(3)
        M = np.eye(4)
        M[:3, :3] += 0.1 * np.eye(3)
        h = rng.standard_normal(4)
        J = rng.standard_normal((4, 4))
        sv = np.linalg.svd(J_t, compute_uv=False)
        ok = K.exact_torque(J_t, rhs, M, h, J, 1e-3, qdd, W, tau, Km)
        if not ok:  # only when the bound 2|det| / |J|_F^2 is inconclusive
            assert 2 * abs(np.linalg.det(J_t)) < 1e-3 * (J_t**2).sum() * (1 + 1e-9)
            continue
        assert sv[-1] >= 1e-3
        np.testing.assert_allclose(J_t @ qdd, rhs, rtol=0, atol=1e-12 * np.abs(rhs).max() / sv[-1])
        np.testing.assert_allclose(tau, M[:3, :3] @ qdd + h[:3], rtol=1e-14, atol=1e-14)
        np.testing.assert_array_equal(Km, -J[:, :3].T)
    J_t = np.diag([1.0, 1.0, 1e-4])  # sigma_3 below sigma_min: the SVD path decides
    assert not K.exact_torque(J_t, np.ones(3), np.eye(4), np.zeros(4), np.ones((4, 4)), 1e-3,
                              qdd, W, tau, Km)
    # any J_t with sigma_3 below sigma_min, in any orientation, is declined (the bound never
    # overstates sigma_3): U diag(s) V^T with random rotations and s_3 = 0.3 sigma_min. (A
    # survivor of the sampled kernel mutants read one entry of J_t from the wrong row in the
    # bound; the diagonal case above cannot see that.)
    for _ in range(50):
        U, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        V, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        J_t = U @ np.diag([rng.uniform(0.5, 2.0), rng.uniform(0.05, 0.5), 3e-4]) @ V.T
        assert np.linalg.svd(J_t, compute_uv=False)[-1] < 1e-3
        assert not K.exact_torque(J_t, np.ones(3), np.eye(4), np.zeros(4), np.ones((4, 4)),
                                  1e-3, qdd, W, tau, Km)
    # and with entries above 1 (the bound's |J_t|_F^2 is a sum of squares, of any size: a
    # survivor squared all but one entry)
    for diag in ([1.0, 10.0, 5e-4], [10.0, 1.0, 5e-4], [5e-4, 1.0, 10.0]):
        assert not K.exact_torque(np.diag(diag), np.ones(3), np.eye(4), np.zeros(4),
                                  np.ones((4, 4)), 1e-3, qdd, W, tau, Km)


def test_compiled_paper_controller_stage_equals_its_python_output(setup) -> None:
    """The stage with the paper controller's compiled command (tip kinematics, Eq. 22-25, 18-21
    in the kernel) against the stage fed by SlipController.output (Python Phi, N_des and d_des
    through SoftTip.d_of_N), at random sliding states and a stored Phi on either side of the
    current delta_s."""
    sim = Simulator(setup.system, setup.controller)
    ctrl, system = setup.controller, setup.system
    ctrl.reset()
    ctrl.bind(system.finger)
    rng = np.random.default_rng(7)
    for i in range(10):
        y = _fresh_state(sim, setup, rng)
        ctrl.Phi = 0.0 if i % 2 else 0.2
        sim._from_cache = False
        _, modes, fbars, _ = sim._eval(0.01, y, [False, False])
        frozen = (modes, fbars, system.ground.mu_at(y[2 * sim.n + 1]))
        _, _, _, _, terms, kin, out = sim._drive_at(0.01, y)
        generic = system.stage_rates(y, terms, kin, out.tau0, out.K, frozen)
        command = ctrl.compiled_command(0.01, system.finger)
        assert command is not None
        compiled = system.stage_rates(y, terms, None, None, None, frozen, command)
        assert generic is not None and compiled is not None
        np.testing.assert_allclose(compiled, generic, rtol=1e-12, atol=1e-14 * np.abs(generic).max())
    # a delayed sensor or another model: no compiled command, the simulator calls output()
    ctrl.reading = "delayed"
    ctrl.bind(system.finger)
    assert ctrl.compiled_command(0.01, system.finger) is None
    ctrl.reading = "same-step"
    ctrl.bind(system.finger)


def test_rk4_kernels_are_numpys_expressions_bit_for_bit() -> None:
    # the stage state y + c k and the combination y + h/6 (k1 + 2 k2 + 2 k3 + k4) must be the
    # very IEEE operations numpy does, so that the compiled step changes no result
    rng = np.random.default_rng(7)
    for m in (1, 16, 19):
        y, k1, k2, k3, k4 = (rng.standard_normal(m) * 10.0 ** rng.uniform(-8, 3) for _ in range(5))
        h = float(rng.uniform(1e-6, 1e-3))
        out = np.empty(m)
        K.rk4_point(y, k2, 0.5 * h, out)
        assert np.array_equal(out, y + 0.5 * h * k2)
        K.rk4_combine(y, k1, k2, k3, k4, h / 6.0, out)
        assert np.array_equal(out, y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


def test_the_compiled_stop_screen_passes_a_sound_sample_and_fails_every_broken_bound(setup) -> None:
    # the screen may only skip the Python checks when none of them would fire: every bound
    # broken on purpose (one at a time, on a real grid sample) must fail it, and then the
    # Python check names the stop
    from softslip.guards import BoundExceeded
    from softslip.simulator import _Stop

    sim = Simulator(setup.system, setup.controller)
    sim.run(setup.x0, setup.dt, 2 * setup.dt)
    lim = sim._check_limits()
    sol, _, _, _ = sim._eval(0.0, _start_state(sim, setup), [False, True])
    y0 = _start_state(sim, setup)
    n = sim.n

    def screen(y, sol, torque_stop=False):
        return K.checks_pass(y, sol.F_c, sol.F_g, sol.tau, sol.d, sol.d_dot, sol.terms.p_tip,
                             lim, sim._effort, torque_stop)

    assert screen(y0, sol)
    sim._check_stops(0.0, y0, sol)  # and indeed no Python check fires
    import copy

    R = setup.system.finger.tip.R
    cases = {
        "state nan": lambda y, s: y.__setitem__(n, math.nan),
        "F_g inf": lambda y, s: s.F_g.__setitem__(1, math.inf),
        "tau nan": lambda y, s: s.tau.__setitem__(0, math.nan),
        "object speed": lambda y, s: y.__setitem__(2 * n + 4, 2 * lim[K.CHK_VO_MAX]),
        "joint speed": lambda y, s: y.__setitem__(n + 1, -2 * lim[K.CHK_QD_MAX]),
        "torque": lambda y, s: s.tau.__setitem__(1, 2 * lim[K.CHK_TAU_MAX]),
        "N_max": lambda y, s: s.F_c.__setitem__(3, 2 * lim[K.CHK_N_MAX]),
        "lift-off": lambda y, s: s.F_c.__setitem__(3, 0.0),
        "d >= R": lambda y, s: setattr(s, "d", R),
        "bottom out": lambda y, s: setattr(s, "d", 0.05 * R),
        "off the face": lambda y, s: y.__setitem__(2 * n, y[2 * n] + setup.system.obj.a),
    }
    for name, breaks in cases.items():
        y, s = y0.copy(), copy.deepcopy(sol)
        breaks(y, s)
        assert not screen(y, s), name
        with pytest.raises((_Stop, BoundExceeded)):
            sim._check_stops(0.0, y, s)
    # the URDF effort only with stop_on_torque_limit
    y, s = y0.copy(), copy.deepcopy(sol)
    s.tau[0] = 1.5 * sim._effort[0]
    assert screen(y, s) == (1.5 * sim._effort[0] <= lim[K.CHK_TAU_MAX])
    assert not screen(y, s, torque_stop=True)


def _start_state(sim, setup):
    n = sim.n
    y = np.zeros(sim.size)
    y[:n] = setup.x0.q_r
    y[2 * n : 2 * n + 3] = setup.x0.q_o
    return y


def test_compiled_load_ratio_is_the_ellipsoids_own_bit_for_bit() -> None:
    """softslip._kernels.ellipsoid_load_ratio, the compiled step loop's B, equals
    EllipsoidLaw.load_ratio exactly (the Table-1 decision B < 1 is taken on the same float),
    including a load without capacity (mu N <= 0) and no load at all; and B is the closed form
    (f_x^2 + f_y^2 + (m_z/lambda)^2) / (mu N)^2 (B = 1 on the ellipsoid's surface)."""
    law = EllipsoidLaw()
    rng = np.random.default_rng(7)
    for _ in range(2000):
        f = rng.standard_normal(3) * 10.0 ** rng.uniform(-3, 2, 3)
        N, mu, lam = rng.uniform(-0.5, 5.0), rng.uniform(0.05, 1.0), rng.uniform(1e-3, 0.05)
        assert K.ellipsoid_load_ratio(f[0], f[1], f[2], N, mu, lam) == law.load_ratio(f, N, mu, lam)
    assert K.ellipsoid_load_ratio(0.0, 0.0, 0.0, -1.0, 0.5, 0.01) == 0.0
    assert K.ellipsoid_load_ratio(0.1, 0.0, 0.0, 0.0, 0.5, 0.01) == math.inf
    # on the surface: f = mu N (cos a, sin a cos b, lambda sin a sin b)
    mu, N, lam = 0.4, 2.5, 0.012
    for a, b in rng.uniform(0, 2 * math.pi, (50, 2)):
        f = mu * N * np.array([math.cos(a), math.sin(a) * math.cos(b), lam * math.sin(a) * math.sin(b)])
        assert K.ellipsoid_load_ratio(f[0], f[1], f[2], N, mu, lam) == pytest.approx(1.0, rel=1e-14)


def test_slip_tests_resolve_small_turns_and_flag_reversals() -> None:
    """The step loop's slip tests (shared by the Python and the compiled loop): a twist that
    turns by 20 degrees is resolved, by 30 degrees not (the limit is acos(0.9) ~ 25.8 deg, in
    the lambda metric); one that grows to more than twice its size is not resolved; a twist
    that reverses (<s0, s1>_lambda <= 0) or stops below V_EPS may stop inside the step."""
    lam = 0.02
    a0 = np.array([0.03, 0.0, 0.0])
    for deg, unresolved in ((20.0, False), (30.0, True)):
        r = math.radians(deg)
        a1 = np.array([0.03 * math.cos(r), 0.0, 0.03 * math.sin(r) / lam])  # same size in the metric
        assert K.slip_unresolved(a0, a1, lam) is unresolved, deg
        assert not K.slip_stops(a0, a1, lam)
    assert K.slip_unresolved(a0, 2.5 * a0, lam)  # |a1 - a0| = 1.5 |a0| > |a0|
    assert not K.slip_unresolved(a0, 1.5 * a0, lam)
    assert K.slip_stops(a0, -0.5 * a0, lam)
    assert K.slip_stops(a0, np.array([0.0, 0.03, 0.0]), lam)  # a quarter turn: <s0, s1> = 0
    assert K.slip_stops(a0, np.array([1e-15, 0.0, 0.0]), lam)  # below V_EPS
    assert K.slip_dot(a0, np.array([0.0, 0.0, 2.0]), lam) == 0.0
    assert K.slip_dot(np.array([0.0, 0.0, 1.5]), np.array([0.0, 0.0, 2.0]), lam) == lam * lam * 3.0


def test_compiled_paths_are_their_closed_forms() -> None:
    """softslip._kernels.path_values, which evaluates the built-in paths in Python and in the
    compiled step loop: Eq. 27 (y the cubic, x = A sqrt(1 - (y/B)^2), NaN where |y| >= |B|);
    a line's minimum-jerk midpoint ((p0 + p1) / 2 at 15/8 of the mean speed, zero
    acceleration) and rest outside [0, T]; an arc's constant radius and tangential speed."""
    from softslip.control import CirclePath, EllipsePath, LinePath

    out = np.empty(6)
    e = EllipsePath()
    for t in np.linspace(0.0, 2.0, 41):
        K.path_values(float(t), e.compiled_parameters(), out)
        a0, a1, a2, a3 = e.a
        y = a0 + a1 * t + a2 * t**2 + a3 * t**3
        assert out[1] == pytest.approx(y, rel=1e-14, abs=1e-16)
        assert out[0] == pytest.approx(e.A * math.sqrt(1.0 - (y / e.B) ** 2), rel=1e-13)
        assert out[3] == pytest.approx(a1 + 2 * a2 * t + 3 * a3 * t**2, rel=1e-13, abs=1e-16)
    K.path_values(3.0, EllipsePath(a=(-0.0813, 0.0, 0.1219, 0.5)).compiled_parameters(), out)
    assert np.all(np.isnan(out))
    line = LinePath((0.2, 0.0), (0.3, 0.05), 1.5)
    K.path_values(0.75, line.compiled_parameters(), out)
    dp = np.array([0.1, 0.05])
    np.testing.assert_allclose(out[0:2], [0.25, 0.025], rtol=1e-15)
    np.testing.assert_allclose(out[2:4], 1.875 * dp / 1.5, rtol=1e-14)
    np.testing.assert_allclose(out[4:6], 0.0, atol=1e-15)
    for t, p in ((-0.2, (0.2, 0.0)), (2.0, (0.3, 0.05))):
        K.path_values(t, line.compiled_parameters(), out)
        np.testing.assert_array_equal(out, [*p, 0.0, 0.0, 0.0, 0.0])
    arc = CirclePath((0.0, 0.02), 0.04, -math.pi / 2, math.pi / 2, 1.0)
    for t in np.linspace(0.05, 0.95, 19):
        K.path_values(float(t), arc.compiled_parameters(), out)
        rel = out[0:2] - np.array([0.0, 0.02])
        assert np.hypot(*rel) == pytest.approx(0.04, rel=1e-14)
        assert abs(rel @ out[2:4]) < 1e-15  # the velocity is tangential


def test_torque_kernel_is_tau0_plus_K_F() -> None:
    rng = np.random.default_rng(3)
    for n in (2, 3, 4):
        tau0, K_, F = rng.standard_normal(n), rng.standard_normal((n, 4)), rng.standard_normal(4)
        tau = np.empty(n)
        K.torque(tau0, K_, F, tau)
        np.testing.assert_allclose(tau, tau0 + K_ @ F, rtol=0, atol=8 * 2.2e-16 * np.abs(K_).max())
