"""A planar body alone on the ground: slide and spin on the limit surface until it stops.

The pushing community's basic experiment. It runs through the same contact layer and integrator
as the finger system (softslip.contact, softslip.system, softslip.simulator), only without a
finger. Closed forms that it reproduces (tests/test_slide.py): pure translation stops at
t = v0 / (mu g) after v0^2 / (2 mu g); pure spin stops at t = omega0 I / (mu m g lambda); with
I / m = lambda^2, v / (lambda omega) stays constant and the stop time is s0 / (mu g),
s0 = sqrt(v0^2 + lambda^2 omega0^2). For any inertia ratio translation and rotation stop together.

How long to run (derived here, used by :func:`slide_and_spin` when ``t_end`` is not given). With
the ellipsoidal limit surface (Eq. 5) and P = I / (m lambda^2), u = |v| and w = lambda |omega|
obey u' = -mu g u / s and w' = -(mu g / P) w / s, s = sqrt(u^2 + w^2). Hence
s' = (u u' + w w') / s = -mu g (u^2 + w^2 / P) / s^2 <= -mu g min(1, 1/P), and the body is at rest
no later than

    T_stop <= s0 max(1, P) / (mu g)                                        (bound)

(and no earlier than s0 min(1, P) / (mu g)); the bound is exact for P = 1, for pure translation
when P <= 1 and for pure spin when P >= 1. The exact stop time is the quadrature
T_stop = (P / (mu g)) int_0^1 sqrt(u0^2 x^(2P-2) + w0^2) dx (x = w / w0), which tests check.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .contact import Contact, FrictionLaw, make_law
from .contact.ellipsoid import EllipsoidLaw
from .errors import ParameterError, SoftslipWarning
from .models import model_path
from .planar_object import PlanarObject, load_object
from .simulator import InitialState, RunResult, Simulator
from .system import System


@dataclass
class SlideResult:
    """Outcome of :func:`slide_and_spin`.

    Attributes:
        t: (n,) times [s];  q_o: (n, 3) pose [m, m, rad];  v_o: (n, 3) twist;
        F_g: (n, 4) ground wrench on the object;  state_g: (n,) contact state;
        stop_time: time at which the body came to rest [s] (located event); NaN only when it
            had not stopped by ``t_end`` (then ``stopped`` is False and a warning was issued);
        run: the full RunResult;
        stopped: whether the body came to rest within the run;
        stop_time_bound: the closed-form upper bound s0 max(1, P) / (mu g) on the stop time [s]
            for the ellipsoidal law (module docstring; inf when mu = 0).
    """

    t: np.ndarray
    q_o: np.ndarray
    v_o: np.ndarray
    F_g: np.ndarray
    state_g: np.ndarray
    stop_time: float
    run: RunResult
    stopped: bool = True
    stop_time_bound: float = math.nan


STOP_FRACTION = 1e-3


def _speed_stop_time(t: np.ndarray, v: np.ndarray, lam: float) -> float:
    """First time [s] the body comes to rest: its twist reverses (<v_k, v_k+1>_lambda <= 0,
    the zero crossing interpolated linearly), or its speed |v|_lambda falls to STOP_FRACTION of
    its start (interpolated). NaN: neither happens on the grid."""
    w = np.array([1.0, 1.0, lam * lam])
    speed = np.sqrt((v * v) @ w)
    level = STOP_FRACTION * speed[0]
    if not speed[0] > 0.0:
        return float("nan")
    proj = ((v[:-1] * v[1:]) @ w) / np.maximum(speed[:-1], 1e-300)  # v_k+1 along v_k
    hits = np.flatnonzero((proj <= 0.0) | (speed[1:] <= level))
    if hits.size == 0:
        return float("nan")
    k = int(hits[0]) + 1
    s0 = speed[k - 1]
    if proj[k - 1] <= 0.0:  # reversal: where the component along v_k-1 crosses zero
        frac = s0 / (s0 - proj[k - 1])
    else:
        frac = (s0 - level) / (s0 - speed[k])
    return float(t[k - 1] + (t[k] - t[k - 1]) * frac)


def stop_time_bound(twist: Sequence[float], mu: float, obj: PlanarObject, lam: float) -> float:
    """Upper bound [s] on the time an ellipsoidal-law body with ``twist`` takes to stop.

    T_stop <= s0 max(1, P) / (mu g), s0 = sqrt(v_x^2 + v_y^2 + lam^2 omega^2), P = I / (m lam^2)
    (derivation in the module docstring). 0 for a body at rest, inf for mu = 0.
    """
    vx, vy, w = (float(x) for x in twist)
    s0 = math.sqrt(vx * vx + vy * vy + (lam * w) ** 2)
    if s0 == 0.0:
        return 0.0
    if mu == 0.0:
        return math.inf
    P = obj.I_o / (obj.mass * lam * lam)
    return s0 * max(1.0, P) / (mu * obj.g)


def slide_and_spin(
    twist: Sequence[float],
    *,
    mu: float = 0.1,
    obj: PlanarObject | None = None,
    lam: float | None = None,
    law: FrictionLaw | str | None = None,
    dt: float = 1e-3,
    t_end: float | None = None,
    pose: Sequence[float] = (0.0, 0.0, 0.0),
    engine: str = "softslip",
    ground: str = "single",
    push: Sequence[float] | None = None,
    law_state: Sequence[float] | None = None,
) -> SlideResult:
    """Slide a planar body with initial twist (v_x [m/s], v_y [m/s], omega [rad/s]).

    Args:
        twist: initial body twist at its COM.
        mu: ground friction coefficient (>= 0).
        obj: the body (default: the paper's box, models/box.urdf).
        lam: limit-surface lambda [m] (default: lambda_g of the box footprint, Eq. 13).
        law: friction law (default: the ellipsoid), or a law's name for
            :func:`softslip.contact.make_law` ("ellipsoid", "patch": the exact limit surface of
            the object's footprint under uniform pressure, ...), built for the ground with the
            object's footprint.
        dt: time step [s].
        t_end: duration [s]. Default: run until the body stops, i.e. to the closed-form bound
            :func:`stop_time_bound` (plus 1 % and two steps); a law other than the ellipsoid gets
            twice that bound. If the body has not stopped by ``t_end`` (a short ``t_end``, or a
            law slower than the bound), ``stop_time`` is NaN, ``stopped`` is False and a
            :class:`~softslip.errors.SoftslipWarning` says so.
        pose: initial (x, y, theta).
        engine: "softslip" (default) or "mujoco": the same box in MuJoCo
            (softslip.mujoco.slide_and_spin_mujoco, needs the mujoco extra; ``run`` is then None).
        ground: MuJoCo's ground contact, "single" or "native" (engine="mujoco" only).
        push: a constant external wrench (F_x [N], F_y [N], M_z [N m]) on the body at its COM
            (pre-sliding and break-away tests); needs ``t_end``. None: no push.
        law_state: start value of the law's internal state (a law with ``n_states`` > 0, e.g.
            LuGre's bristle deflection [m, m, m^2]); None: the law's ``initial_state`` (LuGre:
            steady sliding at ``twist``, relaxed at rest).

    Stop time of a law without Table-1 switching (``law.hybrid`` False, e.g. LuGre): such a law
    has no stick event; the body is taken to have stopped at the first time its twist reverses
    (the bristles' spring-back; the ellipsoid's stop event is a reversal too) or its speed
    ``|v|_lambda`` falls to STOP_FRACTION (1e-3) of its initial value, whichever comes first
    (linear interpolation between grid points).

    Raises:
        ParameterError: bad twist, mu, lam, dt or t_end; or mu = 0 with a moving body and no
            ``t_end`` (a frictionless body never stops).
    """
    if engine == "mujoco":
        if push is not None or law_state is not None:
            raise ParameterError("engine='mujoco' takes no push or law_state")
        if law is not None:
            raise ParameterError("engine='mujoco' has its own friction (elliptic cone); law must be None")
        from .mujoco.slide import slide_and_spin_mujoco

        if t_end is None:  # MuJoCo's soft contact stops a little late: 1.5 x the bound
            o = obj if obj is not None else load_object(model_path("box.urdf"))
            bound = stop_time_bound(twist, mu, o, lam if lam is not None else o.lambda_g)
            if not math.isfinite(bound):
                raise ParameterError(f"mu = {mu!r}: a frictionless body never stops; give t_end [s]")
            t_end = max(1.5 * bound, 2.0 * dt)
        return slide_and_spin_mujoco(
            twist, mu=mu, obj=obj, lam=lam, dt=dt, t_end=t_end, pose=pose, ground=ground
        )
    if engine != "softslip":
        raise ParameterError(f"engine must be 'softslip' or 'mujoco', got {engine!r}")
    twist = np.asarray(twist, dtype=float)
    if twist.shape != (3,) or not np.all(np.isfinite(twist)):
        raise ParameterError(f"twist must be 3 finite numbers (v_x, v_y, omega), got {twist!r}")
    obj = obj if obj is not None else load_object(model_path("box.urdf"))
    if push is not None:
        push = tuple(float(x) for x in push)
        if len(push) != 3 or not all(math.isfinite(x) for x in push):
            raise ParameterError(f"push must be 3 finite numbers (F_x, F_y, M_z), got {push!r}")
        if t_end is None:
            raise ParameterError("a pushed body need not stop: give t_end [s] with push")
    if isinstance(law, str):
        law = make_law(law, None, "ground", footprint=(obj.a, obj.b), mu=mu)
    contact = Contact(
        "ground", mu=mu, lam=lam if lam is not None else obj.lambda_g, law=law or EllipsoidLaw()
    )
    sim = Simulator(System(obj, contact, push=push))
    moving = bool(np.any(twist != 0.0))
    bound = stop_time_bound(twist, contact.mu, obj, contact.lam)
    if t_end is None:
        if not math.isfinite(bound):
            raise ParameterError(
                f"mu = {mu!r}: a moving body on a frictionless ground never stops; give t_end [s]"
            )
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt must be a finite number > 0 s, got {dt!r}")
        factor = 1.0 if isinstance(contact.law, EllipsoidLaw) else 2.0
        t_end = max(factor * bound * 1.01 + 2.0 * dt, 2.0 * dt)
    x0 = InitialState(
        None, None, np.asarray(pose, float), twist, stuck=(False, not moving),
        law_states=(None, law_state),
    )
    run = sim.run(x0, dt, t_end)
    a = run.arrays
    stop_time = float("nan")
    if "events" in run.extra and run.extra["events"]:
        stop_time = float(run.extra["events"][0][0])
    elif not moving:
        stop_time = 0.0
    elif not contact.law.hybrid:
        stop_time = _speed_stop_time(a["t"], a["v_o"], contact.lam)
    stopped = not math.isnan(stop_time)
    if not stopped and push is None:  # (a pushed body need not stop)
        warnings.warn(
            f"slide_and_spin: the body has not stopped by t_end = {t_end:g} s (run status "
            f"{run.status!r}); stop_time is NaN. With the ellipsoidal law it stops by "
            f"s0 max(1, P) / (mu g) = {bound:.6g} s; leave t_end unset to run until it stops.",
            SoftslipWarning,
            stacklevel=2,
        )
    return SlideResult(
        a["t"], a["q_o"], a["v_o"], a["F_g"], a["state_g"], stop_time, run, stopped, bound
    )
