"""The paper's slip-reducing controller (Eq. 15-25).

Feedback linearisation with the measured contact wrench (Eq. 18)::

    tau_c = M_r J_t^-1 (a - J_t' q_r') + h_r - J_c^T F_c

with hybrid position/force control (Eq. 20-21)::

    a_T = X''_des + K_Tv (X'_des - X'_o) + K_Tp (X_des - X_o)      (the OBJECT's position error)
    a_N = K_Nv (0 - z_t') + K_Np (z_c + d_des - z_t)               (Eq. 24, X'_des,N = 0)

and the slip-reducing normal force law (Eq. 22-25)::

    N_des = N_ini + K_s Phi(delta_s, t),  Phi = running maximum of delta_s (Eq. 23)
    d_des = sqrt(R^2 - c^2 N_des^(2 gamma))

Readings of "measured F_c":

* ``"same-step"`` (default): the control law is linear in F_c, so the system solves controller and
  plant together (tau = tau_0 - J_c^T F_c); with an exact model Eq. 19 (X_t'' = a) then holds to
  round-off.
* ``"delayed"``: a force sensor one grid step old. It biases the result and is only stable for
  dt below about m_eff / C_eq (a fraction of a millisecond for Table 2).

The controller keeps its own finger model (default: the plant's). Where J_t is not square or is
near-singular (smallest singular value below ``sigma_min``) a damped least-squares inverse from
the SVD, ``V diag(sigma / (sigma^2 + rho^2)) U^T``, is used (rho = 0 while well conditioned):
with more than 3 joints it adds a joint-space posture term in its null space; with fewer than 3
(a 2-link finger) it is the least-squares inverse, so the tip follows the projection of ``a``
onto the directions it can move in. Each damped evaluation is counted in ``n_damped``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from .._lazy import kernels as _kernels  # numba on first use
from .._linalg import svd as _svd
from ..errors import ParameterError
from ..robot.finger import Finger
from .base import Drive, DriveOutput
from .paths import Path

READINGS = ("same-step", "delayed")


@functools.lru_cache(maxsize=8)
def _eye(n: int) -> np.ndarray:
    """The n x n identity, shared (read only)."""
    eye = np.eye(n)
    eye.setflags(write=False)
    return eye


@dataclass
class Gains:
    """Controller gains of Eq. 21-22 (paper values by default).

    Attributes: K_Tv [1/s], K_Tp [1/s^2], K_Nv [1/s], K_Np [1/s^2], K_s [N s/m].
    """

    K_Tv: float = 10.0
    K_Tp: float = 100.0
    K_Nv: float = 20.0
    K_Np: float = 100.0
    K_s: float = 20.0

    def __post_init__(self) -> None:
        for name in ("K_Tv", "K_Tp", "K_Nv", "K_Np", "K_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ParameterError(
                    f"controller.{name} must be a finite number >= 0, got {value!r}"
                )


def check_reading_and_N_ini(reading: str, N_ini: float) -> None:
    """Refuse a sensor reading other than READINGS, or an N_ini [N] that is not finite and > 0."""
    if reading not in READINGS:
        raise ParameterError(f"controller.reading must be one of {READINGS}, got {reading!r}")
    if not (math.isfinite(N_ini) and N_ini > 0):
        raise ParameterError(f"controller.N_ini must be a finite number > 0 N, got {N_ini!r}")


@dataclass
class SlipController(Drive):
    """Eq. 15-25 on a finger model, tracking ``path`` with the object.

    Attributes:
        path: desired object path.
        N_ini: initial normal force N_c^ini [N].
        gains: Eq. 21-22 gains.
        reading: "same-step" or "delayed".
        model: the controller's own finger model (None: the plant's).
        sigma_min: J_t smallest singular value below which the damped inverse is used [m/rad].
        rho: damping of the damped inverse [m/rad].
        K_post: null-space posture gain [1/s^2] (redundant fingers).
        q_post: posture target [rad] (None: the start configuration).
    """

    path: Path
    N_ini: float
    gains: Gains = field(default_factory=Gains)
    reading: str = "same-step"
    model: Finger | None = None
    sigma_min: float = 1e-3
    rho: float = 1e-2
    K_post: float = 10.0
    q_post: np.ndarray | None = None

    def __post_init__(self) -> None:
        check_reading_and_N_ini(self.reading, self.N_ini)
        self.reset()

    def reset(self) -> None:
        self._qdd = np.empty(3)  # scratch of the compiled exact inverse (3 joints)
        self._W3 = np.empty((3, 3))
        self._cmd: np.ndarray | None = None  # compiled_command's vector (filled by bind)
        self.Phi = 0.0
        self.F_prev = np.zeros(4)
        self.version = 0
        self.n_damped = 0
        self._plant: Finger | None = None

    def bind(self, plant: Finger) -> None:
        """Attach to the plant (gives the default model and the posture target's size)."""
        self._plant = plant
        if self.model is None:
            self.model = plant
        self._cmd = None
        if self.model is plant and self.reading == "same-step" and plant.n == 3:
            k = _kernels()
            cmd = np.zeros(k.CMD_SIZE)
            g, tip = self.gains, plant.tip
            cmd[k.CMD_KTV], cmd[k.CMD_KTP], cmd[k.CMD_KNV], cmd[k.CMD_KNP] = (
                g.K_Tv, g.K_Tp, g.K_Nv, g.K_Np,
            )
            cmd[k.CMD_KS], cmd[k.CMD_NINI] = g.K_s, self.N_ini
            cmd[k.CMD_LOGC], cmd[k.CMD_GAMMA], cmd[k.CMD_R] = tip._log_c, tip.gamma, tip.R
            cmd[k.CMD_SIGMA_MIN] = self.sigma_min
            self._cmd = cmd

    def compiled_command(self, t: float, plant: Finger) -> np.ndarray | None:
        """The command vector of softslip._kernels.paper_stage_rates at time t [s], or None.

        The RK4 stages then evaluate :meth:`output`'s equations (Eq. 18-25) compiled, together
        with the plant (System.stage_rates). Only for a same-step reading on the plant's own
        3-joint model (bound with :meth:`bind`); otherwise None and the simulator calls
        :meth:`output`. The vector is reused (X_des, X'_des, X''_des of the path at t and the
        stored Phi are written on each call; gains and tip constants at bind).
        """
        cmd = self._cmd
        if cmd is None or plant is not self._plant:
            return None
        self.path.evaluate_into(t, cmd)  # CMD_X, CMD_XD, CMD_XDD: cmd[0:6]
        cmd[12] = self.Phi  # CMD_PHI
        return cmd

    @staticmethod
    def delta_s(slip) -> float:
        """Eq. 23: delta_s = sqrt(x_s'^2 + y_s'^2 + lambda_c^2 theta_s'^2) [m/s]."""
        s, lam = slip
        m = lam * s[2]  # products, not ** 2: the compiled step loop's arithmetic (record_row)
        return math.sqrt(s[0] * s[0] + s[1] * s[1] + m * m)

    def output(self, t, q_r, v_r, q_o, v_o, terms, plane_z, slip) -> DriveOutput:
        g = self.gains
        model = self.model if self.model is not None else self._plant
        mt = terms if model is self._plant else model.compute(q_r, v_r, terms.d, terms.d_dot)
        x_des, xd_des, xdd_des = self.path.evaluate(t)
        # Phi(delta_s, t) = max over [0, t] (Eq. 22): the stored maximum of the grid points,
        # combined with the current delta_s, so that Phi is a continuous function of the state
        Phi = max(self.Phi, self.delta_s(slip))
        N_des = self.N_ini + g.K_s * Phi
        d_des = model.tip.d_of_N(N_des)
        n = model.n
        J_t = mt.J_t
        # Eq. 20-21, 24: the commanded acceleration a and rhs = a - J_t' q_r' (compiled)
        kernels = _kernels()
        a = np.empty(3)
        rhs = np.empty(3)
        kernels.paper_command(
            x_des, xd_des, xdd_des, q_o, v_o, v_r, terms.p_tip, terms.J_t, d_des, plane_z,
            g.K_Tv, g.K_Tp, g.K_Nv, g.K_Np, mt.Jt_dot_v, a, rhs,
        )
        tau_ff = np.empty(n)
        K = np.empty((n, 4))
        # Eq. 18-19 with an exact inverse while J_t is surely well conditioned (compiled:
        # softslip._kernels.exact_torque), else the SVD's damped inverse
        if not kernels.exact_torque(J_t, rhs, mt.M, mt.h, mt.J, self.sigma_min, self._qdd,
                                       self._W3, tau_ff, K):
            qdd = self._damped_qdd(J_t, rhs, q_r, v_r)
            tau_ff = mt.M[:n, :n] @ qdd + mt.h[:n]
            K = np.ascontiguousarray(-mt.J[:, :n].T)
        if self.reading == "same-step":
            return DriveOutput(tau_ff, K, a, x_des, N_des)
        return DriveOutput(tau_ff + K @ self.F_prev, np.zeros((n, 4)), a, x_des, N_des)

    def _damped_qdd(self, J_t, rhs, q_r, v_r) -> np.ndarray:
        """q_r'' from the SVD of J_t: exact while well conditioned, else damped least squares."""
        n = J_t.shape[1]
        U, sv, Vt = _svd(J_t)
        if n == 3 and sv[-1] >= self.sigma_min:
            return np.linalg.solve(J_t, rhs)  # exact: Eq. 19 holds to round-off
        # damped least squares from the SVD: sigma / (sigma^2 + rho^2) on each direction,
        # which is the plain pseudo-inverse (rho = 0) while J_t is well conditioned; for a
        # finger with fewer than 3 joints it is the least-squares inverse of the 3-D task
        rho2 = self.rho**2 if sv[-1] < self.sigma_min else 0.0
        if rho2:
            self.n_damped += 1
        J_pinv = (Vt.T * (sv / (sv * sv + rho2))) @ U.T
        qdd = J_pinv @ rhs
        if n > 3:
            q_post = self.q_post if self.q_post is not None else np.zeros(n)
            null = _eye(n) - J_pinv @ J_t
            qdd += null @ (self.K_post * (q_post - q_r) - 2.0 * math.sqrt(self.K_post) * v_r)
        return qdd

    # step_start raises Phi to delta_s of the grid point; output() already uses
    # max(Phi, delta_s(current state)), so at that state its output is unchanged (the simulator
    # may then reuse the grid solve for the first RK4 stage)
    step_start_keeps_output = True

    def step_start(self, t: float, sol) -> None:
        # the running maximum takes the grid point t_k (the stage values add the current delta_s)
        delta_s = self.delta_s((sol.s_c, sol.lam_c))
        if delta_s > self.Phi:
            self.Phi = delta_s

    def step_end(self, t: float, sol) -> None:
        # the delayed sensor reads the wrench of t_k during [t_k+1, t_k+2]
        self.F_prev = sol.F_c.copy()
        if self.reading == "delayed":
            self.version += 1  # outputs changed: cached solutions are stale
