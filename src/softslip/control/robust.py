"""A robust slip controller: Eq. 21-23 with a disturbance observer and a normal force loop.

Why the paper's controller is not robust (docs/paper-reproduction.md, Scenario 3): Eq. 18 cancels
the measured contact wrench, so the normal force is set only through the tip *position*
(z_des = W + d_des, Eq. 24-25). With gamma = 0.02 the range 0.05 N ... 2.7 N is under a millimetre
of deformation, and the tip's damper turns an upward tip speed of only N_c / C_eq (0.17 mm/s at
N_ini = 0.05 N) into lift-off. In the first 60 plants of ``paper-s3 --set study.seed=1``, the
tip-force equivalent of the gravity-compensation error at the start pose is 0.087 N (median of
its magnitude) and up to 0.27 N, against N_ini = 0.05 N: most plants lift off in the first
millisecond.

This controller keeps the paper's structure (Eq. 18's feedback linearisation on the controller's
own nominal model, the tangential loop on the object, Eq. 21, the slip parameter, Eq. 22, and the
grip law N_des = N_ini + K_s Phi, Eq. 23) and adds two things::

    tau = M_n J_t^-1 (a - J_t' q_r') + h_n - J_c^T [f_x, f_y, M_c, N_c]_meas - tau_d_hat  (Eq. 18)
    a_T = X''_des + K_Tv (X'_des - X'_o) + K_Tp (X_des - X_o)                           (Eq. 21)
    a_N = K_Np (d_des - d) - K_Nv d' - K_Fp (N_ref - N_c) - I                          (Eq. 24 + PI)
    I_{k+1} = I_k + dt K_Fi (N_ref - N_c)_k
    N_ref = N_el(d_r) - C_eq d_r',   d_r'' = K_Np (d_des - d_r) - K_Nv d_r'   (reference model)

1. **A joint-space disturbance observer** (Ohnishi's DOB; Schrijver & van Dijk 2002 for rigid
   manipulators): at every grid step the torque the nominal model misses,
   ``tau_d = M_n q'' + h_n - J_c,n^T F_meas - tau`` (zero for an exact model), is measured from
   the joint accelerations, the applied torque and the measured wrench, low-pass filtered at
   ``dob_bandwidth`` and subtracted. The plant then behaves as the nominal model up to the
   observer's lag. It lumps gravity, inertia and Jacobian (link length) errors, so it is the
   "adaptive gravity compensation" of the issue without a parameter model. Start-up: the
   observer takes its first reading whole (t = 0, the finger at rest in the start state: the
   scenario's start state is a held pose), which is what stops the lift-off at t = 1 ms.
2. **Explicit force feedback with integral action in the normal direction** (hybrid
   position/force control, Raibert & Craig 1981: the normal direction force-controlled, the
   tangential ones position-controlled; integral force feedback, the most robust of the explicit
   force laws on stiff contacts in Volpe & Khosla 1993), in parallel with Eq. 24's position term
   (the parallel force/position scheme of Chiaverini & Sciavicco 1993). The force loop does not
   compare N_c with the step N_des directly: it compares it with N_ref, the force that the
   nominal closed loop of Eq. 24 would produce on the nominal tip (a reference model, the
   two-degree-of-freedom structure of model-following control). With an exact model N_c = N_ref
   and the force terms vanish, so the nominal behaviour is the paper's (the slip peak that sets
   Phi, and with it the grip margin, is the paper's); with model error the force loop and its
   integrator pull N_c back onto N_ref, which tends to N_des.

Why not simply high-gain force feedback or "feel" the contact (not cancelling N_c): N_c depends
on the tip's velocity through the damper C_eq, so a force loop of gain k moves a pole to about
k C_eq / m_eff (m_eff ~ 0.15 kg): beyond a few thousand 1/s, far above what a 1 kHz controller
can close and stiff for the simulator's RK4 at dt = 1 ms. Measured: such a loop (K_Fp = 10 N/N
on the force itself) blows up within 16 ms on paper-s1. Why not an admittance outer loop on
d_des alone: the inner loop is still a position source, and the first millisecond of a 10 % mass
error lifts the tip off before an outer loop acts. And a fast normal force loop without the
reference model (comparing with N_des) stops the first slip so early that Phi, and with it the
grip force, stays at a third of the paper's; the contact then fails again at t ~ 0.8 s, where
the path's load rises, and the Table-1 stick/slip resolution chatters (measured on paper-s1 and
on 12/12 perturbed plants). The reference model keeps the paper's grip margin.

Information used (what a real finger measures): joint angles, rates and accelerations (encoders;
the observer); the tip's deformation d, d' (the normal force through the nominal tip law, Eq. 14,
never late); the tangential wrench [f_x, f_y, M_c] from a fingertip sensor, read in the same step
or one grid step late (``reading``), optionally with Gaussian noise (:class:`WrenchNoise`, on all
four components); the object pose and twist (vision); the tip's sliding twist (tactile, for
delta_s). Model: the controller's own nominal finger and tip (``model``), never the plant's:
:meth:`output` reads nothing of ``terms`` but d and d' unless ``model`` *is* the plant.

Digital part: the integrator, the reference model (exact zero-order-hold discretisation), the
delayed reading and the noise sample are held over a grid step and updated in
:meth:`step_end`; the observer is updated in :meth:`step_start` from the grid solution of t_k
(so the torque recorded at t_k is the one before that update).

**The delayed reading: a one-step wrench predictor** (``reading = "delayed"``). The sensor's
tangential wrench of t_k is used over [t_k+1, t_k+2]. Why holding it alone is not enough
(measured on paper-s1-robust, dt = 1 ms): the same-step run cancels the tangential wrench
exactly (Eq. 18 solved with the plant), a held one lags it. Most of the time the lag is
harmless: when stuck, the wrench is the constraint force that drags the object and changes
smoothly, and the one-step-late loop it closes converges (gain about m_o / (m_o + m_eff) < 1).
At the end of a slip it is not. In slippage the wrench is Eq. 5,
``F_t = -mu N W s' / |s'|_lambda``, so near the stop it acts as a damper of coefficient
mu N / |s'|_lambda on the tip's own motion. That coefficient grows without bound as the slip
ends: about 160 N s/m at t = 0.24 s, so the time constant m_eff / (mu N / |s'|) is under the 1 ms
sample. The held reading cancels a force that has already changed, and the slip direction
reverses (f_y changes sign), N_c dips and the object leaves the path: max path deviation
5.35 mm against 1.12 mm same-step, max tracking error +28 %. Two checks showed it is a
sampling problem, not a delay problem. A zero-order hold with no delay (the wrench of t_k held
over [t_k, t_k+1]) does the same (+39 %). And the observer already turns the delay into a
plain hold: its residual contains J_c^T (F(t_k) - F_held). Filtering faster does not help
(dob_bandwidth 1000 and 5000 rad/s: +35 % and +39 %); slower loses the contact (200 rad/s:
lift-off at 3 ms).

The fix is a predictor in the Smith-predictor sense. The measurement supplies the value, and
the controller's own nominal contact model (:attr:`friction`: friction law, mu_c, lambda_c of
the nominal tip) supplies the change the hold hides:
``F_hat(t) = F_meas(t_k) + W(s'(t), N(t)) - W(s'(t_k), N(t_k))``. Here W is the law's slippage
wrench and s', N are what the controller already measures (the tactile slip twist and N_c from
the deformation, both never late). The increment is used only when the tip slides at both
instants (|s'|_lambda > :attr:`slip_tol`). A stationary tip's wrench is a constraint force the
law does not give: the held reading is kept there, and also across a stick/slip transition.
With an exact contact model the predictor gives the plant's wrench while the tip slides. A
wrong mu scales only the increment, not the value. Measured: the delayed run is then within
1.3 % of the same-step run on every metric. With mu in the predictor 20 % low / high:
path deviation +24 % / +15 %, tracking error -0.9 % / -1.0 %. With mu 50 % low: still ok,
path deviation +170 %, tracking error +3 %. The observer's residual uses the same estimate
that was applied at t_k (delay-consistent), so it measures only what the predictor misses.
``friction = None`` switches the predictor off (the held reading alone; tested as the
ablation).

References (also in docs/paper-reproduction.md):

* M. H. Raibert, J. J. Craig, "Hybrid position/force control of manipulators", ASME J. Dyn.
  Sys. Meas. Control 103(2):126-133, 1981.
* R. Volpe, P. Khosla, "A theoretical and experimental investigation of explicit force control
  strategies for manipulators", IEEE Trans. Automatic Control 38(11):1634-1650, 1993.
* S. Chiaverini, L. Sciavicco, "The parallel approach to force/position control of robotic
  manipulators", IEEE Trans. Robotics and Automation 9(4):361-373, 1993.
* K. Ohnishi, M. Shibata, T. Murakami, "Motion control for advanced mechatronics", IEEE/ASME
  Trans. Mechatronics 1(1):56-67, 1996 (the disturbance observer).
* E. Schrijver, J. van Dijk, "Disturbance observers for rigid mechanical systems: equivalence,
  stability, and design", ASME J. Dyn. Sys. Meas. Control 124(4):539-548, 2002.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..contact import Contact
from ..errors import ParameterError
from ..robot.finger import Finger
from .base import Drive, DriveOutput
from .controller import Gains, check_reading_and_N_ini
from .paths import Path


@dataclass
class ForceGains:
    """Gains of the normal force loop and of the disturbance observer.

    Attributes:
        K_Fp: proportional force feedback [m/s^2 per N] (= 1/kg).
        K_Fi: integral force feedback [m/s^3 per N].
        dob_bandwidth: bandwidth of the joint-space disturbance observer [rad/s]; 0 turns it off.
    """

    K_Fp: float = 1.0
    K_Fi: float = 20.0
    dob_bandwidth: float = 500.0

    def __post_init__(self) -> None:
        for name in ("K_Fp", "K_Fi", "dob_bandwidth"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ParameterError(
                    f"controller.{name} must be a finite number >= 0, got {value!r}"
                )


@dataclass
class WrenchNoise:
    """Gaussian noise on the measured contact wrench [f_x, f_y, M_c, N_c].

    Attributes:
        force_std: standard deviation of f_x, f_y and N_c [N].
        moment_std: standard deviation of M_c [N m].
        seed: seed of the generator (each run restarts it: runs are deterministic).

    One sample per grid step (a sensor sampled at the step dt and held).
    """

    force_std: float = 0.0
    moment_std: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("force_std", "moment_std"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ParameterError(
                    f"controller.noise_{name} must be a finite number >= 0, got {value!r}"
                )

    @property
    def active(self) -> bool:
        return self.force_std > 0 or self.moment_std > 0

    @property
    def std(self) -> np.ndarray:
        return np.array([self.force_std, self.force_std, self.moment_std, self.force_std])


def _task_inverse(J_t: np.ndarray, sigma_min: float, rho: float):
    """(J^-1 or damped pseudo-inverse, damped?) as in the paper controller (controller.py)."""
    U, sv, Vt = np.linalg.svd(J_t, full_matrices=False)
    if J_t.shape[1] == 3 and sv[-1] >= sigma_min:
        return None, False
    rho2 = rho**2 if sv[-1] < sigma_min else 0.0
    return (Vt.T * (sv / (sv * sv + rho2))) @ U.T, bool(rho2)


@dataclass
class RobustSlipController(Drive):
    """Eq. 18-24 with a disturbance observer and a PI normal-force loop (module docstring).

    Attributes:
        path: desired object path.
        N_ini: initial normal force N_c^ini [N].
        model: the controller's own (nominal) finger model. None: the plant's (bound at run time;
            only for a plant without model error).
        gains: Eq. 21-22 gains (K_Np, K_Nv: Eq. 24 and the reference model).
        force: normal force-loop and observer gains.
        reading: "same-step" or "delayed" (the wrench of the previous grid step).
        noise: Gaussian noise on the measured wrench.
        dt: sample period of the digital part (integrator, sensor) [s]: the simulator's step.
        sigma_min, rho, K_post, q_post: the J_t inverse, as in the paper controller.
        friction: the controller's nominal tip contact (friction law, mu_c, lambda_c), the model
            of the delayed reading's one-step predictor (module docstring); None: no predictor.
        slip_tol: sliding speed |s'|_lambda [m/s] under which the tip counts as stationary for
            the predictor (a stuck tip's twist is round-off, ~1e-17 m/s).
        normal_force: where N_c comes from: "deformation" (Eq. 14 on the measured d, d' with the
            nominal tip law, never late; the default) or "sensor" (the wrench sensor's N_c, one
            step late; only with reading = "delayed"). "sensor" is for a plant whose d is not a
            deformation, e.g. the MuJoCo twin's rigid-sphere stand-in (d from the measured
            force): Eq. 14 there would add a fictitious damper C_eq d' (docs/mujoco.md).
    """

    path: Path
    N_ini: float
    model: Finger | None = None
    gains: Gains = field(default_factory=Gains)
    force: ForceGains = field(default_factory=ForceGains)
    reading: str = "same-step"
    noise: WrenchNoise = field(default_factory=WrenchNoise)
    dt: float = 1e-3
    sigma_min: float = 1e-3
    rho: float = 1e-2
    K_post: float = 10.0
    q_post: np.ndarray | None = None
    friction: Contact | None = None
    slip_tol: float = 1e-6
    normal_force: str = "deformation"

    def __post_init__(self) -> None:
        check_reading_and_N_ini(self.reading, self.N_ini)
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ParameterError(f"controller dt must be a finite number > 0 s, got {self.dt!r}")
        if self.normal_force not in ("deformation", "sensor"):
            raise ParameterError(
                "controller normal_force must be 'deformation' or 'sensor', got "
                f"{self.normal_force!r}"
            )
        if self.normal_force == "sensor" and self.reading != "delayed":
            raise ParameterError(
                "controller normal_force = 'sensor' needs reading = 'delayed' (the same-step "
                "normal force is not known before the step's solve)"
            )
        if not (math.isfinite(self.slip_tol) and self.slip_tol >= 0):
            raise ParameterError(
                f"controller slip_tol must be a finite number >= 0 m/s, got {self.slip_tol!r}"
            )
        self.reset()

    def reset(self) -> None:
        self.Phi = 0.0
        self.I = 0.0
        self.F_prev = np.zeros(4)
        self._held = None  # (slip twist, N_c, d) when the held reading was sampled
        self.version = 0
        self.n_damped = 0
        self._rng = np.random.default_rng(self.noise.seed)
        self._noise = self._draw()
        self._plant: Finger | None = None
        self.tau_dist = np.zeros(self.model.n if self.model is not None else 0)
        self._dob_started = False
        self.n_dob_skipped = 0
        self._seen: deque = deque(maxlen=8)
        self._ref: np.ndarray | None = None
        g = self.gains
        A = np.array([[0.0, 1.0], [-g.K_Np, -g.K_Nv]])
        from scipy.linalg import expm  # here, not at the top: keeps `import softslip` light

        # ZOH: [Ad Bd; 0 1] = expm([[A, b], [0, 0]] dt), b = [0, K_Np]
        E = np.zeros((3, 3))
        E[:2, :2] = A
        E[1, 2] = g.K_Np
        Phi3 = expm(E * self.dt)
        self._Ad = Phi3[:2, :2]
        self._Bd = Phi3[:2, 2].copy()

    def _draw(self) -> np.ndarray:
        if not self.noise.active:
            return np.zeros(4)
        return self._rng.standard_normal(4) * self.noise.std

    def bind(self, plant: Finger) -> None:
        """Attach to the plant: only for the default model (None) and the posture target size."""
        self._plant = plant
        if self.model is None:
            self.model = plant
        if self.tau_dist.size != self.model.n:
            self.tau_dist = np.zeros(self.model.n)

    @staticmethod
    def delta_s(slip) -> float:
        """Eq. 23: delta_s = sqrt(x_s'^2 + y_s'^2 + lambda_c^2 theta_s'^2) [m/s]."""
        s, lam = slip
        return math.sqrt(s[0] ** 2 + s[1] ** 2 + (lam * s[2]) ** 2)

    def N_desired(self, slip) -> float:
        """Eq. 22: N_des = N_ini + K_s Phi [N], Phi the running maximum of delta_s."""
        return self.N_ini + self.gains.K_s * max(self.Phi, self.delta_s(slip))

    def output(self, t, q_r, v_r, q_o, v_o, terms, plane_z, slip) -> DriveOutput:
        g = self.gains
        fg = self.force
        model = self.model if self.model is not None else self._plant
        d, d_dot = terms.d, terms.d_dot  # the tip's measured deformation
        self._seen.append((t, q_r.copy(), v_r.copy(), d, d_dot))
        if model is self._plant:
            mt = terms
        else:  # the controller's own model at the measured joint state and tip deformation
            mt = model.compute(q_r, v_r, d, d_dot)
        if self.tau_dist.size != model.n:
            self.tau_dist = np.zeros(model.n)
        tip = model.tip
        x_des, xd_des, xdd_des = self.path.evaluate(t)
        N_des = self.N_desired(slip)
        if self._ref is None:  # the reference model starts at the measured start state
            self._ref = np.array([d, d_dot])
        N_ref = tip.N_el(self._ref[0]) - tip.C_eq * self._ref[1]
        # normal force from the deformation sensor and the nominal tip law (Eq. 14), never late
        N_meas = self._normal_force(d, d_dot)
        a = np.empty(3)
        a[:2] = xdd_des + g.K_Tv * (xd_des - v_o[:2]) + g.K_Tp * (x_des - q_o[:2])  # Eq. 21
        # parallel force/position control in the normal direction: Eq. 24 on the measured d,
        # plus PI action on the measured normal force (pushing down is a_z < 0)
        a[2] = (
            g.K_Np * (tip.d_of_N(N_des) - d)
            - g.K_Nv * d_dot
            - fg.K_Fp * (N_ref - N_meas)
            - self.I
        )
        n = model.n
        rhs = a - mt.Jt_dot_v
        J_t = mt.J_t
        J_pinv, damped = _task_inverse(J_t, self.sigma_min, self.rho)
        if J_pinv is None:
            qdd = np.linalg.solve(J_t, rhs)
        else:
            if damped:
                self.n_damped += 1
            qdd = J_pinv @ rhs
            if n > 3:
                q_post = self.q_post if self.q_post is not None else np.zeros(n)
                null = np.eye(n) - J_pinv @ J_t
                qdd += null @ (self.K_post * (q_post - q_r) - 2.0 * math.sqrt(self.K_post) * v_r)
        Jc_T = mt.J[:, :n].T
        # Eq. 18 on the nominal model: cancel the measured wrench (normal part from the
        # deformation), minus the disturbance observer's estimate of the model error
        tau0 = mt.M[:n, :n] @ qdd + mt.h[:n] - Jc_T[:, 3] * N_meas - self.tau_dist
        K = np.zeros((n, 4))
        if self.reading == "same-step":
            K[:, :3] = -Jc_T[:, :3]
            if self.noise.active:
                tau0 = tau0 - (Jc_T[:, :3] @ self._noise[:3])
            return DriveOutput(tau0, K, a, x_des, N_des)
        # delayed: the held sensor wrench plus the nominal friction law's change since it was
        # sampled, while the tip slides (the one-step predictor, module docstring)
        F_hat = self._wrench_estimate(slip[0], N_meas, d)
        tau0 = tau0 - (Jc_T[:, :3] @ (F_hat + self._noise[:3]))
        return DriveOutput(tau0, K, a, x_des, N_des)

    def _normal_force(self, d: float, d_dot: float) -> float:
        """The measured N_c [N]: Eq. 14 on the deformation, or the held sensor reading."""
        if self.normal_force == "sensor":
            return float(self.F_prev[3]) + self._noise[3]
        tip = (self.model if self.model is not None else self._plant).tip
        return tip.N_el(d) - tip.C_eq * d_dot + self._noise[3]

    def _model_wrench(self, s: np.ndarray, N: float, d: float) -> np.ndarray | None:
        """The nominal friction law's wrench [f_x, f_y, M_c] for the slip twist s, or None."""
        fr = self.friction
        if fr is None or not N > 0.0:
            return None
        lam = fr.lam if fr.lam is not None else fr.lam_of(d)
        if math.sqrt(s[0] ** 2 + s[1] ** 2 + (lam * s[2]) ** 2) <= self.slip_tol:
            return None  # stationary (a stuck tip's twist is round-off): a constraint wrench
        return fr.law.wrench(s, N, fr.mu, lam)

    def _wrench_estimate(self, s: np.ndarray, N: float, d: float) -> np.ndarray:
        """The held tangential reading plus the model's increment since it was sampled."""
        F = self.F_prev[:3]
        if self._held is None:
            return F
        now = self._model_wrench(s, N, d)
        if now is None:
            return F
        s_h, N_h, d_h = self._held
        then = self._model_wrench(s_h, N_h, d_h)
        if then is None:
            return F
        return F + (now - then)

    def _model_terms(self, t: float, sol):
        """The controller's model terms at the grid state of sol (found among output()'s calls)."""
        for t_s, q_r, v_r, d, d_dot in reversed(self._seen):
            if abs(t_s - t) <= 1e-12 * max(1.0, abs(t)) and d == sol.d and d_dot == sol.d_dot:
                model = self.model if self.model is not None else self._plant
                if model is self._plant:
                    return sol.terms
                return model.compute(q_r, v_r, d, d_dot)
        return None

    def _measured_wrench(self, sol) -> np.ndarray:
        """The wrench reading of the grid solution: [f_x, f_y, M_c] from the sensor, N_c."""
        F = np.empty(4)
        F[3] = self._normal_force(sol.d, sol.d_dot)
        if self.reading == "same-step":
            F[:3] = sol.F_c[:3] + self._noise[:3]
        else:
            F[:3] = self._wrench_estimate(sol.s_c, F[3], sol.d) + self._noise[:3]
        return F

    def step_start(self, t: float, sol) -> None:
        """The grid solution at t_k: Phi's running maximum, the disturbance observer."""
        delta_s = self.delta_s((sol.s_c, sol.lam_c))
        if delta_s > self.Phi:
            self.Phi = delta_s
        if self.force.dob_bandwidth <= 0:
            return
        # disturbance observer: the torque the nominal model misses at t_k, from the measured
        # joint accelerations, the applied torque and the measured wrench,
        #   tau_d = M_n q'' + h_n - J_c,n^T F_meas - tau   (zero for an exact model),
        # low-pass filtered at dob_bandwidth (first reading taken whole: the observer starts
        # from its first measurement, the finger having held the start pose before t = 0)
        model = self.model if self.model is not None else self._plant
        n = model.n
        mt = self._model_terms(t, sol)
        if mt is None:  # the grid state was not seen by output(): keep the estimate
            self.n_dob_skipped += 1
            return
        F = self._measured_wrench(sol)
        resid = mt.M[:n, :n] @ sol.qdd[:n] + mt.h[:n] - mt.J[:, :n].T @ F - sol.tau
        measured = resid  # independent of the estimate (up to q''): no accumulation
        if not self._dob_started:
            self.tau_dist = measured
            self._dob_started = True
        else:
            alpha = 1.0 - math.exp(-self.force.dob_bandwidth * self.dt)
            self.tau_dist = self.tau_dist + alpha * (measured - self.tau_dist)
        self.version += 1

    def step_end(self, t: float, sol) -> None:
        """Update the digital part at the grid time t_k: integrator, sensor sample, noise."""
        tip = (self.model if self.model is not None else self._plant).tip
        N_meas = self._measured_wrench(sol)[3]  # the reading the controller used for t_k
        if self._ref is None:
            self._ref = np.array([sol.d, sol.d_dot])
        N_ref = tip.N_el(self._ref[0]) - tip.C_eq * self._ref[1]
        self.I += self.dt * self.force.K_Fi * (N_ref - N_meas)
        # the reference model (Eq. 24's closed loop on the nominal tip) over [t_k, t_k+1], its
        # input d_des(N_des) held from t_k: exact zero-order-hold discretisation
        d_des = tip.d_of_N(self.N_ini + self.gains.K_s * self.Phi)
        self._ref = self._Ad @ self._ref + self._Bd * d_des
        self.F_prev = sol.F_c.copy()
        # the instant of the new held reading: its twist, N_c (the sensor's own with "sensor")
        N_held = N_meas if self.normal_force == "deformation" else float(sol.F_c[3])
        self._held = (sol.s_c.copy(), N_held, sol.d)
        self._noise = self._draw()
        self.version += 1  # outputs changed: cached solutions are stale
