"""One loader for every finger: the paper's URDF, a user's file, example-robot-data's finger_edu."""

from __future__ import annotations

import pickle
import shutil

import numpy as np
import pinocchio as pin
import pytest

from fd_helpers import material_point_fd
from softslip.errors import ModelError, URDFError
from softslip.models import model_path
from softslip.robot import load_finger
from softslip.tip import SoftTip


@pytest.fixture(scope="module")
def finger_edu():
    return load_finger("finger_edu", tip_frame="finger_tip_link", tip=SoftTip(), n_actuated=3)


def test_finger_edu_loads_through_the_same_entry_point(finger_edu):
    assert finger_edu.n == 3
    assert finger_edu.urdf_path.name == "finger_edu.urdf"
    assert finger_edu.tip_frame == "finger_tip_link"
    assert np.allclose(finger_edu.gravity, [0, 0, -9.81])


def test_finger_edu_contact_jacobian_matchesmaterial_point_fd(finger_edu):
    rng = np.random.default_rng(3)
    lo, hi = finger_edu.model.lowerPositionLimit, finger_edu.model.upperPositionLimit
    for _ in range(50):
        q_r = rng.uniform(lo, hi)
        d = rng.uniform(0.002, 0.9 * finger_edu.tip.R)
        J = finger_edu.contact_jacobian(np.append(q_r, d))
        J_fd = material_point_fd(finger_edu, q_r, d)
        assert np.max(np.abs(J - J_fd)) < 1e-7 * (1 + np.abs(J).max())


def test_paper_finger_contact_jacobian_matchesmaterial_point_fd():
    finger = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    rng = np.random.default_rng(4)
    for _ in range(50):
        q_r = rng.uniform(-np.pi, np.pi, 3)
        d = rng.uniform(0.002, 0.019)
        J = finger.contact_jacobian(np.append(q_r, d))
        assert np.max(np.abs(J - material_point_fd(finger, q_r, d))) < 1e-7


def test_finger_edu_kinetic_energy_from_link_velocities(finger_edu):
    rng = np.random.default_rng(5)
    model = finger_edu.model
    data = model.createData()
    for _ in range(50):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        v = rng.normal(size=3)
        pin.forwardKinematics(model, data, q, v)
        ke_links = 0.0
        for j in range(1, model.njoints):
            ke_links += 0.5 * float(model.inertias[j].vtiv(data.v[j]))  # body-frame twist
        M = finger_edu.mass_matrix(np.append(q, 0.01))
        ke_M = 0.5 * np.append(v, 0.3) @ M @ np.append(v, 0.3)
        assert abs(ke_M - ke_links) <= 1e-12 * max(1.0, ke_links)


def test_user_urdf_outside_the_repo(tmp_path):
    src = model_path("three_link_soft_finger.urdf")
    dst = tmp_path / "elsewhere" / "my_finger.urdf"
    dst.parent.mkdir()
    shutil.copyfile(src, dst)
    f = load_finger(dst, tip_frame="tip")
    g = load_finger(src, tip_frame="tip")
    q = np.array([0.2, 0.4, 1.5, 0.015])
    assert np.array_equal(f.contact_jacobian(q), g.contact_jacobian(q))


def test_base_placement_moves_the_tip():
    f = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip",
                    base_xyz=(0.1, -0.2, 0.05), base_rpy=(0.0, 0.0, np.pi / 2))
    g = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    q = np.array([0.0, 0.5, 1.0])
    p, p0 = f.tip_position(q), g.tip_position(q)
    Rz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    assert np.allclose(p, Rz @ p0 + [0.1, -0.2, 0.05], atol=1e-14)


def test_finger_pickles_and_keeps_its_numbers():
    f = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    g = pickle.loads(pickle.dumps(f))
    q, v = np.array([0.1, 0.5, 1.2, 0.016]), np.array([0.3, -0.2, 0.1, 0.01])
    assert np.array_equal(f.mass_matrix(q), g.mass_matrix(q))
    assert np.array_equal(f.nonlinear_effects(q, v), g.nonlinear_effects(q, v))


def test_unknown_robot_and_missing_file_name_the_cause(tmp_path):
    with pytest.raises(ModelError, match="finger_edu"):
        load_finger("no_such_robot", tip_frame="tip")
    with pytest.raises(ModelError, match="not found"):
        load_finger(tmp_path / "missing.urdf", tip_frame="tip")


def test_wrong_tip_frame_and_actuated_count():
    with pytest.raises(URDFError, match="nosuch"):
        load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="nosuch")
    with pytest.raises(ModelError, match="expected 4 actuated joints"):
        load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip", n_actuated=4)


def test_locked_joint_reduces_the_model():
    f = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip",
                    locked_joints={"joint1": 0.3})
    assert f.n == 2 and f.joint_names == ["joint2", "joint3"]
    g = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    assert np.allclose(f.tip_position(np.array([0.4, 1.1])),
                       g.tip_position(np.array([0.3, 0.4, 1.1])), atol=1e-14)
    with pytest.raises(ModelError, match="joint9"):
        load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip",
                    locked_joints={"joint9": 0.0})


@pytest.mark.parametrize(
    ("method", "args", "named"),
    [
        ("tip_jacobian_dot_times_v", (np.zeros(2), np.zeros(3)),
         r"q_r must have length 3 \(joint angles\) for this finger"),
        ("tip_jacobian_dot_times_v", (np.zeros(3), np.zeros(4)),
         r"v_r must have length 3 \(joint velocities\) for this finger"),
        ("tip_jacobian", (np.zeros(4),), r"q_r must have length 3 \(joint angles\)"),
        ("tip_position", (np.zeros(2),), r"q_r must have length 3 \(joint angles\)"),
    ],
)
def test_a_joint_vector_of_the_wrong_length_is_refused_naming_what_it_holds(method, args, named):
    """The paper's finger has 3 joints: a vector of another length is refused with its name,
    the length expected and what it holds, instead of a shape error deep in Pinocchio."""
    from softslip.errors import ParameterError

    finger = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    with pytest.raises(ParameterError, match=named):
        getattr(finger, method)(*args)
