"""Honest statuses: physical and sanity bounds checked at every grid sample of a run.

The simulator calls :func:`check_sample` once per grid time t_k, on the solution it is about to
record (before its own contact checks), and stops the run with the raised message as its status.
The records up to t_k-1 are kept. The bounds (docs/conventions.md, "Statuses"):

* a non-finite value in the sample's state, forces or torques is a **divergence** (it is named
  as such, not as a lift-off or another event that a NaN comparison would fake);
* the tip's normal force N_c above ``tip.N_max`` [N] (default :data:`N_MAX_DEFAULT` = 50 N, the
  load a silicone fingertip of a few cm survives) stops the run: the soft-tip law (Eq. 1-2) and
  its parameters are not meant for such loads, and a run that reaches them has left the model;
* sanity bounds where the URDF gives none: a joint speed above :data:`JOINT_SPEED_MAX` [rad/s or
  m/s], a joint torque above :data:`TORQUE_MAX` [N m or N], or an object speed above
  :data:`OBJECT_SPEED_MAX` [m/s]. These are far beyond any finger; reaching them means a run
  has blown up while its values were still finite.

Raise a bound with the scenario key (``tip.N_max``) or by building :class:`Bounds` yourself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

N_MAX_DEFAULT = 50.0  # N
JOINT_SPEED_MAX = 1e3  # rad/s (m/s for a prismatic joint)
TORQUE_MAX = 1e4  # N m (N for a prismatic joint)
OBJECT_SPEED_MAX = 1e2  # m/s (rad/s for the yaw rate)


class BoundExceeded(Exception):
    """A sample broke a bound; the message is the run's status (names time, quantity, value)."""


@dataclass(frozen=True)
class Bounds:
    """The limits a recorded sample must satisfy (SI units)."""

    N_max: float = N_MAX_DEFAULT
    joint_speed_max: float = JOINT_SPEED_MAX
    torque_max: float = TORQUE_MAX
    object_speed_max: float = OBJECT_SPEED_MAX


DEFAULT_BOUNDS = Bounds()


def _first_nonfinite(name: str, arr) -> str | None:
    # fast path, once per grid step: a finite sum means every entry is finite (an overflowing
    # sum of finite entries falls through to the exact test below)
    if math.isfinite(arr if isinstance(arr, float) else float(np.sum(arr))):
        return None
    a = np.atleast_1d(np.asarray(arr, dtype=float))
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        i = int(bad[0])
        v = float(a[i])
        return f"{name}[{i}] = {v!r}" if a.size > 1 else f"{name} = {v!r}"
    return None


def check_sample(bounds: Bounds | None, t: float, y: np.ndarray, sol, n: int) -> None:
    """Raise :class:`BoundExceeded` if the sample at time ``t`` [s] breaks a bound.

    Args:
        bounds: the limits (None: :data:`DEFAULT_BOUNDS`).
        t: grid time [s].
        y: the integrator state ``[q_r (n), v_r (n), q_o (3), v_o (3), energies (4)]``.
        sol: the system's :class:`~softslip.system.Solution` at ``t``.
        n: the number of finger joints (0 for the object alone).
    """
    b = DEFAULT_BOUNDS if bounds is None else bounds
    named = [("state", y), ("F_c", sol.F_c), ("F_g", sol.F_g)]
    if n:
        named += [("tau", sol.tau), ("d", sol.d), ("d'", sol.d_dot)]
    for name, arr in named:
        what = _first_nonfinite(name, arr)
        if what is not None:
            raise BoundExceeded(f"diverged at t = {t:.6g} s: {what} (a non-finite value)")
    v_o = np.asarray(y[2 * n + 3 : 2 * n + 6], dtype=float)
    if np.max(np.abs(v_o)) > b.object_speed_max:
        i = int(np.argmax(np.abs(v_o)))
        raise BoundExceeded(
            f"diverged at t = {t:.6g} s: object speed v_o[{i}] = {v_o[i]:.4g} beyond the sanity "
            f"bound {b.object_speed_max:g} m/s (rad/s)"
        )
    if not n:
        return
    N_c = float(sol.F_c[3])
    if N_c > b.N_max:
        raise BoundExceeded(
            f"stopped at t = {t:.6g} s: tip normal force N_c = {N_c:.4g} N exceeds the tip's "
            f"force limit tip.N_max = {b.N_max:g} N"
        )
    v_r = np.asarray(y[n : 2 * n], dtype=float)
    if v_r.size and np.max(np.abs(v_r)) > b.joint_speed_max:
        j = int(np.argmax(np.abs(v_r)))
        raise BoundExceeded(
            f"diverged at t = {t:.6g} s: joint {j} speed {v_r[j]:.4g} rad/s beyond the sanity "
            f"bound {b.joint_speed_max:g} rad/s"
        )
    tau = np.asarray(sol.tau, dtype=float)
    if tau.size and np.max(np.abs(tau)) > b.torque_max:
        j = int(np.argmax(np.abs(tau)))
        raise BoundExceeded(
            f"diverged at t = {t:.6g} s: joint {j} torque {tau[j]:.4g} N m beyond the sanity "
            f"bound {b.torque_max:g} N m"
        )


def bounds_of(params: dict) -> Bounds:
    """The bounds of a validated scenario's parameters (``tip.N_max``; the rest are fixed)."""
    N_max = params.get("tip", {}).get("N_max", N_MAX_DEFAULT)
    return Bounds(N_max=float(N_max) if N_max is not None and math.isfinite(N_max) else N_MAX_DEFAULT)


# ---------------------------------------------------------------------------- memory of a run
MAX_MEMORY_DEFAULT = 2 * 1024**3  # bytes


def record_bytes(n_joints: int, n_samples: int) -> int:
    """Bytes of a run's records [B]: the simulator keeps 3 n + 41 float64 columns and two int8
    columns per grid sample (result and diagnostics arrays), and writing them holds a second,
    compressed copy at most as large, so the estimate is twice the raw size."""
    per_sample = 8 * (3 * int(n_joints) + 41) + 2
    return 2 * per_sample * int(n_samples)


def n_grid_samples(dt: float, t_end: float) -> int:
    """Grid samples of a run (t_0 = 0 ... t_end), as the simulator counts them."""
    n_steps = int(round(t_end / dt))
    if abs(n_steps * dt - t_end) > 1e-9 * t_end:
        n_steps = int(math.ceil(t_end / dt - 1e-9))
    return n_steps + 1


def format_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024 or unit == "TiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n} B"  # pragma: no cover


def parse_size(text: str) -> int:
    """``"2G"``, ``"500M"``, ``"1.5GiB"``, ``"123456"`` -> bytes (powers of 1024). ValueError."""
    s = str(text).strip().upper().removesuffix("B").removesuffix("I")
    mult = 1
    for suffix, m in (("K", 1024), ("M", 1024**2), ("G", 1024**3), ("T", 1024**4)):
        if s.endswith(suffix):
            s, mult = s[:-1], m
            break
    value = float(s) * mult
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{text!r} is not a positive size")
    return int(value)
