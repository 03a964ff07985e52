"""The soft finger: a Pinocchio linkage plus the soft-tip DOF d (Eq. 9-14, 29).

The generalised coordinates are ``q = [q_r, d]`` (Eq. 9): the n joint angles of the linkage and
the tip-centre-to-plane distance d [m]. The tip is massless (its mass is inside the last link,
Table 2 note), so the 4x4 (in general (n+1)x(n+1)) mass matrix has a zero last row and column.

Everything dynamic comes from Pinocchio (CRBA, RNEA, frame Jacobians, classical frame
acceleration); the soft-tip layer only adds the rolling term and the d column. Nothing here is
specific to the paper's three links: any serial finger with a tip frame at the hemisphere centre
works.

Contact Jacobian (docs/conventions.md): rows ``[v_x, v_y, omega_z, v_z]`` of the fingertip's
material point at the contact centre c = o_tip - d e_z, columns ``[q_r', d']``:
``v_c = v_tip + omega x (-d e_z)``, and row 4 is ``z_tip' - d'``. For the paper's finger this is
exactly Eq. 29, whose "- d" in J2 and J3 is the rolling term.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._lazy import kernels as _kernels  # numba on first use
from ..errors import ParameterError
from ..tip import SoftTip

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_F64 = np.dtype(np.float64)


@dataclass
class FingerTerms:
    """Every linkage term of one state, computed in one pass (arrays are reused between calls).

    Attributes:
        M: (n+1, n+1) mass matrix of Eq. 12 [kg m^2, ...]; last row and column zero.
        h: (n+1,) Coriolis, centrifugal and gravity terms plus the soft-tip row
           ``C_eq d' - N_el(d)`` [N m, N].
        J: (4, n+1) contact Jacobian (Eq. 29).
        Jdot_v: (4,) ``J'(q, q') q'`` [m/s^2, rad/s^2].
        J_t: (3, n) linear Jacobian of the tip centre o_tip (Eq. 15).
        Jt_dot_v: (3,) ``J_t' q_r'`` [m/s^2].
        p_tip: (3,) position of o_tip in the world [m].
        omega: (3,) angular velocity of the tip link [rad/s].
    """

    M: np.ndarray
    h: np.ndarray
    J: np.ndarray
    Jdot_v: np.ndarray
    J_t: np.ndarray
    Jt_dot_v: np.ndarray
    p_tip: np.ndarray
    omega: np.ndarray
    d: float = 0.0
    d_dot: float = 0.0


@dataclass
class Finger:
    """A serial finger linkage (Pinocchio model) with a soft hemispherical tip.

    Build it with :func:`softslip.robot.load_finger`. Attributes:
        model: the Pinocchio model of the linkage (nq == nv == n, base placed in the world).
        tip: the soft tip parameters.
        tip_frame: name of the frame at the hemisphere centre o_tip.
        source: what it was built from (URDF path, example-robot-data or robot_descriptions
            name, or a description of the Pinocchio model it was given).
        urdf_path: the URDF file on disk (None for a finger given as a Pinocchio model).
        package_dirs: folders searched for meshes.
        joint_names: the n actuated joints, in q order.
        repairs: inertia tensors the loader replaced (``inertia="repair"``), one line each.
    """

    model: pin.Model
    tip: SoftTip
    tip_frame: str
    source: str
    urdf_path: Path | None
    package_dirs: list[str] = field(default_factory=list)
    base_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    locked_joints: dict[str, float] = field(default_factory=dict)
    repairs: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.data = self.model.createData()
        self.frame_id = self.model.getFrameId(self.tip_frame)
        self.n = self.model.nv
        self.joint_names = [self.model.names[j] for j in range(1, self.model.njoints)]
        n = self.n
        self._zero_a = np.zeros(n)
        self.n_compute = 0  # calls of compute() so far (softslip.simulator reuses by this count)
        # the reused terms are views of one buffer, in this order, which the compiled
        # softslip._kernels.finger_rows fills in one call
        self._buf = np.zeros(self._buf_size())
        self._terms = self.terms_in(self._buf)
        self._terms.J[3, n] = -1.0
        self._native = None  # the native Pinocchio pass (softslip.robot.native), on first use
        self._native_tried = False

    def _buf_sizes(self) -> tuple[int, ...]:
        n = self.n
        return ((n + 1) * (n + 1), n + 1, 4 * (n + 1), 4, 3 * n, 3, 3, 3)

    def _buf_size(self) -> int:
        return sum(self._buf_sizes())

    def terms_in(self, buf: np.ndarray, d: float = 0.0, d_dot: float = 0.0) -> FingerTerms:
        """FingerTerms whose arrays are views of ``buf``, laid out as :meth:`compute` fills its
        buffer (softslip._kernels.terms_views): M, h, J, J' q', J_t, J_t' q_r', p_tip, omega."""
        n = self.n
        views, o = [], 0
        for size in self._buf_sizes():
            views.append(buf[o : o + size])
            o += size
        return FingerTerms(
            M=views[0].reshape(n + 1, n + 1),
            h=views[1],
            J=views[2].reshape(4, n + 1),
            Jdot_v=views[3],
            J_t=views[4].reshape(3, n),
            Jt_dot_v=views[5],
            p_tip=views[6],
            omega=views[7],
            d=d,
            d_dot=d_dot,
        )

    # The Pinocchio data is rebuilt on unpickling, so a Finger can be sent to worker processes.
    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        for key in ("data", "_terms", "_zero_a", "n_compute", "_native", "_native_tried", "_scratch",
                    "_plant"):
            state.pop(key, None)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.__post_init__()

    @property
    def gravity(self) -> np.ndarray:
        """Gravity vector of the model [m/s^2] (world frame)."""
        return np.array(self.model.gravity.linear)

    # ------------------------------------------------------------------ per-step path
    def compute(
        self,
        q_r: np.ndarray,
        v_r: np.ndarray,
        d: float | None = None,
        d_dot: float | None = None,
        plane_z: float = 0.0,
    ) -> FingerTerms:
        """All terms at the state (q_r, v_r, d, d') in one pass. The returned object is reused.

        Every call overwrites the same preallocated :class:`FingerTerms` (copy what must outlive
        the next call) and increments ``n_compute``, so a caller that holds the terms of a state
        can tell whether they are still current (``softslip.simulator`` does, per step).

        Args:
            q_r: joint angles [rad] (n,).
            v_r: joint velocities [rad/s] (n,).
            d: distance from o_tip to the contact plane [m]; None: from the contact constraint
               ``d = z_tip - plane_z`` (Eq. 12.3, row 4), and then ``d' = z_tip'``.
            d_dot: its rate [m/s] (ignored when d is None).
            plane_z: height of the contact plane [m], used when d is None.
        """
        t = self._terms
        self.n_compute += 1
        native = self._native if self._native_tried else self._native_pass()
        if native is not None and q_r.dtype == _F64 and v_r.dtype == _F64 and (
            q_r.flags.c_contiguous and v_r.flags.c_contiguous
        ):
            # the same Pinocchio algorithms in one compiled call (softslip.robot.native)
            t.d, t.d_dot = native[0](
                native[1], q_r, v_r, d is None, float(plane_z if d is None else d),
                float(d_dot or 0.0), self._buf, *self._scratch,
            )
            t.h[self.n] = self.tip.C_eq * t.d_dot - self.tip.N_el(t.d)  # the soft tip's row
            return t
        model, data, fid = self.model, self.data, self.frame_id
        # one kinematic pass (positions, velocities, zero joint accelerations), the joint
        # Jacobians and the tip frame's placement from it, then CRBA and RNEA
        pin.forwardKinematics(model, data, q_r, v_r, self._zero_a)
        pin.computeJointJacobians(model, data)
        p_tip = pin.updateFramePlacement(model, data, fid).translation  # the tip frame only
        J6 = pin.getFrameJacobian(model, data, fid, _LWA)
        acc = pin.getFrameClassicalAcceleration(model, data, fid, _LWA).vector
        w = pin.getFrameVelocity(model, data, fid, _LWA).angular
        # d, d' (from the contact constraint when d is None: d = z_tip - plane_z, d' = z_tip'),
        # Eq. 29's rows and the copies into the reused terms (softslip._kernels.finger_rows)
        t.d, t.d_dot = _kernels().finger_rows(
            J6, acc, w, p_tip, pin.crba(model, data, q_r), pin.nonLinearEffects(model, data, q_r, v_r),
            v_r, d is None, float(plane_z if d is None else d), float(d_dot or 0.0), self._buf,
        )
        t.h[self.n] = self.tip.C_eq * t.d_dot - self.tip.N_el(t.d)  # the soft tip's row
        return t

    def _native_pass(self):
        """(kernel, plant handle) of the native Pinocchio pass, or None: Pinocchio's Python API
        (softslip.robot.native.status says why)."""
        from . import native

        self._native_tried = True
        plant = native.plant_for(self.model, self.frame_id)
        if plant is None:
            self._native = None
            return None
        from .. import _native_kernels

        n = self.n
        self._plant = plant  # owns the C++ model; freed with the finger
        self._scratch = (
            np.zeros((n, n)), np.zeros(n), np.zeros((6, n)), np.zeros(6), np.zeros(3), np.zeros(3)
        )
        self._native = (_native_kernels.finger_pass, plant.handle)
        return self._native

    # ------------------------------------------------------------------ convenience API
    def _vector(self, name: str, x: np.ndarray, n: int, layout: str) -> np.ndarray:
        """``x`` as a float vector of length n; ParameterError names the expected length."""
        try:
            arr = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{name} must be {n} numbers {layout}, got {x!r}") from exc
        if arr.shape != (n,):
            raise ParameterError(
                f"{name} must have length {n} {layout} for this finger "
                f"({self.n} joints {self.joint_names}), got shape {arr.shape}"
            )
        return arr

    def _split(self, q: np.ndarray, v: np.ndarray | None = None):
        q = self._vector("q", q, self.n + 1, "= [q_r, d]")
        if v is None:
            return q[: self.n], np.zeros(self.n), float(q[self.n]), 0.0
        v = self._vector("v", v, self.n + 1, "= [q_r', d']")
        return q[: self.n], v[: self.n], float(q[self.n]), float(v[self.n])

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) of Eq. 12, (n+1, n+1), zero last row and column [kg m^2]."""
        return self.compute(*self._split(q)).M.copy()

    def nonlinear_effects(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """h(q, q') of Eq. 12, (n+1,): RNEA terms of the linkage and ``C_eq d' - N_el(d)``."""
        return self.compute(*self._split(q, v)).h.copy()

    def contact_jacobian(self, q: np.ndarray) -> np.ndarray:
        """J(q) of Eq. 29, (4, n+1)."""
        return self.compute(*self._split(q)).J.copy()

    def contact_jacobian_dot_times_v(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """J'(q, q') q' (4,) [m/s^2, rad/s^2]."""
        return self.compute(*self._split(q, v)).Jdot_v.copy()

    def tip_jacobian(self, q_r: np.ndarray) -> np.ndarray:
        """J_t(q_r) of Eq. 15, (3, n): linear velocity of o_tip."""
        q_r = self._vector("q_r", q_r, self.n, "(joint angles)")
        return self.compute(q_r, np.zeros(self.n), self.tip.R, 0.0).J_t.copy()

    def tip_jacobian_dot_times_v(self, q_r: np.ndarray, v_r: np.ndarray) -> np.ndarray:
        """J_t' q_r' (3,) [m/s^2] (Eq. 16)."""
        q_r = self._vector("q_r", q_r, self.n, "(joint angles)")
        v_r = self._vector("v_r", v_r, self.n, "(joint velocities)")
        return self.compute(q_r, v_r, self.tip.R, 0.0).Jt_dot_v.copy()

    def tip_position(self, q_r: np.ndarray) -> np.ndarray:
        """Position of the tip centre o_tip in the world [m]."""
        q_r = self._vector("q_r", q_r, self.n, "(joint angles)")
        pin.framesForwardKinematics(self.model, self.data, q_r)
        return self.data.oMf[self.frame_id].translation.copy()

    def kinetic_energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """1/2 q'^T M q' [J] (the massless tip adds nothing)."""
        q_r, v_r, _, _ = self._split(q, v)
        return float(pin.computeKineticEnergy(self.model, self.data, q_r, v_r))

    def potential_energy(self, q_r: np.ndarray) -> float:
        """Gravitational potential energy of the linkage [J] (zero at z = 0)."""
        q_r = self._vector("q_r", q_r, self.n, "(joint angles)")
        return float(pin.computePotentialEnergy(self.model, self.data, q_r))

    def neutral(self) -> np.ndarray:
        """The linkage's neutral configuration (n,)."""
        return pin.neutral(self.model)
