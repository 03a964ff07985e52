"""The soft hemispherical fingertip: power-law elasticity (Eq. 8), damper and Eq. 14.

Geometry (docs/conventions.md): the tip is a hemisphere of radius R [m] centred at o_tip.
``d`` [m] is the distance from o_tip to the contact plane (not the compression, which is R - d).
The contact patch is a disc of radius ``r = sqrt(R^2 - d^2)`` and the power law ``r = c N^gamma``
(Eq. 8) gives the elastic normal force ``N_el(d) = (R^2 - d^2)^(1/(2 gamma)) c^(-1/gamma)``.
With the linear damper C_eq [N s/m], the contact normal force is Eq. 14:
``N_c = N_el(d) - C_eq d'``.

Table 2 prints C_eq as "300 (Nm/s)"; it is a linear damper, 300 N s/m (model notes).
All powers are evaluated in log space: with gamma = 0.02 the force grows like r^50.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ParameterError
from .limit_surface import lambda_c_ratio


@dataclass(frozen=True)
class SoftTip:
    """Soft hemispherical tip parameters (Table 2).

    Attributes:
        R: hemisphere radius [m].
        c: power-law coefficient of Eq. 8 [m N^-gamma].
        gamma: power-law exponent of Eq. 8 [-].
        k: pressure-profile exponent of the contact patch (Eq. 13) [-].
        C_eq: equivalent linear damper [N s/m].
    """

    R: float = 0.02
    c: float = 0.012
    gamma: float = 0.02
    k: float = 3.0
    C_eq: float = 300.0

    def __post_init__(self) -> None:
        for name in ("R", "c", "gamma", "k"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ParameterError(f"tip.{name} must be a finite number > 0, got {value!r}")
        if not math.isfinite(self.C_eq) or self.C_eq < 0:
            raise ParameterError(f"tip.C_eq must be a finite number >= 0 N s/m, got {self.C_eq!r}")
        object.__setattr__(self, "_inv_gamma", 1.0 / self.gamma)
        object.__setattr__(self, "_log_c", math.log(self.c))
        object.__setattr__(self, "_lambda_ratio", lambda_c_ratio(self.k))

    @classmethod
    def paper(cls) -> SoftTip:
        """The tip of the paper's Table 2."""
        return cls()

    # --- Eq. 8 both ways -------------------------------------------------------------------
    def r_of_N(self, N: float) -> float:
        """Contact radius r [m] under normal force N [N] (Eq. 8)."""
        if not N > 0.0:
            raise ParameterError(f"normal force N must be > 0 N, got {N!r}")
        return math.exp(self._log_c + self.gamma * math.log(N))

    def N_of_r(self, r: float) -> float:
        """Normal force N [N] that gives contact radius r [m] (inverse of Eq. 8)."""
        if not r > 0.0:
            raise ParameterError(f"contact radius r must be > 0 m, got {r!r}")
        return math.exp((math.log(r) - self._log_c) * self._inv_gamma)

    def d_of_N(self, N: float) -> float:
        """Tip-centre distance d [m] to the plane at static normal force N [N] (Eq. 25)."""
        r = self.r_of_N(N)
        if r >= self.R:
            raise ParameterError(
                f"normal force N = {N!r} N needs a contact radius {r:.6g} m >= R = {self.R} m; "
                f"the largest force this tip can carry is below {self.N_of_r(self.R):.6g} N"
            )
        return math.sqrt((self.R - r) * (self.R + r))

    def r_of_d(self, d: float) -> float:
        """Contact radius r = sqrt(R^2 - d^2) [m] for 0 < d < R."""
        return math.sqrt((self.R - d) * (self.R + d))

    def N_el(self, d: float) -> float:
        """Elastic normal force N_el(d) = (R^2 - d^2)^(1/(2 gamma)) c^(-1/gamma) [N] (Eq. 14).

        Strictly decreasing on 0 < d < R; 0 at d >= R (no contact).
        """
        if d >= self.R:
            return 0.0
        s = (self.R - d) * (self.R + d)
        if s <= 0.0:  # d <= -R: not a state of the tip (the simulator stops on d <= 0)
            return math.inf
        return math.exp((0.5 * math.log(s) - self._log_c) * self._inv_gamma)

    def dN_el_dd(self, d: float) -> float:
        """Derivative dN_el/dd [N/m] (negative: the tip stiffens as it is pressed)."""
        if d >= self.R:
            return 0.0
        s = (self.R - d) * (self.R + d)
        if s <= 0.0:
            return -math.inf
        return -self.N_el(d) * d / (self.gamma * s)

    def N_c(self, d: float, d_dot: float) -> float:
        """Contact normal force N_c = N_el(d) - C_eq d' [N] (Eq. 14)."""
        return self.N_el(d) - self.C_eq * d_dot

    def lambda_c(self, d: float) -> float:
        """lambda_c [m] of the current contact disc (Eq. 13); depends on N through r."""
        return self._lambda_ratio * self.r_of_d(d)

    def elastic_energy(self, d: float) -> float:
        """Elastic energy stored in the tip, int_d^R N_el(s) ds [J] (numerical quadrature)."""
        from scipy.integrate import quad

        if d >= self.R:
            return 0.0
        value, _ = quad(self.N_el, d, self.R, epsabs=0.0, epsrel=1e-12, limit=200)
        return value
