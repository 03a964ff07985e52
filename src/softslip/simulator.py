"""The hybrid stick/slip integrator.

Scheme: classical fixed-step RK4 on ``y = [q_r, q_r', q_o, q_o', energy integrals]`` with the
contact hypotheses of Table 1 frozen over the step (each stage solves Eq. 26 with them); the
output grid is t_k = k dt. Hybrid transitions are events inside a step:

* **slip to stick.** A sliding contact whose twist reverses inside a step,
  ``<s'(t), s'(t+h)>_lambda <= 0`` with the metric diag(1, 1, lambda^2), has its zero crossing
  located by the Illinois (regula falsi) method on the RK4 step length (tolerance 1e-12 s).
  Within the step the slippage law is continued smoothly through the reversal (system._continued),
  so the locator sees the true crossing. At the crossing the sliding twist is set to exactly zero
  by the plastic-impulse projection ``dv = -M^-1 S^T (S M^-1 S^T)^+ S v`` (S: slip Jacobians of the
  contacts at zero velocity; the kinetic energy it removes is recorded), then Table 1 runs again
  and the rest of the step is integrated.
* **stick to slip.** A stationary contact's load ratio B crossing 1 inside a step is located the
  same way (one extra solve at the step end, reused as the next grid point's solve); Table 1
  then switches it to incipient slip.
* **stiff slow slip.** As |s'| -> 0 the friction direction's gain mu N / |s'| makes sliding stiff.
  A trial step whose sliding twist turns by more than ~26 degrees or changes by more than its
  own size is halved (down to dt/256); at the finest sub-step a contact whose stationary
  hypothesis holds (B < 1) is stuck.
* **friction bands.** The ground's mu is held over a step; the object's y crossing an edge of an
  Eq. 28 band is located the same way and the step is split there.
* **position-level constraints.** d is always ``z_tip - W`` (Eq. 12.3, row 4, held exactly), the
  velocities of contacts held stationary are re-projected after every accepted advance, and a stationary
  ground contact has exactly zero object acceleration, so stiction has no drift.

* **laws with internal state** (FrictionLaw.n_states > 0, ``hybrid`` False; e.g. LuGre's
  bristles, softslip.contact.lugre). Their states follow the energy integrals in ``y`` (tip, then
  ground; recorded as ``z_c`` / ``z_g``), with the law's ``rate`` as derivative. Such a contact
  is never stuck, has no Table-1 switching and no slip-to-stick events: its wrench is always
  prescribed by its state. The bristle relaxation is stiff (rate a = sigma0 |s'| / g, up to
  ~1e6 1/s while sliding), so the law states take ETD-RK4 (Cox and Matthews 2002) with a frozen
  at the step start, alongside the mechanical RK4 (:meth:`Simulator._etd_rk4`): exact for the
  relaxation at any step, classical RK4 when a = 0. A trial step over which a changes by more
  than 1 / h is halved (:meth:`Simulator._law_unresolved`). The remaining explicit part is the
  bristle spring and damper on the bodies (frequency sqrt(sigma0 N / m_eff)), which the step
  must resolve: the trial steps are capped so that omega h <= 1, omega^2 = sum_i k_i / m_i, and
  h sum_i c_i / m_i <= 2.5, with each contact's pre-sliding spring and damper
  (FrictionLaw.spring_damper; LuGre: sigma0 N, sigma1 N) on the object's lighter mode
  (:meth:`Simulator._law_step_limit`), so that a stiff bristle sub-steps instead of going
  unstable. Measured convergence: tests/test_lugre.py,
  benchmarks/lugre_numbers.py.

Why RK4: within a contact mode the same-step closed loop is smooth and non-stiff (the PD poles
are at a few rad/s), so a 4th-order explicit scheme is accurate at 1 ms. Measured orders
(tests/test_integrator_convergence.py): 4.0 inside a mode; 3.3 for a sliding box's stop time
when the stop is smooth (I / (m lambda^2) >= 4); no clean order for the paper's box, whose Eq. 5
solution is only C^P at the stop (P = I / (m lambda^2) = 1.15; errors stay below 5e-5 relative);
1.5 to 2 for the closed-loop coupled run (Phi's running maximum is not an event). The open-loop finger with the damper C_eq is stiff (time constant
~ m_eff / C_eq): use dt <= 1e-4 s there.

* Cost per grid step (docs/performance.md): about 5 solves of Eq. 26 and 5.6 Pinocchio passes
  on paper-s1. The step start's Table-1 solve is the first RK4 stage of every trial and locator
  step from that state (``_remember_start``); the stationary-contact test's solve at the step's
  end is the next grid solve; the plant's terms of the last state are reused while the state
  and the finger's call count are unchanged (``_terms_at``). All of it is bit-identical to
  solving again (benchmarks/compare_commits.py).
* Per-step stop checks live in one method, ``_check_stops`` (called at every grid point).
* Torque limits: with ``stop_on_torque_limit`` a joint torque beyond the URDF effort stops
  the run; otherwise nothing is saturated (Eq. 19 needs the exact torque) and the runner
  records the violations in the summary.
* Stops (never a silent NaN; the status names the time, the quantity and its value):
  non-finite state, d outside (0, R), the tip bottoming out (contact radius above 0.99 R, where
  the power law of Eq. 8 no longer describes a hemisphere), tip lift-off (N_c <= 0), the contact
  centre leaving the object's top face, more than 400 sub-steps or events in one step (a
  chattering contact).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import _kernels
from .contact import ContactState
from .control.base import Drive, DriveOutput
from .errors import ParameterError
from .guards import BoundExceeded, Bounds, check_sample
from .results import contract_records
from .robot.finger import FingerTerms
from .system import INCIPIENT, SLIPPAGE, STATIONARY, System

# the compiled step loop's state vector (softslip._native_kernels.RUN_*; that module loads
# only with the native Pinocchio pass)
_RUN_PHI, _RUN_LOSS, _RUN_FPREV, _RUN_SUBSTEPS, _RUN_SIZE = 0, 1, 2, 6, 7

EVENT_TOL = 1e-12
V_EPS = _kernels.V_EPS  # [m/s] a sliding twist below it has stopped (_find_event)
MAX_SUBSTEPS = 400
MIN_SUBSTEP = 1.0 / 256.0
RESOLVED_COS2 = _kernels.RESOLVED_COS2  # cos^2 of the largest turn of a resolved twist
R_BOTTOM_OUT = 0.99  # contact radius / R beyond which the hemisphere is flattened
LAW_RESOLVE_AH = 1.0  # law states: largest |a(t+h) - a(t)| h of an accepted step (_law_unresolved)
LAW_DAMPING_H = 2.5  # law states: largest (sum of bristle dampers / mass) h (_law_step_limit)


def _phi(z: float, k: int) -> float:
    """phi_k(z) = sum_j z^j / (j + k)! (phi_1 = (e^z - 1) / z, ...), for the ETD-RK4 stages."""
    if abs(z) < 0.5:
        term = 1.0 / math.factorial(k)
        total = term
        for j in range(1, 20):
            term *= z / (j + k)
            total += term
        return total
    ez = math.exp(z)
    if k == 1:
        return (ez - 1.0) / z
    if k == 2:
        return (ez - 1.0 - z) / (z * z)
    return (ez - 1.0 - z - 0.5 * z * z) / (z * z * z)
_EMPTY = np.zeros(0)


@dataclass
class InitialState:
    """Start state. Contacts listed in ``stuck`` start at exactly zero sliding velocity.

    Attributes: q_r [rad] (n,), v_r [rad/s], q_o [m, m, rad] (3,), v_o (3,),
    stuck: (tip, ground).
    law_states: (tip, ground) start values of the internal states of laws with state
    (FrictionLaw.n_states > 0); None: the law's ``initial_state`` for the start twist.
    """

    q_r: np.ndarray
    v_r: np.ndarray
    q_o: np.ndarray
    v_o: np.ndarray
    stuck: tuple[bool, bool] = (True, True)
    law_states: tuple = (None, None)


@dataclass
class RunResult:
    """Per-step records and the run's status.

    Attributes:
        arrays: the result contract's arrays (see softslip.results) plus diagnostics.
        status: "ok" or a one-line failure cause naming time, quantity and value.
        n_steps: grid steps taken.  n_events: located slip-to-stick events.
        wall_time_s: wall-clock time of the run [s].
    """

    arrays: dict[str, np.ndarray]
    status: str
    n_steps: int
    n_events: int
    n_regularised: int
    wall_time_s: float
    dt: float
    t_end: float
    extra: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def extra_counts(self) -> dict:
        """Scalar counters of ``extra`` (for summaries)."""
        return {k: v for k, v in self.extra.items() if isinstance(v, (int, float))}


class _Stop(Exception):
    pass


@dataclass
class _Counters:
    """What a run counts while it steps (RunResult.extra, the summary's integrator block)."""

    impulse_loss: float = 0.0
    events: list = field(default_factory=list)
    n_events: int = 0
    n_stick_tests: int = 0
    n_substeps: int = 0
    n_slip_events: int = 0
    n_region_events: int = 0
    n_reg: int = 0


def _copy_terms(t: FingerTerms) -> FingerTerms:
    return FingerTerms(
        t.M.copy(), t.h.copy(), t.J.copy(), t.Jdot_v.copy(), t.J_t.copy(), t.Jt_dot_v.copy(),
        t.p_tip.copy(), t.omega.copy(), t.d, t.d_dot,
    )


def _illinois(g, h: float, g0: float):
    """Root of g on (0, h] by the Illinois method, given g(0) = g0 > 0 and g(h) <= 0.

    ``g(tau)`` returns ``(value, payload)``. Returns ``(tau, payload)`` at the right end of the
    final bracket (value <= 0 there), bracket width <= EVENT_TOL [s].
    """
    lo, g_lo = 0.0, g0
    hi = h
    g_hi, pay_hi = g(hi)
    side = 0
    for _ in range(60):
        if hi - lo <= EVENT_TOL:
            break
        mid = (lo * g_hi - hi * g_lo) / (g_hi - g_lo) if g_lo != g_hi else 0.5 * (lo + hi)
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)
        g_mid, pay_mid = g(mid)
        if g_mid <= 0.0:
            hi, g_hi, pay_hi = mid, g_mid, pay_mid
            if side == -1:
                g_lo *= 0.5
            side = -1
        else:
            lo, g_lo = mid, g_mid
            if side == 1:
                g_hi *= 0.5
            side = 1
    return hi, pay_hi


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise ParameterError(f"{name} must be a finite number > 0, got {value!r}")
    return value


class Simulator:
    """Steps a :class:`System` under a :class:`Drive` (None for the object alone)."""

    bounds: Bounds | None = None  # guards.py limits checked at every grid sample (None: defaults)

    def __init__(
        self, system: System, drive: Drive | None = None, stop_on_torque_limit: bool = False
    ):
        self.system = system
        self.drive = drive
        self.stop_on_torque_limit = stop_on_torque_limit
        self._cache = None
        if system.finger is not None and drive is None:
            raise ParameterError("a system with a finger needs a drive (controller or torques)")
        self.n = system.finger.n if system.finger is not None else 0
        n = self.n
        self._sl = (
            slice(0, n),
            slice(n, 2 * n),
            slice(2 * n, 2 * n + 3),
            slice(2 * n + 3, 2 * n + 6),
            slice(2 * n + 6, 2 * n + 10),
        )
        self.size = 2 * n + 10
        # --- laws with internal state (LAWS_CONTRACT item 3): their states follow the energy
        # integrals, tip first; slices (or None) per contact, and which contacts are hybrid
        self._zsl: list = [None, None]
        laws = (system.tip.law if system.tip is not None else None, system.ground.law)
        for i, law in enumerate(laws):
            if law is not None and law.n_states:
                self._zsl[i] = slice(self.size, self.size + law.n_states)
                self.size += law.n_states
        self._laws = laws
        self._hyb = tuple(law is None or law.hybrid for law in laws)
        self._terms_key: tuple | None = None
        self._terms_count = -1
        self._k1: tuple | None = None
        self._from_cache = False
        self._h_law = math.inf
        self._check_lim: np.ndarray | None = None
        self._compiled_command = None
        self._fast_rk4 = None
        self._run_kernel: dict | None = None
        self._rec_tuple: tuple | None = None
        self._edges = _EMPTY
        self._cmd_bufs: tuple | None = None
        self._kin_key: bytes | None = None
        self._kin_count = -1
        self._kin_val: tuple | None = None
        self._effort = _EMPTY

    # ------------------------------------------------------------------ evaluation
    def _eval(self, t: float, y: np.ndarray, stuck, frozen=None):
        if frozen is None and self._cache is not None:
            c_t, c_y, c_stuck, c_version, result = self._cache
            self._cache = None
            if (
                abs(c_t - t) <= 1e-12 * max(1.0, abs(t))  # sub-steps sum to the grid time
                and c_stuck == tuple(stuck)
                and c_version == self._drive_version()
                and c_y.tobytes() == y.tobytes()
            ):
                self._from_cache = True
                return result
        self._from_cache = False
        if frozen is not None and self._fast_rk4 is not None:
            fast = self._compiled_solve(t, y, frozen)
            if fast is not None:
                return fast
        sys = self.system
        if sys.finger is not None:
            q_r, v_r, q_o, v_o, terms, kin, out = self._drive_at(t, y)
            sol, modes, fbars = sys.solve(
                q_r, v_r, q_o, v_o, out.tau0, out.K, stuck, frozen, terms, kin, self._zs(y)
            )
        else:
            out = None
            q_o, v_o = y[self._sl[2]], y[self._sl[3]]
            sol, modes, fbars = sys.solve(
                None, None, q_o, v_o, None, None, stuck, frozen, law_states=self._zs(y)
            )
        if frozen is None and isinstance(stuck, list):
            # Table 1 may find a contact of exactly zero twist stationary: keep the flags in step
            for i in (0, 1):
                if modes[i] == STATIONARY and (i == 1 or self.n):
                    stuck[i] = True
        return sol, modes, fbars, out

    def _compiled_solve(self, t, y, frozen):
        """_eval under frozen hypotheses with the paper controller, compiled
        (System.paper_solve): (solution, modes, fbars, drive output), or None (the Python path
        solves, and reports what it must)."""
        cmd = self._compiled_command(t, self.system.finger)
        if cmd is None:
            return None
        x_des = cmd[_kernels.CMD_X : _kernels.CMD_X + 2].copy()
        current = self._terms_current(y)
        res = self.system.paper_solve(self._fast_rk4, y, frozen, cmd, current)
        if res is None:
            return None
        if not current:  # the finger's terms are now those of y (Finger.compute's contract)
            self._terms_key = self._state_key(y)
            self._terms_count = self.system.finger.n_compute
        sol, ctl = res
        return sol, frozen[0], frozen[1], self._drive_output(ctl, x_des)

    def _drive_output(self, ctl, x_des) -> DriveOutput:
        """The paper controller's DriveOutput from a compiled stage's ctl vector
        (softslip._kernels.CTL_*: tau0, K, a, N_des) and the path's X_des."""
        n, o = self.n, _kernels.CTL_TAU0
        return DriveOutput(
            ctl[o : o + n], ctl[o + n : o + 5 * n].reshape(n, 4),
            ctl[_kernels.CTL_A : _kernels.CTL_A + 3], x_des, float(ctl[_kernels.CTL_NDES]),
        )

    def _zs(self, y):
        """(tip, ground) internal law states in y (None for a hybrid law)."""
        a, b = self._zsl
        return (y[a] if a is not None else None, y[b] if b is not None else None)
    def _drive_at(self, t: float, y: np.ndarray):
        """The finger's terms, the tip kinematics and the drive's output at (t, y)."""
        sys = self.system
        s_qr, s_vr, s_qo, s_vo, _ = self._sl
        q_r, v_r, q_o, v_o = y[s_qr], y[s_vr], y[s_qo], y[s_vo]
        terms = self._terms_at(q_r, v_r)
        self._check_d(terms.d, t)
        kin = self._kin_at(terms, y)
        out = self.drive.output(t, q_r, v_r, q_o, v_o, terms, sys.plane_z, (kin[0], kin[2]))
        return q_r, v_r, q_o, v_o, terms, kin, out

    def _terms_at(self, q_r: np.ndarray, v_r: np.ndarray) -> FingerTerms:
        """The plant's finger terms at (q_r, v_r), with d, d' from the contact constraint.

        The finger overwrites one terms object per call; the last state is remembered with the
        finger's call count, so asking again for the same state (the step's start is needed by
        the first RK4 stage, the slip tests and the projection) costs no second Pinocchio pass.
        """
        finger = self.system.finger
        key = (q_r.tobytes(), v_r.tobytes())
        if self._terms_key == key and self._terms_count == finger.n_compute:
            return finger._terms
        terms = self.system.finger_terms(q_r, v_r)[0]
        self._terms_key, self._terms_count = key, finger.n_compute
        return terms

    def _state_key(self, y):
        """_terms_at's key of the finger state in y."""
        return (y[self._sl[0]].tobytes(), y[self._sl[1]].tobytes())

    def _terms_current(self, y) -> bool:
        """Whether the finger's shared terms are those of the finger state in y."""
        return (
            self._terms_count == self.system.finger.n_compute
            and self._terms_key == self._state_key(y)
        )

    def _check_d(self, d: float, t: float) -> None:
        R = self.system.finger.tip.R
        if not math.isfinite(d):
            raise _Stop(f"diverged near t = {t:.6g} s: the tip distance d is {d!r}")
        if not 0.0 < d < R:
            what = (
                "lifted off the object (d >= R)" if d >= R else "went through the object (d <= 0)"
            )
            when = f"near t = {t:.6g} s" if math.isfinite(t) else "inside a step"
            raise _Stop(
                f"stopped {when}: the tip {what}: d = {d:.6g} m, valid range (0, R = {R} m)"
            )

    def _drive_version(self) -> int:
        return getattr(self.drive, "version", 0) if self.drive is not None else 0

    def _load_ratios(self, sol, modes) -> float:
        """The largest Table-1 load ratio B over the stationary contacts of a solution."""
        B = -math.inf
        if modes[0] == STATIONARY and self.n:
            B = max(B, sol.B_c)
        if modes[1] == STATIONARY:
            B = max(B, sol.B_g)
        return B

    def _stick_to_slip(self, t, y0, y1, h, stuck, modes, frozen, held, t1):
        """Locate a stationary contact's load ratio B crossing 1 inside (0, h].

        Returns (tau, y(tau), projection loss) with B >= 1 at tau, or None (y1 is then valid,
        and the solution at its end, ``t1``, is kept for the Table-1 solve that starts the next
        trial, at the next grid point or inside this grid step: :meth:`_keep_end_solve`).
        ``t1``: t + h, or the next grid time k dt where the trial ends the grid step (the
        solution is that grid point's, its command the path's there).
        """
        if STATIONARY not in modes:
            return None
        sol1, m1, f1, out1 = self._eval(t1, y1, tuple(stuck), frozen)
        if self._load_ratios(sol1, modes) < 1.0:
            self._keep_end_solve(t1, y1, stuck, frozen, sol1, m1, out1)
            return None

        def g(tau):
            yt = self._rk4(t, y0, tau, tuple(stuck), frozen)
            loss = self._project(yt, held)
            sol, _, _, _ = self._eval(t + tau, yt, tuple(stuck), frozen)
            return 1.0 - self._load_ratios(sol, modes), (yt, loss)

        g0 = 1.0 - self._load_ratios(self._eval(t, y0, tuple(stuck), frozen)[0], modes)
        if g0 <= 0.0:
            return None  # already at the limit at the start: Table 1 handles it there
        tau, (y_hi, loss_hi) = _illinois(g, h, g0)
        return tau, y_hi, loss_hi

    def _keep_end_solve(self, t1, y1, stuck, frozen, sol1, m1, out1) -> None:
        """Keep the frozen solve at a grid step's end (t1, y1) as the next grid point's
        Table-1 solve (_eval's cache).

        Table 1 at y1 starts from the same hypotheses: the stuck flags are unchanged (no event
        in the step), a sliding contact's twist is not zero (|s'| >= V_EPS, else it was an
        event) and did not reverse (<s'(t), s'(t1)> > 0: its row is the one its own twist gives),
        and every stationary contact has B < 1 (checked by the caller), so Table 1 stops at
        its first solve, which is this one. Not kept for an incipient contact (it slides from
        here: Table 1 changes its row) or where the ground's mu at y1 is not the frozen one.
        """
        if any(m == INCIPIENT for m in m1):
            return
        if frozen is not None and len(frozen) > 2 and frozen[2] != self.system.ground.mu_at(
            float(y1[self._sl[2]][1])
        ):
            return
        fb = (
            sol1.s_c.copy() if m1[0] == SLIPPAGE and self.n else None,
            sol1.s_g.copy() if m1[1] == SLIPPAGE else None,
        )
        if sol1.terms is not None:
            sol1.terms = _copy_terms(sol1.terms)
        self._cache = (t1, y1.copy(), tuple(stuck), self._drive_version(), (sol1, m1, fb, out1))

    def _deriv(self, t, y, stuck, frozen):
        """dy/dt at (t, y) under the frozen hypotheses (one solve of Eq. 26).

        With a finger this is System.stage_rates (compiled rows, Eq. 26, solve and rates in
        one kernel call; with the paper controller's compiled command, the tip kinematics and
        the controller too); where that gives up, the full solve decides or reports.
        """
        sys = self.system
        if sys.finger is not None:
            # a drive that offers a compiled command (the paper controller) is compiled too
            command = self._compiled_command
            command = command(t, sys.finger) if command is not None else None
            if command is not None:
                terms = self._terms_at(y[self._sl[0]], y[self._sl[1]])
                self._check_d(terms.d, t)
                kin = tau0 = K = None
            else:
                _, _, _, _, terms, kin, out = self._drive_at(t, y)
                tau0, K = out.tau0, out.K
            yd = sys.stage_rates(y, terms, kin, tau0, K, frozen, command)
            if yd is not None:
                return yd
        return self._rates(y, self._eval(t, y, stuck, frozen)[0])

    def _rates(self, y, sol):
        """dy/dt from a solution of Eq. 26 at state y: [q_r', q_r'', q_o', q_o'', powers]
        (softslip._kernels.rates)."""
        yd = np.empty_like(y)
        if self.n:
            qdd, tau, s_c = sol.qdd, sol.tau, sol.s_c
            C_eq = self.system.finger.tip.C_eq
        else:
            qdd = tau = _EMPTY
            s_c = sol.s_c
            C_eq = 0.0
        _kernels.rates(
            self.n, y, qdd, sol.qodd, sol.F_c, sol.F_g, tau, s_c, sol.state_g == STATIONARY,
            C_eq, sol.d_dot, yd,
        )
        zc, zg = self._zsl
        if zc is not None:
            yd[zc] = self._laws[0].rate(y[zc], sol.s_c, sol.mu_c, sol.lam_c)
        if zg is not None:
            yd[zg] = self._laws[1].rate(y[zg], sol.s_g, sol.mu_g, sol.lam_g)
        return yd

    def _remember_start(self, t, y, sol, modes, fbars) -> None:
        """Keep dy/dt of a Table-1 solution at a step's start for the first RK4 stage.

        The first stage from (t, y) under the hypotheses (modes, fbars) that this very solution
        chose solves the same Eq. 26 (same rows, same ground mu at the same y, the sliding
        contacts' reference twist equal to their twist), so its rates are reused: one solve
        less per trial step and per event-locator iteration. Not for a solution reused from
        the previous step's end (its rows are that step's) or one that ran out of Table-1
        iterations (System.solve's ``consistent``).
        """
        if self._from_cache or not sol.consistent:
            self._k1 = None
            return
        self._k1 = (t, y.tobytes(), modes, fbars, self._rates(y, sol))

    def _first_stage(self, t, y, stuck, frozen):
        k1 = self._reused_k1(t, y, frozen)
        return k1 if k1 is not None else self._deriv(t, y, stuck, frozen)

    def _reused_k1(self, t, y, frozen):
        """The step start's rates kept by _remember_start, if they are this stage's, or None."""
        k1 = self._k1
        if (
            k1 is not None
            and k1[0] == t
            and k1[3] is frozen[1]
            and k1[2] == frozen[0]
            and k1[1] == y.tobytes()
        ):
            return k1[4]
        return None

    def _decays(self, y, frozen):
        """The stiff relaxation rates a >= 0 of the law states at y (FrictionLaw.decay_rate)."""
        sys = self.system
        s = self._slips(y)
        out = []
        for i, sl in enumerate(self._zsl):
            if sl is None:
                continue
            if i == 0:
                a = self._laws[0].decay_rate(y[sl], s[0], sys.tip.mu, s[2])
            else:
                mu_g = frozen[2] if frozen is not None and len(frozen) > 2 else None
                mu_g = mu_g if mu_g is not None else sys.ground.mu_at(y[self._sl[2]][1])
                a = self._laws[1].decay_rate(y[sl], s[1], mu_g, s[3])
            out.append((sl, a))
        return out

    def _rk4(self, t, y, h, stuck, frozen):
        if self._zsl[0] is not None or self._zsl[1] is not None:
            return self._etd_rk4(t, y, h, stuck, frozen)
        # classical RK4; the stage states and the combination in numpy's order (_kernels.rk4_*)
        if self._fast_rk4 is not None:
            y1 = self._compiled_rk4(t, y, h, self._reused_k1(t, y, frozen), frozen)
            if y1 is not None:
                return y1
        k1 = self._first_stage(t, y, stuck, frozen)
        ys = np.empty_like(y)
        _kernels.rk4_point(y, k1, 0.5 * h, ys)
        k2 = self._deriv(t + 0.5 * h, ys, stuck, frozen)
        ys = np.empty_like(y)
        _kernels.rk4_point(y, k2, 0.5 * h, ys)
        k3 = self._deriv(t + 0.5 * h, ys, stuck, frozen)
        ys = np.empty_like(y)
        _kernels.rk4_point(y, k3, h, ys)
        k4 = self._deriv(t + h, ys, stuck, frozen)
        y1 = np.empty_like(y)
        _kernels.rk4_combine(y, k1, k2, k3, k4, h / 6.0, y1)
        return y1

    def _compiled_rk4(self, t, y, h, k1, frozen):
        """_rk4 in one compiled call (System.paper_rk4): the four stages, or stages 2-4 when
        the step start's rates are reused (``k1``). None: a stage must take the Python path,
        which then computes the same stages and decides or stops."""
        cmds = self._commands(t, h, k1 is None)
        if cmds is None:
            return None
        return self.system.paper_rk4(
            self._fast_rk4, y, k1, h, frozen, *cmds, k1 is None and self._terms_current(y)
        )

    def _commands(self, t, h, start: bool):
        """The paper controller's command vectors at t (if ``start``), t + h/2 and t + h, or
        None (then the controller must run in Python)."""
        command, finger = self._compiled_command, self.system.finger
        bufs = self._cmd_bufs
        for i, tau in ((0, t), (1, t + 0.5 * h)):  # the path at the stages' times
            if i == 0 and not start:
                continue  # the first stage's rates are given
            cmd = command(tau, finger)
            if cmd is None:
                return None
            if bufs is None:
                bufs = self._cmd_bufs = (np.empty_like(cmd), np.empty_like(cmd))
            np.copyto(bufs[i], cmd)  # the controller reuses its command vector
        cmd_end = command(t + h, finger)
        if cmd_end is None:
            return None
        return bufs[0], bufs[1], cmd_end

    def _etd_rk4(self, t, y, h, stuck, frozen):
        """RK4 for the mechanical state, ETD-RK4 (Cox and Matthews 2002) for the law states.

        A law state obeys ``z' = r(z, y)``, stiff through its relaxation ``-a z`` (LuGre:
        a = sigma0 |s'| / g, up to ~1e6 1/s while sliding). With ``a0`` frozen at the step start
        and ``F = r + a0 z`` the rest, the stages are ``z_a = e z + (h/2) phi1 F(z)``,
        ``z_b = e z + (h/2) phi1 F(z_a)``, ``z_c = e z_a + (h/2) phi1 (2 F(z_b) - F(z))`` at the
        mechanical RK4 stages' times, and
        ``z_1 = E z + h [(phi1 - 3 phi2 + 4 phi3) F + 2 (phi2 - 2 phi3)(F_a + F_b)
        + (4 phi3 - phi2) F_c]`` (phi_k of -a0 h; e, phi1 at -a0 h / 2). Exact for a constant
        rate and twist (steady sliding, a fixed bristle target), L-stable in a0, and classical
        RK4 for a0 = 0. The remaining stiffness (a changing within the step) is controlled by
        step halving (_law_unresolved).
        """
        dec = self._decays(y, frozen)
        k1 = self._first_stage(t, y, stuck, frozen)
        coef = []
        for sl, a in dec:
            c = -a * h
            e2 = math.exp(0.5 * c)
            p1h = _phi(0.5 * c, 1)
            p1, p2, p3 = _phi(c, 1), _phi(c, 2), _phi(c, 3)
            coef.append((sl, a, e2, e2 * e2, p1h, p1 - 3 * p2 + 4 * p3, p2 - 2 * p3, 4 * p3 - p2))
        y2 = y + 0.5 * h * k1
        for sl, a, e2, _, p1h, *_ in coef:
            y2[sl] = e2 * y[sl] + 0.5 * h * p1h * (k1[sl] + a * y[sl])
        k2 = self._deriv(t + 0.5 * h, y2, stuck, frozen)
        y3 = y + 0.5 * h * k2
        for sl, a, e2, _, p1h, *_ in coef:
            y3[sl] = e2 * y[sl] + 0.5 * h * p1h * (k2[sl] + a * y2[sl])
        k3 = self._deriv(t + 0.5 * h, y3, stuck, frozen)
        y4 = y + h * k3
        for sl, a, e2, _, p1h, *_ in coef:
            F1 = k1[sl] + a * y[sl]
            F3 = k3[sl] + a * y3[sl]
            y4[sl] = e2 * y2[sl] + 0.5 * h * p1h * (2.0 * F3 - F1)
        k4 = self._deriv(t + h, y4, stuck, frozen)
        out = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        for sl, a, _, E, _, f1, f2, f3 in coef:
            F1 = k1[sl] + a * y[sl]
            F2 = k2[sl] + a * y2[sl]
            F3 = k3[sl] + a * y3[sl]
            F4 = k4[sl] + a * y4[sl]
            out[sl] = E * y[sl] + h * (f1 * F1 + 2.0 * f2 * (F2 + F3) + f3 * F4)
        return out

    def _law_step_limit(self, sol) -> float:
        """Largest trial step [s] that resolves the law states' springs and dampers on the object.

        Each law contact i adds its pre-sliding spring k_i and damper c_i
        (FrictionLaw.spring_damper at the grid solution's normal force) on the object, whose
        moving mass is m_i = min(m_o, I_o / lambda_i^2) (translation or spin, whichever is
        lighter; the finger is a position source in the same-step loop). The step keeps
        ``h sqrt(sum k_i / m_i) <= 1`` and ``h sum c_i / m_i <= LAW_DAMPING_H`` (2.5; RK4's real
        stability limit is 2.79). inf without law states.
        """
        obj = self.system.obj
        w2 = lam_d = 0.0
        for i, (sl, N, lam) in enumerate(
            ((self._zsl[0], sol.F_c[3], sol.lam_c), (self._zsl[1], sol.F_g[3], sol.lam_g))
        ):
            if sl is None:
                continue
            k, c_d = self._laws[i].spring_damper(abs(float(N)))
            m = min(obj.mass, obj.I_o / (lam * lam)) if lam > 0 else obj.mass
            w2 += k / m
            lam_d += c_d / m
        h = math.inf
        if w2 > 0.0:
            h = 1.0 / math.sqrt(w2)
        if lam_d > 0.0:
            h = min(h, LAW_DAMPING_H / lam_d)
        return h

    def _law_unresolved(self, y0, y1, h, frozen) -> bool:
        """Whether a law state's relaxation rate changed too much over a trial step.

        ETD-RK4 treats the rate a0 of the step start exactly; the change ``|a(y1) - a0| h`` is
        integrated explicitly and must stay below LAW_RESOLVE_AH (1: well inside RK4's
        stability interval) for the step to be accepted; otherwise it is halved.
        """
        if self._zsl[0] is None and self._zsl[1] is None:
            return False
        for (_, a0), (_, a1) in zip(self._decays(y0, frozen), self._decays(y1, frozen)):
            if abs(a1 - a0) * h > LAW_RESOLVE_AH:
                return True
        return False

    # ------------------------------------------------------------------ kinematics helpers
    def _slips(self, y):
        """Sliding twists (tip, ground) and their lambdas at state y."""
        sys = self.system
        s_qr, s_vr, s_qo, s_vo, _ = self._sl
        v_o = y[s_vo]
        lam_g = sys.ground.lam
        if sys.finger is None:
            return None, v_o.copy(), math.nan, lam_g, None
        terms = self._terms_at(y[s_qr], y[s_vr])
        self._check_d(terms.d, math.nan)
        s_c, _, lam_c = self._kin_at(terms, y)
        return s_c, v_o.copy(), lam_c, lam_g, terms

    def _kin_at(self, terms: FingerTerms, y: np.ndarray):
        """System.tip_kinematics at state y with the plant's terms of that state, remembered
        for the last state: the step's start and end are asked for by the slip tests and the
        solves (the returned arrays are shared: callers only read them)."""
        n = self.n
        key = y[: 2 * n + 6].tobytes()
        if self._kin_key == key and self._kin_count == self.system.finger.n_compute:
            return self._kin_val
        sl = self._sl
        kin = self.system.tip_kinematics(terms, y[sl[1]], y[sl[2]], y[sl[3]])
        self._kin_key, self._kin_count, self._kin_val = key, self.system.finger.n_compute, kin
        return kin

    @staticmethod
    def _dot(a, b, lam):
        return a[0] * b[0] + a[1] * b[1] + lam * lam * a[2] * b[2]

    def _project(self, y, stuck):
        """Plastic-impulse projection making the sliding twist of stuck contacts exactly zero."""
        sys = self.system
        s_qr, s_vr, s_qo, s_vo, _ = self._sl
        if not any(stuck):
            return 0.0
        if sys.finger is None:
            ke = 0.5 * float(y[s_vo] @ sys.obj._M3 @ y[s_vo])
            y[s_vo] = 0.0
            return ke
        terms = self._terms_at(y[s_qr], y[s_vr])
        # dv = -M^-1 S^T (S M^-1 S^T)^+ S v: softslip._kernels.project
        G = sys.G(y[s_qo], terms.p_tip)
        loss = _kernels.project(terms.M, sys.obj._M3, terms.J, G, bool(stuck[0]), bool(stuck[1]), y)
        if math.isnan(loss):
            raise np.linalg.LinAlgError("Singular matrix (the projection's joint-space mass matrix)")
        return loss

    # ------------------------------------------------------------------ guards
    def _check_stops(self, t, y, sol):
        """Every per-step stop check, at each grid point t_k (the one place for them).

        Raises _Stop with a status that names the time, the quantity and its value: a
        non-finite state, d outside (0, R), the tip bottoming out, a torque beyond the URDF
        effort (with stop_on_torque_limit), tip lift-off, the contact centre off the top face.
        Then the run guards of guards.py (:func:`~softslip.guards.check_sample`): non-finite
        wrenches, torques or d named as a divergence, the tip force limit tip.N_max, and the
        sanity bounds on object speed, joint speed and torque.
        """
        sys = self.system
        lim = self._check_lim
        if (
            lim is not None
            and sol.terms is not None
            and _kernels.checks_pass(
                y, sol.F_c, sol.F_g, sol.tau, sol.d, sol.d_dot, sol.terms.p_tip, lim,
                self._effort, self.stop_on_torque_limit,
            )
        ):
            return  # the compiled screen: no check below would fire
        if not np.all(np.isfinite(y)):
            bad = int(np.flatnonzero(~np.isfinite(y))[0])
            raise _Stop(f"diverged at t = {t:.6g} s: state component {bad} is {float(y[bad])!r}")
        # guards.py: non-finite wrenches named as divergence, tip.N_max, speed/torque sanity
        check_sample(self.bounds, t, y, sol, 0 if sys.finger is None else sys.finger.n)
        if sys.finger is None:
            return
        R = sys.finger.tip.R
        if not 0.0 < sol.d < R:
            raise _Stop(
                f"stopped at t = {t:.6g} s: tip distance d = {sol.d:.6g} m outside (0, R = {R} m)"
            )
        r_ratio = math.sqrt(max(R * R - sol.d * sol.d, 0.0)) / R
        if r_ratio > R_BOTTOM_OUT:
            raise _Stop(
                f"stopped at t = {t:.6g} s: tip bottomed out: contact radius r = {r_ratio:.4f} R "
                f"(d = {sol.d:.4g} m), beyond the power law's range (N_c = {sol.F_c[3]:.4g} N)"
            )
        if self.stop_on_torque_limit:
            effort = sys.finger.model.effortLimit
            over = np.flatnonzero(np.abs(sol.tau) > effort)
            if over.size:
                j = int(over[0])
                raise _Stop(
                    f"stopped at t = {t:.6g} s: joint {sys.finger.joint_names[j]!r} needs torque "
                    f"{sol.tau[j]:.4g} N m beyond its URDF effort limit {effort[j]:.4g} N m"
                )
        N_c = sol.F_c[3]
        if not N_c > 0.0:
            raise _Stop(f"tip lift-off at t = {t:.6g} s: normal force N_c = {N_c:.6g} N <= 0")
        q_o = y[self._sl[2]]
        p = sol.terms.p_tip
        c, s = math.cos(q_o[2]), math.sin(q_o[2])
        dx, dy = p[0] - q_o[0], p[1] - q_o[1]
        xl, yl = c * dx + s * dy, -s * dx + c * dy
        if abs(xl) > 0.5 * sys.obj.a or abs(yl) > 0.5 * sys.obj.b:
            raise _Stop(
                f"stopped at t = {t:.6g} s: the contact centre left the object's top face "
                f"(at {xl:.4g}, {yl:.4g} m in the object frame; face is {sys.obj.a} x {sys.obj.b} m)"
            )

    def _check_limits(self) -> np.ndarray | None:
        """The limits of _check_stops as the compiled screen's vector (None: no finger)."""
        sys = self.system
        if sys.finger is None:
            return None
        b = self.bounds if self.bounds is not None else Bounds()
        lim = np.empty(_kernels.CHK_SIZE)
        lim[_kernels.CHK_N_MAX] = b.N_max
        lim[_kernels.CHK_QD_MAX] = b.joint_speed_max
        lim[_kernels.CHK_TAU_MAX] = b.torque_max
        lim[_kernels.CHK_VO_MAX] = b.object_speed_max
        lim[_kernels.CHK_R] = sys.finger.tip.R
        lim[_kernels.CHK_BOTTOM] = R_BOTTOM_OUT
        lim[_kernels.CHK_HALF_A] = 0.5 * sys.obj.a
        lim[_kernels.CHK_HALF_B] = 0.5 * sys.obj.b
        self._effort = np.ascontiguousarray(sys.finger.model.effortLimit, dtype=float)
        return lim

    # ------------------------------------------------------------------ main loop
    def run(self, x0: InitialState, dt: float, t_end: float, progress: bool = False) -> RunResult:
        """Integrate from x0 on the grid t_k = k dt up to t_end.

        Args:
            x0: start state.
            dt: step [s] (> 0).
            t_end: end time [s] (> 0).
            progress: show a tqdm progress bar.
        """
        dt = _check_positive("dt [s]", dt)
        t_end = _check_positive("t_end [s]", t_end)
        if dt > t_end:
            raise ParameterError(f"dt = {dt} s must not exceed t_end = {t_end} s")
        n_steps = int(round(t_end / dt))
        if abs(n_steps * dt - t_end) > 1e-9 * t_end:
            n_steps = int(math.ceil(t_end / dt - 1e-9))
        sys = self.system
        n = self.n
        if self.drive is not None:
            self.drive.reset()
            if hasattr(self.drive, "bind"):
                self.drive.bind(sys.finger)
        y = np.zeros(self.size)
        s_qr, s_vr, s_qo, s_vo, s_e = self._sl
        y[s_qr] = x0.q_r if n else 0.0
        y[s_vr] = x0.v_r if n else 0.0
        y[s_qo] = x0.q_o
        y[s_vo] = x0.v_o
        stuck = [bool(x0.stuck[0]) and n > 0 and self._hyb[0], bool(x0.stuck[1]) and self._hyb[1]]
        self._project(y, stuck)
        self._init_law_states(y, x0)

        N = n_steps + 1
        rec = {
            **contract_records(N, n),
            "B_c": np.full(N, np.nan),
            "B_g": np.zeros(N),
            "a_cmd": np.full((N, 3), np.nan),
            "tip_acc": np.full((N, 3), np.nan),
            "s_c": np.zeros((N, 3)),
            "lam_c": np.full(N, np.nan),
            "energy": np.zeros((N, 5)),
            "p_tip": np.zeros((N, 3)),
        }
        for name, sl in zip(("z_c", "z_g"), self._zsl):  # internal law states (if any)
            if sl is not None:
                rec[name] = np.zeros((N, sl.stop - sl.start))
        c = _Counters()
        self._rec_tuple = tuple(rec[key] for key in _kernels.RECORD_KEYS) if n else None
        self._check_lim = self._check_limits()
        self._compiled_command = getattr(self.drive, "compiled_command", None)
        # the paper controller's RK4 trial steps and frozen solves, each one compiled call
        # (System.paper_rk4, System.paper_solve)
        self._fast_rk4 = (
            self.system.paper_rk4_kernel() if self._compiled_command is not None else None
        )
        self._cmd_bufs = None
        self._run_kernel = self._run_kernel_for(n_steps)
        self._edges = np.array(
            [e for r in sys.ground.regions for e in (r.y_min, r.y_max)], dtype=float
        )
        self._cache = None
        self._terms_key = None
        self._kin_key = None
        self._k1 = None
        # the drive's step_start hook sits between the grid solve and the first stage: reuse
        # that solve's rates only if the hook cannot change the drive's output
        start_safe = self.drive is None or (
            type(self.drive).step_start is Drive.step_start
            or getattr(self.drive, "step_start_keeps_output", False)
        )
        status = "ok"
        k_done = -1
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n_steps, unit="step", desc="simulating", leave=False)
        start = time.perf_counter()
        try:
            t = 0.0
            k = 0
            while k <= n_steps:
                t = k * dt
                sol, modes, fbars, out = self._eval(t, y, stuck)
                # the finger reuses its terms object: keep t_k's (a cached solution's are a copy)
                if sol.terms is not None and not self._from_cache:
                    sol.terms = _copy_terms(sol.terms)
                c.n_reg += sol.regularised
                self._check_stops(t, y, sol)
                self._record(rec, k, t, y, sol, out, c.impulse_loss)
                k_done = k
                if k == n_steps:
                    break
                if start_safe:
                    self._remember_start(t, y, sol, modes, fbars)
                else:
                    self._k1 = None
                if self.drive is not None:
                    self.drive.step_start(t, sol)
                self._h_law = self._law_step_limit(sol)
                if self._run_kernel is not None:
                    # the steps without hybrid events from here, compiled (grid points up to
                    # j - 1 recorded, grid point j's solution kept for _eval)
                    j, y = self._compiled_run(k, n_steps, dt, y, stuck, modes, fbars, sol, c)
                    if j > k:
                        k_done = min(j - 1, n_steps)
                        if bar is not None:
                            bar.update(min(j, n_steps) - k)
                        k = j
                        continue
                y = self._grid_step(t, dt, y, stuck, modes, fbars, c, (k + 1) * dt)
                # the drive's memory (Phi, a delayed F_c) takes the grid solution of t_k only now,
                # so that the torque recorded at t_k is the one applied over [t_k, t_k+1]
                if self.drive is not None:
                    self.drive.step_end(t, sol)
                if bar is not None:
                    bar.update(1)
                k += 1
        except (_Stop, BoundExceeded) as stop:
            status = str(stop)
        except np.linalg.LinAlgError as exc:
            status = f"stopped at t = {t:.6g} s: singular system ({exc})"
        except (ParameterError, ArithmeticError, ValueError) as exc:
            # e.g. N_des beyond what the tip can carry (Eq. 25): keep the records, name it
            status = f"stopped at t = {t:.6g} s: {exc}"
        except Exception as exc:  # anything else (e.g. a Pinocchio RuntimeError): keep the records
            status = f"stopped at t = {t:.6g} s: unexpected {type(exc).__name__}: {exc}"
        finally:
            if bar is not None:
                bar.close()
            self._run_kernel = self._rec_tuple = None  # the path tables and record views
        wall = time.perf_counter() - start
        m = k_done + 1
        arrays = {key: val[:m] for key, val in rec.items()}
        extra: dict = {
            "events": c.events,
            "n_stick_tests": c.n_stick_tests,
            "n_substeps": c.n_substeps,
            "n_stick_to_slip_events": c.n_slip_events,
            "n_friction_region_events": c.n_region_events,
        }
        if self.drive is not None and hasattr(self.drive, "n_damped"):
            extra["n_damped"] = int(self.drive.n_damped)
        return RunResult(
            arrays, status, max(m - 1, 0), c.n_events, c.n_reg, wall, dt, t_end, extra
        )

    def _init_law_states(self, y, x0: InitialState) -> None:
        """Start values of the law states: x0.law_states, else each law's initial_state."""
        given = tuple(x0.law_states) if x0.law_states is not None else (None, None)
        if any(sl is not None for sl in self._zsl):
            s = self._slips(y)
        for i, sl in enumerate(self._zsl):
            if sl is None:
                continue
            law = self._laws[i]
            if i < len(given) and given[i] is not None:
                z = np.asarray(given[i], dtype=float)
                if z.shape != (law.n_states,) or not np.all(np.isfinite(z)):
                    raise ParameterError(
                        f"InitialState.law_states[{i}] must be {law.n_states} finite numbers, got {z!r}"
                    )
            elif i == 0:
                z = law.initial_state(s[0], self.system.tip.mu, s[2])
            else:
                z = law.initial_state(s[1], self.system.ground.mu_at(y[self._sl[2]][1]), s[3])
            y[sl] = z

    # ------------------------------------------------------------------ one grid step
    def _grid_step(self, t, dt, y, stuck, modes, fbars, c: _Counters, t_next=None) -> np.ndarray:
        """Integrate [t_k, t_k + dt] from y; returns y(t_k+1). ``stuck`` is updated in place.
        ``t_next``: the next grid time (k + 1) dt (default t + dt).

        Each trial is one RK4 step of length h under the frozen Table-1 hypotheses (Eq. 26 per
        stage). A trial whose sliding twist is under-resolved is halved (down to dt/256); an
        accepted trial ends at the first of its hybrid events, each handled by its own method:
        a friction-band edge (:meth:`_on_band_edge`, Eq. 28), a slip-to-stick reversal
        (:meth:`_on_slip_to_stick`), a stiff slow slip that sticks (:meth:`_on_stiff_stop`),
        a stationary contact reaching its limit surface (:meth:`_advance`, stick to slip).
        After each accepted advance Table 1 runs again at the new state.
        """
        t_loc, h_left, h_try = t, dt, dt
        t_next = t + dt if t_next is None else t_next
        for _ in range(MAX_SUBSTEPS):
            if h_left <= EVENT_TOL:
                return y
            h = min(h_try, h_left, self._h_law)
            fine = h <= dt * MIN_SUBSTEP  # the finest sub-step: no more halving
            frozen = (modes, fbars, self.system.ground.mu_at(y[self._sl[2]][1]))
            s0 = self._slips(y)  # (before the stages: the first one reuses its terms)
            y1 = self._rk4(t_loc, y, h, tuple(stuck), frozen)
            s1 = self._slips(y1)
            bad = self._under_resolved(modes, s0, s1)
            if not fine and self._law_unresolved(y, y1, h, frozen):
                h_try = 0.5 * h  # a law state's relaxation rate changed too fast (ETD-RK4)
                c.n_substeps += 1
                continue
            event = None
            if not bad or fine:
                event = self._find_event(t_loc, y, h, stuck, modes, frozen, s0, s1)
            if (bad or (event is not None and self._turned(event, s0))) and not fine:
                h_try = 0.5 * h  # resolve the slip before accepting or locating
                c.n_substeps += 1
                continue
            region = self._region_crossing(
                t_loc, y, y1, h, stuck, frozen, event[0] if event else h
            )
            held = [stuck[i] and modes[i] == STATIONARY for i in (0, 1)]
            which: list[int] = []
            if region is not None:
                tau, y_new, loss = self._on_band_edge(region, held, c)
            elif event is not None:
                tau, y_new, which, loss = self._on_slip_to_stick(t_loc, event, c)
            else:
                if bad and self._on_stiff_stop(t_loc, y, stuck, bad, c):
                    _, modes, fbars, _ = self._start_hypotheses(t_loc, y, stuck, c, count=False)
                    h_try = dt  # the stiff slip is gone: back to full steps
                    continue
                t1 = t_next if h_left - h <= EVENT_TOL else t_loc + h
                tau, y_new, loss = self._advance(
                    t_loc, y, y1, h, stuck, modes, frozen, held, t1, c
                )
            # every accepted advance: incipient contacts now slide; reversals stick
            for i in (0, 1):
                if modes[i] == INCIPIENT:
                    stuck[i] = False
            for i in which:
                stuck[i] = True
            if which:
                loss = self._project(y_new, stuck)
            y = y_new
            c.impulse_loss += loss
            t_loc += tau
            h_left -= tau
            if h_left > EVENT_TOL:
                _, modes, fbars, _ = self._start_hypotheses(t_loc, y, stuck, c)
        raise _Stop(
            f"stopped at t = {t:.6g} s: more than {MAX_SUBSTEPS} sub-steps "
            "or events in one step (chattering contact)"
        )

    # ------------------------------------------------------------------ compiled steps
    def _run_kernel_for(self, n_steps: int):
        """What :meth:`_compiled_run` needs for this run, or None: the paper controller's
        compiled stages (System.paper_rk4_kernel) with its own step start and end (which keeps
        its output: the step end's rates start the next step), the ellipsoid's compiled load
        ratio at both contacts, and no internal law states."""
        from .control.controller import SlipController

        drive, sys = self.drive, self.system
        if self._fast_rk4 is None or not isinstance(drive, SlipController):
            return None
        kind = type(drive)
        if (
            kind.step_start is not SlipController.step_start
            or kind.step_end is not SlipController.step_end
            or kind.compiled_command is not SlipController.compiled_command
            or not getattr(drive, "step_start_keeps_output", False)
        ):
            return None  # a subclass with its own memory: the Python loop calls it
        if not all(getattr(c.law, "compiled_rows", False) for c in (sys.tip, sys.ground)):
            return None
        cmd = self._compiled_command(0.0, sys.finger)
        if cmd is None:
            return None
        n = self.n
        kept_buf = np.empty_like(sys.finger._buf)
        par = drive.path.compiled_parameters()
        return {
            "cmds": tuple(cmd.copy() for _ in range(4)),
            "path_par": _EMPTY if par is None else np.ascontiguousarray(par, dtype=float),
            # without a compiled path: its tables, made on first use (_path_tables)
            "paths": None if par is None else (np.zeros((0, 6)),) * 3,
            "n_steps": n_steps,
            "state": np.zeros(_RUN_SIZE),
            "kept": (np.empty(n + 15), np.empty(_kernels.CTL_TAU0 + 5 * n), np.empty(3),
                     np.empty(n), kept_buf, np.empty(2)),
            "checks": (self._check_lim, self._effort, bool(self.stop_on_torque_limit)),
            "rec": self._rec_tuple,
        }

    def _path_tables(self, dt: float):
        """The path's rows [X, X', X''] at t_k (k = 0 ... n_steps), t_k + dt/2 and t_k + dt
        (k < n_steps), with the same floats the stages' times take (t_k = k dt)."""
        rk = self._run_kernel
        if rk["paths"] is None:
            t = np.arange(rk["n_steps"] + 1) * dt
            path = self.drive.path
            rk["paths"] = (
                path.evaluate_many(t),
                path.evaluate_many(t[:-1] + 0.5 * dt),
                path.evaluate_many(t[:-1] + dt),
            )
        return rk["paths"]

    def _compiled_run(self, k, n_steps, dt, y, stuck, modes, fbars, sol, c: _Counters):
        """Take the grid steps from t_k that have no hybrid event in one compiled call
        (System.paper_run). Returns (j, y(t_j)): grid points up to j - 1 are recorded, and
        grid point j's solution is kept for the step loop's next solve (_eval's cache);
        j = k where the first step needs the general loop (:meth:`_grid_step`), and
        j = n_steps + 1 where the run is done.

        The same arithmetic as the step loop (compiled stages, slip tests, projection, the
        step end's frozen solve kept as the next grid solve, the checks' screen, the record,
        the controller's step start and end) for the steps the loop would take as accepted
        trials (halved where a sliding twist is unresolved) with no event: frozen hypotheses
        with no incipient contact and not both contacts stationary, no internal law states.
        Anything else hands the grid step back to the loop, from t_j.
        """
        if INCIPIENT in modes or (modes[0] == STATIONARY and modes[1] == STATIONARY):
            return k, y
        if self._h_law < dt:
            return k, y
        sys, drive, rk = self.system, self.drive, self._run_kernel
        t = k * dt
        frozen = (modes, fbars, sys.ground.mu_at(y[self._sl[2]][1]))
        k1 = self._reused_k1(t, y, frozen)
        state = rk["state"]
        state[_RUN_PHI] = drive.Phi
        state[_RUN_LOSS] = c.impulse_loss
        state[_RUN_FPREV : _RUN_FPREV + 4] = sol.F_c
        state[_RUN_SUBSTEPS] = 0.0
        held = (stuck[0] and modes[0] == STATIONARY, stuck[1] and modes[1] == STATIONARY)
        y_run = y.copy()
        j = sys.paper_run(
            self._fast_rk4, k, n_steps, dt, y_run, k1, self._terms_current(y), frozen,
            rk["cmds"], rk["path_par"], self._path_tables(dt), state, sol.s_c, sol.lam_c, held,
            self._edges,
            rk["checks"], rk["kept"], rk["rec"],
        )
        if j is None:
            return k, y
        self._terms_key = None  # the finger's terms are those of some stage
        drive.Phi = float(state[_RUN_PHI])
        if j == k:
            return k, y
        drive.F_prev = state[_RUN_FPREV : _RUN_FPREV + 4].copy()
        c.impulse_loss = float(state[_RUN_LOSS])
        c.n_substeps += int(state[_RUN_SUBSTEPS])
        if j <= n_steps:  # grid point j's solution, for _eval
            kx, kctl, kdd, ktau, kbuf, kxd = rk["kept"]
            terms = sys.finger.terms_in(kbuf.copy(), float(kdd[0]), float(kdd[1]))
            sol_j, ctl = sys._paper_solution(y_run, modes, frozen[2], kx, kctl, kdd, ktau, terms)
            out_j = self._drive_output(ctl, kxd.copy())
            self._keep_end_solve(j * dt, y_run, stuck, frozen, sol_j, modes, out_j)
        return j, y_run

    def _start_hypotheses(self, t, y, stuck, c: _Counters, count: bool = True):
        """Table 1 at a state inside a grid step; its rates start the next trial."""
        sol, modes, fbars, out = self._eval(t, y, stuck)
        self._remember_start(t, y, sol, modes, fbars)
        if count:
            c.n_reg += sol.regularised
        return sol, modes, fbars, out

    def _on_band_edge(self, region, held, c: _Counters):
        """Friction bands (Eq. 28): advance to just past the located edge; mu changes there."""
        tau, y_new = region
        c.n_region_events += 1
        return tau, y_new, self._project(y_new, held)

    def _on_slip_to_stick(self, t, event, c: _Counters):
        """Slip to stick: advance to the located reversal; the contacts in it stick there."""
        tau, y_new, which = event
        c.n_events += 1
        c.events.append((t + tau, tuple(which)))
        return tau, y_new, which, 0.0

    def _on_stiff_stop(self, t, y, stuck, bad, c: _Counters) -> bool:
        """Stiff slow slip at the finest sub-step: stick the contacts whose stationary
        hypothesis holds (B < 1, Table 1) with their slip zeroed by the plastic impulse."""
        stuck_now = self._stick_test(t, y, stuck, bad)
        if not stuck_now:
            return False
        c.n_stick_tests += 1
        c.events.append((t, tuple(stuck_now)))
        for i in stuck_now:
            stuck[i] = True
        c.impulse_loss += self._project(y, stuck)
        return True

    def _advance(self, t, y, y1, h, stuck, modes, frozen, held, t1, c: _Counters):
        """No reversal or band edge in the trial: accept it, unless a stationary contact's load
        ratio B crosses 1 inside (stick to slip: advance to the located crossing instead).
        ``t1``: the trial's end time (:meth:`_stick_to_slip`)."""
        # contacts held stationary over the step keep exactly zero slip
        loss = self._project(y1, held)
        crossing = self._stick_to_slip(t, y, y1, h, stuck, modes, frozen, held, t1)
        if crossing is not None:
            c.n_slip_events += 1
            return crossing
        # (h_try stays small for the rest of this grid step after a halving: growing it back
        # costs accuracy, see the energy-balance test)
        return h, y1, loss

    def _record(self, rec, k, t, y, sol, out, impulse_loss) -> None:
        """Write grid point k of the result contract (softslip.results); with a finger in one
        compiled call (softslip._kernels.record_row, as the compiled step loop records)."""
        n = self.n
        if n:
            terms = sol.terms
            _kernels.record_row(
                k, t, y, sol.F_c, sol.F_g, sol.tau, sol.s_c, sol.lam_c, sol.B_c, sol.B_g,
                int(sol.state_c), int(sol.state_g), sol.d, sol.d_dot, impulse_loss,
                out.x_des, out.N_des, out.a, sol.qdd, terms.J_t, terms.Jt_dot_v, terms.p_tip,
                self._rec_tuple,
            )
            if not self._hyb[0]:  # a law with internal state records its own observed state
                rec["state_c"][k] = int(
                    self._laws[0].observed_state(sol.s_c, sol.lam_c, sol.state_c)
                )
        else:
            s_qo, s_vo, s_e = self._sl[2:]
            rec["t"][k] = t
            rec["q_o"][k] = y[s_qo]
            rec["v_o"][k] = y[s_vo]
            rec["F_g"][k] = sol.F_g
            rec["B_g"][k] = sol.B_g
            rec["state_g"][k] = int(sol.state_g)
            rec["energy"][k, :4] = y[s_e]
            rec["energy"][k, 4] = impulse_loss
            rec["state_c"][k] = int(ContactState.STATIONARY)
        if not self._hyb[1]:
            rec["state_g"][k] = int(self._laws[1].observed_state(sol.s_g, sol.lam_g, sol.state_g))
        for name, sl in zip(("z_c", "z_g"), self._zsl):
            if sl is not None:
                rec[name][k] = y[sl]

    def _under_resolved(self, modes, s0, s1) -> list[int]:
        """Sliding contacts whose twist the trial step did not resolve.

        A slowly sliding contact is stiff: the friction direction has a gain mu N / |s'|, so its
        time constant m_eff |s'| / (mu N) falls below any fixed step as |s'| -> 0, and explicit
        stages make the direction swing. The trial step is taken as unresolved when the sliding
        twist (continued through a reversal, see system._continued) turns by more than
        acos(0.9) ~ 26 degrees, or changes by more than its own size, in the lambda metric.
        """
        bad = []
        for i in (0, 1):
            if modes[i] != SLIPPAGE or s0[i] is None or not self._hyb[i]:
                continue
            if _kernels.slip_unresolved(s0[i], s1[i], s0[2 + i]):
                bad.append(i)
        return bad

    def _stick_test(self, t, y, stuck, bad) -> list[int]:
        """Contacts of ``bad`` that are stationary (Table 1, B < 1) once their slip is zeroed."""
        out = []
        for i in bad:
            trial = list(stuck)
            trial[i] = True
            for j in out:
                trial[j] = True
            y_t = y.copy()
            self._project(y_t, trial)
            _, modes_t, _, _ = self._eval(t, y_t, tuple(trial))
            if modes_t[i] == STATIONARY:
                out.append(i)
        return out

    def _region_crossing(self, t, y0, y1, h, stuck, frozen, before):
        """The object's y crossing an edge of an Eq. 28 friction band inside (0, before].

        Returns (tau, y(tau)) just past the edge (the new band's mu applies from there), or None.
        """
        ground = self.system.ground
        if not ground.regions:
            return None
        iy = self._sl[2].start + 1
        ya, yb = float(y0[iy]), float(y1[iy])
        if ground.mu_at(ya) == ground.mu_at(yb) and before >= h:
            return None
        edges = [e for r in ground.regions for e in (r.y_min, r.y_max)]
        crossed = [
            e for e in edges if min(ya, yb) < e <= max(ya, yb) or min(ya, yb) <= e < max(ya, yb)
        ]
        if not crossed or ground.mu_at(ya) == ground.mu_at(yb):
            return None
        b = min(crossed, key=lambda e: abs(e - ya))
        sgn = 1.0 if b > ya else -1.0

        def g(tau):
            yt = self._rk4(t, y0, tau, tuple(stuck), frozen)
            return sgn * (b - yt[iy]), yt

        if sgn * (b - ya) <= 0.0:
            return None
        tau, y_t = _illinois(g, h, sgn * (b - ya))
        if tau > before:
            return None  # a stick event comes first
        if ground.mu_at(y_t[iy]) == ground.mu_at(ya):
            y_t = y_t.copy()
            y_t[iy] = b + sgn * 1e-15 * max(1.0, abs(b))  # land on the new side of the edge
        return tau, y_t

    def _turned(self, event, s0) -> bool:
        """Whether a located crossing is a turn of the twist rather than its stop.

        The event function <s'(0), s'(tau)>_lambda = 0 also vanishes when the twist turns by 90
        degrees; a true reversal leaves |s'(tau)| small. More than 0.1 |s'(0)| left means the
        step did not resolve the slip: it is halved.
        """
        tau, y_ev, which = event
        s_ev = self._slips(y_ev)
        for i in which:
            lam = s0[2 + i]
            if self._dot(s_ev[i], s_ev[i], lam) > 0.01 * self._dot(s0[i], s0[i], lam):
                return True
        return False

    def _find_event(self, t, y0, h, stuck, modes, frozen, s0, s1):
        """Earliest slip-to-stick event in (0, h]: (tau, y(tau), contacts) or None."""
        cands = []
        for i in (0, 1):
            if modes[i] != SLIPPAGE or s0[i] is None or not self._hyb[i]:
                continue
            if _kernels.slip_stops(s0[i], s1[i], s0[2 + i]):
                cands.append(i)
        if not cands:
            return None
        best = None
        for i in cands:
            a0 = s0[i]
            lam = s0[2 + i]

            def g(tau, a0=a0, lam=lam, i=i):
                yt = self._rk4(t, y0, tau, tuple(stuck), frozen)
                return self._dot(a0, self._slips(yt)[i], lam), yt

            hi, y_hi = _illinois(g, h, self._dot(a0, a0, lam))
            if best is None or hi < best[0] - EVENT_TOL:
                best = (hi, y_hi, [i])
            elif abs(hi - best[0]) <= EVENT_TOL:
                best[2].append(i)
        return best
