"""The compiled kernels of the patch and LuGre laws (softslip._law_kernels) against independent
computations: scipy's elliptic integrals, the shapes' numpy quadrature (softslip.contact.patch
_Shape.wrench), a brute-force maximisation of the gauge's ratio, the LuGre law's Python rows and
formulas, and the uncompiled Solution path of the step loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.special import ellipe, ellipkm1

from softslip import _law_kernels as LK
from softslip.build import build
from softslip.contact import patch as P
from softslip.contact.base import ContactState
from softslip.contact.lugre import G_MIN, LuGreLaw
from softslip.contact.patch import PatchLaw
from softslip.limit_surface import lambda_g
from softslip.scenario import load_scenario
from softslip.simulator import Simulator
from softslip.system import _continued

A, B = 0.2, 0.15
LAM_G = lambda_g(A, B)
LAM_C = 0.0031


def _laws():
    return [("rectangle", PatchLaw.rectangle(A, B), LAM_G), ("disc", PatchLaw.disc(3.0), LAM_C)]


def test_the_python_side_lays_out_the_kernels_arrays_as_they_read_them():
    assert (P._PRM_KIND, P._PRM_FAR2, P._PRM_NF, P._PRM_NR, P._PRM_AREA, P._PRM_R, P._PRM_C,
            P._PRM_K, P._PRM_A, P._PRM_CORNERS, P._PRM_SIZE, P._WARM_SIZE) == (
        LK.PRM_KIND, LK.PRM_FAR2, LK.PRM_NF, LK.PRM_NR, LK.PRM_AREA, LK.PRM_R, LK.PRM_C,
        LK.PRM_K, LK.PRM_A, LK.PRM_CORNERS, LK.PRM_SIZE, LK.WARM_SIZE)
    law = LuGreLaw(sigma0=2e4, sigma1=30.0, sigma2=0.5, mu_s_ratio=1.3, v_s=2e-3, alpha=1.5,
                   passive_damping=False)
    prm = law._prm
    assert [prm[i] for i in (LK.LG_SIGMA0, LK.LG_SIGMA1, LK.LG_SIGMA2, LK.LG_MUS_RATIO, LK.LG_VS,
                             LK.LG_ALPHA, LK.LG_PASSIVE, LK.LG_GMIN)] == [
        2e4, 30.0, 0.5, 1.3, 2e-3, 1.5, 0.0, G_MIN]


def test_elliptic_integrals_are_scipys_to_an_ulp():
    rng = np.random.default_rng(0)
    m = np.concatenate([rng.uniform(0, 1, 2000), 10.0 ** rng.uniform(-18, 0, 500),
                        1 - 10.0 ** rng.uniform(-18, 0, 500), [0.0, 1.0]])
    e = np.array([LK.ellipe(x) for x in m])
    np.testing.assert_allclose(e, ellipe(m), rtol=4e-16, atol=0)
    k = np.array([LK.ellipkm1(x) for x in m[m > 0]])
    np.testing.assert_allclose(k, ellipkm1(m[m > 0]), rtol=4e-16, atol=0)
    assert LK.ellipkm1(0.0) == math.inf


@pytest.mark.parametrize("theta", [0.0, 0.7])
def test_compiled_patch_wrench_is_the_numpy_quadrature(theta):
    """patch_U (the wrench U and support h of a scaled twist) against the shapes' numpy code,
    near (closed-form fan / elliptic rings) and far (product rule) ICR, pure translation."""
    rng = np.random.default_rng(1)
    for _, law0, _lam in _laws():
        law = law0.at_pose(np.array([0.0, 0.0, theta]))
        kinds = set()
        for i in range(200):
            y = rng.normal(size=3) * 10.0 ** rng.uniform(-3, 0, size=3)
            if i % 10 == 0:
                y[2] = 0.0
            U, h = law._U(y)
            U0, h0 = law._U_reference(y)
            np.testing.assert_allclose(U, U0, rtol=0, atol=2e-14)
            assert h == pytest.approx(h0, rel=2e-14)
            if y[2]:
                far = (y[0] ** 2 + y[1] ** 2) / y[2] ** 2 > law.shape.prm[P._PRM_FAR2]
                kinds.add(far)
        assert kinds == {True, False}  # both rules were exercised


def _gauge_brute_force(law, w):
    """max over twists y of (w . y) / h(y), with h from the numpy quadrature (degree 1 in y)."""

    def neg_ratio(ang):
        y = np.array([math.cos(ang[0]) * math.cos(ang[1]), math.sin(ang[0]) * math.cos(ang[1]),
                      math.sin(ang[1])])
        return -(w @ y) / law._U_reference(y)[1]

    u = w / np.linalg.norm(w)
    start = [math.atan2(u[1], u[0]), math.asin(u[2])]
    res = minimize(neg_ratio, start, method="Nelder-Mead",
                   options={"xatol": 1e-10, "fatol": 1e-15, "maxiter": 4000})
    return -res.fun


def test_compiled_gauge_is_the_brute_force_maximum_and_one_on_the_surface():
    rng = np.random.default_rng(2)
    for _, law, _lam in _laws():
        for _ in range(6):
            # a point of the surface (numpy quadrature): gauge 1, normal along its twist
            s = rng.normal(size=3)
            U0, _ = law._U_reference(s)
            cold = PatchLaw(law.spec)
            g, y = cold.gauge(U0)
            assert g == pytest.approx(1.0, abs=1e-12)
            np.testing.assert_allclose(y / np.linalg.norm(y), s / np.linalg.norm(s), atol=1e-7)
            assert cold.gauge(0.37 * U0)[0] == pytest.approx(0.37, rel=1e-12)
            # any wrench: the maximum of (w . y) / h(y)
            w = rng.normal(size=3)
            assert cold.gauge(w)[0] == pytest.approx(_gauge_brute_force(law, w), rel=1e-9)


def test_compiled_patch_rows_are_the_quadratures_table_1_columns():
    """patch_row against Table 1 built from the numpy quadrature: slippage (continued through a
    reversal against the step's reference twist), incipient on the surface along f_bar,
    stationary."""
    rng = np.random.default_rng(3)
    out = np.empty(5)
    for _, law, lam in _laws():
        mu = 0.35
        for _ in range(30):
            s = rng.normal(size=3) * np.array([1, 1, 1 / lam]) * 10.0 ** rng.uniform(-3, 0, 3)
            ref = rng.normal(size=3) * np.array([1, 1, 1 / lam])
            for r in (None, ref):
                assert law.table1_numbers(out, ContactState.SLIPPAGE, r, s, mu, lam)
                sc = _continued(s, r, lam)
                U0, _ = law._U_reference(np.array([sc[0], sc[1], lam * sc[2]]))
                np.testing.assert_allclose(out[:2], [0.0, 1.0])
                np.testing.assert_allclose(out[2:], mu * np.array([U0[0], U0[1], lam * U0[2]]),
                                           rtol=0, atol=1e-13 * mu * max(1.0, lam))
            fbar = rng.normal(size=3) * np.array([1, 1, lam])
            assert law.table1_numbers(out, ContactState.INCIPIENT, fbar, s, mu, lam)
            w = np.array([fbar[0], fbar[1], fbar[2] / lam])
            g_ref = PatchLaw(law.spec).gauge(w)[0]
            np.testing.assert_allclose(out[2:], -mu / g_ref * fbar, rtol=1e-12)
            assert law.table1_numbers(out, ContactState.STATIONARY, None, s, mu, lam)
            np.testing.assert_array_equal(out, [1.0, 0.0, 0.0, 0.0, 0.0])
        # where the law must report, the fast path gives up (and the method raises)
        assert not law.table1_numbers(out, ContactState.SLIPPAGE, None, np.zeros(3), mu, lam)
        assert not law.table1_numbers(out, ContactState.INCIPIENT, np.zeros(3), s, mu, lam)


def test_compiled_lugre_rate_and_row_are_the_laws_formulas():
    rng = np.random.default_rng(4)
    out = np.empty(5)
    for passive in (True, False):
        law = LuGreLaw(sigma0=3e4, sigma1=40.0, sigma2=0.7, mu_s_ratio=1.4, v_s=2e-3,
                       alpha=2.0, passive_damping=passive)
        for _ in range(50):
            lam, mu = 10.0 ** rng.uniform(-3, -1), rng.uniform(0.05, 0.8)
            s = rng.normal(size=3) * np.array([1, 1, 1 / lam]) * 10.0 ** rng.uniform(-5, -1)
            z = rng.normal(size=3) * np.array([1, 1, lam * lam]) * 1e-5
            # the model written out (module docstring of softslip.contact.lugre)
            speed = math.sqrt(s[0] ** 2 + s[1] ** 2 + (lam * s[2]) ** 2)
            g = mu * (1 + 0.4 * math.exp(-((speed / 2e-3) ** 2)))
            a = 3e4 * speed / g
            As = np.array([s[0], s[1], lam * lam * s[2]])
            zdot = As - a * z
            s1 = 40.0 / (1 + 40.0 * speed / (4 * g)) if passive else 40.0
            assert law.decay_rate(z, s, mu, lam) == pytest.approx(a, rel=1e-14)
            np.testing.assert_allclose(law.rate(z, s, mu, lam), zdot, rtol=1e-13,
                                       atol=1e-15 * np.abs(As).max())
            assert law.table1_numbers(out, ContactState.SLIPPAGE, None, s, mu, lam, z)
            beta = 3e4 * z + s1 * zdot + 0.7 * As
            np.testing.assert_allclose(out, [0.0, 1.0, *beta], rtol=1e-12,
                                       atol=1e-14 * np.abs(beta).max())
            # and the law's own (Python) row, operation for operation
            np.testing.assert_array_equal(out[2:], law.state_row(z, s, mu, lam).beta_22)
        assert not law.table1_numbers(out, ContactState.SLIPPAGE, None, s, mu, lam, None)


def _fresh_state(sim, setup, rng):
    n = sim.n
    y = np.zeros(sim.size)
    y[:n] = setup.x0.q_r + 0.002 * rng.standard_normal(n)  # the tip stays pressed
    y[n : 2 * n] = 0.3 * rng.standard_normal(n)
    y[2 * n : 2 * n + 3] = setup.x0.q_o + 0.01 * rng.standard_normal(3)
    y[2 * n + 3 : 2 * n + 6] = 0.05 * rng.standard_normal(3)
    for sl in sim._zsl:  # a bristle state of pre-sliding size
        if sl is not None:
            y[sl] = 1e-5 * rng.standard_normal(sl.stop - sl.start)
    return y


@pytest.mark.parametrize("where", ["tip", "ground"])
@pytest.mark.parametrize("law", ["patch", "lugre"])
def test_a_stage_with_the_law_stays_compiled_and_equals_the_solution_path(where, law):
    """System.stage_rates with the law at one contact (its rows by its compiled fast path, the
    paper controller's compiled command or a drive's output, LuGre's bristle rates) against
    System.solve + Simulator._rates under the same frozen hypotheses, at random sliding
    states."""
    setup = build(load_scenario("paper-s1").with_overrides(
        {"sim.t_end": 0.05, f"{where}.law": law}))
    sim = Simulator(setup.system, setup.controller)
    ctrl, system = setup.controller, setup.system
    ctrl.reset()
    ctrl.bind(system.finger)
    rng = np.random.default_rng(8)
    for _ in range(6):
        y = _fresh_state(sim, setup, rng)
        sim._from_cache = False
        _, modes, fbars, _ = sim._eval(0.01, y, [False, False])
        frozen = (modes, fbars, system.ground.mu_at(y[2 * sim.n + 1]))
        terms = sim._terms_at(y[: sim.n], y[sim.n : 2 * sim.n])
        command = ctrl.compiled_command(0.01, system.finger)
        assert command is not None
        fast = system.stage_rates(y, terms, None, None, None, frozen, command)
        assert fast is not None  # compiled, not the Solution path
        full = sim._rates(y, sim._eval(0.01, y, (False, False), frozen)[0])
        np.testing.assert_allclose(fast, full, rtol=1e-10, atol=1e-12 * np.abs(full).max())
        # a drive without a compiled command (Drive.output, then the compiled stage)
        _, _, _, _, terms, kin, out = sim._drive_at(0.01, y)
        generic = system.stage_rates(y, terms, kin, out.tau0, out.K, frozen)
        assert generic is not None
        np.testing.assert_allclose(generic, full, rtol=1e-10, atol=1e-12 * np.abs(full).max())
