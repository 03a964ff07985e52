"""The defaults are the paper's: Table 2 and the gains of the text, written here by hand.

Every number on the right of an ``==`` below is read from the paper (Fakhari, Kao & Keshmiri
2019, Table 2 and the paragraph after Eq. 27), not from softslip; a default that drifts by 1 %
fails. Also: Eq. 22 against the records, the 'paper' slip kinematics (Eq. 11: G = I), and the
plant perturbation's mass and inertia scaling against closed forms.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from softslip.build import build
from softslip.control import Gains
from softslip.errors import ParameterError
from softslip.limit_surface import lambda_c_ratio
from softslip.models import model_path
from softslip.planar_object import load_object
from softslip.robot import load_finger
from softslip.robot.perturb import perturb_finger
from softslip.scenario import SCHEMA, load_scenario
from softslip.tip import SoftTip

# Table 2 of the paper (SI units)
TABLE2_TIP = {"R": 0.02, "c": 0.012, "gamma": 0.02, "k": 3.0, "C_eq": 300.0}
TABLE2_MU = {"mu_c": 0.5, "mu_g": 0.1}
TABLE2_LINKS = {"l": (0.025, 0.20, 0.20), "m": (0.02, 0.2, 0.2)}
TABLE2_BOX = {"a": 0.20, "b": 0.15, "W": 0.02, "m_o": 0.1}
# the gains after Eq. 27: K_T,v = 10 I_2, K_T,p = 100 I_2, K_N,v = 20, K_N,p = 100, K_S = 20
PAPER_GAINS = {"K_Tv": 10.0, "K_Tp": 100.0, "K_Nv": 20.0, "K_Np": 100.0, "K_s": 20.0}
# Eq. 27: A = 0.3200, B = -0.0905, a0..a3 = -0.0813, 0, 0.1219, -0.0406; N_c^ini = 0.05 N
PAPER_PATH = {"A": 0.32, "B": -0.0905, "a": [-0.0813, 0.0, 0.1219, -0.0406]}


def test_soft_tip_defaults_are_table_2():
    tip = SoftTip()
    for name, value in TABLE2_TIP.items():
        assert getattr(tip, name) == value, name
    assert SoftTip.paper() == tip


def test_controller_gain_defaults_are_the_papers():
    g = Gains()
    for name, value in PAPER_GAINS.items():
        assert getattr(g, name) == value, name
        assert SCHEMA["controller"][name][2] == value, f"scenario default controller.{name}"


def test_paper_s1_scenario_is_table_2():
    p = load_scenario("paper-s1").params
    for name, value in TABLE2_TIP.items():
        assert p["tip"][name] == value, name
    assert p["tip"]["mu"] == TABLE2_MU["mu_c"] and p["ground"]["mu"] == TABLE2_MU["mu_g"]
    assert p["controller"]["N_ini"] == 0.05
    for name, value in PAPER_GAINS.items():
        assert p["controller"][name] == value, name
    for name, value in PAPER_PATH.items():
        assert p["path"][name] == value, name
    assert p["sim"]["g"] == 9.81


def test_the_shipped_finger_is_table_2():
    """Link i: length l_i (the next joint's offset), mass m_i, COM at l_i / 2 along the rod, and
    inertia m_i l_i^2 / 12 about the two axes across the rod, 0 about it (Table 2)."""
    finger = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    model = finger.model
    lengths = [float(np.linalg.norm(model.jointPlacements[j].translation)) for j in (2, 3)]
    lengths.append(float(np.linalg.norm(
        model.frames[model.getFrameId("tip")].placement.translation)))
    assert lengths == pytest.approx(TABLE2_LINKS["l"], rel=1e-12)
    for j, (l_i, m_i) in enumerate(zip(TABLE2_LINKS["l"], TABLE2_LINKS["m"]), start=1):
        inertia = model.inertias[j]
        assert inertia.mass == pytest.approx(m_i, rel=1e-12)
        assert np.linalg.norm(inertia.lever) == pytest.approx(l_i / 2, rel=1e-12)
        across = np.sort(np.linalg.eigvalsh(inertia.inertia))
        assert across == pytest.approx([0.0, m_i * l_i**2 / 12, m_i * l_i**2 / 12],
                                       rel=1e-9, abs=1e-15)


def test_the_shipped_box_is_table_2():
    box = load_object(model_path("box.urdf"))
    assert (box.a, box.b, box.W) == (TABLE2_BOX["a"], TABLE2_BOX["b"], TABLE2_BOX["W"])
    assert box.mass == pytest.approx(TABLE2_BOX["m_o"], rel=1e-12)
    # I_o = m_o (a^2 + b^2) / 12 = 0.1 (0.04 + 0.0225) / 12
    assert box.I_o == pytest.approx(0.1 * 0.0625 / 12, rel=1e-12)
    # Table 2 prints lambda_g = 0.0674 m and lambda_c = 0.620 r (4 and 3 significant digits)
    assert abs(box.lambda_g - 0.0674) <= 5e-5
    assert abs(lambda_c_ratio(TABLE2_TIP["k"]) - 0.620) <= 5e-4


# ---------------------------------------------------------------------------- Eq. 22
def test_N_des_is_N_ini_plus_K_s_times_the_running_maximum_of_delta_s(make_coupled,
                                                                     sliding_push):
    """Eq. 22 against the records of a run whose slip rises and falls: N_des(t_k) =
    N_ini + K_s max_{j <= k} delta_s(t_j) (the same-step controller reads delta_s at t_k)."""
    cs = make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.1)
    K_s = 20.0
    run = sliding_push(cs, v_tip=(0.03, 0.0, 0.0), K_s=K_s, dt=1e-3, t_end=0.05)
    a = run.arrays
    assert run.ok, run.status
    Phi = np.maximum.accumulate(a["delta_s"])
    assert Phi[-1] > 0.01  # the slip is large enough for K_s Phi to matter (0.2 N and more)
    np.testing.assert_allclose(a["N_des"], cs.N_ini + K_s * Phi, rtol=1e-12, atol=1e-15)


def test_the_recorded_task_acceleration_is_eq21_of_the_recorded_state(make_coupled, sliding_push):
    """Eq. 21 (x-y rows) against the records: a_T = x''_des + K_Tv (x'_des - x_o') +
    K_Tp (x_des - x_o). The path is a constant point (x'_des = x''_des = 0) and the pushed object
    moves (mu_g (m_o g + N) = 0.01 N < mu_c N = 0.025 N), so both gain terms are non-zero.
    Same-step reading: a_cmd(t_k) uses the state at t_k; 1e-12 relative (a few multiply-adds)."""
    cs = make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.01)
    run = sliding_push(cs, v_tip=(0.03, 0.0, 0.0), dt=1e-3, t_end=0.05)
    a = run.arrays
    assert run.ok, run.status
    g = Gains()
    x_des = np.broadcast_to(cs.qo0[:2], a["x_des"].shape)
    np.testing.assert_array_equal(a["x_des"], x_des)
    expected = g.K_Tv * (0.0 - a["v_o"][:, :2]) + g.K_Tp * (x_des - a["q_o"][:, :2])
    assert np.abs(expected).max() > 1e-3  # the object moves: the law is exercised
    np.testing.assert_allclose(a["a_cmd"][:, :2], expected, rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------- Eq. 11 option
def test_paper_slip_kinematics_uses_G_identity_and_consistent_the_lever_arm(make_coupled):
    """Eq. 11 as printed takes the object's twist at its centre (G = I); 'consistent' moves it to
    the contact centre: G[0, 2] = y_o - y_c, G[1, 2] = x_c - x_o."""
    q_o = np.array([0.1, -0.05, 0.3])
    p_c = np.array([0.13, -0.01, 0.02])
    paper = make_coupled(slip_kinematics="paper").system
    consistent = make_coupled(slip_kinematics="consistent").system
    assert paper.slip_kinematics == "paper"
    np.testing.assert_array_equal(paper.G(q_o, p_c), np.eye(3))
    expected = np.eye(3)
    expected[0, 2], expected[1, 2] = -0.05 - (-0.01), 0.13 - 0.1
    np.testing.assert_allclose(consistent.G(q_o, p_c), expected, rtol=0, atol=1e-15)
    # the sliding twist of a tip at rest on a spinning object: -G q_o'
    cs = make_coupled(slip_kinematics="paper")
    v_o = np.array([0.0, 0.0, 1.0])
    for system in (paper, consistent):
        terms = system.finger_terms(cs.q0, np.zeros(3))[0]
        s = system.tip_slip(terms, np.zeros(3), cs.qo0, v_o)
        G = system.G(cs.qo0, terms.p_tip)
        np.testing.assert_allclose(s, -G @ v_o, rtol=1e-12, atol=1e-15)


def test_the_scenario_option_reaches_the_system():
    sc = load_scenario("paper-s1")
    assert build(sc).system.slip_kinematics == "consistent"
    assert build(sc.with_overrides({"sim.slip_kinematics": "paper"})).system.slip_kinematics \
        == "paper"


# ---------------------------------------------------------------------------- plant perturbation
def test_perturbed_links_have_the_thin_rod_inertia_of_their_new_length_and_mass():
    """A thin rod of mass m and length l has m l^2 / 12 about its COM across the rod: scaling
    l by s_l and m by s_m must scale it by s_m s_l^2; the COM moves to s_l l / 2."""
    finger = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    ls, ms = [1.0, 1.5, 0.8], [2.0, 1.0, 0.5]
    pert = perturb_finger(finger, ls, ms)
    for j in (1, 2, 3):
        l_new = TABLE2_LINKS["l"][j - 1] * ls[j - 1]
        m_new = TABLE2_LINKS["m"][j - 1] * ms[j - 1]
        inertia = pert.model.inertias[j]
        assert inertia.mass == pytest.approx(m_new, rel=1e-12)
        assert np.linalg.norm(inertia.lever) == pytest.approx(l_new / 2, rel=1e-12)
        across = np.sort(np.linalg.eigvalsh(inertia.inertia))
        assert across == pytest.approx([0.0, m_new * l_new**2 / 12, m_new * l_new**2 / 12],
                                       rel=1e-9, abs=1e-15)
    # the rest of the finger is the nominal one's (found by the sampled mutmut run)
    assert pert.tip is finger.tip and pert.tip is not None and pert.tip_frame == "tip"
    tip_offset = pert.model.frames[pert.model.getFrameId("tip")].placement.translation
    assert np.linalg.norm(tip_offset) == pytest.approx(0.20 * 0.8, rel=1e-12)
    assert np.linalg.norm(pert.model.jointPlacements[3].translation) == pytest.approx(0.3)
    # its provenance names the nominal finger and both scales (seed-19 survivor: dropped)
    assert pert.source == f"{finger.source} (lengths x {ls}, masses x {ms})"


def test_a_perturbed_finger_keeps_its_locked_joints_and_base_pose():
    finger = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip",
                         locked_joints={"joint1": 0.4}, base_xyz=(0.01, 0.0, 0.0))
    pert = perturb_finger(finger, [1.1, 0.9], [1.0, 1.2])
    assert pert.n == finger.n == 2
    assert pert.locked_joints == {"joint1": 0.4}
    assert tuple(pert.base_xyz) == tuple(finger.base_xyz)


@pytest.mark.parametrize(
    ("length_scale", "mass_scale", "named"),
    [
        ([1.0, 1.0], [1.0, 1.0, 1.0], "link_length_scale must be 3 finite numbers > 0"),
        ([1.0, 0.0, 1.0], [1.0, 1.0, 1.0], "link_length_scale must be 3 finite numbers > 0"),
        ([1.0, 1.0, -0.5], [1.0, 1.0, 1.0], "link_length_scale must be 3 finite numbers > 0"),
        ([math.nan, 1.0, 1.0], [1.0, 1.0, 1.0], "link_length_scale must be 3 finite numbers > 0"),
        ([1.0, 1.0, 1.0], [1.0, 1.0, 0.0], "link_mass_scale must be 3 finite numbers > 0"),
        ([1.0, 1.0, 1.0], [1.0, math.inf, 1.0], "link_mass_scale must be 3 finite numbers > 0"),
    ],
)
def test_a_perturbation_scale_that_is_not_a_positive_number_per_link_is_refused(
        length_scale, mass_scale, named):
    """A link of zero or negative length or mass is no plant; one scale per moving link."""
    finger = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip")
    with pytest.raises(ParameterError, match=re.escape(named)):
        perturb_finger(finger, length_scale, mass_scale)


def test_object_mass_scale_scales_the_box_mass_and_its_yaw_inertia():
    """The box is uniform: I_o = m_o (a^2 + b^2) / 12 must follow a scaled mass."""
    sc = load_scenario("paper-s1").with_overrides({"plant.object_mass_scale": 1.3})
    obj = build(sc).system.obj
    assert obj.mass == pytest.approx(0.13, rel=1e-12)
    assert obj.I_o == pytest.approx(0.13 * (0.2**2 + 0.15**2) / 12, rel=1e-12)
    # the weight (m_o g) follows too: the ground's normal force at rest
    assert obj.mass * obj.g == pytest.approx(0.13 * 9.81, rel=1e-12)
    assert math.isclose(obj.lambda_g, load_object(model_path("box.urdf")).lambda_g)
