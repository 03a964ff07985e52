"""Check the finger's Pinocchio-based kinematics and dynamics against closed forms.

The oracle is ``tests/closed_form/lagrange_three_link.py``: an independent sympy Lagrangian
derivation of the linkage mass matrix and nonlinear terms from the geometric conventions of
``docs/model-notes.md`` (it never reads the URDF), plus the paper's Eq. 29 written out verbatim.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "closed_form"))

import lagrange_three_link as oracle  # noqa: E402

P = oracle.PAPER_PARAMS
L1, L2, L3 = P["l1"], P["l2"], P["l3"]
M1, M2, M3 = P["m1"], P["m2"], P["m3"]


@pytest.fixture(scope="module")
def finger():
    from softslip.models import model_path
    from softslip.robot import load_finger
    from softslip.tip import SoftTip

    return load_finger(
        model_path("three_link_soft_finger.urdf"), tip_frame="tip", tip=SoftTip.paper()
    )


@pytest.fixture(scope="module")
def dyn():
    return oracle.derive()


def _random_q4(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate([rng.uniform(-np.pi, np.pi, 3), rng.uniform(0.005, 0.02, 1)])


def _random_v4(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate([rng.uniform(-5.0, 5.0, 3), rng.uniform(-0.1, 0.1, 1)])


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b))


# --------------------------------------------------------------------------------------
# Pure-numpy link kinematics (independent of sympy and of Pinocchio).
# --------------------------------------------------------------------------------------
def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _com_positions(q: np.ndarray) -> list[np.ndarray]:
    q1, q2, q3 = q[:3]
    ez = np.array([0.0, 0.0, 1.0])
    er = np.array([np.cos(q1), np.sin(q1), 0.0])
    u2 = np.sin(q2) * er + np.cos(q2) * ez
    u3 = np.sin(q2 + q3) * er + np.cos(q2 + q3) * ez
    return [L1 / 2 * ez, L1 * ez + L2 / 2 * u2, L1 * ez + L2 * u2 + L3 / 2 * u3]


def _com_velocities(q: np.ndarray, qd: np.ndarray) -> list[np.ndarray]:
    """Analytic time derivatives of the COM positions."""
    q1, q2, q3 = q[:3]
    w1, w2, w3 = qd[:3]
    ez = np.array([0.0, 0.0, 1.0])
    er = np.array([np.cos(q1), np.sin(q1), 0.0])
    ep = np.array([-np.sin(q1), np.cos(q1), 0.0])
    du2 = w2 * (np.cos(q2) * er - np.sin(q2) * ez) + np.sin(q2) * w1 * ep
    du3 = (w2 + w3) * (np.cos(q2 + q3) * er - np.sin(q2 + q3) * ez) + np.sin(q2 + q3) * w1 * ep
    return [np.zeros(3), L2 / 2 * du2, L2 * du2 + L3 / 2 * du3]


def _numpy_kinetic_energy(q: np.ndarray, qd: np.ndarray) -> float:
    q1, q2, q3 = q[:3]
    ez = np.array([0.0, 0.0, 1.0])
    ep = np.array([-np.sin(q1), np.cos(q1), 0.0])
    rots = [_rz(q1), _rz(q1) @ _ry(q2), _rz(q1) @ _ry(q2 + q3)]
    inertias = [
        np.diag([M1 * L1**2 / 12, M1 * L1**2 / 12, 0.0]),
        np.diag([M2 * L2**2 / 12, M2 * L2**2 / 12, 0.0]),
        np.diag([M3 * L3**2 / 12, M3 * L3**2 / 12, 0.0]),
    ]
    omegas = [qd[0] * ez, qd[0] * ez + qd[1] * ep, qd[0] * ez + (qd[1] + qd[2]) * ep]
    T = 0.0
    for m, v, R, Ib, w in zip((M1, M2, M3), _com_velocities(q, qd), rots, inertias, omegas):
        T += 0.5 * m * v @ v + 0.5 * w @ (R @ Ib @ R.T) @ w
    return float(T)


def _closed_form_tip(q: np.ndarray) -> np.ndarray:
    q1, q2, q3 = q[:3]
    rho = L2 * np.sin(q2) + L3 * np.sin(q2 + q3)
    z = L1 + L2 * np.cos(q2) + L3 * np.cos(q2 + q3)
    return np.array([rho * np.cos(q1), rho * np.sin(q1), z])


def _closed_form_tip_jacobian(q: np.ndarray) -> np.ndarray:
    q1, q2, q3 = q[:3]
    s1, c1 = np.sin(q1), np.cos(q1)
    rho = L2 * np.sin(q2) + L3 * np.sin(q2 + q3)
    drho2 = L2 * np.cos(q2) + L3 * np.cos(q2 + q3)
    drho3 = L3 * np.cos(q2 + q3)
    return np.array(
        [
            [-rho * s1, drho2 * c1, drho3 * c1],
            [rho * c1, drho2 * s1, drho3 * s1],
            [0.0, -(L2 * np.sin(q2) + L3 * np.sin(q2 + q3)), -L3 * np.sin(q2 + q3)],
        ]
    )


# --------------------------------------------------------------------------------------
# Self-checks of the oracle (no finger needed).
# --------------------------------------------------------------------------------------
def test_oracle_kinetic_energy_matches_numpy_link_sum(dyn):
    M_fn, _h_fn, T_fn = dyn
    rng = np.random.default_rng(101)
    for _ in range(100):
        q = rng.uniform(-np.pi, np.pi, 3)
        qd = rng.uniform(-5.0, 5.0, 3)
        T_np = _numpy_kinetic_energy(q, qd)
        assert abs(T_fn(q, qd) - T_np) <= 1e-12 * T_np
        assert abs(0.5 * qd @ M_fn(q) @ qd - T_np) <= 1e-12 * T_np


def test_oracle_com_velocities_match_finite_differences():
    rng = np.random.default_rng(102)
    eps = 1e-6
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 3)
        qd = rng.uniform(-5.0, 5.0, 3)
        plus, minus = _com_positions(q + eps * qd), _com_positions(q - eps * qd)
        for vp, vm, va in zip(plus, minus, _com_velocities(q, qd)):
            fd = (vp - vm) / (2 * eps)
            assert np.max(np.abs(fd - va)) <= 1e-7 * (1.0 + qd @ qd)


def test_oracle_energy_balance(dyn):
    """Passivity: qd . (h(q, qd) - g(q)) = 0.5 qd^T Mdot qd, and g = dV/dq."""
    M_fn, h_fn, _T_fn = dyn
    rng = np.random.default_rng(103)
    eps = 1e-6

    def V(x):
        return P["g"] * sum(m * p[2] for m, p in zip((M1, M2, M3), _com_positions(x)))

    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 3)
        qd = rng.uniform(-5.0, 5.0, 3)
        grav = h_fn(q, np.zeros(3))
        Mdot = (M_fn(q + eps * qd) - M_fn(q - eps * qd)) / (2 * eps)
        lhs = qd @ (h_fn(q, qd) - grav)
        rhs = 0.5 * qd @ Mdot @ qd
        assert abs(lhs - rhs) <= 1e-7 * (1.0 + abs(rhs))
        gfd = np.array([(V(q + eps * e) - V(q - eps * e)) / (2 * eps) for e in np.eye(3)])
        assert np.max(np.abs(gfd - grav)) <= 1e-8


def test_oracle_eq29_is_rolling_contact_point_velocity():
    """Eq. 29 is the velocity of the material point d below o_tip (rolling term included)."""
    rng = np.random.default_rng(104)
    for _ in range(50):
        q = _random_q4(rng)
        J = oracle.eq29_jacobian(*q, L2, L3)
        Jt = _closed_form_tip_jacobian(q)
        e_r = np.array([np.cos(q[0]), np.sin(q[0]), 0.0])
        # v_contact = v_tip + omega x (-d e_z) - d' e_z, omega x (-d e_z) = -d (q2'+q3') e_r
        expected = np.zeros((4, 4))
        expected[[0, 1, 3], :3] = Jt
        expected[0:2, 1] -= q[3] * e_r[:2]
        expected[0:2, 2] -= q[3] * e_r[:2]
        expected[2, 0] = 1.0
        expected[3, 3] = -1.0
        assert np.max(np.abs(J - expected)) <= 1e-15


# --------------------------------------------------------------------------------------
# The finger against the closed forms.
# --------------------------------------------------------------------------------------
def test_contact_jacobian_matches_eq29(finger):
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(250):
        q = _random_q4(rng)
        J = np.asarray(finger.contact_jacobian(q))
        assert J.shape == (4, 4)
        worst = max(worst, float(np.max(np.abs(J - oracle.eq29_jacobian(*q, L2, L3)))))
    assert worst <= 1e-12, worst


def test_mass_matrix_and_nonlinear_effects_match_lagrange(finger, dyn):
    M_fn, h_fn, _T_fn = dyn
    assert finger.n == 3
    rng = np.random.default_rng(2)
    for _ in range(120):
        q, v = _random_q4(rng), _random_v4(rng)
        M = np.asarray(finger.mass_matrix(q))
        assert M.shape == (4, 4)
        assert np.all(M[3, :] == 0.0) and np.all(M[:, 3] == 0.0)
        assert _rel(M[:3, :3], M_fn(q[:3])) <= 1e-10
        nle = np.asarray(finger.nonlinear_effects(q, v))
        assert nle.shape == (4,)
        assert _rel(nle[:3], h_fn(q[:3], v[:3])) <= 1e-10
        row4 = finger.tip.C_eq * v[3] - finger.tip.N_el(q[3])
        assert abs(nle[3] - row4) <= 1e-12 * max(abs(row4), 1e-12)


def test_gravity_only_matches_lagrange(finger, dyn):
    _M_fn, h_fn, _T_fn = dyn
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = _random_q4(rng)
        v = np.zeros(4)
        nle = np.asarray(finger.nonlinear_effects(q, v))
        g_ref = h_fn(q[:3], np.zeros(3))
        assert np.max(np.abs(nle[:3] - g_ref)) <= 1e-10 * (1.0 + np.linalg.norm(g_ref))


def test_kinetic_energy_matches_link_sum(finger, dyn):
    _M_fn, _h_fn, T_fn = dyn
    rng = np.random.default_rng(4)
    for _ in range(100):
        q, v = _random_q4(rng), _random_v4(rng)
        M = np.asarray(finger.mass_matrix(q))
        T_quad = 0.5 * v @ M @ v
        T_api = float(finger.kinetic_energy(q, v))
        T_sym = T_fn(q[:3], v[:3])
        T_np = _numpy_kinetic_energy(q, v)
        assert abs(T_api - T_quad) <= 1e-12 * T_np
        assert abs(T_quad - T_sym) <= 1e-10 * T_np
        assert abs(T_quad - T_np) <= 1e-10 * T_np


def test_contact_jacobian_dot_times_v_matches_finite_difference(finger):
    rng = np.random.default_rng(5)
    eps = 1e-6
    for _ in range(100):
        q, v = _random_q4(rng), _random_v4(rng)
        Jp = np.asarray(finger.contact_jacobian(q + eps * v))
        Jm = np.asarray(finger.contact_jacobian(q - eps * v))
        fd = (Jp - Jm) / (2 * eps) @ v
        Jdv = np.asarray(finger.contact_jacobian_dot_times_v(q, v))
        assert Jdv.shape == (4,)
        assert np.max(np.abs(Jdv - fd)) <= 1e-6 * (1.0 + v @ v)


def test_tip_jacobian_dot_times_v_matches_finite_difference(finger):
    rng = np.random.default_rng(6)
    eps = 1e-6
    for _ in range(100):
        q, v = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-5.0, 5.0, 3)
        Jp = np.asarray(finger.tip_jacobian(q + eps * v))
        Jm = np.asarray(finger.tip_jacobian(q - eps * v))
        fd = (Jp - Jm) / (2 * eps) @ v
        Jdv = np.asarray(finger.tip_jacobian_dot_times_v(q, v))
        assert Jdv.shape == (3,)
        assert np.max(np.abs(Jdv - fd)) <= 1e-6 * (1.0 + v @ v)


def test_tip_position_and_jacobian_closed_form(finger):
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 3)
        p = np.asarray(finger.tip_position(q))
        assert p.shape == (3,)
        assert np.max(np.abs(p - _closed_form_tip(q))) <= 1e-14
        J = np.asarray(finger.tip_jacobian(q))
        assert J.shape == (3, 3)
        assert np.max(np.abs(J - _closed_form_tip_jacobian(q))) <= 1e-13


def test_the_terms_of_one_pass_are_separate_quantities(finger):
    """compute() fills one buffer whose views are the terms: each view must be its own
    quantity. Against independent computations at one state: J_t' q' by finite differences of
    J_t, p_tip from the tip frame's own placement, and n_compute counting the calls from 0."""
    from softslip.models import model_path
    from softslip.robot import load_finger
    from softslip.tip import SoftTip

    fresh = load_finger(model_path("three_link_soft_finger.urdf"), tip_frame="tip", tip=SoftTip())
    assert fresh.n_compute == 0
    rng = np.random.default_rng(11)
    eps = 1e-6
    for _ in range(5):
        q, v = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-5.0, 5.0, 3)
        Jp, Jm = fresh.tip_jacobian(q + eps * v), fresh.tip_jacobian(q - eps * v)
        fd = (np.asarray(Jp) - np.asarray(Jm)) / (2 * eps) @ v
        p = np.asarray(fresh.tip_position(q))
        calls = fresh.n_compute
        t = fresh.compute(q, v, fresh.tip.R, 0.0)
        assert fresh.n_compute == calls + 1
        assert np.max(np.abs(t.Jt_dot_v - fd)) <= 1e-6 * (1.0 + v @ v)
        np.testing.assert_allclose(t.p_tip, p, rtol=0, atol=1e-15)
