"""The ellipsoidal limit surface (Howe and Cutkosky), Eq. 1-7 and Table 1 of the paper."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from .base import FrictionLaw, Table1Row

_ZERO3 = np.zeros(3)


class EllipsoidLaw(FrictionLaw):
    """``f_x^2 + f_y^2 + (m_z / lambda)^2 <= (mu N)^2`` with the normality rule of Eq. 2, 4.

    In slippage (Eq. 5) ``[f_x, f_y, m_z] = -mu N [x', y', lambda^2 theta'] / |s'|_lambda`` with
    ``|s'|_lambda = sqrt(x'^2 + y'^2 + lambda^2 theta'^2)``: the wrench lies on the surface and is
    the normal-cone (maximum-dissipation) response to the sliding twist.

    ``compiled_rows``: the step loop computes this law's Table-1 rows with the compiled
    softslip._kernels.ellipsoid_row (the same arithmetic as :meth:`slippage`,
    :meth:`stationary`, :meth:`incipient`) and its load ratio with
    softslip._kernels.ellipsoid_load_ratio (:meth:`load_ratio`'s). A subclass that changes a
    row or the load ratio sets it False.
    """

    compiled_rows = True

    def slippage(self, s_dot: np.ndarray, mu: float, lam: float) -> Table1Row:
        # Table 1: A = mu |s'|^-1 [x', y', lambda^2 theta']
        speed = math.sqrt(s_dot[0] ** 2 + s_dot[1] ** 2 + (lam * s_dot[2]) ** 2)
        if speed == 0.0:
            raise ParameterError("the slippage law needs a non-zero sliding twist (Eq. 5)")
        k = mu / speed
        return Table1Row(0.0, 1.0, np.array([k * s_dot[0], k * s_dot[1], k * lam * lam * s_dot[2]]))

    def stationary(self) -> Table1Row:
        return Table1Row(1.0, 0.0, _ZERO3)

    def incipient(self, f_bar: np.ndarray, mu: float, lam: float) -> Table1Row:
        # Table 1: C = -mu (fx^2 + fy^2 + mz^2/lambda^2)^-1/2 [fx, fy, mz]
        size = math.sqrt(f_bar[0] ** 2 + f_bar[1] ** 2 + (f_bar[2] / lam) ** 2)
        if size == 0.0:
            raise ParameterError("the incipient-slip row needs a non-zero stationary wrench")
        return Table1Row(0.0, 1.0, (-mu / size) * np.asarray(f_bar, dtype=float))

    def load_ratio(self, f: np.ndarray, N: float, mu: float, lam: float) -> float:
        cap = mu * N
        if cap <= 0.0:
            return math.inf if (f[0] or f[1] or f[2]) else 0.0
        # products, not ** 2: correctly rounded, and the compiled step loop's arithmetic
        # (softslip._kernels.ellipsoid_load_ratio)
        m = f[2] / lam
        return (f[0] * f[0] + f[1] * f[1] + m * m) / (cap * cap)

    def wrench(self, s_dot: np.ndarray, N: float, mu: float, lam: float) -> np.ndarray:
        return -N * self.slippage(s_dot, mu, lam).beta_22
