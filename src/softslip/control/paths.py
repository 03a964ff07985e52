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
        ts = np.linspace(0.0, t_end, 201)
        bad = ~np.isfinite(self.evaluate_many(ts)).all(axis=1)  # evaluate's values, one call
        if bad.any():
            t = ts[int(np.argmax(bad))]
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
        """(n, 2) points of the path on [0, t_end] (:meth:`evaluate_many`'s X_des)."""
        return self.evaluate_many(np.linspace(0.0, t_end, n))[:, 0:2].copy()


class _CompiledPath(Path):
    """A built-in path: evaluated by softslip._kernels.path_values from its
    :meth:`compiled_parameters`, in Python as in the compiled step loop (one place for each
    path's equations, the same floats everywhere)."""

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = np.empty(6)
        self.evaluate_into(t, out)
        return out[0:2], out[2:4], out[4:6]

    def evaluate_into(self, t: float, out: np.ndarray) -> None:
        from .._kernels import path_values  # imported on first use (start-up time)

        path_values(float(t), self._par, out)

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        from .._kernels import path_table

        out = np.empty((len(ts), 6))
        path_table(np.ascontiguousarray(ts, dtype=float), self._par, out)
        return out

    @property
    def _par(self) -> np.ndarray:
        par = self.__dict__.get("_par_cache")
        if par is None:
            par = self.compiled_parameters()
            object.__setattr__(self, "_par_cache", par)  # frozen dataclass: a private cache
        return par


@dataclass(frozen=True)
class EllipsePath(_CompiledPath):
    """Eq. 27: ``x = A sqrt(1 - (y/B)^2)``, ``y = a0 + a1 t + a2 t^2 + a3 t^3``; NaN where
    |y| >= |B| (undefined). Evaluated by softslip._kernels.ellipse_path.

    Paper values: A = 0.3200 m, B = -0.0905 m, a = (-0.0813, 0, 0.1219, -0.0406) (SI).
    """

    A: float = 0.32
    B: float = -0.0905
    a: tuple[float, float, float, float] = (-0.0813, 0.0, 0.1219, -0.0406)

    def compiled_parameters(self) -> np.ndarray:
        return np.array([PATH_ELLIPSE, self.A, self.B, *self.a], dtype=float)


@dataclass(frozen=True)
class LinePath(_CompiledPath):
    """Straight line from p0 to p1 [m] in ``duration`` [s], with the minimum-jerk time law
    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / duration, clamped to [0, 1]
    (softslip._kernels.min_jerk)."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    duration: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ParameterError(f"path.duration must be > 0 s, got {self.duration!r}")

    def compiled_parameters(self) -> np.ndarray:
        return np.array([PATH_LINE, self.duration, *self.p0, *self.p1], dtype=float)


@dataclass(frozen=True)
class CirclePath(_CompiledPath):
    """Arc of a circle (centre [m], radius [m]) from angle phi0 to phi1 [rad] in ``duration``,
    phi = phi0 + s(t / duration) (phi1 - phi0) with LinePath's minimum-jerk law s."""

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

