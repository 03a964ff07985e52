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
