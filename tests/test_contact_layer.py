"""The limit-surface contact layer: the ellipsoid law (Eq. 1-5), Table 1 and stiction.

* EllipsoidLaw: property tests (hypothesis) of Eq. 4-5 and of the Table-1 rows.
* Contact / FrictionRegion: parameter validation.
* Table 1 through System.solve: the object alone at rest and sliding.
* Stiction is exact: a constant push inside the ground's limit surface leaves the object at rest
  with zero drift (bit-for-bit) over 1 s; a push just outside makes the ground contact go
  stationary (hypothesis rejected) -> incipient slip (on the surface) -> slippage.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from softslip.contact import Contact, ContactState, EllipsoidLaw, FrictionRegion
from softslip.control import ConstantTorque
from softslip.errors import ParameterError
from softslip.simulator import InitialState, Simulator
from softslip.system import System

STAT, INC, SLIP = ContactState.STATIONARY, ContactState.INCIPIENT, ContactState.SLIPPAGE
LAW = EllipsoidLaw()

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
twists = st.tuples(finite, finite, finite).filter(lambda s: math.hypot(*s) > 1e-6)
mus = st.floats(0.01, 2.0)
lams = st.floats(1e-3, 0.2)
normals = st.floats(1e-3, 100.0)


def _norm(f, lam):
    return math.sqrt(f[0] ** 2 + f[1] ** 2 + (f[2] / lam) ** 2)


# ---------------------------------------------------------------- the ellipsoid law
@settings(max_examples=300, deadline=None)
@given(twists, mus, lams, normals)
def test_slippage_wrench_is_eq5_on_the_surface(s, mu, lam, N):
    s = np.array(s)
    f = LAW.wrench(s, N, mu, lam)
    speed = math.sqrt(s[0] ** 2 + s[1] ** 2 + (lam * s[2]) ** 2)
    expected = -mu * N * np.array([s[0], s[1], lam * lam * s[2]]) / speed
    np.testing.assert_allclose(f, expected, rtol=1e-12, atol=1e-14 * mu * N)
    # on the limit surface (Eq. 1)
    assert LAW.load_ratio(f, N, mu, lam) == pytest.approx(1.0, rel=1e-12)
    assert _norm(f, lam) == pytest.approx(mu * N, rel=1e-12)
    # dissipative, with power -mu N |s|_lambda
    power = float(f @ s)
    assert power == pytest.approx(-mu * N * speed, rel=1e-12)
    # Coulomb: independent of the sliding speed
    np.testing.assert_allclose(LAW.wrench(7.3 * s, N, mu, lam), f, rtol=1e-12, atol=1e-15)
    # the Table-1 slippage row gives the same wrench: F_t + beta_22 N = 0
    row = LAW.slippage(s, mu, lam)
    assert (row.beta_1, row.beta_21) == (0.0, 1.0)
    np.testing.assert_allclose(-row.beta_22 * N, f, rtol=1e-12, atol=1e-15)


@settings(max_examples=200, deadline=None)
@given(twists, mus, lams, normals, st.tuples(finite, finite, finite), st.floats(0.0, 1.0))
def test_slippage_wrench_maximises_dissipation(s, mu, lam, N, g, r):
    """Eq. 2 (normality): no admissible wrench dissipates more power than Eq. 5's."""
    s = np.array(s)
    f = LAW.wrench(s, N, mu, lam)
    g = np.array(g)
    if _norm(g, lam) == 0.0:
        return
    g = g * (r * mu * N / _norm(g, lam))  # an arbitrary wrench inside or on the surface
    assert float(g @ s) >= float(f @ s) - 1e-12 * mu * N * (1 + np.abs(s).max())


@settings(max_examples=200, deadline=None)
@given(st.tuples(finite, finite, finite).filter(lambda f: math.hypot(*f) > 1e-9), mus, lams,
       normals)
def test_incipient_row_puts_the_wrench_on_the_surface_along_f_bar(f_bar, mu, lam, N):
    f_bar = np.array(f_bar)
    row = LAW.incipient(f_bar, mu, lam)
    assert (row.beta_1, row.beta_21) == (0.0, 1.0)
    F = -row.beta_22 * N
    assert LAW.load_ratio(F, N, mu, lam) == pytest.approx(1.0, rel=1e-12)
    # a positive multiple of f_bar
    k = mu * N / _norm(f_bar, lam)
    np.testing.assert_allclose(F, k * f_bar, rtol=1e-12, atol=1e-15 * mu * N)


@settings(max_examples=200, deadline=None)
@given(st.tuples(finite, finite, finite), mus, lams, normals, st.floats(1e-3, 1e3))
def test_load_ratio_is_eq1(f, mu, lam, N, k):
    f = np.array(f)
    B = LAW.load_ratio(f, N, mu, lam)
    assert B == pytest.approx((f[0] ** 2 + f[1] ** 2 + (f[2] / lam) ** 2) / (mu * N) ** 2,
                              rel=1e-12, abs=1e-300)
    assert LAW.load_ratio(k * f, k * N, mu, lam) == pytest.approx(B, rel=1e-11, abs=1e-300)


def test_stationary_row_and_zero_normal_force():
    row = LAW.stationary()
    assert (row.beta_1, row.beta_21) == (1.0, 0.0)
    assert np.all(row.beta_22 == 0.0)
    assert LAW.load_ratio(np.zeros(3), 0.0, 0.5, 0.01) == 0.0
    assert LAW.load_ratio(np.array([0.0, 0.0, 1e-12]), 0.0, 0.5, 0.01) == math.inf


# ---------------------------------------------------------------- Contact parameters
@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"mu": -0.1, "lam": 0.05}, ("mu", ">= 0")),
        ({"mu": float("nan"), "lam": 0.05}, ("mu", ">= 0")),
        ({"mu": float("inf"), "lam": 0.05}, ("mu", ">= 0")),
        ({"mu": 0.1, "lam": 0.0}, ("lambda", "> 0")),
        ({"mu": 0.1, "lam": -0.05}, ("lambda", "> 0")),
        ({"mu": 0.1, "lam": float("nan")}, ("lambda", "> 0")),
        ({"mu": 0.1}, ("lam",)),
    ],
)
def test_contact_rejects_bad_parameters(kwargs, words):
    with pytest.raises(ParameterError) as info:
        Contact("ground", **kwargs)
    for word in words:
        assert word in str(info.value)


def test_friction_regions():
    with pytest.raises(ParameterError, match="mu"):
        FrictionRegion(0.0, 1.0, -0.2)
    with pytest.raises(ParameterError, match="y_min < y_max"):
        FrictionRegion(0.1, 0.1, 0.2)
    c = Contact("ground", mu=0.1, lam=0.05, regions=[FrictionRegion(-0.02, 0.02, 0.3)])
    assert c.mu_at(0.0) == 0.3
    assert c.mu_at(0.02) == 0.1  # open band
    assert c.mu_at(-0.5) == 0.1


# ---------------------------------------------------------------- Table 1, object alone
def test_object_alone_at_rest_is_stationary_with_its_weight(box):
    system = System(box, Contact("ground", mu=0.1, lam=box.lambda_g))
    sol, modes, _ = system.solve(None, None, np.array([0.1, 0.2, 0.3]), np.zeros(3), None, None,
                                 (False, True))
    assert modes[1] == STAT
    assert np.all(sol.qodd == 0.0)
    np.testing.assert_array_equal(sol.F_g[:3], 0.0)
    assert sol.F_g[3] == pytest.approx(box.mass * box.g, rel=1e-14)
    assert sol.B_g == 0.0
    # no finger: no joint torques (n = 0, an empty vector like the other finger arrays) and no
    # tip wrench
    assert sol.tau.shape == (0,) and sol.F_c.tolist() == [0.0, 0.0, 0.0, 0.0]


@pytest.mark.parametrize("v", [(0.1, 0.0, 0.0), (0.0, 0.0, -2.0), (0.03, -0.04, 1.5)])
def test_object_alone_sliding_is_slippage_on_the_surface(box, v):
    mu = 0.3
    system = System(box, Contact("ground", mu=mu, lam=box.lambda_g))
    v = np.array(v)
    sol, modes, _ = system.solve(None, None, np.zeros(3), v, None, None, (False, False))
    assert modes[1] == SLIP
    N = box.mass * box.g
    np.testing.assert_allclose(sol.F_g[:3], LAW.wrench(v, N, mu, box.lambda_g), rtol=1e-12)
    np.testing.assert_allclose(sol.qodd * np.diag(box._M3), sol.F_g[:3], rtol=1e-12, atol=1e-15)
    assert sol.B_g == pytest.approx(1.0, rel=1e-12)


# ---------------------------------------------------------------- stiction with a push
def _ground_wrench_holding(a, k):
    """The ground wrench that keeps the object at rest against the tip's wrench at record k:
    F_g = B_c F_c + h_o (Eq. 12.2 with q_o'' = 0), moments about the object's COM."""
    F_c, q_o, p = a["F_c"][k], a["q_o"][k], a["p_tip"][k]
    return np.array([F_c[0], F_c[1],
                     F_c[2] + (q_o[1] - p[1]) * F_c[0] + (p[0] - q_o[0]) * F_c[1]])


def test_constant_push_inside_the_surface_leaves_the_object_exactly_at_rest(make_coupled,
                                                                             sliding_push):
    """The tip slides over the box for 1 s, pushing it with mu_c N_c = 0.025 N (B_g ~ 0.06)."""
    cs = make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.1)
    run = sliding_push(cs, v_tip=(0.03, 0.0, 0.0), dt=1e-3, t_end=1.0)
    a = run.arrays
    assert run.ok, run.status
    assert a["t"][-1] == pytest.approx(1.0)
    # the push: the tip slides the whole time, its friction on the limit surface
    assert np.all(a["state_c"] == SLIP)
    assert np.all(a["delta_s"] > 0.02)
    assert np.allclose(a["B_c"], 1.0, rtol=1e-9)
    push = np.hypot(a["F_c"][:, 0], a["F_c"][:, 1])
    assert np.all(push > 0.9 * 0.5 * 0.05)
    # ... inside the ground's surface
    assert np.all(a["state_g"] == STAT)
    assert 0.01 < a["B_g"].min() and a["B_g"].max() < 0.1
    # exact zeros: no drift of the pose, no velocity, at every step
    assert np.array_equal(a["q_o"], np.tile(cs.qo0, (len(a["t"]), 1)))
    assert np.all(a["v_o"] == 0.0)
    # the ground holds the object: F_g balances the tip's wrench (the object does not accelerate)
    hold = np.array([_ground_wrench_holding(a, k) for k in range(len(a["t"]))])
    np.testing.assert_allclose(a["F_g"][:, :3], hold, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(a["F_g"][:, 3], cs.obj.mass * cs.obj.g + a["F_c"][:, 3], rtol=1e-12)
    assert a["energy"][-1, 2] == 0.0  # the ground does no work


@pytest.mark.parametrize("rule", ["paper", "max-dissipation"])
def test_push_just_outside_goes_stationary_incipient_slippage(make_coupled, sliding_push, rule):
    """Tip friction 5 % above the ground's capacity from t = 0: Table 1 rejects 'stationary'."""
    mu_c, mu_g = 0.5, 0.1
    # mu_c N = sqrt(1.05) mu_g (m g + N): B_g of the stationary hypothesis is about 1.05
    k = math.sqrt(1.05) * mu_g
    m_g = make_coupled().obj.mass * 9.81
    N = k * m_g / (mu_c - k)
    cs = make_coupled(N_ini=N, mu_c=mu_c, mu_g=mu_g, incipient_rule=rule)
    lam_g = cs.obj.lambda_g
    # 1. the stationary hypothesis at the start fails: B_g > 1
    stat, _, _ = sliding_push.first_solve(cs, frozen=(SLIP, STAT))
    assert np.all(stat.qodd == 0.0)
    assert 1.0 < stat.B_g < 1.1
    # 2. Table 1 makes the ground incipient, its wrench on the surface
    inc, modes, _ = sliding_push.first_solve(cs)
    assert modes == (SLIP, INC)
    assert inc.B_g == pytest.approx(1.0, rel=1e-9)
    f_inc, f_bar = inc.F_g[:3], stat.F_g[:3]
    assert float(f_inc @ inc.qodd) < 0.0  # dissipative for the slip it starts
    if rule == "paper":  # Table 1, column 3: along the stationary wrench
        cos = float(f_inc @ f_bar) / (np.linalg.norm(f_inc) * np.linalg.norm(f_bar))
        assert cos == pytest.approx(1.0, abs=1e-12)
    else:  # Eq. 4 for the slip it starts: the wrench opposes the object's acceleration
        a = inc.qodd
        expected = -mu_g * inc.F_g[3] * np.array([a[0], a[1], lam_g**2 * a[2]])
        expected /= math.sqrt(a[0] ** 2 + a[1] ** 2 + (lam_g * a[2]) ** 2)
        np.testing.assert_allclose(f_inc, expected, rtol=1e-6, atol=1e-9)
        assert float(f_inc @ f_bar) > 0.9 * np.linalg.norm(f_inc) * np.linalg.norm(f_bar)
    # 3. the records: incipient at t = 0, slippage from the next step on
    run = sliding_push(cs, v_tip=(0.03, 0.0, 0.0), dt=1e-3, t_end=0.02)
    a = run.arrays
    assert run.ok, run.status
    assert a["state_g"][0] == INC and np.all(a["state_g"][1:] == SLIP)
    np.testing.assert_allclose(a["F_g"][0], inc.F_g, rtol=1e-12, atol=1e-15)
    assert np.all(a["v_o"][0] == 0.0) and np.all(np.abs(a["v_o"][1:, :2]).max(axis=1) > 0)
    # the box moves the way it is pushed (the tip's friction on the box is along +x here)
    assert a["q_o"][-1, 0] - cs.qo0[0] > 0.0


def test_ramped_push_crosses_the_surface_once(make_coupled, sliding_push):
    """N_c grows with the slip (Eq. 22): B_g rises through 1 once; stationary then slippage."""
    cs = make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.1)
    run = sliding_push(cs, v_tip=(0.03, 0.0, 0.0), K_s=20.0, dt=1e-3, t_end=0.05)
    a = run.arrays
    assert run.ok, run.status
    sg = a["state_g"]
    k = int(np.argmax(sg != STAT))
    assert 0 < k < len(sg) - 1, sg
    assert np.all(sg[:k] == STAT)
    assert np.all(sg[k:] != STAT)  # never sticks again while the push grows
    assert np.all(sg[k + 1:] == SLIP)
    assert np.all(np.diff(a["B_g"][:k]) > 0.0) and a["B_g"][k - 1] < 1.0
    assert np.all(a["q_o"][:k] == cs.qo0) and np.all(a["v_o"][:k] == 0.0)
    # the crossing is located inside the step (see test_simulator_branches for what that changes)
    assert run.extra["n_stick_to_slip_events"] == 1


# ---------------------------------------------------------------- the static-torque push
# Both contacts stationary under a torque source: Eq. 26 is singular (rank J[:3, :3] = 2, see
# test_coupled_system) and regularised; the regularisation must not invent a spin moment (its
# spin row is eps / lambda^2, Eq. 4's metric), the stick projection must cope with the dependent
# constraints, and the object must not creep.
def _static_hold(make_coupled, undamped_finger, f_push, N):
    """Constant joint torques holding the tip on the box with normal force N and pushing the
    box with the horizontal force f_push: tau = g(q) - J_c^T F, F = [-f_push, 0, N] on the
    finger (gravity compensation plus the Jacobian transpose of the wrench)."""
    cs = make_coupled(N_ini=N, mu_c=0.5, mu_g=0.1, finger=undamped_finger)
    terms = cs.system.finger_terms(cs.q0, np.zeros(3))[0]
    F = np.array([-f_push[0], -f_push[1], 0.0, N])
    tau = terms.h[:3] - terms.J[:, :3].T @ F
    return cs, tau


def test_static_torque_push_inside_both_surfaces_is_exact_stiction(make_coupled,
                                                                   undamped_finger):
    N = 0.5
    f_push = 0.1 * np.array([math.cos(0.7), math.sin(0.7)])  # 0.1 N: B_c ~ 0.16, B_g ~ 0.46
    cs, tau = _static_hold(make_coupled, undamped_finger, f_push, N)
    sol, modes, _ = cs.system.solve(cs.q0, np.zeros(3), cs.qo0, np.zeros(3), tau,
                                    np.zeros((3, 4)), (True, True))
    assert modes == (STAT, STAT), (modes, sol.B_c, sol.B_g, sol.F_c)
    np.testing.assert_allclose(sol.F_g[:2], -f_push, rtol=1e-2)  # the ground holds the push
    run = Simulator(cs.system, ConstantTorque(tau)).run(
        InitialState(cs.q0, np.zeros(3), cs.qo0, np.zeros(3)), 1e-3, 1.0)
    a = run.arrays
    assert run.ok, run.status
    assert np.all(a["state_c"] == STAT) and np.all(a["state_g"] == STAT)
    assert np.array_equal(a["q_o"], np.tile(cs.qo0, (len(a["t"]), 1)))
    assert np.all(a["v_o"] == 0.0)


def test_contacts_at_rest_but_not_flagged_stuck_are_held_exactly_like_flagged_ones(
        make_coupled, undamped_finger):
    """The static hold above started with stuck = (False, False): both twists are exactly zero,
    so Table 1 finds both contacts stationary at the first solve, and from then on they are
    held like stuck contacts: the box must not move by a single bit, and nothing slips.
    (Written for a survivor of the sampled mutmut run, the stuck flags not updated from
    Table 1's stationary modes; it does not kill it: the twists stay exactly zero here even
    without the flags, see docs/testing.md.)"""
    f_push = 0.1 * np.array([math.cos(0.7), math.sin(0.7)])
    cs, tau = _static_hold(make_coupled, undamped_finger, f_push, 0.5)
    run = Simulator(cs.system, ConstantTorque(tau)).run(
        InitialState(cs.q0, np.zeros(3), cs.qo0, np.zeros(3), stuck=(False, False)), 1e-3, 0.05)
    a = run.arrays
    assert run.ok, run.status
    assert np.all(a["state_c"] == STAT) and np.all(a["state_g"] == STAT)
    assert np.array_equal(a["q_o"], np.tile(cs.qo0, (len(a["t"]), 1)))
    assert np.all(a["v_o"] == 0.0)
    assert run.n_events == 0  # no slip-to-stick event: they never slipped


def test_a_sampled_torque_recorded_at_t_k_is_the_one_held_over_the_step(make_coupled,
                                                                        undamped_finger):
    """A digital drive (zero-order hold): its torque changes only at a step end, where it bumps
    its ``version`` (the controllers' convention for "my output changed"). The static hold of
    the test above plus a small alternating push, 1e-3 of tau, keeps both contacts stationary
    (B well below 1), so every grid step ends at a state the simulator has already solved;
    the torque recorded at t_k must still be the drive's value for step k (exactly: K = 0, so
    tau = tau_0), not the one it had when that state was first solved (step k - 1's).
    (Survivor of the sampled mutmut run: the kept solve reused without the drive's version.)"""
    from softslip.control import Drive, DriveOutput

    f_push = 0.1 * np.array([math.cos(0.7), math.sin(0.7)])
    cs, tau = _static_hold(make_coupled, undamped_finger, f_push, 0.5)
    delta = 1e-3 * tau

    class Sampled(Drive):
        def reset(self):
            self.k, self.version = 0, 0

        def value(self, k):
            return tau + (k % 2) * delta

        def output(self, t, q_r, v_r, q_o, v_o, terms, plane_z, slip):
            return DriveOutput(self.value(self.k), np.zeros((3, 4)), np.full(3, np.nan),
                               np.full(2, np.nan), float("nan"))

        def step_end(self, t, sol):
            self.k += 1
            self.version += 1

    drive = Sampled()
    run = Simulator(cs.system, drive).run(
        InitialState(cs.q0, np.zeros(3), cs.qo0, np.zeros(3)), 1e-3, 0.05)
    assert run.ok, run.status
    a = run.arrays
    assert np.all(a["state_c"] == STAT) and np.all(a["state_g"] == STAT)
    assert drive.k == run.n_steps == 50
    for k in range(len(a["t"])):
        np.testing.assert_array_equal(a["tau"][k], drive.value(k), err_msg=f"t_{k}")


def test_static_torque_push_just_outside_the_ground_surface_slides_the_ground(make_coupled,
                                                                             undamped_finger):
    """B_g = 1.02 and B_c = 0.36 for the intended push: the ground must go incipient."""
    N = 0.5
    cap = 0.1 * (0.1 * 9.81 + N)
    f_push = math.sqrt(1.02) * cap * np.array([math.cos(0.7), math.sin(0.7)])
    cs, tau = _static_hold(make_coupled, undamped_finger, f_push, N)
    sol, modes, _ = cs.system.solve(cs.q0, np.zeros(3), cs.qo0, np.zeros(3), tau,
                                    np.zeros((3, 4)), (True, True))
    stat, _, _ = cs.system.solve(cs.q0, np.zeros(3), cs.qo0, np.zeros(3), tau, np.zeros((3, 4)),
                                 (True, True), frozen=((STAT, STAT), (None, None)))
    assert 1.0 < stat.B_g < 1.05 and stat.B_c < 0.5, (stat.B_g, stat.B_c)
    assert modes[1] == INC, (modes, sol.B_c, sol.B_g)
    assert sol.B_g == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("mu", [-0.1, math.nan, math.inf])
def test_a_ground_region_with_a_bad_mu_is_refused_naming_it(mu):
    """Eq. 28's band needs a friction coefficient mu >= 0 (0: frictionless band is allowed)."""
    assert FrictionRegion(0.0, 1.0, 0.0).mu == 0.0
    with pytest.raises(ParameterError, match=r"ground region mu must be a finite number >= 0"):
        FrictionRegion(0.0, 1.0, mu)


def test_the_incipient_row_of_a_zero_stationary_wrench_is_refused():
    """Table 1's incipient row divides by |f_bar|: with no stationary wrench there is no slip
    direction, and the law says so instead of returning NaN."""
    law = EllipsoidLaw()
    row = law.incipient(np.array([3.0, 4.0, 0.0]), 0.5, 0.01)
    assert (row.beta_1, row.beta_21) == (0.0, 1.0)
    assert row.beta_22 == pytest.approx([-0.3, -0.4, 0.0], rel=1e-12)  # -mu f / |f|, |f| = 5
    with pytest.raises(ParameterError, match="incipient-slip row needs a non-zero stationary"):
        law.incipient(np.zeros(3), 0.5, 0.01)


def test_a_constant_torque_drive_commands_no_task():
    """Open loop: tau = tau0 exactly (K = 0), and the task quantities a, x_des and N_des are
    undefined, i.e. float NaN, not a placeholder of another type."""
    out = ConstantTorque([0.1, -0.2, 0.3]).output(0.0, None, None, None, None, None, 0.0, None)
    assert out.tau0.tolist() == [0.1, -0.2, 0.3] and not out.K.any() and out.K.shape == (3, 4)
    assert out.a.shape == (3,) and np.isnan(out.a).all()
    assert out.x_des.shape == (2,) and np.isnan(out.x_des).all()
    assert math.isnan(out.N_des)


def test_the_object_alone_books_only_ground_friction_work(box):
    """No finger: the energy integrals of the tip (torque work, tip friction work, damper work)
    stay exactly zero, and the object's kinetic energy lost equals the ground friction work
    (1e-9 relative: RK4 at dt = 1 ms on a smooth deceleration)."""
    system = System(box, Contact("ground", mu=0.3, lam=box.lambda_g))
    x0 = InitialState(np.zeros(0), np.zeros(0), np.zeros(3), np.array([0.2, 0.0, 1.0]),
                      stuck=(False, False))
    run = Simulator(system, None).run(x0, 1e-3, 0.02)
    assert run.ok, run.status
    e = run.arrays["energy"]
    assert not e[:, [0, 1, 3]].any()
    v = run.arrays["v_o"]
    ke = 0.5 * (box.mass * (v[:, 0] ** 2 + v[:, 1] ** 2) + box.I_o * v[:, 2] ** 2)
    assert e[-1, 2] < -1e-3  # friction took energy out
    np.testing.assert_allclose(ke - ke[0], e[:, 2], rtol=1e-9, atol=1e-12)


def test_a_bad_friction_coefficient_is_refused_naming_the_contact():
    with pytest.raises(ParameterError, match="tip friction coefficient mu must be"):
        Contact("tip", mu=-0.1, lam=0.01)
    with pytest.raises(ParameterError, match="ground friction coefficient mu must be"):
        Contact("ground", mu=float("nan"), lam=0.01)


def test_ellipsoid_max_dissipation_of_an_almost_immobile_contact_is_the_closed_form():
    """G = g I with g tiny (a very heavy object) and the free slip acceleration a0 along x: the
    maximum-dissipation wrench is -mu N along x whatever g (f = -(g + nu W^-1)^-1 a0, on the
    ellipsoid). The search for nu must bracket the root from |a0| / (mu N), not from |G|."""
    lam = 0.02
    for g in (1.0, 1e-6, 1e-14):
        f = LAW.max_dissipation_wrench(np.array([2.0, 0.0, 0.0]), g * np.eye(3), 0.5, 1.0, lam)
        assert f is not None, g
        np.testing.assert_allclose(f, [-0.5, 0.0, 0.0], rtol=1e-9, atol=1e-12)
    # no friction capacity (mu N = 0): no wrench on a surface of size zero; the system keeps
    # the stationary wrench's direction
    assert LAW.max_dissipation_wrench(np.array([2.0, 0.0, 0.0]), np.eye(3), 0.0, 1.0, lam) is None
    assert LAW.max_dissipation_wrench(np.array([2.0, 0.0, 0.0]), np.eye(3), 0.5, 0.0, lam) is None
