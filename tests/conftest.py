"""Shared fixtures of the physics suite: the paper's box and finger, a coupled-system builder.

Everything here is built from the shipped models (models/box.urdf,
models/three_link_soft_finger.urdf) and Table 2 of the paper; nothing is hard-coded that the
library computes (lambda_g, lambda_c, d(N)).
"""

from __future__ import annotations

import math
import os
import signal
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import pytest

from softslip.contact import Contact, FrictionRegion
from softslip.control import EllipsePath
from softslip.ik import solve_tip_position
from softslip.models import model_path
from softslip.planar_object import PlanarObject, load_object
from softslip.robot import load_finger
from softslip.system import System
from softslip.tip import SoftTip

# A job that a non-interactive shell starts with `&` inherits SIGINT ignored, and Python keeps an
# inherited SIG_IGN: so would every child process the suite starts, and the tests that send
# Ctrl-C to a child (a study's resume, the replay server) would see it ignored. The suite runs
# its children as a terminal would: SIGINT raises KeyboardInterrupt (exec resets a handled
# signal to its default in the child).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

# hypothesis keeps its example database and caches in the system's temporary folder, never in
# the checkout
try:
    import tempfile as _tempfile

    from hypothesis.configuration import set_hypothesis_home_dir

    set_hypothesis_home_dir(os.path.join(_tempfile.gettempdir(), "softslip-hypothesis"))
except ImportError:  # pragma: no cover - hypothesis is in the test extra
    pass



G = 9.81
W_BOX = 0.02  # Table 2: the box height, the tip/object contact plane is z = W


def _box_with_inertia(obj: PlanarObject, I_zz: float) -> PlanarObject:
    """A copy of ``obj`` whose yaw inertia about the COM is ``I_zz`` [kg m^2] (mass unchanged)."""
    model = obj.model.copy()
    body = model.inertias[3]
    inertia = body.inertia.copy()
    inertia[2, 2] = I_zz
    model.inertias[3] = pin.Inertia(body.mass, body.lever, inertia)
    return PlanarObject(model, obj.a, obj.b, obj.W, obj.urdf_path)


@dataclass
class Coupled:
    """A coupled finger-object-ground system and the paper's start state for it."""

    system: System
    finger: object
    tip: SoftTip
    obj: PlanarObject
    ground: Contact
    tip_contact: Contact
    q0: np.ndarray  # joint angles putting the tip centre at (x_o, y_o, W + d(N_ini))
    qo0: np.ndarray  # object pose (x_o, y_o, 0)
    N_ini: float


@pytest.fixture(scope="session")
def box() -> PlanarObject:
    """The paper's box (Table 2), loaded from models/box.urdf."""
    return load_object(model_path("box.urdf"))


@pytest.fixture(scope="session")
def box_with_inertia():
    """``box_with_inertia(obj, I_zz)``: a copy of a PlanarObject with another yaw inertia."""
    return _box_with_inertia


@pytest.fixture(scope="session")
def paper_finger():
    """The paper's three-link soft finger with the Table-2 tip."""
    return load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip", tip=SoftTip())


def start_pose(finger, obj: PlanarObject, xy, N_ini: float) -> np.ndarray:
    """Elbow-up joint angles that put the tip centre over (x, y) at height W + d(N_ini)."""
    d0 = finger.tip.d_of_N(N_ini)
    target = np.array([xy[0], xy[1], obj.W + d0])
    seed = np.array([math.atan2(xy[1], xy[0]), 0.3, 2.0])
    return solve_tip_position(finger, target, seed)


@pytest.fixture(scope="session")
def undamped_finger():
    """The paper's finger with C_eq = 0: a pure power-law spring tip, not stiff at dt = 1 ms."""
    return load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip",
                       tip=SoftTip(C_eq=0.0))


@pytest.fixture(scope="session")
def make_coupled(box, paper_finger):
    """Builder: ``make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.1, regions=(), xy=None, ...)``.

    Further keywords: ``slip_kinematics``, ``finger`` (default: the paper's), ``incipient_rule``.

    The object starts at the start of the paper's path (Eq. 27 at t = 0) unless ``xy`` is given;
    the tip centre is over the object's centre pressing with ``N_ini`` (d0 = d(N_ini)).
    """

    def build(
        N_ini: float = 0.05,
        mu_c: float = 0.5,
        mu_g: float = 0.1,
        regions: tuple[FrictionRegion, ...] = (),
        xy=None,
        slip_kinematics: str = "consistent",
        finger=None,
        incipient_rule: str = "max-dissipation",
    ) -> Coupled:
        finger = finger if finger is not None else paper_finger
        tip = finger.tip
        ground = Contact("ground", mu=mu_g, lam=box.lambda_g, regions=regions)
        tip_contact = Contact("tip", mu=mu_c, lam_of=tip.lambda_c)
        system = System(box, ground, finger, tip_contact, slip_kinematics=slip_kinematics,
                        incipient_rule=incipient_rule)
        if xy is None:
            xy = EllipsePath().evaluate(0.0)[0]
        q0 = start_pose(finger, box, xy, N_ini)
        qo0 = np.array([xy[0], xy[1], 0.0])
        return Coupled(system, finger, tip, box, ground, tip_contact, q0, qo0, N_ini)

    return build


@pytest.fixture(scope="session")
def sliding_push():
    """``sliding_push(cs, v_tip=(0.03, 0, 0), K_s=0.0, dt=1e-3, t_end=1.0)`` -> RunResult.

    A constant push on the object through the tip's friction: the tip starts sliding over the
    object (tip in slippage, the object at rest and stuck) with the paper's same-step controller
    holding the object's position (a constant desired path at the start) and the normal force at
    N_ini. With an exact model the controller makes the tip a position source, so a_T = 0 and the
    tip keeps sliding at ``v_tip`` [m/s]; the object gets the tip's friction wrench, of size
    mu_c N_c in the lambda_c metric, for the whole run. K_s > 0 lets N_c grow with the slip
    (Eq. 22), so the push ramps up.
    """
    from softslip.control import Gains, LinePath, SlipController
    from softslip.simulator import InitialState, Simulator

    def setup(cs: Coupled, v_tip, K_s):
        xy = (float(cs.qo0[0]), float(cs.qo0[1]))
        ctrl = SlipController(path=LinePath(xy, xy, 1.0), N_ini=cs.N_ini, gains=Gains(K_s=K_s))
        terms = cs.system.finger_terms(cs.q0, np.zeros(cs.finger.n))[0]
        v_r = np.linalg.solve(terms.J_t, np.asarray(v_tip, dtype=float))
        return ctrl, InitialState(cs.q0, v_r, cs.qo0, np.zeros(3), stuck=(False, True))

    def run(cs: Coupled, v_tip=(0.03, 0.0, 0.0), K_s=0.0, dt=1e-3, t_end=1.0):
        ctrl, x0 = setup(cs, v_tip, K_s)
        return Simulator(cs.system, ctrl).run(x0, dt, t_end)

    def first_solve(cs: Coupled, v_tip=(0.03, 0.0, 0.0), K_s=0.0, frozen=None):
        """System.solve at the start state (Table 1 unless ``frozen`` hypotheses are given)."""
        ctrl, x0 = setup(cs, v_tip, K_s)
        ctrl.reset()
        ctrl.bind(cs.finger)
        system = cs.system
        terms = system.finger_terms(x0.q_r, x0.v_r)[0]
        s_c = system.tip_slip(terms, x0.v_r, x0.q_o, x0.v_o)
        out = ctrl.output(0.0, x0.q_r, x0.v_r, x0.q_o, x0.v_o, terms, system.plane_z,
                          (s_c, cs.tip.lambda_c(terms.d)))
        if frozen is not None:
            frozen = (frozen, (s_c.copy(), None))
        return system.solve(x0.q_r, x0.v_r, x0.q_o, x0.v_o, out.tau0, out.K, x0.stuck, frozen)

    run.first_solve = first_solve
    return run


# ---------------------------------------------------------------------------- strict summary.json
def _refuse_constant(constant: str):
    raise ValueError(f"bare {constant} is not JSON (RFC 8259)")


def non_strict_summaries(root) -> list[str]:
    """Every summary.json softslip wrote below ``root`` that a strict JSON parser rejects.

    softslip's summaries carry a ``run_id``; files without one, or that are not JSON at all, are
    the tests' own deliberately broken inputs and are skipped.
    """
    import json
    from pathlib import Path

    bad = []
    for p in Path(root).rglob("summary.json"):
        try:
            text = p.read_text(encoding="utf-8")
            lenient = json.loads(text)
        except (ValueError, OSError, RecursionError):
            continue
        if not (isinstance(lenient, dict) and "run_id" in lenient):
            continue
        try:
            json.loads(text, parse_constant=_refuse_constant)
        except ValueError as exc:
            bad.append(f"{p}: {exc}")
    return bad


@pytest.fixture(autouse=True)
def _summaries_are_strict_json(request):
    """After each test that used tmp_path: every summary.json it wrote is strict JSON."""
    yield
    tmp = request.node.funcargs.get("tmp_path") if hasattr(request.node, "funcargs") else None
    if tmp is not None:
        bad = non_strict_summaries(tmp)
        assert not bad, f"summary.json not strict JSON: {bad}"


def pytest_sessionfinish(session, exitstatus):
    """The same for the session's shared folders (session-scoped fixtures' runs)."""
    new = _new_checkout_paths(session)
    if new:
        print("\ntests wrote into the checkout (use tmp_path):\n  " + "\n  ".join(new))
        session.exitstatus = 1
    factory = getattr(session.config, "_tmp_path_factory", None)
    if factory is None:
        return
    try:
        base = factory.getbasetemp()
    except Exception:  # no temporary folder was made
        return
    bad = non_strict_summaries(base)
    if bad:
        print("\nsummary.json files that are not strict JSON:\n  " + "\n  ".join(bad))
        session.exitstatus = 1


# ---------------------------------------------------------------------------- a clean checkout
# No test writes into the checkout (issue 16): hypothesis keeps its database under the system's
# temporary folder (above), screenshots go to a temporary folder (tests/viz/conftest.py), runs go
# to tmp_path. The session compares `git status --ignored` before and after and fails on any new
# path, apart from the interpreter's and pytest's own caches.
_REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_OWN_CACHES = ("__pycache__", ".pytest_cache")


def _checkout_paths() -> set[str] | None:
    import subprocess

    try:
        out = subprocess.run(
            ["git", "status", "--porcelain", "--ignored"], cwd=_REPO, capture_output=True,
            text=True, timeout=60, check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None  # not a git checkout (e.g. an sdist): nothing to compare
    paths = {line[3:].strip() for line in out.splitlines() if line[:2] in ("??", "!!")}
    return {p for p in paths if not any(part in _OWN_CACHES for part in p.split("/"))}


def pytest_sessionstart(session):
    session.config._softslip_checkout = _checkout_paths()
    # Build the native Pinocchio pass (softslip.robot.native) before the first test: a first
    # build takes about a minute of one core and must not fall inside a test that times a child
    # process. Where it cannot be built the suite runs on Pinocchio's Python API.
    from softslip.robot import native

    native.load()


def _new_checkout_paths(session) -> list[str]:
    before = getattr(session.config, "_softslip_checkout", None)
    if before is None:
        return []
    after = _checkout_paths()
    return sorted((after or set()) - before)
