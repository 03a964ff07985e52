"""Compiled arithmetic of one evaluation of the step loop (numba, nopython, cached on disk).

Each kernel is one piece of the paper's per-state arithmetic, written into preallocated arrays:

* :func:`finger_rows`: the contact Jacobian J and J' q' of Eq. 29 (the material point at the
  contact centre c = o_tip - d e_z) from the tip frame's Pinocchio Jacobian and classical
  acceleration, and the copies of M, h that fill the finger's terms (Eq. 12).
* :func:`tip_kinematics`: the map G and the tip's sliding twist s_c = J q_r' - G q_o' (Eq. 11).
* :func:`exact_torque`: the paper controller's feed-forward torque for a well-conditioned square
  J_t (Eq. 18-19): q_r'' = J_t^-1 (a - J_t' q_r'), tau_ff = M_r q_r'' + h_r, K = -J_c^T.
* :func:`assemble_solve`: Eq. 26 for given Table-1 rows (Eq. 7, passed as numbers, so that any
  friction law plugs in), the regularisation of two stationary contacts (softslip.system), and
  its solution by Gaussian elimination with partial pivoting.
* :func:`ellipsoid_slippage_row`: the ellipsoid's slippage column of Table 1 (Eq. 5), continued
  through a reversal within a step (softslip.system._continued).
* :func:`rates`: dy/dt of the simulator's state from a solution of Eq. 26.

Pinocchio stays the one source of rigid-body terms (CRBA, RNEA, frame Jacobians and
accelerations): the kernels only rearrange its outputs. The kernels use no fast-math flags, so
every operation is the IEEE operation Python would do; sums of products may be ordered
differently from numpy's BLAS calls (a few ulp; benchmarks/compare_commits.py bounds the effect
on every scenario's metrics). ``cache=True`` stores the machine code in ``__pycache__`` beside
this file, or in numba's user cache folder when that is read-only (an installed wheel).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# contact modes as the kernels see them (softslip.contact.ContactState values)
STATIONARY, INCIPIENT, SLIPPAGE = 0, 1, 2
REG_EPS = 1e-9
DECOUPLED_TOL = 1e-9
COND_MAX = 1e12


@njit(cache=True)
def finger_rows(J6, acc, w, p_tip, Mr, nle, d, d_dot, h_tip, M, h, J, Jdot_v, J_t, Jt_dot_v, p_out, w_out):
    """Fill a FingerTerms' arrays (Eq. 12, 29) from one Pinocchio pass.

    J6: (6, n) LOCAL_WORLD_ALIGNED Jacobian of o_tip, rows [v (3), omega (3)]; acc: (6,) its
    classical acceleration [a (3), alpha (3)]; w: (3,) its angular velocity; Mr, nle: CRBA and
    RNEA of the linkage; h_tip: the soft tip's row ``C_eq d' - N_el(d)``.

    Eq. 29 rows [v_x, v_y, omega_z, v_z] of the material point at c = o_tip - d e_z:
    v_c = v_tip + omega x (-d e_z), and d/dt [omega x (-d e_z)] = alpha x (-d e_z) + omega x (-d' e_z).
    """
    n = J6.shape[1]
    for i in range(n):
        for j in range(n):
            M[i, j] = Mr[i, j]
        h[i] = nle[i]
        J[0, i] = J6[0, i] - d * J6[4, i]
        J[1, i] = J6[1, i] + d * J6[3, i]
        J[2, i] = J6[5, i]
        J[3, i] = J6[2, i]
        J_t[0, i] = J6[0, i]
        J_t[1, i] = J6[1, i]
        J_t[2, i] = J6[2, i]
    h[n] = h_tip
    Jdot_v[0] = acc[0] - d * acc[4] - d_dot * w[1]
    Jdot_v[1] = acc[1] + d * acc[3] + d_dot * w[0]
    Jdot_v[2] = acc[5]
    Jdot_v[3] = acc[2]
    for k in range(3):
        Jt_dot_v[k] = acc[k]
        p_out[k] = p_tip[k]
        w_out[k] = w[k]


@njit(cache=True)
def tip_kinematics(J, p_tip, v_r, q_o, v_o, consistent, G, s_c):
    """G and the tip's sliding twist s_c = J[:3, :n] q_r' - G q_o' (Eq. 11) [m/s, m/s, rad/s].

    G maps the object's rates to the twist of its material point at the contact centre:
    ``G = B_c^T B`` (consistent) or the identity (the paper's Eq. 11).
    """
    n = v_r.shape[0]
    for i in range(3):
        for k in range(3):
            G[i, k] = 1.0 if i == k else 0.0
    if consistent:
        G[0, 2] = q_o[1] - p_tip[1]
        G[1, 2] = p_tip[0] - q_o[0]
    for i in range(3):
        s = 0.0
        for j in range(n):
            s += J[i, j] * v_r[j]
        g = 0.0
        for k in range(3):
            g += G[i, k] * v_o[k]
        s_c[i] = s - g


@njit(cache=True)
def _gauss(A, b, x, W):
    """x = A^-1 b by Gaussian elimination with partial pivoting on the copy W of A.

    Returns False for an exactly zero pivot or a non-finite x (the caller then lets numpy's
    LAPACK path decide, so the error and its message stay numpy's).
    """
    m = A.shape[0]
    for i in range(m):
        for j in range(m):
            W[i, j] = A[i, j]
        x[i] = b[i]
    for k in range(m):
        p = k
        amax = abs(W[k, k])
        for i in range(k + 1, m):
            v = abs(W[i, k])
            if v > amax:
                amax = v
                p = i
        if not amax > 0.0:
            return False
        if p != k:
            for j in range(k, m):
                tmp = W[k, j]
                W[k, j] = W[p, j]
                W[p, j] = tmp
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
        piv = W[k, k]
        for i in range(k + 1, m):
            f = W[i, k] / piv
            if f != 0.0:
                for j in range(k + 1, m):
                    W[i, j] -= f * W[k, j]
                x[i] -= f * x[k]
    for k in range(m - 1, -1, -1):
        s = x[k]
        for j in range(k + 1, m):
            s -= W[k, j] * x[j]
        x[k] = s / W[k, k]
    for i in range(m):
        if not math.isfinite(x[i]):
            return False
    return True


@njit(cache=True)
def exact_torque(J_t, rhs, M, h, J, sigma_min, qdd, W, tau_ff, K):
    """Eq. 18-19 for a 3x3 J_t that surely has sigma_3 >= sigma_min; False when not sure.

    sigma_3 = |det J_t| / (sigma_1 sigma_2) >= 2 |det J_t| / |J_t|_F^2 (a margin of 1e-9
    relative keeps the answer the SVD's); an inconclusive bound is left to the caller's SVD path.
    Then q_r'' = J_t^-1 rhs (rhs = a - J_t' q_r'), tau_ff = M_r q_r'' + h_r and K = -J_c^T.
    """
    n = J_t.shape[1]
    if n != 3:
        return False
    a, b, c = J_t[0, 0], J_t[0, 1], J_t[0, 2]
    d, e, f = J_t[1, 0], J_t[1, 1], J_t[1, 2]
    g, hh, i = J_t[2, 0], J_t[2, 1], J_t[2, 2]
    det = a * (e * i - f * hh) - b * (d * i - f * g) + c * (d * hh - e * g)
    fro2 = a * a + b * b + c * c + d * d + e * e + f * f + g * g + hh * hh + i * i
    if not 2.0 * abs(det) >= sigma_min * fro2 * (1.0 + 1e-9):
        return False
    if not _gauss(J_t, rhs, qdd, W):
        return False
    for r in range(n):
        s = 0.0
        for k in range(n):
            s += M[r, k] * qdd[k]
        tau_ff[r] = s + h[r]
        for k in range(4):
            K[r, k] = -J[k, r]
    return True


@njit(cache=True)
def assemble_solve(A, b, M, h, J, Jdot_v, J_t, v_r, q_o, v_o, p_tip, G, tau0, K, rows, modes,
                   lam_c, lam_g, consistent, x, W):
    """Eq. 26 for the given Table-1 rows, then its solution x (module docstring of system.py).

    Rows (n: joints): finger (Eq. 12.1) ``M q'' - (J^T + B K) F_c = B tau0 - h``; object
    (Eq. 12.2, only B_c's state-dependent row; the constant entries are in A already); contact
    (Eq. 12.3) ``J q'' - B q_s'' - G q_o'' = -J' q' + G' q_o'``; tip and ground laws (Eq. 12.4,
    12.5, Eq. 7) ``beta_1 X'' + beta_21 F + beta_22 N = 0`` with ``rows[k] = [beta_1, beta_21,
    beta_22 (3)]`` of the tip (k = 0) and the ground (k = 1).

    Two stationary contacts under a (near) perfect position source make Eq. 26 singular or
    badly conditioned: then the stationary rows are regularised, ``q_s'' + eps W^-1 F = 0``.
    Returns (solved, regularised); solved is False when the elimination met a zero pivot or a
    non-finite result (the caller then solves through numpy, which raises its own error).
    """
    n = J.shape[1] - 1
    o = n + 1
    c0 = n + 5
    for i in range(n + 1):
        for j in range(n + 1):
            A[i, j] = M[i, j]
        for k in range(4):
            A[i, n + 7 + k] = -J[k, i]
        b[i] = -h[i]
    for i in range(n):
        for k in range(4):
            A[i, n + 7 + k] -= K[i, k]
        b[i] += tau0[i]
    A[o + 2, n + 7] = q_o[1] - p_tip[1]
    A[o + 2, n + 8] = p_tip[0] - q_o[0]
    for k in range(4):
        for j in range(n + 1):
            A[c0 + k, j] = J[k, j]
        b[c0 + k] = -Jdot_v[k]
    for k in range(3):
        for j in range(3):
            A[c0 + k, n + 4 + j] = -G[k, j]
    if consistent:
        # d/dt of G: G[0,2] = y_o - y_c, G[1,2] = x_c - x_o, with c' = the tip centre's rate
        px = 0.0
        py = 0.0
        for j in range(n):
            px += J_t[0, j] * v_r[j]
            py += J_t[1, j] * v_r[j]
        b[c0] += (v_o[1] - py) * v_o[2]
        b[c0 + 1] += (px - v_o[0]) * v_o[2]
    for c in range(2):
        r0 = n + 9 + 3 * c
        i0 = n + 1 + 3 * c
        f0 = n + 7 + 4 * c
        for k in range(3):
            A[r0 + k, i0 + k] = rows[c, 0]
            A[r0 + k, f0 + k] = rows[c, 1]
            A[r0 + k, f0 + 3] = rows[c, 2 + k]
    regularised = False
    if modes[0] == STATIONARY and modes[1] == STATIONARY:
        coupling = 0.0
        jmax = 0.0
        for i in range(n):
            for k in range(3):
                coupling = max(coupling, abs(A[i, n + 7 + k]))
                jmax = max(jmax, abs(J[k, i]))
        singular = coupling <= DECOUPLED_TOL * (1.0 + jmax)
        if not singular:
            # a model error may leave F_c in only some finger rows: test the conditioning
            singular = np.linalg.cond(A) > COND_MAX
        if singular:
            regularised = True
            for c in range(2):
                r0 = n + 9 + 3 * c
                f0 = n + 7 + 4 * c
                lam = lam_c if c == 0 else lam_g
                A[r0, f0] = REG_EPS
                A[r0 + 1, f0 + 1] = REG_EPS
                A[r0 + 2, f0 + 2] = REG_EPS / (lam * lam)
    return _gauss(A, b, x, W), regularised
