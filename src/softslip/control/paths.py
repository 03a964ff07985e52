"""Desired object paths X_des(t) in the plane (Eq. 27 and friends).

A path gives position, velocity and acceleration at time t [s] (all (2,) arrays, SI units).
Subclass :class:`Path` for your own.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

# kinds of compiled_parameters (softslip._kernels.path_values)
PATH_ELLIPSE, PATH_LINE, PATH_CIRCLE = 1.0, 2.0, 3.0


class Path(ABC):
    """A planar desired path; ``evaluate(t)`` returns (X_des, X_des', X_des'')."""

    @abstractmethod
    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position [m], velocity [m/s] and acceleration [m/s^2] at time t [s]."""

    def check(self, t_end: float) -> None:
        """Raise ParameterError if the path is undefined somewhere on [0, t_end]."""
        for t in np.linspace(0.0, t_end, 201):
            p, v, a = self.evaluate(float(t))
            if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))):
                raise ParameterError(f"path {self!r} is undefined at t = {t:.4g} s")

    def evaluate_into(self, t: float, out: np.ndarray) -> None:
        """Write [X_des (2), X_des' (2), X_des'' (2)] at time t [s] into ``out`` (6,).

        The simulator's compiled stages call this once per RK4 stage; the default copies
        :meth:`evaluate`'s arrays. A subclass may write its floats directly (same values).
        """
        x, xd, xdd = self.evaluate(t)
        out[0:2] = x
        out[2:4] = xd
        out[4:6] = xdd

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        """(len(ts), 6) rows [X_des, X_des', X_des''] at the times ts [s]: :meth:`evaluate_into`
        row by row (a subclass may vectorise it; the values must be the same floats). The
        simulator's compiled step loop reads the path from these tables."""
        out = np.empty((len(ts), 6))
        for i, t in enumerate(ts):
            self.evaluate_into(float(t), out[i])
        return out

    def compiled_parameters(self) -> np.ndarray | None:
        """The parameters of a compiled form of this path, or None (the default): [kind, ...]
        for softslip._kernels.path_values (PATH_ELLIPSE, PATH_LINE, PATH_CIRCLE: the built-in
        paths, the same floats as their :meth:`evaluate`), which the compiled step loop then
        evaluates at any time; without one it reads :meth:`evaluate_many`'s tables at the
        grid's stage times and leaves halved steps to the Python loop."""
        return None

    def sample(self, t_end: float, n: int = 2001) -> np.ndarray:
        """(n, 2) points of the path on [0, t_end]."""
        return np.array([self.evaluate(float(t))[0] for t in np.linspace(0.0, t_end, n)])


@dataclass(frozen=True)
class EllipsePath(Path):
    """Eq. 27: ``x = A sqrt(1 - (y/B)^2)``, ``y = a0 + a1 t + a2 t^2 + a3 t^3``.

    Paper values: A = 0.3200 m, B = -0.0905 m, a = (-0.0813, 0, 0.1219, -0.0406) (SI).
    """

    A: float = 0.32
    B: float = -0.0905
    a: tuple[float, float, float, float] = (-0.0813, 0.0, 0.1219, -0.0406)

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v = self._values(t)
        if v is None:
            nan = np.full(2, math.nan)
            return nan, nan, nan
        x, y, xd, yd, xdd, ydd = v
        return np.array([x, y]), np.array([xd, yd]), np.array([xdd, ydd])

    def evaluate_into(self, t: float, out: np.ndarray) -> None:
        v = self._values(t)
        if v is None:
            out[0:6] = math.nan
            return
        out[0], out[1], out[2], out[3], out[4], out[5] = v

    def compiled_parameters(self) -> np.ndarray:
        return np.array([PATH_ELLIPSE, self.A, self.B, *self.a], dtype=float)

    def _values(self, t: float):
        """(x, y, x', y', x'', y'') of Eq. 27 at t [s], or None where it is undefined."""
        a0, a1, a2, a3 = self.a
        y = a0 + t * (a1 + t * (a2 + t * a3))
        yd = a1 + t * (2 * a2 + 3 * a3 * t)
        ydd = 2 * a2 + 6 * a3 * t
        B2 = self.B * self.B
        u = 1.0 - y * y / B2
        if u <= 0.0:
            return None
        su = math.sqrt(u)
        ud = -2.0 * y * yd / B2
        udd = -2.0 * (yd * yd + y * ydd) / B2
        x = self.A * su
        xd = self.A * ud / (2.0 * su)
        xdd = self.A * (udd / (2.0 * su) - ud * ud / (4.0 * u * su))
        return x, y, xd, yd, xdd, ydd


def _min_jerk(tau: float) -> tuple[float, float, float]:
    """s, s', s'' of the quintic 10 t^3 - 15 t^4 + 6 t^5 on [0, 1] (clamped outside)."""
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    # products, not **: correctly rounded, and the compiled twin's arithmetic
    # (softslip._kernels.path_values)
    u = 1 - tau
    s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau)
    sd = 30 * (tau * tau) * (u * u)
    sdd = 60 * tau * u * (1 - 2 * tau)
    return s, sd, sdd


@dataclass(frozen=True)
class LinePath(Path):
    """Straight line from p0 to p1 [m] in ``duration`` [s], with a minimum-jerk time law."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    duration: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ParameterError(f"path.duration must be > 0 s, got {self.duration!r}")

    def compiled_parameters(self) -> np.ndarray:
        return np.array([PATH_LINE, self.duration, *self.p0, *self.p1], dtype=float)

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, sd, sdd = _min_jerk(t / self.duration)
        p0, p1 = np.asarray(self.p0, float), np.asarray(self.p1, float)
        dp = p1 - p0
        T = self.duration
        return p0 + s * dp, (sd / T) * dp, (sdd / (T * T)) * dp


@dataclass(frozen=True)
class CirclePath(Path):
    """Arc of a circle (centre [m], radius [m]) from angle phi0 to phi1 [rad] in ``duration``."""

    center: tuple[float, float]
    radius: float
    phi0: float
    phi1: float
    duration: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise ParameterError(f"path.radius must be > 0 m, got {self.radius!r}")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ParameterError(f"path.duration must be > 0 s, got {self.duration!r}")

    def compiled_parameters(self) -> np.ndarray:
        return np.array(
            [PATH_CIRCLE, self.duration, *self.center, self.radius, self.phi0, self.phi1],
            dtype=float,
        )

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, sd, sdd = _min_jerk(t / self.duration)
        T = self.duration
        dphi = self.phi1 - self.phi0
        phi = self.phi0 + s * dphi
        w = sd * dphi / T
        al = sdd * dphi / (T * T)
        c, si = math.cos(phi), math.sin(phi)
        r = self.radius
        p = np.array([self.center[0] + r * c, self.center[1] + r * si])
        v = np.array([-r * si * w, r * c * w])
        a = np.array([-r * si * al - r * c * w * w, r * c * al - r * si * w * w])
        return p, v, a
