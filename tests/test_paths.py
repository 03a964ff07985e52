"""The desired paths: velocity and acceleration are the derivatives of position, and Path.check.

Derivatives are checked by central differences with h = 1e-5 s. Their error is
h^2 / 6 max|x'''| (truncation) + eps max|x| / h (round-off): with |x'''| < 50 m/s^3 and
|x| < 1 m on these paths that is < 1e-9 + 2e-11; the bound 1e-7 m/s (m/s^2) is 100x that,
and a wrong factor (a missing 2 or 3 of a polynomial, a sign) is off by 1e-2 or more.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softslip.control import CirclePath, EllipsePath, LinePath
from softslip.control.paths import Path
from softslip.errors import ParameterError

H = 1e-5
TOL = 1e-7

PATHS = {
    "ellipse (Eq. 27, paper)": (EllipsePath(), 2.0),
    "ellipse, a1 != 0": (EllipsePath(A=0.25, B=0.12, a=(0.01, 0.05, -0.02, 0.004)), 1.5),
    # inside their duration: at its ends the minimum-jerk law is clamped, and x''' jumps there
    # (central differences across the jump are only first order; the ends are tested below)
    "line": (LinePath((0.1, -0.05), (0.25, 0.08), 1.2), 1.2),
    "circle": (CirclePath((0.15, 0.0), 0.06, -0.5, 2.0, 1.0), 1.0),
}


@pytest.mark.parametrize("name", list(PATHS))
def test_velocity_and_acceleration_are_the_derivatives_of_position(name):
    path, t_end = PATHS[name]
    worst = 0.0
    for t in np.linspace(H, t_end - H, 37):
        p, v, a = path.evaluate(float(t))
        pm, vm, _ = path.evaluate(float(t) - H)
        pp, vp, _ = path.evaluate(float(t) + H)
        np.testing.assert_allclose(v, (pp - pm) / (2 * H), rtol=0, atol=TOL, err_msg=f"{t}")
        np.testing.assert_allclose(a, (vp - vm) / (2 * H), rtol=0, atol=TOL, err_msg=f"{t}")
        worst = max(worst, float(np.abs(a).max()))
    assert worst > 1e-3  # the paths do accelerate: the check is not vacuous


def test_the_ellipse_is_eq_27():
    """x = A sqrt(1 - (y/B)^2) with y the cubic of Eq. 27: (x/A)^2 + (y/B)^2 = 1, x >= 0."""
    path = EllipsePath()
    for t in np.linspace(0.0, 2.0, 21):
        (x, y), _, _ = path.evaluate(float(t))
        assert y == pytest.approx(-0.0813 + 0.1219 * t**2 - 0.0406 * t**3, abs=1e-15)
        assert (x / 0.32) ** 2 + (y / -0.0905) ** 2 == pytest.approx(1.0, abs=1e-12)
        assert x >= 0.0


def test_line_and_circle_start_and_end_at_rest_on_their_geometry():
    line = LinePath((0.1, -0.05), (0.25, 0.08), 1.2)
    for t, p in ((0.0, (0.1, -0.05)), (1.2, (0.25, 0.08)), (5.0, (0.25, 0.08))):
        pos, vel, acc = line.evaluate(t)
        np.testing.assert_allclose(pos, p, atol=1e-15)
        assert np.all(vel == 0.0) and np.all(acc == 0.0)
    # half way: s(1/2) = 1/2 and the speed peaks at s'(1/2) / T = 15 / 8 / T of the length
    pos, vel, _ = line.evaluate(0.6)
    np.testing.assert_allclose(pos, (0.175, 0.015), atol=1e-15)
    assert np.linalg.norm(vel) == pytest.approx(15 / 8 / 1.2 * math.hypot(0.15, 0.13), rel=1e-12)
    circle = CirclePath((0.15, 0.0), 0.06, -0.5, 2.0, 1.0)
    for t in np.linspace(0.0, 1.0, 11):
        p, v, _ = circle.evaluate(float(t))
        assert np.linalg.norm(p - (0.15, 0.0)) == pytest.approx(0.06, rel=1e-12)
        assert float(v @ (p - (0.15, 0.0))) == pytest.approx(0.0, abs=1e-15)  # tangent
    p1, _, _ = circle.evaluate(1.0)
    np.testing.assert_allclose(p1, (0.15 + 0.06 * math.cos(2.0), 0.06 * math.sin(2.0)),
                               atol=1e-15)


def test_check_passes_where_the_path_is_defined_and_names_the_time_where_it_is_not():
    """Eq. 27's y(t) leaves [-|B|, |B|] = [-0.0905, 0.0905] m between t = 3.0 s
    (y = -0.0804) and 3.1 s (y = -0.1193): beyond it sqrt(1 - (y/B)^2) is undefined."""
    path = EllipsePath()
    path.check(2.0)
    path.check(3.0)
    with pytest.raises(ParameterError, match=r"undefined at t = 3\.0[0-9]* s"):
        path.check(3.5)


def test_check_catches_a_user_path_that_is_nan_only_in_its_acceleration():
    class Kinked(Path):
        def evaluate(self, t):
            a = math.nan if t > 0.5 else 0.0
            return np.array([t, 0.0]), np.array([1.0, 0.0]), np.array([a, 0.0])

    Kinked().check(0.5)
    with pytest.raises(ParameterError, match="undefined at t = 0.505 s"):
        Kinked().check(1.0)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_a_path_duration_must_be_positive_and_finite(bad):
    with pytest.raises(ParameterError, match="path.duration must be > 0 s"):
        LinePath((0.0, 0.0), (1.0, 0.0), bad)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_a_circle_needs_a_positive_radius_and_duration(bad):
    """A circle of radius 0 is a point (no path to follow); a duration of 0 divides by zero."""
    with pytest.raises(ParameterError, match="path.radius must be > 0 m"):
        CirclePath((0.0, 0.0), bad, 0.0, 1.0, 1.0)
    with pytest.raises(ParameterError, match="path.duration must be > 0 s"):
        CirclePath((0.0, 0.0), 0.1, 0.0, 1.0, bad)


def test_at_the_ellipses_vertex_the_path_is_undefined_not_an_error():
    """At |y| = |B| exactly, x = A sqrt(1 - (y/B)^2) = 0 has an infinite slope dx/dy, so x' is
    0/0 even when y' = 0: the path is undefined there like beyond it (NaN, which Path.check
    names), never a ZeroDivisionError inside a run."""
    for B in (0.1, -0.0905):
        path = EllipsePath(A=0.3, B=B, a=(B, 0.0, 0.0, 0.0))  # y = B for all t
        for value in path.evaluate(0.0):
            assert np.all(np.isnan(value))
        out = np.zeros(6)
        path.evaluate_into(0.0, out)
        assert np.all(np.isnan(out))
        with pytest.raises(ParameterError, match="undefined at t = 0"):
            path.check(1.0)


@pytest.mark.parametrize("path", [EllipsePath(), LinePath((0.0, 0.0), (0.1, 0.05), 1.5),
                                  CirclePath((0.0, 0.02), 0.04, -math.pi / 2, math.pi / 2, 2.0)])
def test_evaluate_many_is_evaluate_row_by_row(path):
    """Path.evaluate_many (the compiled step loop's path tables) gives evaluate's floats."""
    ts = np.arange(101) * 0.013
    rows = path.evaluate_many(ts)
    assert rows.shape == (101, 6)
    for t, row in zip(ts, rows):
        x, xd, xdd = path.evaluate(float(t))
        np.testing.assert_array_equal(row, np.concatenate([x, xd, xdd]))
