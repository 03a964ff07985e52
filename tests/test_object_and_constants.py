"""The object's terms (Eq. 30-31), lambda_c and lambda_g (Eq. 13), and the tip's power law (Eq. 8)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.integrate import dblquad

from softslip.errors import ParameterError
from softslip.limit_surface import lambda_c, lambda_c_ratio, lambda_g
from softslip.models import model_path
from softslip.planar_object import B_c_matrix, B_matrix, load_object
from softslip.tip import SoftTip

M_O, A, B, W = 0.1, 0.20, 0.15, 0.02


def test_object_terms_equal_eq30_eq31():
    obj = load_object(model_path("box.urdf"))
    I_o = M_O * (A * A + B * B) / 12
    M_expected = np.array([[M_O, 0, 0], [0, M_O, 0], [0, 0, I_o], [0, 0, 0]])
    assert np.allclose(obj.M_o(), M_expected, rtol=1e-14, atol=0)
    assert np.allclose(obj.h_o(), [0, 0, 0, M_O * 9.81], rtol=1e-14, atol=0)
    assert (obj.a, obj.b, obj.W) == (A, B, W)
    assert np.array_equal(B_matrix(), np.vstack([np.eye(3), np.zeros((1, 3))]))
    q_o, p_c = np.array([0.14, -0.08, 0.3]), np.array([0.15, -0.07, 0.03])
    Bc = B_c_matrix(q_o, p_c)
    expected = np.eye(4)
    expected[2, :2] = [q_o[1] - p_c[1], p_c[0] - q_o[0]]
    assert np.array_equal(Bc, expected)  # typo fixed: row 4 is [0 0 0 1]
    # -B_c F_c is the wrench of -F_c applied at c, about the COM
    F = np.array([0.3, -0.2, 0.01, 1.0])
    r = p_c[:2] - q_o[:2]
    moment = r[0] * (-F[1]) - r[1] * (-F[0]) + (-F[2])
    assert math.isclose((-Bc @ F)[2], moment, rel_tol=1e-14)


def test_lambda_c_closed_forms():
    assert abs(lambda_c_ratio(3.0) - 0.620) < 5e-4
    assert math.isclose(lambda_c_ratio(2.0), 3 * math.pi / 16, rel_tol=1e-14)
    assert abs(lambda_c_ratio(1e6) - 2 / 3) < 1e-5
    # uniform pressure in the limit, also where Gamma(2/k) overflows a float (k > ~1e300)
    for k in (1e300, 1e308):
        assert math.isclose(lambda_c_ratio(k), 2 / 3, rel_tol=1e-12)
    assert abs(lambda_c_ratio(1e299) - lambda_c_ratio(1e301)) < 1e-12  # both forms meet
    assert lambda_c_ratio(50) > lambda_c_ratio(5) > lambda_c_ratio(3)  # approaches 2/3 from below
    assert math.isclose(lambda_c(3.0, 0.011), 0.011 * lambda_c_ratio(3.0), rel_tol=1e-15)


def test_lambda_c_is_the_moment_to_force_ratio_of_the_pressure_profile():
    """Independent check of Eq. 13: for p(rho) ~ (1 - (rho/r)^k)^(1/k) (ref. [6] of the paper)
    the maximum moment over the maximum force, int rho p dA / int p dA, equals lambda_c."""
    from scipy.integrate import quad

    for k in (2.0, 3.0, 5.0):
        f = quad(lambda rho, k=k: (1 - rho**k) ** (1 / k) * rho, 0, 1)[0]
        m = quad(lambda rho, k=k: (1 - rho**k) ** (1 / k) * rho * rho, 0, 1)[0]
        assert math.isclose(m / f, lambda_c_ratio(k), rel_tol=1e-9)


def test_lambda_g_table2_and_quadrature():
    assert abs(lambda_g(0.20, 0.15) - 0.0674) <= 5e-5
    for a, b in ((0.1, 0.1), (0.3, 0.05), (0.02, 0.5)):
        # one quadrant (the kink of sqrt(x^2 + y^2) sits at its corner), times four
        val = 4 * dblquad(lambda y, x: math.hypot(x, y), 0, a / 2, 0, b / 2,
                          epsabs=1e-13, epsrel=1e-10)[0] / (a * b)
        assert math.isclose(lambda_g(a, b), val, rel_tol=1e-8)
    with pytest.raises(ParameterError, match="length a"):
        lambda_g(0.0, 0.1)


def test_power_law_round_trips():
    tip = SoftTip()
    for N in np.geomspace(1e-3, 100, 200):
        r = tip.r_of_N(N)
        assert math.isclose(tip.N_of_r(r), N, rel_tol=1e-12)
        d = tip.d_of_N(N)
        assert math.isclose(tip.N_el(d), N, rel_tol=1e-12)
        assert math.isclose(tip.r_of_d(d), r, rel_tol=1e-12)


def test_N_el_decreases_on_0_R():
    tip = SoftTip()
    d = np.linspace(1e-6, tip.R - 1e-6, 2000)
    N = np.array([tip.N_el(x) for x in d])
    assert np.all(np.diff(N) < 0)
    assert tip.N_el(tip.R) == 0.0
    h = 1e-9
    for x in (0.012, 0.0165, 0.019):
        fd = (tip.N_el(x + h) - tip.N_el(x - h)) / (2 * h)
        assert math.isclose(tip.dN_el_dd(x), fd, rel_tol=1e-5)


@pytest.mark.parametrize("field, value", [("R", 0.0), ("c", -1.0), ("gamma", float("nan")),
                                          ("C_eq", -3.0)])
def test_bad_tip_parameters(field, value):
    with pytest.raises(ParameterError, match=f"tip.{field}"):
        SoftTip(**{field: value})


@pytest.mark.parametrize(
    ("call", "named"),
    [
        (lambda: lambda_g(0.2, -0.15), "rectangle width b [m]"),
        (lambda: lambda_g(math.nan, 0.15), "rectangle length a [m]"),
        (lambda: lambda_c(3.0, 0.0), "contact radius r [m]"),
        (lambda: lambda_c_ratio(-3.0), "pressure-profile exponent k"),
    ],
)
def test_limit_surface_inputs_outside_their_domain_are_named(call, named):
    """Eq. 13 needs a > 0, b > 0, r > 0 and k > 0; the error names the quantity and the rule."""
    with pytest.raises(ParameterError, match=re.escape(named) + " must be a finite number > 0"):
        call()


def _box_urdf(tmp_path, visual_size: str, collision_size: str):
    text = model_path("box.urdf").read_text(encoding="utf-8")
    text = text.replace('<visual><origin xyz="0 0 0.01"/><geometry><box size="0.2 0.15 0.02"/>',
                        f'<visual><origin xyz="0 0 0.01"/><geometry><box size="{visual_size}"/>')
    text = text.replace('<collision><origin xyz="0 0 0.01"/><geometry><box size="0.2 0.15 0.02"/>',
                        f'<collision><origin xyz="0 0 0.01"/><geometry><box size="{collision_size}"/>')
    path = tmp_path / "box.urdf"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_object_takes_its_size_from_the_collision_box_not_the_visual_one(tmp_path):
    """Contact happens on the collision geometry; a visual box of another size (listed first in
    the file) only changes the picture. a, b, W and lambda_g come from the collision box."""
    obj = load_object(_box_urdf(tmp_path, "0.3 0.3 0.05", "0.2 0.15 0.02"))
    assert (obj.a, obj.b, obj.W) == (0.2, 0.15, 0.02)


def test_an_object_pinocchio_cannot_build_is_refused_naming_the_file(tmp_path, monkeypatch):
    import softslip.planar_object as po

    path = _box_urdf(tmp_path, "0.2 0.15 0.02", "0.2 0.15 0.02")

    def refuse(_path):
        raise ValueError("joint 'theta' has no child")

    monkeypatch.setattr(po.pin, "buildModelFromUrdf", refuse)
    with pytest.raises(po.ModelError, match=re.escape(f"{path}: Pinocchio could not build the "
                                                      "object: joint 'theta' has no child")):
        load_object(path)


@pytest.mark.parametrize("field", ["a", "b", "W"])
@pytest.mark.parametrize("value", [0.0, -0.05, float("nan"), float("inf")])
def test_a_bad_object_size_is_refused_naming_the_field(box, field, value):
    """The footprint a x b and the height W must be finite and > 0; the error names the field
    and the value. (Survivor of the seed-19 mutmut run: the message dropped.)"""
    from softslip.planar_object import PlanarObject

    sizes = {"a": box.a, "b": box.b, "W": box.W, field: value}
    with pytest.raises(ParameterError,
                       match=rf"object size {field} must be a finite number > 0 m, got {value!r}"):
        PlanarObject(box.model, sizes["a"], sizes["b"], sizes["W"], box.urdf_path)
