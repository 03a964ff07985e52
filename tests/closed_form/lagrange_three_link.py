"""Independent Lagrangian derivation of the three-link soft finger's linkage dynamics.

This module is a *test oracle*: it derives the linkage mass matrix ``M_r(q)`` (3x3) and the
nonlinear terms ``h_r(q, qdot)`` (Coriolis/centrifugal + gravity, 3-vector) of the finger of
Fakhari, Kao, Keshmiri (2019) symbolically with sympy, from the geometric conventions of
``docs/model-notes.md`` only (it never reads the URDF), so that the CI tests can check the
terms that Pinocchio computes from the URDF.

Conventions (world z up, gravity ``g`` along ``-z``):

* Joint 1 at the origin rotates about world z by ``q1``. Link 1 is a vertical rod of length
  ``l1`` with its COM at height ``l1/2``.
* Joint 2 at height ``l1`` pitches in the vertical plane of the finger; ``q2`` is measured from
  the upward vertical and ``q3`` is relative to link 2. With ``e_r = (cos q1, sin q1, 0)``,
  link 2 runs along ``u2 = sin(q2) e_r + cos(q2) e_z`` (length ``l2``), link 3 from the elbow
  along ``u3 = sin(q2+q3) e_r + cos(q2+q3) e_z`` (length ``l3``); COMs at mid-length.
* Orientations: ``R1 = Rz(q1)``, ``R2 = Rz(q1) Ry(q2)``, ``R3 = Rz(q1) Ry(q2+q3)``; the body z
  axis of links 2 and 3 is the rod axis (``R2 e_z = u2``, ``R3 e_z = u3``). Angular velocities:
  ``w1 = q1' e_z``, ``w2 = q1' e_z + q2' e_perp``, ``w3 = q1' e_z + (q2'+q3') e_perp`` with
  ``e_perp = (-sin q1, cos q1, 0)`` (checked against ``skew(w) = R' R^T`` in :func:`derive`).
* Inertias (Table 2): link 1 ``diag(m1 l1^2/12, m1 l1^2/12, 0)`` (zero about its vertical
  axis); links 2 and 3 thin rods ``diag(m l^2/12, m l^2/12, 0)`` in the body frame (zero about
  the rod axis). World inertia ``R I R^T``.

``M = d^2 T / d qdot^2`` and ``h_i = sum_j d^2T/(d qdot_i d q_j) qdot_j - dT/dq_i + dV/dq_i``
(the Euler-Lagrange equations with ``qddot = 0``).

Numerical signatures: ``M(q, params) -> (3, 3)``, ``h(q, qd, params) -> (3,)``,
``T(q, qd, params) -> float`` with ``q``, ``qd`` array-likes of length 3 and ``params`` a dict
with keys ``l1, l2, l3, m1, m2, m3, g`` (missing keys default to :data:`PAPER_PARAMS`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping

import numpy as np
import sympy as sp

#: Table 2 of the paper (lengths in m, masses in kg, g in m/s^2).
PAPER_PARAMS: dict[str, float] = {
    "l1": 0.025,
    "l2": 0.20,
    "l3": 0.20,
    "m1": 0.02,
    "m2": 0.2,
    "m3": 0.2,
    "g": 9.81,
}

_PARAM_NAMES = ("l1", "l2", "l3", "m1", "m2", "m3", "g")


def _rz(a: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _ry(a: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _vee(S: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([S[2, 1], S[0, 2], S[1, 0]])


def _params_tuple(params: Mapping[str, float] | None) -> tuple[float, ...]:
    p = dict(PAPER_PARAMS)
    if params is not None:
        unknown = set(params) - set(_PARAM_NAMES)
        if unknown:
            raise KeyError(f"unknown parameter(s): {sorted(unknown)}")
        p.update(params)
    return tuple(float(p[k]) for k in _PARAM_NAMES)


@functools.lru_cache(maxsize=1)
def _symbolic():
    """Return the symbolic ``(q, qd, params, T, V, M, h)``; cached (sympy is slow)."""
    t = sp.Symbol("t")
    q1, q2, q3 = sp.symbols("q1 q2 q3", real=True)
    qd1, qd2, qd3 = sp.symbols("qd1 qd2 qd3", real=True)
    l1, l2, l3, m1, m2, m3, g = sp.symbols("l1 l2 l3 m1 m2 m3 g", positive=True)
    q = sp.Matrix([q1, q2, q3])
    qd = sp.Matrix([qd1, qd2, qd3])

    ez = sp.Matrix([0, 0, 1])
    er = sp.Matrix([sp.cos(q1), sp.sin(q1), 0])
    eperp = sp.Matrix([-sp.sin(q1), sp.cos(q1), 0])
    u2 = sp.sin(q2) * er + sp.cos(q2) * ez
    u3 = sp.sin(q2 + q3) * er + sp.cos(q2 + q3) * ez

    # COM positions.
    p1 = l1 / 2 * ez
    j2 = l1 * ez
    p2 = j2 + l2 / 2 * u2
    p3 = j2 + l2 * u2 + l3 / 2 * u3
    coms = (p1, p2, p3)

    # Orientations and body inertias.
    R1 = _rz(q1)
    R2 = _rz(q1) * _ry(q2)
    R3 = _rz(q1) * _ry(q2 + q3)
    I1 = sp.diag(m1 * l1**2 / 12, m1 * l1**2 / 12, 0)
    I2 = sp.diag(m2 * l2**2 / 12, m2 * l2**2 / 12, 0)
    I3 = sp.diag(m3 * l3**2 / 12, m3 * l3**2 / 12, 0)

    # Angular velocities as stated in the conventions.
    w1 = qd1 * ez
    w2 = qd1 * ez + qd2 * eperp
    w3 = qd1 * ez + (qd2 + qd3) * eperp

    # Self-checks: rod axes and angular velocities agree with the rotation matrices.
    assert sp.simplify(R2 * ez - u2) == sp.zeros(3, 1)
    assert sp.simplify(R3 * ez - u3) == sp.zeros(3, 1)
    qt = [sp.Function(f"q{i}_t")(t) for i in (1, 2, 3)]
    to_t = dict(zip((q1, q2, q3), qt))
    from_t = {sp.Derivative(qt[i], t): qd[i] for i in range(3)}
    from_t.update({qt[i]: q[i] for i in range(3)})
    for R, w in ((R1, w1), (R2, w2), (R3, w3)):
        Rt = R.subs(to_t)
        S = (Rt.diff(t) * Rt.T).subs(from_t)
        assert sp.simplify(_vee(S) - w) == sp.zeros(3, 1)
        assert sp.simplify(S + S.T) == sp.zeros(3, 3)

    def velocity(p: sp.Matrix) -> sp.Matrix:
        return p.jacobian(q) * qd

    masses = (m1, m2, m3)
    T = sp.Integer(0)
    for m, p, R, Ib, w in zip(masses, coms, (R1, R2, R3), (I1, I2, I3), (w1, w2, w3)):
        v = velocity(p)
        Iw = R * Ib * R.T
        T += sp.Rational(1, 2) * m * (v.T * v)[0, 0] + sp.Rational(1, 2) * (w.T * Iw * w)[0, 0]
    T = sp.simplify(sp.expand(T))
    V = sum(m * g * p[2] for m, p in zip(masses, coms))

    M = sp.hessian(T, qd)
    M = M.applyfunc(sp.simplify)
    dT_dqd = sp.Matrix([T.diff(x) for x in qd])
    h = (
        dT_dqd.jacobian(q) * qd
        - sp.Matrix([T.diff(x) for x in q])
        + sp.Matrix([V.diff(x) for x in q])
    )
    h = h.applyfunc(sp.simplify)
    params = (l1, l2, l3, m1, m2, m3, g)
    return (q1, q2, q3), (qd1, qd2, qd3), params, T, V, M, h


@functools.lru_cache(maxsize=1)
def derive() -> tuple[Callable, Callable, Callable]:
    """Derive and lambdify the linkage dynamics.

    Returns ``(M, h, T)`` with ``M(q, params) -> (3, 3)``, ``h(q, qd, params) -> (3,)`` and
    ``T(q, qd, params) -> float`` (``params`` may be ``None`` for Table 2).
    """
    qs, qds, ps, T, _V, M, h = _symbolic()
    M_l = sp.lambdify((*qs, *ps), M, modules="numpy")
    h_l = sp.lambdify((*qs, *qds, *ps), h, modules="numpy")
    T_l = sp.lambdify((*qs, *qds, *ps), T, modules="numpy")

    def M_fn(q, params: Mapping[str, float] | None = None) -> np.ndarray:
        q = np.asarray(q, dtype=float).reshape(3)
        return np.array(M_l(*q, *_params_tuple(params)), dtype=float).reshape(3, 3)

    def h_fn(q, qd, params: Mapping[str, float] | None = None) -> np.ndarray:
        q = np.asarray(q, dtype=float).reshape(3)
        qd = np.asarray(qd, dtype=float).reshape(3)
        return np.array(h_l(*q, *qd, *_params_tuple(params)), dtype=float).reshape(3)

    def T_fn(q, qd, params: Mapping[str, float] | None = None) -> float:
        q = np.asarray(q, dtype=float).reshape(3)
        qd = np.asarray(qd, dtype=float).reshape(3)
        return float(T_l(*q, *qd, *_params_tuple(params)))

    return M_fn, h_fn, T_fn


def eq29_jacobian(q1: float, q2: float, q3: float, d: float, l2: float, l3: float) -> np.ndarray:
    """The paper's Eq. 29, verbatim.

    Rows ``[v_x, v_y, omega_z, v_z]`` of the fingertip material point at the contact centre
    (``d`` below the tip centre), columns ``[q1', q2', q3', d']``.
    """
    s1, c1 = np.sin(q1), np.cos(q1)
    s2, c2 = np.sin(q2), np.cos(q2)
    s23, c23 = np.sin(q2 + q3), np.cos(q2 + q3)
    J1 = l3 * s23 + l2 * s2
    J2 = l3 * c23 + l2 * c2 - d
    J3 = l3 * c23 - d
    return np.array(
        [
            [-s1 * J1, c1 * J2, c1 * J3, 0.0],
            [c1 * J1, s1 * J2, s1 * J3, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, -l3 * s23 - l2 * s2, -l3 * s23, -1.0],
        ]
    )
