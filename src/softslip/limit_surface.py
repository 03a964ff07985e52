"""The ellipsoidal friction limit surface and its shape parameter lambda (Eq. 1-3, 13).

lambda = (m_z)_max / (f_t)_max [m] is the ratio of the largest frictional moment to the largest
frictional force that a planar contact patch can sustain (Eq. 3). The ellipsoid of Eq. 1 is then
``f_x^2 + f_y^2 + (m_z / lambda)^2 = (mu N)^2``.
"""

from __future__ import annotations

import math

from .errors import ParameterError


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ParameterError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def lambda_c_ratio(k: float) -> float:
    """lambda_c / r for a circular patch with pressure-profile exponent k (Eq. 13), dimensionless.

    ``(3/4) Gamma(3/k)^2 / (Gamma(2/k) Gamma(4/k))``: 0.620 for k = 3 (Table 2), 3 pi / 16 for the
    Hertzian k = 2, and 2/3 (uniform pressure) as k grows without bound.
    """
    # math.gamma, not scipy.special's (whose import is about 0.4 s of a run's start-up); the
    # two differ by about an ulp
    k = _positive("pressure-profile exponent k", k)
    try:
        return 0.75 * math.gamma(3.0 / k) ** 2 / (math.gamma(2.0 / k) * math.gamma(4.0 / k))
    except OverflowError:  # k beyond about 1e300: Gamma(x) ~ 1/x overflows; the logarithms do not
        return 0.75 * math.exp(
            2.0 * math.lgamma(3.0 / k) - math.lgamma(2.0 / k) - math.lgamma(4.0 / k)
        )


def lambda_c(k: float, r: float) -> float:
    """lambda_c [m] of a circular soft-finger contact of radius r [m] (Eq. 13)."""
    return lambda_c_ratio(k) * _positive("contact radius r [m]", r)


def lambda_g(a: float, b: float) -> float:
    """lambda_g [m] of an a x b rectangle [m] under uniform pressure (Eq. 13), in closed form.

    Eq. 13 is the mean distance from the centre of the rectangle. With half-sides p = a/2, q = b/2
    and diagonal e = sqrt(p^2 + q^2):
    ``lambda_g = (2 p q e + p^3 ln((q + e)/p) + q^3 ln((p + e)/q)) / (6 p q)``.
    For Table 2 (a = 0.20 m, b = 0.15 m) this is 0.06736 m (the paper prints 0.0674 m).
    """
    p = 0.5 * _positive("rectangle length a [m]", a)
    q = 0.5 * _positive("rectangle width b [m]", b)
    e = math.hypot(p, q)
    return (2.0 * p * q * e + p**3 * math.log((q + e) / p) + q**3 * math.log((p + e) / q)) / (
        6.0 * p * q
    )
