"""Eq. 8 (r = c N^gamma) at the edges of its domain, with Table 2's tip (c = 0.012, gamma = 0.02).

Found by the sampled mutmut run (tests/mutation/run_mutmut.py): r_of_N accepted N = 0 when
its check was relaxed to N >= 0, and d_of_N's refusal message could be dropped.
"""

from __future__ import annotations

import math

import pytest

from softslip.errors import ParameterError
from softslip.tip import SoftTip


@pytest.mark.parametrize("N", [0.0, -0.1, math.nan])
def test_r_of_N_refuses_a_force_that_is_not_positive(N):
    with pytest.raises(ParameterError, match="normal force N must be > 0 N"):
        SoftTip().r_of_N(N)


def test_d_of_N_names_the_largest_force_the_tip_carries():
    """r = R at N = (R / c)^(1 / gamma) = (0.02 / 0.012)^50 = 1.23e11 N (Eq. 8 solved for N)."""
    tip = SoftTip()
    N_cap = (0.02 / 0.012) ** 50
    assert tip.N_of_r(tip.R) == pytest.approx(N_cap, rel=1e-9)
    assert 0.0 < tip.d_of_N(0.5 * N_cap) < tip.R
    with pytest.raises(ParameterError, match=r"largest force this tip can carry is below 1\.23\d*e\+11 N"):
        tip.d_of_N(2.0 * N_cap)


@pytest.mark.parametrize("d_over_R", [1.0, 1.5])
def test_out_of_contact_the_elastic_force_and_its_slope_are_zero(d_over_R):
    """At d >= R the tip does not touch the plane: N_el = 0 there, so dN_el/dd = 0 too.

    Checked against a central difference of N_el itself (h = 1e-6 R, inside the flat region),
    so the slope and the force cannot disagree about where contact ends.
    """
    tip = SoftTip()
    d = d_over_R * tip.R + 1e-5
    h = 1e-6 * tip.R
    assert tip.N_el(d) == 0.0
    fd = (tip.N_el(d + h) - tip.N_el(d - h)) / (2.0 * h)
    assert tip.dN_el_dd(d) == fd == 0.0


def test_at_the_onset_of_contact_force_slope_and_energy_are_zero():
    """d = R exactly (the hemisphere just touches): r = 0, so N_el = 0, and with
    N_el ~ (R - d)^(1/(2 gamma)) = (R - d)^25 its slope and the stored energy are 0 too (the
    same values as out of contact: no jump where contact starts). A one-sided difference from
    inside (h = 1e-3 R: N_el(R - h) ~ 1e-9 N, slope ~ 1e-6 N/m) bounds the slope. (Survivors of
    the sampled mutmut run: `d > R` for `d >= R` in dN_el_dd, which then returned -inf at R;
    the energy out of contact returned as 1 J.)"""
    tip = SoftTip()
    R = tip.R
    assert tip.N_el(R) == 0.0 and tip.dN_el_dd(R) == 0.0
    h = 1e-3 * R
    assert abs(tip.N_el(R - h) / h) < 1e-3
    assert tip.elastic_energy(R) == 0.0 and tip.elastic_energy(1.5 * R) == 0.0


@pytest.mark.parametrize("gamma", [0.02, 0.3, 0.45])
@pytest.mark.parametrize("r_over_R", [0.3, 0.7, 0.95])
def test_elastic_energy_is_the_closed_form_integral_of_eq_8(gamma, r_over_R):
    """E(d) = int_d^R N_el(s) ds with N_el = c^(-1/gamma) (R^2 - s^2)^p, p = 1/(2 gamma):
    s = R sqrt(v) gives E = c^(-1/gamma) R^(2p+1) B(1/2, p+1) (1 - I_{(d/R)^2}(1/2, p+1)) / 2,
    the regularised incomplete beta function (scipy.special.betaincc is 1 - I, accurate for
    small tails). The quadrature asks for 1e-12 relative; the bound, 1e-11, is 10x that. For
    gamma = 0.3 and 0.45 N_el has a non-integer power (R - s)^p at the contact edge, where one
    quadrature panel is not enough: a quadrature stopped early (an absolute tolerance of 1 J,
    survivor of the sampled mutmut run) is off by 2e-9 to 5e-8."""
    from scipy.special import beta, betaincc

    tip = SoftTip(gamma=gamma, c=0.012 if gamma == 0.02 else 0.02 * 0.5**gamma)
    R, p = tip.R, 1.0 / (2.0 * gamma)
    d = R * math.sqrt(1.0 - r_over_R**2)
    exact = (0.5 * R ** (2 * p + 1) * math.exp(-math.log(tip.c) / gamma) * beta(0.5, p + 1)
             * betaincc(0.5, p + 1, (d / R) ** 2))
    assert exact > 0.0
    assert tip.elastic_energy(d) == pytest.approx(exact, rel=1e-11, abs=0.0)
