"""From a scenario to a runnable setup: finger, object, contacts, controller and start state.

Start state (model notes): the object at rest at the start of the desired path, theta_o = 0; the
tip centred over the object's centre, pressing with N_c^ini, so d0 = d(N_ini) (Eq. 25); the
finger at rest, placed by inverse kinematics from the scenario's ``ik_seed`` (elbow up for the
paper's finger). Both contacts start at zero sliding velocity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .contact import Contact, FrictionRegion, make_law
from .control import CirclePath, EllipsePath, Gains, LinePath, Path, SlipController
from .control.robust import ForceGains, RobustSlipController, WrenchNoise
from .errors import KinematicsError, ParameterError, ScenarioError
from .ik import _newton, solve_tip_position
from .planar_object import PlanarObject, load_object
from .robot import Finger, load_finger
from .robot.perturb import perturb_finger
from .scenario import Scenario, resolve_model_path
from .simulator import InitialState
from .system import System
from .tip import SoftTip


@dataclass
class Setup:
    """Everything a run needs, built from one scenario."""

    scenario: Scenario
    system: System
    controller: SlipController | RobustSlipController
    x0: InitialState
    path: Path
    plant: Finger
    nominal: Finger
    dt: float
    t_end: float


def make_path(p: dict) -> Path:
    """The desired path of a scenario's [path] table."""
    if p["kind"] == "ellipse":
        return EllipsePath(A=p["A"], B=p["B"], a=tuple(p["a"]))
    if p["kind"] == "line":
        return LinePath(p0=tuple(p["p0"]), p1=tuple(p["p1"]), duration=p["duration"])
    return CirclePath(
        center=tuple(p["center"]),
        radius=p["radius"],
        phi0=p["phi0"],
        phi1=p["phi1"],
        duration=p["duration"],
    )


def _set_gravity(model: pin.Model, g: float) -> None:
    model.gravity = pin.Motion(np.array([0.0, 0.0, -g]), np.zeros(3))


def _scaled_object(obj: PlanarObject, scale: float) -> PlanarObject:
    model = obj.model.copy()
    j = model.njoints - 1
    I = model.inertias[j]
    model.inertias[j] = pin.Inertia(I.mass * scale, I.lever, I.inertia * scale)
    return PlanarObject(model=model, a=obj.a, b=obj.b, W=obj.W, urdf_path=obj.urdf_path)


def build(scenario: Scenario) -> Setup:
    """Build the system, controller and start state of a scenario.

    Raises:
        ScenarioError, ModelError, KinematicsError: with a message naming the cause.
    """
    P = scenario.params
    src = scenario.source
    f, t, sim = P["finger"], P["tip"], P["sim"]
    try:
        tip = SoftTip(R=t["R"], c=t["c"], gamma=t["gamma"], k=t["k"], C_eq=t["C_eq"])
    except ParameterError as exc:
        raise ScenarioError(f"{src}: [tip] {exc}") from exc
    source = resolve_model_path(f["urdf"], src) if f["urdf"] else f["robot"]
    nominal = load_finger(
        source,
        tip_frame=f["tip_frame"],
        tip=tip,
        base_xyz=f["base_xyz"],
        base_rpy=f["base_rpy"],
        locked_joints=f["locked_joints"],
        n_actuated=f["n_actuated"],
        inertia=f["inertia"],
    )
    if f["actuated"] is not None and sorted(f["actuated"]) != sorted(nominal.joint_names):
        raise ScenarioError(
            f"{src}: [finger] actuated = {f['actuated']} does not match the joints left after "
            f"locking: {nominal.joint_names} (lock the others with locked_joints)"
        )
    _set_gravity(nominal.model, sim["g"])
    plant = nominal
    pl = P.get("plant")
    if pl is not None and (
        pl["link_length_scale"] is not None or pl["link_mass_scale"] is not None
    ):
        n = nominal.n
        ls = pl["link_length_scale"] if pl["link_length_scale"] is not None else [1.0] * n
        ms = pl["link_mass_scale"] if pl["link_mass_scale"] is not None else [1.0] * n
        try:
            plant = perturb_finger(nominal, ls, ms)
        except ParameterError as exc:
            raise ScenarioError(f"{src}: [plant] {exc}") from exc
    if len(f["ik_seed"]) != plant.n:
        raise ScenarioError(
            f"{src}: [finger] ik_seed = {f['ik_seed']} must have {plant.n} values "
            f"(one per actuated joint: {plant.joint_names})"
        )
    obj = load_object(resolve_model_path(P["object"]["urdf"], src))
    _set_gravity(obj.model, sim["g"])
    obj = PlanarObject(obj.model, obj.a, obj.b, obj.W, obj.urdf_path)  # re-reads the weight
    if pl is not None and pl["object_mass_scale"] != 1.0:
        obj = _scaled_object(obj, pl["object_mass_scale"])

    regions = [FrictionRegion(r["y_min"], r["y_max"], r["mu"]) for r in P["ground"]["regions"]]
    try:  # friction laws by name (softslip.contact.registry); sub-tables [ground.LAW], [tip.LAW]
        law_g = make_law(P["ground"]["law"], P["ground"].get(P["ground"]["law"]), "ground",
                         footprint=(obj.a, obj.b), mu=P["ground"]["mu"])
        law_c = make_law(t["law"], t.get(t["law"]), "tip", k=tip.k, mu=t["mu"])
    except ParameterError as exc:
        raise ScenarioError(f"{src}: {exc}") from exc
    ground = Contact("ground", mu=P["ground"]["mu"], lam=obj.lambda_g, regions=regions, law=law_g)
    tip_contact = Contact("tip", mu=t["mu"], lam_of=tip.lambda_c, law=law_c)
    system = System(
        obj,
        ground,
        plant,
        tip_contact,
        slip_kinematics=sim["slip_kinematics"],
        incipient_rule=sim["incipient_rule"],
    )

    path = make_path(P["path"])
    try:
        path.check(sim["t_end"])
    except ParameterError as exc:
        raise ScenarioError(f"{src}: [path] {exc}") from exc
    c = P["controller"]
    p0 = path.evaluate(0.0)[0]
    try:
        d0 = tip.d_of_N(c["N_ini"])
    except ParameterError as exc:
        raise ScenarioError(f"{src}: [controller] N_ini: {exc}") from exc
    target = np.array([p0[0], p0[1], obj.W + d0])
    check_reaches_plane(plant, obj.W + d0)
    q0 = solve_tip_position(plant, target, np.asarray(f["ik_seed"], float))
    check_path_reachable(plant, path, sim["t_end"], obj.W + d0, q0)
    controller = SlipController(
        path=path,
        N_ini=c["N_ini"],
        gains=Gains(c["K_Tv"], c["K_Tp"], c["K_Nv"], c["K_Np"], c["K_s"]),
        reading=c["reading"],
        model=None if plant is nominal else nominal,
        K_post=c["K_post"],
        q_post=q0.copy(),
    )
    if c["kind"] == "robust":  # controller.kind (docs/scenarios.md)
        controller = make_robust(c, path, nominal, q0, sim["dt"], src, tip_mu=t["mu"])
    x0 = InitialState(q0, np.zeros(plant.n), np.array([p0[0], p0[1], 0.0]), np.zeros(3))
    return Setup(scenario, system, controller, x0, path, plant, nominal, sim["dt"], sim["t_end"])


def make_robust(
    c: dict,
    path: Path,
    nominal: Finger,
    q0: np.ndarray,
    dt: float,
    src: str,
    tip_mu: float | None = None,
) -> RobustSlipController:
    """The robust controller of a scenario's [controller] table (controller.kind = "robust").

    It always gets the nominal model (a copy the plant cannot share): the controller never sees
    the plant's perturbed parameters, with or without a [plant] table. ``tip_mu`` (the [tip]
    table's mu) gives it its own nominal tip contact (friction law, mu_c, lambda_c of the nominal
    tip), the model of the wrench predictor of a delayed reading; None: no predictor.
    """
    friction = (
        Contact("tip", mu=tip_mu, lam_of=nominal.tip.lambda_c) if tip_mu is not None else None
    )
    try:
        return RobustSlipController(
            path=path,
            N_ini=c["N_ini"],
            model=nominal,
            gains=Gains(c["K_Tv"], c["K_Tp"], c["K_Nv"], c["K_Np"], c["K_s"]),
            force=ForceGains(c["K_Fp"], c["K_Fi"], c["dob_bandwidth"]),
            reading=c["reading"],
            noise=WrenchNoise(c["noise_force_std"], c["noise_moment_std"], c["noise_seed"]),
            dt=dt,
            K_post=c["K_post"],
            q_post=q0.copy(),
            friction=friction,
        )
    except ParameterError as exc:
        raise ScenarioError(f"{src}: [controller] {exc}") from exc


def check_reaches_plane(finger: Finger, z: float, samples: int = 4000) -> None:
    """Raise KinematicsError if the tip centre can never get down to height z [m].

    Samples the joint space within the URDF limits (clipped to +-pi) and descends from the lowest
    sample; a finger mounted too high, or pointing away from the object, fails here with the
    lowest tip height it can reach.
    """
    rng = np.random.default_rng(0)
    lo = np.maximum(finger.model.lowerPositionLimit, -np.pi)
    hi = np.minimum(finger.model.upperPositionLimit, np.pi)
    qs = rng.uniform(lo, hi, size=(samples, finger.n))
    for q in qs:  # the first sample at or below z settles it (most fingers: the first few)
        if finger.tip_position(q)[2] <= z:
            return
    heights = np.array([finger.tip_position(q)[2] for q in qs])
    k = int(np.argmin(heights))
    if heights[k] <= z:
        return
    q = qs[k]
    for _ in range(200):  # gradient descent on the tip height within the limits
        J = finger.tip_jacobian(q)
        q = np.clip(q - 0.05 * J[2], lo, hi)
    low = min(float(heights[k]), float(finger.tip_position(q)[2]))
    if low > z:
        raise KinematicsError(
            f"the tip of {finger.source} never reaches the object's top plane: the contact needs "
            f"the tip centre at z = {z:.4g} m, but the lowest it reaches is z = {low:.4g} m "
            f"({low - z:.4g} m too high); lower the finger's base_xyz or raise the object"
        )


def check_path_reachable(
    finger: Finger, path: Path, t_end: float, z: float, q0: np.ndarray, n: int = 60
) -> None:
    """Raise KinematicsError if the tip cannot follow the path at height z [m] (warm-started IK).

    Geometric reach only: joint limits are not enforced here; a run that crosses them records
    the violations in its summary (runner.limit_report).
    """
    q = q0.copy()
    for t in np.linspace(0.0, t_end, n):
        p = path.evaluate(float(t))[0]
        target = np.array([p[0], p[1], z])
        q, res = _newton(finger, target, q, iters=60, limits=False)
        if res > 1e-6:
            raise KinematicsError(
                f"the desired path leaves the finger's workspace at t = {t:.3g} s: point "
                f"{np.round(target, 4).tolist()} m is {res:.4g} m from the closest reachable tip position"
            )
