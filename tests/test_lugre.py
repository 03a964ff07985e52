"""The planar LuGre law (softslip.contact.lugre): physical facts of the bristle model.

Each test runs the law through the simulator (slide_and_spin: the box alone on the ground,
ETD-RK4 for the bristle state) or, for the steady-state map, integrates the bristle ODE with an
independent stiff solver (scipy's Radau).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from softslip.contact import EllipsoidLaw, LuGreLaw, make_law
from softslip.errors import ParameterError
from softslip.models import model_path
from softslip.planar_object import load_object
from softslip.slide import slide_and_spin

MU = 0.1


@pytest.fixture(scope="module")
def box():
    return load_object(model_path("box.urdf"))


def _critical_sigma1(sigma0: float, box) -> float:
    """sigma1 [s/m] that damps the box's translational bristle mode critically."""
    return 2.0 * math.sqrt(sigma0 * box.mass / box.weight)


@pytest.mark.parametrize(
    "twist", [(0.2, 0.0, 0.0), (0.0, 0.0, 3.0), (0.1, -0.05, 2.0), (2e-3, 0.0, 0.0)]
)
def test_steady_sliding_is_the_limit_surface(twist, box):
    """Constant twist, bristle from rest to steady state (Radau): the wrench is the ellipsoid's
    Eq. 5 with mu -> g(|s'|_lambda) (the Stribeck curve), within 1 %."""
    law = LuGreLaw(sigma0=1e4, sigma1=50.0, mu_s_ratio=1.3, v_s=1e-3)
    lam, N = box.lambda_g, box.weight
    s = np.array(twist)
    sol = solve_ivp(
        lambda t, z: law.rate(z, s, MU, lam), (0.0, 2.0), np.zeros(3), method="Radau",
        rtol=1e-10, atol=1e-14,
    )
    z = sol.y[:, -1]
    f = -N * law.state_row(z, s, MU, lam).beta_22
    speed = math.sqrt(s[0] ** 2 + s[1] ** 2 + (lam * s[2]) ** 2)
    g = MU * (1.0 + 0.3 * math.exp(-((speed / 1e-3) ** 2)))
    ref = EllipsoidLaw().wrench(s, N, g, lam)
    scale = np.array([1.0, 1.0, 1.0 / lam])  # compare in Eq. 4's scaled coordinates
    assert np.linalg.norm((f - ref) * scale) <= 0.01 * g * N
    # on the limit surface of mu_c at high speed: load ratio 1
    if speed > 100 * 1e-3:
        assert law.load_ratio(f, N, MU, lam) == pytest.approx(1.0, rel=0.01)


def test_pushed_box_reaches_the_viscous_terminal_velocity(box):
    """Push F on the box with sigma2 > 0: steady sliding at v* = (F/N - mu_c) / sigma2 (the
    steady-state map through the whole simulator), within 1 %."""
    sigma2 = 0.5
    law = LuGreLaw(sigma0=1e4, sigma1=_critical_sigma1(1e4, box), sigma2=sigma2)
    N = box.weight
    F = 1.5 * MU * N
    v_star = (F / N - MU) / sigma2
    r = slide_and_spin((v_star * 0.5, 0.0, 0.0), mu=MU, law=law, push=(F, 0.0, 0.0), t_end=1.5)
    assert r.run.ok
    # time constant m / (sigma2 N) = 0.2 s: after 1.5 s within e^-7.5 of v*
    assert r.v_o[-1, 0] == pytest.approx(v_star, rel=0.01)


def test_pre_sliding_matches_the_linearised_bristle(box):
    """A small constant push (2 % of mu N): the displacement follows the critically damped
    linear spring k = sigma0 N (x = F/k (1 - e^-wt (1 + wt))) within 2 % of F/k, and the
    bristle settles at exactly F / (sigma0 N)."""
    sigma0 = 1e4
    law = LuGreLaw(sigma0=sigma0, sigma1=_critical_sigma1(sigma0, box), mu_s_ratio=1.2)
    N, m = box.weight, box.mass
    F = 0.02 * MU * N
    r = slide_and_spin((0.0, 0.0, 0.0), mu=MU, law=law, push=(F, 0.0, 0.0), t_end=0.1)
    assert r.run.ok
    k = sigma0 * N
    w = math.sqrt(k / m)
    x_lin = F / k * (1.0 - np.exp(-w * r.t) * (1.0 + w * r.t))
    x = r.q_o[:, 0]
    assert np.max(np.abs(x - x_lin)) <= 0.02 * F / k
    assert np.max(np.abs(x)) <= 1.05 * F / k  # bounded, of order F / sigma0 N
    z = r.run.arrays["z_g"]
    assert z[-1, 0] == pytest.approx(F / k, rel=1e-6)
    assert np.all(np.abs(r.q_o[:, 1:]) < 1e-12)


def test_push_above_mu_s_breaks_away_and_below_mu_c_holds(box):
    """1.05 mu_s N slides off (then accelerates at (F - mu_c N) / m); 0.9 mu_c N holds with a
    pre-sliding displacement of order F / (sigma0 N)."""
    sigma0, ratio = 1e4, 1.2
    law = LuGreLaw(sigma0=sigma0, sigma1=_critical_sigma1(sigma0, box), mu_s_ratio=ratio)
    N, m = box.weight, box.mass
    k = sigma0 * N
    F = 1.05 * ratio * MU * N
    r = slide_and_spin((0.0, 0.0, 0.0), mu=MU, law=law, push=(F, 0.0, 0.0), t_end=0.5)
    assert r.run.ok
    assert r.q_o[-1, 0] > 100 * F / k  # far beyond any bristle deflection
    a = (F - MU * N) / m  # after break-away: Coulomb friction
    late = r.t > 0.25
    slope = np.polyfit(r.t[late], r.v_o[late, 0], 1)[0]
    assert slope == pytest.approx(a, rel=0.02)
    F = 0.9 * MU * N
    r = slide_and_spin((0.0, 0.0, 0.0), mu=MU, law=law, push=(F, 0.0, 0.0), t_end=0.5)
    assert r.run.ok
    assert np.max(np.abs(r.q_o[:, 0])) < 3.0 * F / k
    assert abs(r.v_o[-1, 0]) < 1e-6


TWISTS = [(0.5, 0.0, 0.0), (0.0, 0.0, 2.0), (0.1, 0.0, 2.0), (0.2, 0.1, -0.5)]


@pytest.mark.parametrize("twist", TWISTS)
def test_stiff_bristles_reach_the_hybrid_stop_time(twist, box):
    """sigma0 = 1e5 1/m: the LuGre stop time is the ellipsoid's located stop within 1 %
    (measured: within 1.3e-3, the 1e-3 speed threshold of the LuGre stop included)."""
    ell = slide_and_spin(twist, mu=MU)
    law = LuGreLaw(sigma0=1e5, sigma1=_critical_sigma1(1e5, box))
    r = slide_and_spin(twist, mu=MU, law=law, t_end=1.5 * ell.stop_time)
    assert r.run.ok and r.stopped
    assert abs(r.stop_time - ell.stop_time) <= 0.01 * ell.stop_time


def test_stop_time_gap_closes_as_sigma0_grows(box):
    """A soft bristle (sigma0 = 1e3 1/m) visibly delays the stop of a slide-and-spin; stiff ones
    (1e4, 1e5) are within 0.5 % of the ellipsoid: the gap closes as sigma0 -> large."""
    twist = (0.1, 0.0, 2.0)
    ell = slide_and_spin(twist, mu=MU)
    gap = {}
    for sigma0 in (1e3, 1e4, 1e5):
        law = LuGreLaw(sigma0=sigma0, sigma1=_critical_sigma1(sigma0, box))
        r = slide_and_spin(twist, mu=MU, law=law, t_end=1.5 * ell.stop_time)
        assert r.run.ok and r.stopped
        gap[sigma0] = abs(r.stop_time - ell.stop_time) / ell.stop_time
    assert gap[1e3] > 0.05
    assert gap[1e4] < 0.005 and gap[1e5] < 0.005


def test_final_pose_gap_scales_like_one_over_sigma0(box):
    """Pure spin: LuGre's pose at rest differs from the ellipsoid's by the bristle's spring-back,
    at most the steady bristle angle z_theta / lambda^2 = mu / (sigma0 lambda) [rad]: ten times
    smaller per decade of sigma0 (within 2x)."""
    twist = (0.0, 0.0, 2.0)
    ell = slide_and_spin(twist, mu=MU)
    gap = {}
    for sigma0 in (1e4, 1e5):
        law = LuGreLaw(sigma0=sigma0, sigma1=_critical_sigma1(sigma0, box))
        r = slide_and_spin(twist, mu=MU, law=law, t_end=1.5 * ell.stop_time)
        gap[sigma0] = abs(r.q_o[-1, 2] - ell.q_o[-1, 2])
        assert gap[sigma0] <= MU / (sigma0 * box.lambda_g)
    assert 5.0 < gap[1e4] / gap[1e5] < 20.0


def test_friction_never_adds_energy_beyond_the_bristle_storage(box):
    """From a relaxed bristle (a transient) and a mixed twist: the friction work plus the
    bristle's stored energy never exceeds the stored energy at the start, at every step."""
    sigma0 = 1e4
    law = LuGreLaw(sigma0=sigma0, sigma1=500.0, mu_s_ratio=1.3)
    r = slide_and_spin((0.5, 0.0, 2.0), mu=MU, law=law, law_state=(0.0, 0.0, 0.0), t_end=0.6)
    assert r.run.ok
    z = r.run.arrays["z_g"]
    work = r.run.arrays["energy"][:, 2]  # integral of F_g . v_o
    V = np.array([law.stored_energy(zk, box.weight, box.lambda_g) for zk in z])
    ke0 = 0.5 * box.mass * (0.5**2) + 0.5 * box.I_o * 2.0**2
    assert np.all(work + V - V[0] <= 1e-9 * ke0)
    assert np.all(np.diff(work + V) <= 1e-9 * ke0)  # and over every single step
    assert work[-1] < -0.99 * ke0 + V[-1]  # the kinetic energy went into friction


def _supply(law, z, s, N, mu, lam):
    """Friction power plus the rate of the bristle's stored energy, P + dV/dt [W]."""
    f = -N * law.state_row(z, s, mu, lam).beta_22
    zd = law.rate(z, s, mu, lam)
    Ainv = np.array([1.0, 1.0, 1.0 / lam**2])
    return float(f @ s) + law.sigma0 * N * float((z * Ainv) @ zd)


def test_power_never_exceeds_the_storage_decrease_pointwise():
    """Random bristle states and twists: P + dV/dt <= 0 with the passive damping (the law's
    default); the reference's constant sigma1 violates it at some of the same points."""
    rng = np.random.default_rng(7)
    lam, N, mu = 0.0674, 0.981, MU
    passive = LuGreLaw(sigma0=1e4, sigma1=500.0, mu_s_ratio=1.3)
    const = LuGreLaw(sigma0=1e4, sigma1=500.0, mu_s_ratio=1.3, passive_damping=False)
    worst_p, worst_c = -math.inf, -math.inf
    for _ in range(2000):
        s = rng.normal(size=3) * np.array([0.1, 0.1, 1.5]) * 10.0 ** rng.uniform(-3, 1)
        z = rng.normal(size=3) * np.array([1.0, 1.0, lam * lam]) * 1.5 * mu / 1e4
        worst_p = max(worst_p, _supply(passive, z, s, N, mu, lam))
        worst_c = max(worst_c, _supply(const, z, s, N, mu, lam))
    assert worst_p <= 1e-12
    assert worst_c > 0.0


def test_passive_damping_bound():
    """sigma1' |s'| / g < 4 at every speed (the passivity condition of the module docstring)."""
    law = LuGreLaw(sigma0=1e4, sigma1=500.0, mu_s_ratio=1.5)
    for speed in np.geomspace(1e-6, 10.0, 50):
        g = law.g(speed, MU)
        assert law.damping(speed, g) * speed / g < 4.0
    const = LuGreLaw(sigma0=1e4, sigma1=500.0, passive_damping=False)
    assert const.damping(1.0, MU) * 1.0 / MU > 4.0  # the reference's sigma1 is not passive there


def test_convergence_in_dt(box):
    """The final pose of a mixed slide converges as dt shrinks (measured order > 1)."""
    law = LuGreLaw(sigma0=1e4, sigma1=_critical_sigma1(1e4, box), mu_s_ratio=1.2)
    q = {}
    for dt in (1e-3, 5e-4, 2.5e-4, 1.25e-4):
        r = slide_and_spin((0.3, 0.1, 3.0), mu=MU, law=law, dt=dt, t_end=0.5)
        assert r.run.ok
        q[dt] = r.q_o[-1]
    e1 = np.abs(q[1e-3] - q[1.25e-4]).max()
    e2 = np.abs(q[5e-4] - q[1.25e-4]).max()
    e3 = np.abs(q[2.5e-4] - q[1.25e-4]).max()
    assert e2 < 0.5 * e1 and e3 < 0.5 * e2
    assert e1 < 1e-4  # 0.1 mm at dt = 1 ms


def test_bad_parameters_name_the_parameter():
    with pytest.raises(ParameterError, match="sigma0"):
        LuGreLaw(sigma0=0.0)
    with pytest.raises(ParameterError, match="mu_s / mu_c"):
        LuGreLaw(mu_s_ratio=0.5)
    with pytest.raises(ParameterError, match="mu_s"):
        make_law("lugre", {"mu_s": 0.05}, "ground", mu=0.1)
    with pytest.raises(ParameterError, match="coulomb.*known: ellipsoid, lugre, patch"):
        make_law("coulomb", None, "tip")
    law = make_law("lugre", {"sigma0": 2e4, "mu_s": 0.15}, "ground", mu=0.1)
    assert law.sigma0 == 2e4 and law.mu_s_ratio == pytest.approx(1.5)


def test_mu_s_equal_to_mu_is_plain_coulomb_bristles():
    """mu_s = mu is the boundary of the valid range (no Stribeck peak): accepted, ratio 1."""
    law = make_law("lugre", {"mu_s": 0.1}, "ground", mu=0.1)
    assert law.mu_s_ratio == 1.0
    assert law.g(0.0, 0.1) == law.g(1e3, 0.1) == pytest.approx(0.1, rel=1e-15)


def test_lugres_table_1_rows_are_the_static_ellipsoids():
    """LuGre is not hybrid (the simulator never asks Table 1's switching for its rows), but the
    FrictionLaw interface still answers: stationary [1, 0, 0]; incipient slip on the static
    limit surface (mu_s = mu_s_ratio mu) along f_bar, i.e. the ellipsoid's row with mu_s."""
    law, ell = LuGreLaw(mu_s_ratio=1.5), EllipsoidLaw()
    st = law.stationary()
    assert (st.beta_1, st.beta_21) == (1.0, 0.0)
    np.testing.assert_array_equal(st.beta_22, np.zeros(3))
    lam = 0.05
    for f_bar in ([0.3, -0.4, 0.0], [0.0, 0.0, 0.02], [1.0, 2.0, -0.01]):
        row, ref = law.incipient(np.array(f_bar), MU, lam), ell.incipient(np.array(f_bar), 1.5 * MU, lam)
        assert (row.beta_1, row.beta_21) == (ref.beta_1, ref.beta_21)
        np.testing.assert_allclose(row.beta_22, ref.beta_22, rtol=1e-15, atol=0)
    with pytest.raises(ParameterError, match="non-zero stationary wrench"):
        law.incipient(np.zeros(3), MU, lam)


def test_the_state_row_without_z_names_the_call_that_passes_it():
    with pytest.raises(ParameterError, match=r"LuGre row needs the bristle state z \(System\.solve"):
        LuGreLaw().state_row(None, np.array([0.1, 0.0, 0.0]), MU, 0.05)


def test_the_etd_rk4_step_is_fourth_order_with_a_time_dependent_drive():
    """LuGre at both contacts (no hybrid switching at all) under the paper controller, whose
    path makes the drive depend on time: the ETD-RK4 step's error at the end of 40 ms must
    fall like dt^4 (RK4's order; each stage at its own time t, t + h/2, t + h/2, t + h).
    Measured: order 3.86 (1 -> 0.5 ms) and 4.04 (0.5 -> 0.25 ms), error 2.3e-8 at 1 ms;
    the bound asks order >= 3 (a margin below 4) and 1e-6 at 1 ms (40x the measured). A stage
    taken at a wrong time leaves order 1 (errors near 1e-3)."""
    from softslip.build import build
    from softslip.scenario import load_scenario
    from softslip.simulator import Simulator

    sc = load_scenario("paper-s1").with_overrides(
        {"tip.law": "lugre", "ground.law": "lugre", "sim.t_end": 0.04})

    def final(dt):
        s = build(sc.with_overrides({"sim.dt": dt}))
        run = Simulator(s.system, s.controller).run(s.x0, s.dt, s.t_end)
        assert run.ok, run.status
        a = run.arrays
        return np.concatenate([a["q"][-1], a["q_o"][-1], a["v"][-1]])

    ref = final(1.25e-4)
    err = [float(np.abs(final(dt) - ref).max()) for dt in (1e-3, 5e-4, 2.5e-4)]
    assert err[0] <= 1e-6, err
    orders = [math.log2(err[i] / err[i + 1]) for i in range(2)]
    assert min(orders) >= 3.0, (err, orders)


def test_a_given_bristle_state_is_the_start_state(box):
    """InitialState.law_states: a preloaded bristle (z0, here given through slide_and_spin's
    law_state) is the recorded start state exactly, and its spring sets the resting box in
    motion, against the deflection (the wrench sigma0 z N acts on the box as -sigma0 z N);
    without it the box at rest stays exactly at rest."""
    law = LuGreLaw(sigma0=1e4, sigma1=_critical_sigma1(1e4, box))
    z0 = np.array([2e-6, 0.0, 0.0])
    r = slide_and_spin((0.0, 0.0, 0.0), mu=MU, law=law, law_state=z0, t_end=0.01)
    assert r.run.ok, r.run.status
    np.testing.assert_array_equal(r.run.arrays["z_g"][0], z0)
    assert r.q_o[-1, 0] < -1e-7  # pulled back by the preloaded bristle
    rest = slide_and_spin((0.0, 0.0, 0.0), mu=MU, law=law, t_end=0.01)
    assert np.all(rest.q_o == 0.0)


@pytest.mark.parametrize("sigma0, sigma1", [(1e4, 0.0), (1e4, 30.0), (1e-3, 0.0)])
def test_the_trial_step_limit_is_the_bristles_natural_period_and_damping_bound(box, sigma0, sigma1):
    """Simulator._law_step_limit: the ground's bristle spring k = sigma0 N and damper
    c = sigma1 N on the box's lighter mode, m = min(m, I / lambda^2), give h = 1 / sqrt(k / m),
    and h <= 2.5 m / c (LAW_DAMPING_H); a very soft bristle (k / m < 1 s^-2) still has its
    limit, above 1 s."""
    from types import SimpleNamespace

    from softslip.contact import Contact
    from softslip.simulator import LAW_DAMPING_H, Simulator
    from softslip.system import System

    law = LuGreLaw(sigma0=sigma0, sigma1=sigma1)
    sim = Simulator(System(box, Contact("ground", mu=MU, lam=box.lambda_g, law=law)))
    N = box.weight
    sol = SimpleNamespace(F_c=np.zeros(4), F_g=np.array([0.0, 0.0, 0.0, N]), lam_c=math.nan,
                          lam_g=box.lambda_g)
    m = min(box.mass, box.I_o / box.lambda_g**2)
    want = 1.0 / math.sqrt(sigma0 * N / m)
    if sigma1 > 0.0:
        want = min(want, LAW_DAMPING_H * m / (sigma1 * N))
    assert sim._law_step_limit(sol) == pytest.approx(want, rel=1e-12)

