"""Shared fixtures of the physics suite: the paper's box, the paper's finger, a coupled-system builder.

Everything here is built from the shipped models (models/box.urdf, models/three_link_soft_finger.urdf)
and Table 2 of the paper; nothing is hard-coded that the library computes (lambda_g, lambda_c, d(N)).
"""

from __future__ import annotations

import math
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

G = 9.81
W_BOX = 0.02  # Table 2: the box height, the tip/object contact plane is z = W


def box_with_inertia(obj: PlanarObject, I_zz: float) -> PlanarObject:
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
def make_coupled(box, paper_finger):
    """Builder: ``make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.1, regions=(), xy=None, ...)``.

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
    ) -> Coupled:
        tip = paper_finger.tip
        ground = Contact("ground", mu=mu_g, lam=box.lambda_g, regions=regions)
        tip_contact = Contact("tip", mu=mu_c, lam_of=tip.lambda_c)
        system = System(box, ground, paper_finger, tip_contact, slip_kinematics=slip_kinematics)
        if xy is None:
            xy = EllipsePath().evaluate(0.0)[0]
        q0 = start_pose(paper_finger, box, xy, N_ini)
        qo0 = np.array([xy[0], xy[1], 0.0])
        return Coupled(system, paper_finger, tip, box, ground, tip_contact, q0, qo0, N_ini)

    return build
