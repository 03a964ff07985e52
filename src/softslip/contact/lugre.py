"""Planar LuGre friction with an ellipsoidal limit surface (reduced model, internal bristle states).

Follows the reduced planar model of Arslan Waltersson and Karayiannidis, "Planar Friction
Modelling with LuGre Dynamics and Limit Surfaces" (IEEE T-RO 2024, arXiv:2308.01123; code
github.com/Gabrieleenx/FrictionModelling, ``ReducedFrictionModel.update_lugre``), with the
contact's ellipsoid (Eq. 1, lambda from Eq. 13) as the limit surface. Per contact one bristle
state ``z = (z_x, z_y, z_theta)`` [m, m, m^2] obeys (their Eq. for the reduced model, with
``A = diag(1, 1, lambda^2)``, ``|s'|_lambda = sqrt(x'^2 + y'^2 + lambda^2 theta'^2)``)::

    z' = A s' - sigma0 (|s'|_lambda / g) z                                     (rate)
    g(|s'|_lambda) = mu_c + (mu_s - mu_c) exp(-(|s'|_lambda / v_s)^alpha)      (Stribeck)
    [f_x, f_y, m_z] = -N (sigma0 z + sigma1' z' + sigma2 A s')                  (wrench)

with mu_c the contact's mu. In steady sliding ``z = g A s' / (sigma0 |s'|_lambda)``, and the
wrench is the ellipsoid's Eq. 5 with mu -> g (plus the viscous part): the limit surface is the
steady-state map, as in the reference (where the limit surface is pre-computed and normalised
to mu = 1 and N = 1, so that g carries the friction coefficient). The wrench scales with N, so
the law fits Table 1's prescribed-wrench row: beta_1 = 0, beta_21 = 1,
``beta_22 = sigma0 z + sigma1' z' + sigma2 A s'`` (Eq. 7), from the state and the sliding twist
only; N stays an unknown of Eq. 26.

Units: sigma0 [1/m] (bristle stiffness per unit normal force), sigma1 [s/m], sigma2 [s/m]; the
angular parts follow from the limit surface as in the reference: the torsional bristle stiffness
is ``sigma0 lambda^2 N`` [N m/rad], the Stribeck speed of a pure spin is ``v_s / lambda``
[rad/s], and the viscous moment is ``sigma2 lambda^2 N theta'``.

Deviations from the reference (each documented here):

* **Passive damping.** The reference uses a constant sigma1. LuGre with constant sigma1 is
  passive only while ``sigma1 |s'|_lambda <= 4 g`` (the quadratic form
  ``sigma1 |z'|^2 + sigma1 a z.z' + sigma0 a |z|^2`` with ``a = sigma0 |s'| / g`` must be
  non-negative), so a fast transient can create energy. By default (``passive_damping=True``)
  the law uses ``sigma1' = sigma1 / (1 + sigma1 |s'|_lambda / (4 g))``, equal to sigma1 in
  pre-sliding (``|s'| << 4 g / sigma1``) and passive at every speed: the friction power never
  exceeds the decrease of the bristle's stored energy ``V = sigma0 N z^T A^-1 z / 2`` (for a
  constant N and lambda). ``passive_damping=False`` is the reference's constant sigma1.
* **No "stability" clamp.** The reference limits z' to ``(z_ss - z) / dt`` for its explicit
  Euler step; here the bristle state is integrated with the rest of the state by an
  exponential (ETD-RK4) scheme that is exact for the stiff relaxation (softslip.simulator), so
  the clamp, which depends on dt, is not needed.
* **No elasto-plastic extension** and no skewed (non-symmetric) limit surface: the ellipsoid is
  symmetric about the contact centre; the viscous scale of the moment is 1 (the reference's
  ``viscous_scale`` is <r^2> / lambda^2 of the pressure distribution).

Parameters are checked on construction (ParameterError names the parameter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .. import _lazy
from ..errors import ParameterError
from .base import ContactState, FrictionLaw, Table1Row
from .ellipsoid import EllipsoidLaw

_ZERO3 = np.zeros(3)


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)
G_MIN = 1e-12  # floor of g for mu_c = 0 (the bristle then relaxes to zero at once)


def _finite(name: str, value: float, lo: float, strict: bool) -> float:
    value = float(value)
    bad = not math.isfinite(value) or (value <= lo if strict else value < lo)
    if bad:
        rng = f"> {lo:g}" if strict else f">= {lo:g}"
        raise ParameterError(f"LuGre {name} must be a finite number {rng}, got {value!r}")
    return value


@dataclass(frozen=True)
class LuGreLaw(FrictionLaw):
    """Planar LuGre friction on the contact's ellipsoidal limit surface (module docstring).

    Attributes:
        sigma0: bristle stiffness per unit normal force [1/m] (> 0).
        sigma1: bristle damping per unit normal force [s/m] (>= 0).
        sigma2: viscous friction per unit normal force [s/m] (>= 0).
        mu_s_ratio: mu_s / mu_c, the static over the Coulomb coefficient (>= 1).
        v_s: Stribeck speed [m/s] (> 0), on |s'|_lambda.
        alpha: Stribeck exponent (> 0; "gamma" in the reference, 2 there).
        passive_damping: attenuate sigma1 so that the law is passive (module docstring).
        stick_speed: sliding speed |s'|_lambda [m/s] below which the contact is *recorded*
            as stationary (the law itself has no stick state; >= 0).
    """

    sigma0: float = 1.0e4
    sigma1: float = 60.0
    sigma2: float = 0.0
    mu_s_ratio: float = 1.0
    v_s: float = 1.0e-3
    alpha: float = 2.0
    passive_damping: bool = True
    stick_speed: float = 1.0e-3

    n_states: ClassVar[int] = 3
    hybrid: ClassVar[bool] = False

    def __post_init__(self) -> None:
        _finite("sigma0 [1/m]", self.sigma0, 0.0, True)
        _finite("sigma1 [s/m]", self.sigma1, 0.0, False)
        _finite("sigma2 [s/m]", self.sigma2, 0.0, False)
        _finite("mu_s / mu_c", self.mu_s_ratio, 1.0, False)
        _finite("v_s [m/s]", self.v_s, 0.0, True)
        _finite("Stribeck exponent alpha", self.alpha, 0.0, True)
        _finite("stick_speed [m/s]", self.stick_speed, 0.0, False)
        # the parameters as the compiled kernels take them (softslip._law_kernels LG_*)
        prm = np.array([self.sigma0, self.sigma1, self.sigma2, self.mu_s_ratio, self.v_s,
                        self.alpha, 1.0 if self.passive_damping else 0.0, G_MIN])
        object.__setattr__(self, "_prm", prm)

    # ------------------------------------------------------------------ the model's pieces
    @staticmethod
    def _speed(s: np.ndarray, lam: float) -> float:
        return math.sqrt(s[0] * s[0] + s[1] * s[1] + (lam * s[2]) ** 2)

    def g(self, speed: float, mu: float) -> float:
        """The Stribeck curve g(|s'|_lambda) [-]: mu_s at rest, mu_c = mu when sliding fast."""
        g = mu * (1.0 + (self.mu_s_ratio - 1.0) * math.exp(-((speed / self.v_s) ** self.alpha)))
        return max(g, G_MIN)

    def decay_rate(self, z: np.ndarray, s_dot: np.ndarray, mu: float, lam: float) -> float:
        """a = sigma0 |s'|_lambda / g [1/s]: the bristle's relaxation rate (z' = A s' - a z)."""
        return _lazy.law_kernels().lugre_decay(self._prm, _f64(s_dot), float(mu), float(lam))

    def rate(self, z: np.ndarray, s_dot: np.ndarray, mu: float, lam: float) -> np.ndarray:
        """z' [m/s, m/s, m^2/s] of the bristle state (module docstring; compiled:
        softslip._law_kernels.lugre_rate)."""
        out = np.empty(3)
        _lazy.law_kernels().lugre_rate(self._prm, _f64(z), _f64(s_dot), float(mu), float(lam), out)
        return out

    def table1_numbers(self, out, mode, ref, s, mu, lam, z=None) -> bool:
        """:meth:`state_row`'s numbers [0, 1, beta_22] written into out, compiled
        (softslip._law_kernels.lugre_row); False without a state (state_row reports it)."""
        if z is None:
            return False
        _lazy.law_kernels().lugre_row(self._prm, _f64(z), _f64(s), float(mu), float(lam), out)
        return True

    def damping(self, speed: float, g: float) -> float:
        """The bristle damping sigma1' [s/m] actually applied at sliding speed |s'|_lambda."""
        if not self.passive_damping:
            return self.sigma1
        return self.sigma1 / (1.0 + self.sigma1 * speed / (4.0 * g))

    def steady_state(self, s_dot: np.ndarray, mu: float, lam: float) -> np.ndarray:
        """The bristle state of steady sliding at s_dot: ``g A s' / (sigma0 |s'|_lambda)``."""
        s_dot = np.asarray(s_dot, dtype=float)
        speed = self._speed(s_dot, lam)
        if speed == 0.0:
            return np.zeros(3)
        k = self.g(speed, mu) / (self.sigma0 * speed)
        return k * np.array([s_dot[0], s_dot[1], lam * lam * s_dot[2]])

    def initial_state(self, s_dot: np.ndarray, mu: float, lam: float) -> np.ndarray:
        """A contact that starts sliding starts in steady sliding; one at rest, relaxed."""
        return self.steady_state(s_dot, mu, lam)

    def state_row(self, z: np.ndarray, s_dot: np.ndarray, mu: float, lam: float) -> Table1Row:
        """Table 1's prescribed-wrench row: ``beta_22 = sigma0 z + sigma1' z' + sigma2 A s'``."""
        if z is None:
            raise ParameterError(
                "the LuGre row needs the bristle state z (System.solve(..., law_states=...))"
            )
        speed = self._speed(s_dot, lam)
        g = self.g(speed, mu)
        a = self.sigma0 * speed / g
        s1 = self.damping(speed, g)
        s0, s2 = self.sigma0, self.sigma2
        w = (s_dot[0], s_dot[1], lam * lam * s_dot[2])
        beta = np.array([s0 * z[k] + s1 * (w[k] - a * z[k]) + s2 * w[k] for k in range(3)])
        return Table1Row(0.0, 1.0, beta)

    def stored_energy(self, z: np.ndarray, N: float, lam: float) -> float:
        """V = sigma0 N (z_x^2 + z_y^2 + z_theta^2 / lambda^2) / 2 [J]: the bristle's storage."""
        return 0.5 * self.sigma0 * N * (z[0] ** 2 + z[1] ** 2 + (z[2] / lam) ** 2)

    def observed_state(self, s_dot: np.ndarray, lam: float, state: ContactState) -> ContactState:
        """Recorded state: stationary below ``stick_speed``, else slippage."""
        if self._speed(s_dot, lam) <= self.stick_speed:
            return ContactState.STATIONARY
        return ContactState.SLIPPAGE

    def spring_damper(self, N: float) -> tuple[float, float]:
        """Pre-sliding bristle spring sigma0 N [N/m] and damper sigma1 N [N s/m] (translation;
        the torsional ones are lambda^2 times these)."""
        N = max(float(N), 0.0)
        return self.sigma0 * N, self.sigma1 * N

    # ------------------------------------------------------------------ Table 1 (steady limit)
    def slippage(self, s_dot: np.ndarray, mu: float, lam: float) -> Table1Row:
        """Steady sliding: the ellipsoid's Eq. 5 with mu -> g(|s'|) plus the viscous part."""
        speed = self._speed(s_dot, lam)
        if speed == 0.0:
            raise ParameterError("the slippage law needs a non-zero sliding twist (Eq. 5)")
        k = self.g(speed, mu) / speed + self.sigma2
        return Table1Row(0.0, 1.0, np.array([k * s_dot[0], k * s_dot[1], k * lam * lam * s_dot[2]]))

    def stationary(self) -> Table1Row:
        return Table1Row(1.0, 0.0, _ZERO3)

    def incipient(self, f_bar: np.ndarray, mu: float, lam: float) -> Table1Row:
        """On the static limit surface (mu_s = mu_s_ratio mu) along f_bar (not used: hybrid is
        False, so the Table-1 switching never asks for it)."""
        size = math.sqrt(f_bar[0] ** 2 + f_bar[1] ** 2 + (f_bar[2] / lam) ** 2)
        if size == 0.0:
            raise ParameterError("the incipient-slip row needs a non-zero stationary wrench")
        return Table1Row(0.0, 1.0, (-mu * self.mu_s_ratio / size) * np.asarray(f_bar, float))

    # B against the Coulomb ellipsoid (mu_c N), 1 in steady dry sliding; and the steady-sliding
    # wrench [f_x, f_y, m_z] = -N beta_22 of this law's slippage row (the bristles' limit):
    # the ellipsoid's own formulas, shared
    load_ratio = EllipsoidLaw.load_ratio
    wrench = EllipsoidLaw.wrench
