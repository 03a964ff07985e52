"""The coupled finger-object-ground system: Eq. 12 assembled as the linear system of Eq. 26.

Unknowns (Eq. 26): ``x = [q'' (n+1), q_s'' (3), q_o'' (3), F_c (4), F_g (4)]``; rows:

1. finger (n+1):   ``M q'' - (J^T + B K) F_c = B tau_0 - h``   (Eq. 12.1 with tau = tau_0 + K F_c)
2. object (4):     ``M_o q_o'' + B_c F_c - F_g = -h_o``         (Eq. 12.2)
3. contact (4):    ``J q'' - B q_s'' - G q_o'' = -J' q' + G' q_o'``  (Eq. 12.3)
4. tip law (3):    ``beta_s1 q_s'' + B_s F_c = 0``               (Eq. 12.4, Table 1)
5. ground law (3): ``beta_o1 q_o'' + B_o F_g = 0``               (Eq. 12.5, Table 1)

``tau = tau_0 + K F_c`` lets a drive be a torque source (K = 0), the paper's controller solved in
the same step as the plant (K = -J_c^T of the controller's model, Eq. 18), or a delayed-sensor
controller (K = 0, tau_0 uses the previous F_c).

Slip kinematics (model notes): ``G`` maps the object's rates to the velocity of its material point
at the contact centre c, ``G = B_c^T B`` (power-consistent default, so that the friction power is
``F_c . q_s'`` and friction never adds energy), or ``G = B`` (the paper's Eq. 11, which measures
sliding against the object's COM velocity; kept as the ``"paper"`` option).

The Table-1 procedure (:meth:`System.solve`): a contact with non-zero sliding velocity is in
slippage. A contact at zero velocity is first assumed stationary; if its load ratio B >= 1 it is
switched to incipient slip along its stationary wrench f_bar, and the other contact is re-tested.
When both fail in the same solve, the contact with the larger B switches first (ties: the tip).
With a same-step controller on an exact model both contacts stationary make Eq. 26 singular
(the finger is a perfect position source; F_c cancels from the finger rows, or nearly so, to
a relative 1e-9, when the model errs only in masses or in lengths that J does not see), or
badly conditioned (condition number above 1e12, when a length error leaves F_c in only some
finger rows). Then, and only then, the stationary rows are regularised as
``q_s'' + eps W^-1 F = 0`` (eps = 1e-9, W^-1 = diag(1, 1, 1/lambda^2), the compliance that is
isotropic in Eq. 4's scaled coordinates (v, lambda omega) <-> (f, m / lambda)): the limit of a very stiff tangential compliance, whose forces give the
direction f_bar and a B >> 1 that the procedure above resolves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _kernels
from ._linalg import solve as _solve
from .contact import Contact, ContactState
from .errors import ParameterError
from .planar_object import PlanarObject
from .robot.finger import Finger, FingerTerms

STATIONARY, INCIPIENT, SLIPPAGE = (
    ContactState.STATIONARY,
    ContactState.INCIPIENT,
    ContactState.SLIPPAGE,
)
_EYE3 = np.eye(3)
REG_EPS = 1e-9
DECOUPLED_TOL = 1e-9
COND_MAX = 1e12
SLIP_KINEMATICS = ("consistent", "paper")
INCIPIENT_RULES = ("paper", "max-dissipation")


def _continued(s: np.ndarray, s_ref: np.ndarray | None, lam: float) -> np.ndarray:
    """The sliding twist to feed the slippage law within one integration step.

    Within a step the slippage hypothesis is continued smoothly through a reversal: once the
    twist points against the step's reference twist s_ref (the twist at the step start), its
    sign is flipped, so the friction wrench keeps opposing the original motion. This makes the
    frozen-mode dynamics smooth across the zero crossing, so that RK4 and the event locator see
    the true crossing instead of a chattering friction direction. The located event then ends the
    slippage (softslip.simulator).
    """
    if s_ref is None:
        return s
    dot = s[0] * s_ref[0] + s[1] * s_ref[1] + lam * lam * s[2] * s_ref[2]
    if dot < 0.0:
        return -s
    if dot == 0.0 and not (s[0] or s[1] or s[2]):
        return s_ref
    return s


def _law_row(law, mode: ContactState, ref, s: np.ndarray, mu: float, lam: float, z=None):
    """Table 1's column for a contact's hypothesis (``ref``: f_bar, or the step's start twist).

    A law with internal state (``law.hybrid`` False, LAWS_CONTRACT item 3) always prescribes its
    wrench from its state ``z`` (FrictionLaw.state_row).
    """
    if not law.hybrid:
        return law.state_row(z, s, mu, lam)
    if mode == STATIONARY:
        return law.stationary()
    if mode == INCIPIENT:
        return law.incipient(ref, mu, lam)
    return law.slippage(_continued(s, ref, lam), mu, lam)


def _f64(a) -> np.ndarray:
    """a as a C-contiguous float64 array (one compiled specialisation of each kernel)."""
    return np.ascontiguousarray(a, dtype=np.float64)


def _table1_numbers(
    out: np.ndarray, law, mode: ContactState, ref, s, mu: float, lam: float, z=None
):
    """Table 1's column for a hypothesis as the numbers [beta_1, beta_21, beta_22 (3)] of Eq. 7
    that the compiled assembly takes (softslip._kernels.assemble_solve).

    A law with ``compiled_rows`` (the ellipsoid) has them computed by
    softslip._kernels.ellipsoid_row; any other law by its ``table1_numbers`` (a law's compiled
    fast path, FrictionLaw.table1_numbers) or else its own methods (_law_row). Where the fast
    paths give up (a zero twist or wrench), the law's method raises its own error.
    ``z``: the contact's internal law state (laws with ``hybrid`` False), else None.
    """
    if getattr(law, "compiled_rows", False):
        if _kernels.ellipsoid_row(int(mode), s if ref is None else ref, s, mu, lam, out):
            return
    else:
        numbers = getattr(law, "table1_numbers", None)  # a law's own (compiled) fast path
        if numbers is not None and numbers(out, mode, ref, s, mu, lam, z):
            return
    row = _law_row(law, mode, ref, s, mu, lam, z)
    beta_22 = row.beta_22
    out[0], out[1], out[2], out[3], out[4] = row.beta_1, row.beta_21, beta_22[0], beta_22[1], beta_22[2]


def _write_law_rows(A: np.ndarray, row, r0: int, i0: int, f0: int) -> None:
    """Eq. 7 in rows r0..r0+2: beta_1 X'' (columns i0..) + beta_21 F + beta_22 N (columns f0..)."""
    for k in range(3):
        A[r0 + k, i0 + k] = row.beta_1
        A[r0 + k, f0 + k] = row.beta_21
        A[r0 + k, f0 + 3] = row.beta_22[k]


@dataclass
class Solution:
    """Everything one solve of Eq. 26 gives at one state.

    Attributes:
        qdd: (n+1,) [q_r'', d''];  qsdd: (3,) sliding accelerations at the tip;
        qodd: (3,) object accelerations;  F_c: (4,) wrench on the finger [N, N m];
        F_g: (4,) wrench on the object from the ground;  tau: (n,) joint torques [N m];
        s_c: (3,) tip sliding twist [m/s, m/s, rad/s];  s_g: (3,) object sliding twist;
        lam_c, lam_g: lambda of each contact [m];  mu_c, mu_g: friction coefficients;
        B_c, B_g: load ratios of Table 1;  state_c, state_g: contact states;
        terms: the finger terms of this state;  d, d_dot: tip distance to the plane and rate.
        consistent: False when the Table-1 procedure ran out of iterations, so that the
            solution belongs to the hypotheses before the last switch, not to the returned ones.
    """

    qdd: np.ndarray
    qsdd: np.ndarray
    qodd: np.ndarray
    F_c: np.ndarray
    F_g: np.ndarray
    tau: np.ndarray
    s_c: np.ndarray
    s_g: np.ndarray
    lam_c: float
    lam_g: float
    mu_c: float
    mu_g: float
    B_c: float
    B_g: float
    state_c: ContactState
    state_g: ContactState
    d: float = 0.0
    d_dot: float = 0.0
    terms: FingerTerms | None = None
    regularised: bool = False
    consistent: bool = True


@dataclass
class System:
    """Finger (optional), object, ground: what a scenario builds and a simulator steps.

    Attributes:
        obj: the planar object.
        ground: the object/ground contact (lambda_g fixed, mu possibly a field).
        finger: the soft finger, or None for an object alone on the ground.
        tip: the tip/object contact (lambda from the tip's disc), None without a finger.
        slip_kinematics: "consistent" (default) or "paper" (Eq. 11).
        incipient_rule: "max-dissipation" (default: the incipient wrench opposes the slip
            acceleration it produces, see _max_dissipation) or "paper" (Table 1 column 3: along
            the stationary wrench f_bar; the paper's scenarios use it).
        push: a constant external wrench (F_x [N], F_y [N], M_z [N m]) on the object at its
            COM, in the world frame (e.g. a pre-sliding or break-away test); None: none.
    """

    obj: PlanarObject
    ground: Contact
    finger: Finger | None = None
    tip: Contact | None = None
    slip_kinematics: str = "consistent"
    incipient_rule: str = "max-dissipation"
    push: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.incipient_rule not in INCIPIENT_RULES:
            raise ParameterError(
                f"incipient_rule must be one of {INCIPIENT_RULES}, got {self.incipient_rule!r}"
            )
        if self.slip_kinematics not in SLIP_KINEMATICS:
            raise ParameterError(
                f"slip_kinematics must be one of {SLIP_KINEMATICS}, got {self.slip_kinematics!r}"
            )
        if (self.finger is None) != (self.tip is None):
            raise ParameterError("a finger needs a tip contact and a tip contact needs a finger")
        n = self.finger.n if self.finger is not None else -1
        self.n = n
        size = n + 15 if self.finger is not None else 7
        self._A = np.zeros((size, size))
        self._b = np.zeros(size)
        self.plane_z = self.obj.W
        self.n_solves = 0
        self._rows = np.zeros((2, 5))  # Table-1 rows [beta_1, beta_21, beta_22 (3)] per contact
        self._work = np.empty((size, size))
        self._x = np.empty(size)
        # per contact [mode, compiled rows, reference (3), no reference] (stage_rates)
        self._hyp = np.zeros((2, 6))
        self._hyp_of = None
        self._hyp_compiled = False
        self._lam_g = math.nan
        self._tau = np.empty(max(n, 0))
        self._init_pattern()

    # ------------------------------------------------------------------ kinematics
    def finger_terms(self, q_r: np.ndarray, v_r: np.ndarray) -> tuple[FingerTerms, float, float]:
        """Finger terms with d, d' taken from the contact constraint z_c = W (Eq. 12.3, row 4)."""
        finger = self.finger
        assert finger is not None
        t = finger.compute(q_r, v_r, plane_z=self.plane_z)
        return t, t.d, t.d_dot

    def G(self, q_o: np.ndarray, p_c: np.ndarray) -> np.ndarray:
        """(3, 3) map from q_o' to the object's twist at the contact centre."""
        g = _EYE3.copy()
        if self.slip_kinematics == "paper":
            return g
        g[0, 2] = q_o[1] - p_c[1]
        g[1, 2] = p_c[0] - q_o[0]
        return g

    def tip_slip(self, terms: FingerTerms, v_r: np.ndarray, q_o: np.ndarray, v_o: np.ndarray):
        """Sliding twist q_s' of the tip over the object (Eq. 11) [m/s, m/s, rad/s]."""
        return self.tip_kinematics(terms, v_r, q_o, v_o)[0]

    def _max_dissipation(self, run, split, modes, fbars, k, lam, mu, N, law):
        """Incipient-slip wrench that opposes the slip acceleration it produces (max dissipation).

        Table 1 puts an incipient contact's wrench on the limit surface along its stationary
        wrench f_bar. The maximum-dissipation rule takes the wrench f on the law's limit surface
        whose sliding acceleration ``s'' = a0 + G f`` has f as its friction wrench (Eq. 4's
        normality): the direction in which the contact then really slides, so the state does not
        chatter between incipient slip and slippage. a0 and G (the contact's mobility, the other
        contact held in its hypothesis) are measured here from four solves of Eq. 26 with
        prescribed wrenches; the law solves for f (FrictionLaw.max_dissipation_wrench; the
        ellipsoid's: a bisection, docs in softslip.contact.base). Falls back to f_bar if the law
        finds no f.
        """
        f_bar = np.asarray(fbars[k], dtype=float)
        mu_N = mu * N
        if not mu_N > 0.0:
            return f_bar
        scale = np.array([mu_N, mu_N, mu_N * lam])
        trial = list(fbars)

        def acc(f):
            trial[k] = f
            parts = split(run(tuple(modes), tuple(trial))[0])
            return np.array(parts[1] if k == 0 else parts[2], dtype=float)

        # incipient rows prescribe mu N f_bar / |f_bar|_lambda: probe along +-e1, e2, e3
        E = np.eye(3)
        probes = [acc(scale[i] * E[i]) for i in range(3)]
        a_minus = acc(-scale[0] * E[0])
        a0 = 0.5 * (probes[0] + a_minus)
        G = np.empty((3, 3))
        G[:, 0] = (probes[0] - a_minus) / (2.0 * scale[0])
        G[:, 1] = (probes[1] - a0) / scale[1]
        G[:, 2] = (probes[2] - a0) / scale[2]
        f = law.max_dissipation_wrench(a0, G, mu, N, lam)
        return f_bar if f is None or not np.all(np.isfinite(f)) else f

    # ------------------------------------------------------------------ one solve
    def _init_pattern(self) -> None:
        """Write the constant entries of Eq. 26 once (identity blocks, M_o, the weight).

        Every solve then overwrites only the entries that depend on the state or on the contact
        hypotheses; no entry is written by one hypothesis and left stale by another (the Table-1
        rows always write the same three positions per row, and the regularisation writes the
        beta_21 positions), so the matrix equals a freshly zeroed assembly.
        """
        A, b, obj = self._A, self._b, self.obj
        A.fill(0.0)
        b.fill(0.0)
        if self.finger is None:
            A[:3, :3] = obj._M3
            A[:4, 3:7] = -np.eye(4)
            b[3] = -obj.weight
            if self.push is not None:
                b[:3] = self.push
            return
        n = self.n
        o = n + 1
        A[o : o + 3, n + 4 : n + 7] = obj._M3
        A[o, n + 7] = A[o + 1, n + 8] = A[o + 2, n + 9] = A[o + 3, n + 10] = 1.0
        A[o : o + 4, n + 11 : n + 15] = -np.eye(4)
        b[o + 3] = -obj.weight
        if self.push is not None:
            b[o : o + 3] = self.push
        A[n + 5 : n + 8, n + 1 : n + 4] = -np.eye(3)

    def _assemble_and_solve(
        self, q_r, v_r, q_o, v_o, tau0, K, modes, fbars, t_pack, mu_g=None, zs=(None, None)
    ):
        """Build Eq. 26 for given contact hypotheses and solve it (mu_g: frozen ground mu).

        Only the state-dependent entries are written (see _init_pattern). ``self.n_solves``
        counts the calls (softslip.bench reports solves per step).
        """
        self.n_solves += 1
        gnd = self.ground
        law_g = gnd.law.at_pose(q_o)  # the footprint turns with the object
        lam_g = gnd.lam if gnd.lam is not None else float(gnd.lam_of())
        if mu_g is None:
            mu_g = gnd.mu_at(q_o[1])
        A, b = self._A, self._b
        mode_c, mode_g = modes
        fbar_c, fbar_g = fbars
        if self.finger is None:
            # object alone: unknowns [q_o'' (3), F_g (4)]; rows object (4), ground law (3)
            row = _law_row(law_g, mode_g, fbar_g, v_o, mu_g, lam_g, zs[1])
            _write_law_rows(A, row, r0=4, i0=0, f0=3)
            x = _solve(A, b)
            return x, None, lam_g, mu_g, False

        terms, d, d_dot, s_c, Gm, lam_c, mu_c = t_pack
        # 4. tip law (Eq. 12.4), 5. ground law (Eq. 12.5): Table 1's rows as numbers (Eq. 7)
        rows = self._rows
        _table1_numbers(rows[0], self.tip.law, mode_c, fbar_c, s_c, mu_c, lam_c, zs[0])
        _table1_numbers(rows[1], law_g, mode_g, fbar_g, v_o, mu_g, lam_g, zs[1])
        # rows 1-3 (Eq. 12.1-12.3) and the solve: softslip._kernels.assemble_solve
        x = np.empty(A.shape[0])
        code = _kernels.assemble_solve(
            A, b, terms.M, terms.h, terms.J, terms.Jdot_v, terms.J_t, v_r, q_o, v_o, terms.p_tip,
            Gm, _f64(tau0), _f64(K), rows, int(mode_c), int(mode_g), lam_c, lam_g,
            self.slip_kinematics == "consistent", x, self._work,
        )
        if code == _kernels.NEEDS_COND:
            # two stationary contacts, coupled: regularise only if badly conditioned
            singular = bool(np.linalg.cond(A) > COND_MAX)
            code = _kernels.finish_solve(A, b, x, self._work, lam_c, lam_g, singular)
        if code == _kernels.FAILED:
            x = _solve(A, b)  # numpy's LAPACK path decides (and raises its own error)
        return x, terms, lam_g, mu_g, code == _kernels.SOLVED_REGULARISED

    def stage_rates(self, y: np.ndarray, terms: FingerTerms, kin, tau0, K, frozen, command=None):
        """dy/dt of the simulator's state y under frozen hypotheses, compiled end to end.

        The same equations as :meth:`solve` with ``frozen`` followed by the simulator's rates
        (softslip._kernels.stage_rates: Table-1 rows, Eq. 26, its solve, dy/dt), without the
        Solution: the RK4 stages need only the rates. ``kin``, ``tau0``, ``K``: the tip
        kinematics and the drive's output at this state; or ``command``: the paper controller's
        command vector (SlipController.compiled_command), and then the tip kinematics and the
        controller are compiled too (softslip._kernels.paper_stage_rates). Returns None where
        the compiled path gives up (a law, the elimination or the controller must report or
        decide); the caller then takes the uncompiled path, which does.

        A law without compiled rows gives its Table-1 numbers at every stage (_table1_numbers;
        with ``command``, after the tip kinematics). A law with internal states
        (FrictionLaw.n_states) has them in y after the energy integrals, tip first (as
        softslip.simulator lays them out): its row comes from its state, and their rates from
        FrictionLaw.rate.
        """
        n = self.n
        m = 2 * n + 10  # [q_r, q_r', q_o, q_o', 4 energies], then the law states (tip first)
        nz_c, nz_g = self.tip.law.n_states, self.ground.law.n_states
        if y.shape[0] != m + nz_c + nz_g:
            return None  # a state laid out otherwise: Python path
        z_c = y[m : m + nz_c] if nz_c else None
        z_g = y[m + nz_c :] if nz_g else None
        self.n_solves += 1
        if command is None:
            s_c, Gm, lam_c = kin
        else:
            lam_c = self.tip.lam_of(terms.d) if self.tip.lam is None else self.tip.lam
        if frozen is not self._hyp_of:
            self._set_hypotheses(frozen)
        hyp, rows, gnd = self._hyp, self._rows, self.ground
        mu_c, lam_g = self.tip.mu, self._lam_g
        mu_g = frozen[2] if len(frozen) > 2 else gnd.mu_at(y[2 * n + 1])
        v_o = y[2 * n + 3 : 2 * n + 6]
        if not self._hyp_compiled:
            # a law without compiled rows: its Table-1 numbers at this state
            (mode_c, mode_g), (fbar_c, fbar_g) = frozen[0], frozen[1]
            if not hyp[0, 1]:
                if command is not None:  # the law's row needs the tip's twist first
                    s_c = self.tip_kinematics(terms, y[n : 2 * n], y[2 * n : 2 * n + 3], v_o)[0]
                _table1_numbers(rows[0], self.tip.law, mode_c, fbar_c, s_c, mu_c, lam_c, z_c)
            if not hyp[1, 1]:
                law_g = gnd.law.at_pose(y[2 * n : 2 * n + 3])  # the footprint turns with the object
                _table1_numbers(rows[1], law_g, mode_g, fbar_g, v_o, mu_g, lam_g, z_g)
        yd = np.empty_like(y)
        consistent = self.slip_kinematics == "consistent"
        C_eq = self.finger.tip.C_eq
        if command is None:
            code = _kernels.stage_rates(
                self._A, self._b, self._x, self._work, terms.M, terms.h, terms.J, terms.Jdot_v,
                terms.J_t, terms.p_tip, y, Gm, s_c, _f64(tau0), _f64(K), hyp, rows, mu_c, lam_c,
                mu_g, lam_g, consistent, C_eq, terms.d_dot, self._tau, yd,
            )
        else:
            code = _kernels.paper_stage_rates(
                self._A, self._b, self._x, self._work, terms.M, terms.h, terms.J, terms.Jdot_v,
                terms.J_t, terms.Jt_dot_v, terms.p_tip, y, command, hyp, rows, mu_c, lam_c, mu_g,
                lam_g, consistent, C_eq, terms.d_dot, self.plane_z, self._tau, yd,
            )
        if code:
            self.n_solves -= 1  # the caller's solve counts it
            return None
        # the law states' rates (FrictionLaw.rate), as softslip.simulator lays them out
        if nz_c:
            yd[m : m + nz_c] = self.tip.law.rate(z_c, s_c, mu_c, lam_c)
        if nz_g:
            yd[m + nz_c :] = gnd.law.rate(z_g, v_o, mu_g, lam_g)
        return yd

    def paper_rk4_kernel(self):
        """The compiled paper-controller kernels prepared for this system, or None.

        Prepared once per run (softslip.simulator) for :meth:`paper_rk4` (a whole RK4 trial
        step in one call, softslip._native_kernels.paper_rk4) and :meth:`paper_solve` (a
        frozen-hypotheses solve, softslip._native_kernels.paper_stage): for a plant whose
        Pinocchio pass is native (softslip.robot.native), whose laws have no internal state,
        and whose tip lambda_c is fixed or SoftTip.lambda_c (Eq. 13). Otherwise the step takes
        :meth:`stage_rates` per stage and :meth:`solve`, which compute the same numbers.
        """
        from .tip import SoftTip

        finger, tip = self.finger, self.tip
        if finger is None or self.ground.law.n_states or tip.law.n_states:
            return None
        native = finger._native if finger._native_tried else finger._native_pass()
        if native is None:
            return None
        from . import _native_kernels as nk

        lam_of = tip.lam_of
        vec = np.full(nk.TIP_SIZE, math.nan)  # the tip's constants (nk.TIP_*)
        if tip.lam is None:
            if getattr(lam_of, "__func__", None) is not SoftTip.lambda_c:
                return None  # a user's lambda_c(d): Python stages
            owner = lam_of.__self__  # the SoftTip whose Eq. 13 this is
            vec[nk.TIP_LAM_RATIO], vec[nk.TIP_LAM_R] = owner._lambda_ratio, owner.R
        else:
            vec[nk.TIP_LAM] = tip.lam
        ft = finger.tip
        vec[nk.TIP_C_EQ], vec[nk.TIP_R] = ft.C_eq, ft.R
        vec[nk.TIP_LOG_C], vec[nk.TIP_INV_GAMMA] = ft._log_c, ft._inv_gamma

        n = self.n
        work = tuple(np.empty(2 * n + 10) for _ in range(6))  # k1-k4, stage state, y1
        work += (np.empty(3), np.empty(_kernels.CTL_TAU0 + 5 * n))  # [d, d', lambda_c], ctl
        return nk, native[1], finger._scratch, vec, work

    def paper_rk4(self, prepared, y, k1, h, frozen, cmd_start, cmd_mid, cmd_end, current=False):
        """y(t + h) of one RK4 step under frozen hypotheses and the paper controller, compiled
        (:meth:`paper_rk4_kernel`), or None where a stage must take the Python path.

        ``k1``: the first stage's rates, or None (then the kernel computes them);
        ``cmd_start``, ``cmd_mid``, ``cmd_end``: the controller's command vectors at t, t + h/2
        and t + h (SlipController.compiled_command; ``cmd_start`` is read only without k1).
        ``current``: the finger's shared terms are those of y (no pass for the first stage).
        Counts the Pinocchio passes (Finger.n_compute) and solves it did.
        """
        kern, handle, sc, vec, (k1_buf, k2, k3, k4, ys, y1, dd, _) = prepared
        if not self._frozen_compiled(y, k2, frozen):
            return None
        finger = self.finger
        if current:
            dd[0], dd[1] = finger._terms.d, finger._terms.d_dot
        code, passes, solved = kern.paper_rk4(
            handle, finger._buf, *sc, y, k1_buf if k1 is None else k1, k1 is None, not current,
            h, cmd_start,
            cmd_mid, cmd_end, self._hyp, self._rows, self._A,
            self._b, self._x, self._work, vec, self.tip.mu, frozen[2], self._lam_g,
            self.slip_kinematics == "consistent", self.plane_z, self._tau, k2, k3, k4, ys, y1,
            dd,
        )
        self._passed(passes, dd)
        self.n_solves += solved
        return None if code else y1.copy()

    def _frozen_compiled(self, y, like, frozen) -> bool:
        """Whether the compiled paper stages apply to this state and these frozen hypotheses."""
        if y.shape[0] != like.shape[0] or len(frozen) < 3:
            return False
        if frozen is not self._hyp_of:
            self._set_hypotheses(frozen)
        return self._hyp_compiled

    def _passed(self, passes: int, dd: np.ndarray) -> None:
        """After compiled Pinocchio passes: the finger's shared terms hold the last pass's
        arrays; give them its d, d' and count the passes (Finger.n_compute)."""
        if passes:
            t = self.finger._terms
            t.d, t.d_dot = float(dd[0]), float(dd[1])
            self.finger.n_compute += passes

    def paper_solve(self, prepared, y, frozen, cmd, current=False):
        """:meth:`solve` with ``frozen`` at y under the paper controller, compiled
        (softslip._native_kernels.paper_stage; the same kernels as the Python path), or None
        where the Python path must solve (two stationary contacts: their conditioning test and
        regularisation; a stage code). ``cmd``: the controller's command vector at t;
        ``current``: the finger's shared terms are those of y (no Pinocchio pass).

        Returns (solution, controller ctl vector: softslip._kernels.CTL_*), the solution's
        terms being the finger's shared terms of y (Finger.compute's contract).
        """
        modes = frozen[0]
        if modes[0] == STATIONARY and modes[1] == STATIONARY:
            return None
        kern, handle, sc, vec, (k1_buf, _, _, _, _, _, dd, ctl) = prepared
        if not self._frozen_compiled(y, k1_buf, frozen):
            return None
        finger = self.finger
        mu_c, mu_g, lam_g = self.tip.mu, frozen[2], self._lam_g
        if current:
            dd[0], dd[1] = finger._terms.d, finger._terms.d_dot
        code = kern.paper_stage(
            handle, finger._buf, *sc, y, cmd, self._hyp, self._rows, self._A, self._b, self._x,
            self._work, vec, mu_c, mu_g, lam_g, self.slip_kinematics == "consistent",
            self.plane_z, self._tau, k1_buf, ctl, dd, not current,
        )
        self._passed(0 if current else 1, dd)
        if code:
            return None
        self.n_solves += 1
        return self._paper_solution(y, modes, frozen[2], self._x, ctl, dd, self._tau, finger._terms)

    def paper_run(self, prepared, k0, n_steps, dt, y, k1, current, frozen, cmds, path_par,
                  paths, state, s_c0, lam_c0, held, edges, checks, kept, rec):
        """Grid steps without hybrid events under the paper controller from grid point k0, in
        one compiled call (softslip._native_kernels.paper_run, which documents the arguments),
        or None where the compiled stages do not apply to these hypotheses. Returns j, the
        first grid point left to the caller; y then holds y(t_j). Counts the passes and
        solves (Finger.n_compute, n_solves)."""
        kern, handle, sc, vec, work = prepared
        if not self._frozen_compiled(y, work[1], frozen):
            return None
        finger = self.finger
        dd = work[6]
        if current:
            dd[0], dd[1] = finger._terms.d, finger._terms.d_dot
        j, passes, solved = kern.paper_run(
            k0, n_steps, dt, y, work[0] if k1 is None else k1, k1 is None, current,
            (handle, finger._buf, *sc),
            (self._hyp, self._rows, self._A, self._b, self._x, self._work, self._tau),
            (vec, self.tip.mu, frozen[2], self._lam_g, self.slip_kinematics == "consistent",
             self.plane_z),
            work, cmds, path_par, paths, state, s_c0, lam_c0, bool(held[0]), bool(held[1]),
            self.obj._M3, edges, checks, kept, rec,
        )
        self._passed(passes, dd)
        self.n_solves += solved
        self._hyp_of = None  # the kernel moved the sliding contacts' references
        return j

    def _paper_solution(self, y, modes, mu_g, x, ctl, dd, tau, terms) -> tuple[Solution, np.ndarray]:
        """(Solution, copy of ctl) of a compiled frozen solve at y: its x, the controller's ctl
        vector, dd = [d, d', lambda_c], the torque tau = tau0 + K F_c as the stage computed it,
        the ground's mu_g and the finger terms of y. Arrays are copies (s_g: a view of y)."""
        n = self.n
        mu_c, lam_g = self.tip.mu, self._lam_g
        x, ctl = x.copy(), ctl.copy()
        d, d_dot, lam_c = float(dd[0]), float(dd[1]), float(dd[2])
        q_o, v_o = y[2 * n : 2 * n + 3], y[2 * n + 3 : 2 * n + 6]
        Fc, Fg = x[n + 7 : n + 11], x[n + 11 : n + 15]
        sol = Solution(
            qdd=x[: n + 1],
            qsdd=x[n + 1 : n + 4],
            qodd=x[n + 4 : n + 7],
            F_c=Fc,
            F_g=Fg,
            tau=tau.copy(),
            s_c=ctl[_kernels.CTL_S : _kernels.CTL_S + 3],
            s_g=v_o,
            lam_c=lam_c,
            lam_g=lam_g,
            mu_c=mu_c,
            mu_g=mu_g,
            B_c=self.tip.law.load_ratio(Fc[:3], Fc[3], mu_c, lam_c),
            B_g=self.ground.law.at_pose(q_o).load_ratio(Fg[:3], Fg[3], mu_g, lam_g),
            state_c=modes[0],
            state_g=modes[1],
            d=d,
            d_dot=d_dot,
            terms=terms,
        )
        return sol, ctl

    def _set_hypotheses(self, frozen) -> None:
        """hyp = [mode, compiled rows, reference (3)] per contact for stage_rates (kept while the
        same frozen hypotheses are used: the stages and locator iterations of a trial step)."""
        (mode_c, mode_g), (fbar_c, fbar_g) = frozen[0], frozen[1]
        hyp = self._hyp
        gnd = self.ground
        self._lam_g = gnd.lam if gnd.lam is not None else float(gnd.lam_of())
        compiled_all = True
        for c, law, mode, ref in ((0, self.tip.law, mode_c, fbar_c), (1, gnd.law, mode_g, fbar_g)):
            compiled = bool(getattr(law, "compiled_rows", False))
            compiled_all = compiled_all and compiled
            hyp[c, 0] = int(mode)
            hyp[c, 1] = compiled
            # a slippage hypothesis without a reference twist continues its own twist
            hyp[c, 5] = ref is None
            if ref is not None:
                hyp[c, 2:5] = ref
        self._hyp_compiled = compiled_all
        self._hyp_of = frozen

    def tip_kinematics(self, terms: FingerTerms, v_r: np.ndarray, q_o: np.ndarray, v_o: np.ndarray):
        """(s_c, G, lambda_c): the tip's sliding twist (Eq. 11), the map G and lambda_c (Eq. 13).

        Computed once per state and passed on to :meth:`solve` (``kin``) and to the drive.
        """
        Gm = np.empty((3, 3))
        s_c = np.empty(3)
        _kernels.tip_kinematics(
            terms.J, terms.p_tip, v_r, q_o, v_o, self.slip_kinematics == "consistent", Gm, s_c
        )
        lam_c = self.tip.lam_of(terms.d) if self.tip.lam is None else self.tip.lam
        return s_c, Gm, lam_c

    def solve(
        self,
        q_r: np.ndarray | None,
        v_r: np.ndarray | None,
        q_o: np.ndarray,
        v_o: np.ndarray,
        tau0: np.ndarray | None,
        K: np.ndarray | None,
        stuck: tuple[bool, bool],
        frozen: tuple | None = None,
        terms: FingerTerms | None = None,
        kin: tuple | None = None,
        law_states: tuple = (None, None),
    ) -> tuple[Solution, tuple, tuple]:
        """Run the Table-1 procedure (or reuse frozen hypotheses) and solve Eq. 26.

        Args:
            stuck: (tip, ground): whether each contact is at zero sliding velocity.
            frozen: ((mode_c, mode_g), (fbar_c, fbar_g)[, mu_g]) to reuse within an integration
                step; mu_g, if given, holds the ground's friction coefficient over the step
                (a crossing of an Eq. 28 band edge is an event of the integrator).
            terms: the finger terms at (q_r, v_r) if already computed (see finger_terms).
            kin: (s_c, G, lambda_c) of these terms if already computed (see tip_kinematics).
            law_states: (tip, ground) internal states of laws with state (``hybrid`` False);
                None for a hybrid law.

        Returns:
            (solution, modes, fbars).
        """
        if self.finger is not None:
            if terms is None:
                terms = self.finger_terms(q_r, v_r)[0]
            d, d_dot = terms.d, terms.d_dot
            s_c, Gm, lam_c = kin if kin is not None else self.tip_kinematics(terms, v_r, q_o, v_o)
            mu_c = self.tip.mu
            t_pack = (terms, d, d_dot, s_c, Gm, lam_c, mu_c)
        else:
            t_pack = None
            d = d_dot = 0.0
            lam_c = mu_c = math.nan
            s_c = np.zeros(3)
        has_tip = self.finger is not None

        mu_frozen = frozen[2] if frozen is not None and len(frozen) > 2 else None

        def run(modes, fbars):
            return self._assemble_and_solve(
                q_r, v_r, q_o, v_o, tau0, K, modes, fbars, t_pack, mu_frozen, law_states
            )

        def split(x):
            n = self.n
            if has_tip:
                return (
                    x[: n + 1],
                    x[n + 1 : n + 4],
                    x[n + 4 : n + 7],
                    x[n + 7 : n + 11],
                    x[n + 11 : n + 15],
                )
            return None, None, x[0:3], None, x[3:7]

        lam_g = mu_g = 0.0
        consistent = True
        if frozen is not None:
            modes, fbars = frozen[0], frozen[1]
            x, _, lam_g, mu_g, reg = run(modes, fbars)
        else:
            # a contact is at zero velocity if flagged so, or if its twist is exactly zero
            zero_c = stuck[0] or not (s_c[0] or s_c[1] or s_c[2])
            zero_g = stuck[1] or not (v_o[0] or v_o[1] or v_o[2])
            modes = [STATIONARY if zero_c else SLIPPAGE, STATIONARY if zero_g else SLIPPAGE]
            if not has_tip:
                modes[0] = SLIPPAGE
            # a law with internal state always prescribes its wrench (no Table-1 switching)
            if has_tip and not self.tip.law.hybrid:
                modes[0] = SLIPPAGE
            if not self.ground.law.hybrid:
                modes[1] = SLIPPAGE
            fbars = [None, None]
            reg_any = False
            consistent = False
            for _ in range(3):
                x, _, lam_g, mu_g, reg = run(tuple(modes), tuple(fbars))
                reg_any = reg_any or reg
                _, _, _, Fc, Fg = split(x)
                ratios = {}
                if has_tip and modes[0] == STATIONARY:
                    ratios[0] = self.tip.law.load_ratio(Fc[:3], Fc[3], mu_c, lam_c)
                if modes[1] == STATIONARY:
                    ratios[1] = self.ground.law.at_pose(q_o).load_ratio(Fg[:3], Fg[3], mu_g, lam_g)
                failing = [k for k, B in ratios.items() if not B < 1.0]
                if not failing:
                    consistent = True
                    break
                k = max(failing, key=lambda i: (ratios[i], -i))
                modes[k] = INCIPIENT
                fbars[k] = (Fc if k == 0 else Fg)[:3].copy()
                if self.incipient_rule == "max-dissipation":
                    fbars[k] = self._max_dissipation(
                        run, split, modes, fbars, k, lam_c if k == 0 else lam_g,
                        mu_c if k == 0 else mu_g, (Fc if k == 0 else Fg)[3],
                        self.tip.law if k == 0 else self.ground.law.at_pose(q_o),
                    )
            reg = reg_any
            # a sliding contact keeps its start twist as the reference of the step (see _continued)
            if has_tip and modes[0] == SLIPPAGE:
                fbars[0] = s_c.copy()
            if modes[1] == SLIPPAGE:
                fbars[1] = np.array(v_o, dtype=float)
            modes, fbars = tuple(modes), tuple(fbars)
        qdd, qsdd, qodd, Fc, Fg = split(x)
        if has_tip:
            tau = np.empty(self.n)
            _kernels.torque(tau0, K, Fc, tau)  # tau0 + K F_c, as the compiled stages sum it
            B_c = self.tip.law.load_ratio(Fc[:3], Fc[3], mu_c, lam_c)
        else:
            tau = np.zeros(0)
            B_c = math.nan
            Fc = np.zeros(4)
        B_g = self.ground.law.at_pose(q_o).load_ratio(Fg[:3], Fg[3], mu_g, lam_g)
        sol = Solution(
            qdd=qdd,
            qsdd=qsdd,
            qodd=qodd,
            F_c=Fc,
            F_g=Fg,
            tau=tau,
            s_c=s_c,
            s_g=v_o,
            lam_c=lam_c,
            lam_g=lam_g,
            mu_c=mu_c,
            mu_g=mu_g,
            B_c=B_c,
            B_g=B_g,
            state_c=modes[0],
            state_g=modes[1],
            d=d,
            d_dot=d_dot,
            terms=t_pack[0] if t_pack else None,
            regularised=reg,
            consistent=consistent,
        )
        return sol, modes, fbars
