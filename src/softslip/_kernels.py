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

from ._aot import njit

# contact modes as the kernels see them (softslip.contact.ContactState values)
STATIONARY, INCIPIENT, SLIPPAGE = 0, 1, 2
REG_EPS = 1e-9
DECOUPLED_TOL = 1e-9
COND_MAX = 1e12
# return codes of assemble_solve / finish_solve
SOLVED, SOLVED_REGULARISED, FAILED, NEEDS_COND = 0, 1, 2, 3


@njit(cache=True)
def finger_rows(J6, acc, w, p_tip, Mr, nle, v_r, from_plane, z_or_d, d_dot, buf):
    """Fill a FingerTerms' arrays (Eq. 12, 29) from one Pinocchio pass; returns (d, d').

    J6: (6, n) LOCAL_WORLD_ALIGNED Jacobian of o_tip, rows [v (3), omega (3)]; acc: (6,) its
    classical acceleration [a (3), alpha (3)]; w: (3,) its angular velocity; Mr, nle: CRBA and
    RNEA of the linkage. With ``from_plane`` d and d' follow from the contact constraint
    (Eq. 12.3, row 4): d = z_tip - z_plane (``z_or_d`` is the plane's height) and
    d' = z_tip' = J6[2] q_r'; otherwise ``z_or_d`` is d and ``d_dot`` is d'.

    ``buf`` holds the terms' arrays one after the other (softslip.robot.finger.Finger):
    M (n+1, n+1), h (n+1), J (4, n+1), J' q' (4), J_t (3, n), J_t' q_r' (3), p_tip (3),
    omega (3); the soft tip's entry h[n] = C_eq d' - N_el(d) is written by the caller, and
    J's constant last column is left as it is.

    Eq. 29 rows [v_x, v_y, omega_z, v_z] of the material point at c = o_tip - d e_z:
    v_c = v_tip + omega x (-d e_z), and d/dt [omega x (-d e_z)] = alpha x (-d e_z) + omega x (-d' e_z).
    """
    n = J6.shape[1]
    if from_plane:
        d = p_tip[2] - z_or_d
        d_dot = 0.0
        for i in range(n):
            d_dot += J6[2, i] * v_r[i]
    else:
        d = z_or_d
    M, h, J, Jdot_v, J_t, Jt_dot_v, p_out, w_out = terms_views(buf, n)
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
    Jdot_v[0] = acc[0] - d * acc[4] - d_dot * w[1]
    Jdot_v[1] = acc[1] + d * acc[3] + d_dot * w[0]
    Jdot_v[2] = acc[5]
    Jdot_v[3] = acc[2]
    for k in range(3):
        Jt_dot_v[k] = acc[k]  # J_t' q_r'
        p_out[k] = p_tip[k]
        w_out[k] = w[k]
    return d, d_dot


@njit(cache=True)
def terms_views(buf, n):
    """The FingerTerms arrays in Finger's one buffer (softslip.robot.finger.Finger), in order:
    M (n+1, n+1), h (n+1), J (4, n+1), J' q' (4), J_t (3, n), J_t' q_r' (3), p_tip (3),
    omega (3)."""
    m = n + 1
    o = m * m
    M = buf[0:o].reshape((m, m))
    h = buf[o : o + m]
    o += m
    J = buf[o : o + 4 * m].reshape((4, m))
    o += 4 * m
    Jdot_v = buf[o : o + 4]
    o += 4
    J_t = buf[o : o + 3 * n].reshape((3, n))
    o += 3 * n
    return M, h, J, Jdot_v, J_t, buf[o : o + 3], buf[o + 3 : o + 6], buf[o + 6 : o + 9]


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
def paper_command(x_des, xd_des, xdd_des, q_o, v_o, v_r, p_tip, J_t_plant, d_des, plane_z,
                  K_Tv, K_Tp, K_Nv, K_Np, Jt_dot_v, a, rhs):
    """The commanded tip acceleration a of Eq. 20-21, 24 and rhs = a - J_t' q_r' (Eq. 19).

    Tangential rows track the OBJECT: ``a_T = X''_des + K_Tv (X'_des - X'_o) + K_Tp (X_des - X_o)``;
    the normal row holds the tip centre at d_des above the contact plane (Eq. 24, X'_des,N = 0):
    ``a_N = K_Nv (0 - z_t') + K_Np (z_c + d_des - z_t)``, with z_t, z_t' of the plant's tip.
    """
    for k in range(2):
        a[k] = xdd_des[k] + K_Tv * (xd_des[k] - v_o[k]) + K_Tp * (x_des[k] - q_o[k])
    zd_t = 0.0
    for j in range(v_r.shape[0]):
        zd_t += J_t_plant[2, j] * v_r[j]
    a[2] = K_Nv * (0.0 - zd_t) + K_Np * (plane_z + d_des - p_tip[2])
    for k in range(3):
        rhs[k] = a[k] - Jt_dot_v[k]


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
def assemble_solve(A, b, M, h, J, Jdot_v, J_t, v_r, q_o, v_o, p_tip, G, tau0, K, rows, mode_c,
                   mode_g, lam_c, lam_g, consistent, x, W):
    """Eq. 26 for the given Table-1 rows, then its solution x (module docstring of system.py).

    Rows (n: joints): finger (Eq. 12.1) ``M q'' - (J^T + B K) F_c = B tau0 - h``; object
    (Eq. 12.2, only B_c's state-dependent row; the constant entries are in A already); contact
    (Eq. 12.3) ``J q'' - B q_s'' - G q_o'' = -J' q' + G' q_o'``; tip and ground laws (Eq. 12.4,
    12.5, Eq. 7) ``beta_1 X'' + beta_21 F + beta_22 N = 0`` with ``rows[k] = [beta_1, beta_21,
    beta_22 (3)]`` of the tip (k = 0) and the ground (k = 1).

    Two stationary contacts under a (near) perfect position source make Eq. 26 singular or
    badly conditioned: then the stationary rows are regularised (:func:`finish_solve`).
    Returns SOLVED, SOLVED_REGULARISED, FAILED (a zero pivot or a non-finite x: the caller then
    solves through numpy, which raises its own error) or NEEDS_COND (two stationary contacts
    whose coupling leaves the conditioning to be tested; A and b are assembled, x is not set).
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
    if mode_c == STATIONARY and mode_g == STATIONARY:
        coupling = 0.0
        jmax = 0.0
        for i in range(n):
            for k in range(3):
                coupling = max(coupling, abs(A[i, n + 7 + k]))
                jmax = max(jmax, abs(J[k, i]))
        if coupling <= DECOUPLED_TOL * (1.0 + jmax):
            return finish_solve(A, b, x, W, lam_c, lam_g, True)
        # a model error may leave F_c in only some finger rows: the caller tests the
        # conditioning (numpy's SVD) and calls finish_solve
        return NEEDS_COND
    return finish_solve(A, b, x, W, lam_c, lam_g, False)


@njit(cache=True)
def finish_solve(A, b, x, W, lam_c, lam_g, regularise):
    """Solve the assembled Eq. 26, after regularising the two stationary contacts' rows if asked:
    ``q_s'' + eps W^-1 F = 0`` (eps = 1e-9, W^-1 = diag(1, 1, 1/lambda^2)).

    Returns SOLVED, SOLVED_REGULARISED or FAILED (see assemble_solve).
    """
    if regularise:
        n = A.shape[0] - 15
        for c in range(2):
            r0 = n + 9 + 3 * c
            f0 = n + 7 + 4 * c
            lam = lam_c if c == 0 else lam_g
            A[r0, f0] = REG_EPS
            A[r0 + 1, f0 + 1] = REG_EPS
            A[r0 + 2, f0 + 2] = REG_EPS / (lam * lam)
    if not _gauss(A, b, x, W):
        return FAILED
    return SOLVED_REGULARISED if regularise else SOLVED


@njit(cache=True)
def ellipsoid_row(mode, ref, s, mu, lam, out):
    """The ellipsoid's column of Table 1 (EllipsoidLaw) as [beta_1, beta_21, beta_22 (3)].

    Stationary: [1, 0, 0]. Incipient slip along the stationary wrench f_bar = ref:
    beta_22 = -mu [f_x, f_y, m_z] / sqrt(f_x^2 + f_y^2 + (m_z / lambda)^2). Slippage (Eq. 5):
    beta_22 = mu [x', y', lambda^2 theta'] / |s'|_lambda, with the sliding twist continued
    through a reversal within a step (softslip.system._continued: flipped once it points against
    the step's start twist ref). Returns False where the Python law raises (a zero twist or a
    zero stationary wrench): the caller then asks the law itself, which names the error.
    """
    if mode == STATIONARY:
        out[0] = 1.0
        out[1] = 0.0
        out[2] = 0.0
        out[3] = 0.0
        out[4] = 0.0
        return True
    out[0] = 0.0
    out[1] = 1.0
    if mode == INCIPIENT:
        size = math.sqrt(ref[0] * ref[0] + ref[1] * ref[1] + (ref[2] / lam) * (ref[2] / lam))
        if size == 0.0:
            return False
        k = -mu / size
        out[2] = k * ref[0]
        out[3] = k * ref[1]
        out[4] = k * ref[2]
        return True
    s0, s1, s2 = s[0], s[1], s[2]
    dot = s0 * ref[0] + s1 * ref[1] + lam * lam * s2 * ref[2]
    if dot < 0.0:
        s0, s1, s2 = -s0, -s1, -s2
    elif dot == 0.0 and not (s0 != 0.0 or s1 != 0.0 or s2 != 0.0):
        s0, s1, s2 = ref[0], ref[1], ref[2]
    speed = math.sqrt(s0 * s0 + s1 * s1 + (lam * s2) * (lam * s2))
    if speed == 0.0:
        return False
    k = mu / speed
    out[2] = k * s0
    out[3] = k * s1
    out[4] = k * lam * lam * s2
    return True


@njit(cache=True)
def rates(n, y, qdd, qodd, F_c, F_g, tau, s_c, ground_stationary, C_eq, d_dot, yd):
    """dy/dt of y = [q_r, q_r', q_o, q_o', energy integrals] from a solution of Eq. 26 (n joints).

    The integrals' rates are the joint power tau . q_r', the tip's friction power F_c . s_c,
    the ground's friction power F_g . q_o' and the damper's -C_eq d'^2. A stationary ground
    contact has exactly zero object acceleration (a regularised solve leaves O(1e-9) residues
    that would creep).
    """
    for i in range(n):
        yd[i] = y[n + i]
        yd[n + i] = qdd[i]
    o = 2 * n
    p_g = 0.0
    for k in range(3):
        yd[o + k] = y[o + 3 + k]
        yd[o + 3 + k] = 0.0 if ground_stationary else qodd[k]
        p_g += F_g[k] * y[o + 3 + k]
    p_tau = 0.0
    for i in range(n):
        p_tau += tau[i] * y[n + i]
    p_c = 0.0
    if n:
        for k in range(3):
            p_c += F_c[k] * s_c[k]
    e = 2 * n + 6
    yd[e] = p_tau
    yd[e + 1] = p_c
    yd[e + 2] = p_g
    yd[e + 3] = -C_eq * d_dot * d_dot if n else 0.0


@njit(cache=True)
def torque(tau0, K, F_c, tau):
    """tau = tau0 + K F_c (DriveOutput: the joint torques for the tip wrench F_c) [N m], the
    one summation order of every solve (compiled stages and System.solve)."""
    for i in range(tau0.shape[0]):
        s = 0.0
        for k in range(4):
            s += K[i, k] * F_c[k]
        tau[i] = tau0[i] + s


@njit(cache=True)
def stage_rates(A, b, x, W, M, h, J, Jdot_v, J_t, p_tip, y, G, s_c, tau0, K, hyp, rows,
                mu_c, lam_c, mu_g, lam_g, consistent, C_eq, d_dot, tau, yd):
    """One RK4 stage under frozen Table-1 hypotheses: rows, Eq. 26, its solve and dy/dt.

    ``hyp[c] = [mode, compiled, ref (3), no ref]`` per contact (tip c = 0, ground c = 1): compiled
    rows come from :func:`ellipsoid_row`, the others are given in ``rows[c]`` (Eq. 7 numbers
    of any friction law). Then :func:`assemble_solve`, tau = tau0 + K F_c, and :func:`rates`.
    Returns 0, or 1 (a law row the Python law must report) or 2 (an elimination that numpy
    must report, or a conditioning test): the caller then takes System.solve, which does it.
    """
    n = J.shape[1] - 1
    v_o = y[2 * n + 3 : 2 * n + 6]
    for c in range(2):
        if hyp[c, 1] != 0.0:
            s = s_c if c == 0 else v_o
            mu = mu_c if c == 0 else mu_g
            lam = lam_c if c == 0 else lam_g
            ref = s if hyp[c, 5] != 0.0 else hyp[c, 2:5]
            if not ellipsoid_row(int(hyp[c, 0]), ref, s, mu, lam, rows[c]):
                return 1
    mode_g = int(hyp[1, 0])
    code = assemble_solve(A, b, M, h, J, Jdot_v, J_t, y[n : 2 * n], y[2 * n : 2 * n + 3], v_o,
                          p_tip, G, tau0, K, rows, int(hyp[0, 0]), mode_g, lam_c, lam_g,
                          consistent, x, W)
    if code == FAILED or code == NEEDS_COND:
        return 2
    f0 = n + 7
    torque(tau0, K, x[f0 : f0 + 4], tau)
    rates(n, y, x[: n + 1], x[n + 4 : n + 7], x[f0 : f0 + 4], x[n + 11 : n + 15], tau, s_c,
          mode_g == STATIONARY, C_eq, d_dot, yd)
    return 0


@njit(cache=True)
def project(M, M3, J, G, stuck_c, stuck_g, y):
    """Plastic-impulse projection of the velocities in y = [q_r, q_r', q_o, q_o', ...] that makes
    the sliding twist of the stuck contacts exactly zero; returns the kinetic energy removed [J].

    ``dv = -M^-1 S^T (S M^-1 S^T)^+ S v`` with v = [q_r', q_o'], M = diag(M_r, M_o) and S the
    stuck contacts' slip Jacobians: tip [J_c[:3, :n], -G] (Eq. 11), ground [0, I_3]. The
    pseudo-inverse (least squares, rcond 1e-12) covers dependent constraints (a finger whose q1
    drives both the azimuthal motion and the spin of the tip). The ground's constraint is then
    set exactly, v_o = 0, not to round-off.
    """
    n = M.shape[0] - 1
    m = n + 3
    Mbar = np.zeros((m, m))
    for i in range(n):
        for j in range(n):
            Mbar[i, j] = M[i, j]
    for i in range(3):
        for j in range(3):
            Mbar[n + i, n + j] = M3[i, j]
    rows = 3 * (int(stuck_c) + int(stuck_g))
    S = np.zeros((rows, m))
    r = 0
    if stuck_c:
        for i in range(3):
            for j in range(n):
                S[i, j] = J[i, j]
            for j in range(3):
                S[i, n + j] = -G[i, j]
        r = 3
    if stuck_g:
        for i in range(3):
            S[r + i, n + i] = 1.0
    v = np.empty(m)
    for i in range(n):
        v[i] = y[n + i]
    for i in range(3):
        v[n + i] = y[2 * n + 3 + i]
    # M^-1 S^T column by column, then the least-squares multipliers of S M^-1 S^T
    Minv_St = np.empty((m, rows))
    col = np.empty(m)
    out = np.empty(m)
    W = np.empty((m, m))
    for r in range(rows):
        for i in range(m):
            col[i] = S[r, i]
        if not _gauss(Mbar, col, out, W):
            return math.nan
        for i in range(m):
            Minv_St[i, r] = out[i]
    lhs = np.zeros((rows, rows))
    rhs = np.zeros(rows)
    for a in range(rows):
        for c in range(rows):
            acc = 0.0
            for i in range(m):
                acc += S[a, i] * Minv_St[i, c]
            lhs[a, c] = acc
        acc = 0.0
        for i in range(m):
            acc += S[a, i] * v[i]
        rhs[a] = acc
    lam = _sym_pinv_solve(lhs, rhs, 1e-12)
    dv = np.zeros(m)
    for i in range(m):
        acc = 0.0
        for r in range(rows):
            acc += Minv_St[i, r] * lam[r]
        dv[i] = acc
    ke0 = 0.5 * _quad(Mbar, v)
    for i in range(m):
        v[i] -= dv[i]
    if stuck_g:
        for i in range(3):
            v[n + i] = 0.0
    for i in range(n):
        y[n + i] = v[i]
    for i in range(3):
        y[2 * n + 3 + i] = v[n + i]
    return ke0 - 0.5 * _quad(Mbar, v)


@njit(cache=True)
def _quad(M, v):
    """v^T M v."""
    m = v.shape[0]
    acc = 0.0
    for i in range(m):
        row = 0.0
        for j in range(m):
            row += M[i, j] * v[j]
        acc += v[i] * row
    return acc


@njit(cache=True)
def _sym_pinv_solve(S, r, rcond):
    """The minimum-norm least-squares solution of S x = r for a symmetric S (numpy.linalg.lstsq
    with rcond): cyclic Jacobi eigen-decomposition S = V diag(w) V^T, then
    x = V diag(1/w_i for |w_i| > rcond max|w|, else 0) V^T r (|w| are S's singular values)."""
    m = S.shape[0]
    A = S.copy()
    V = np.zeros((m, m))
    for i in range(m):
        V[i, i] = 1.0
    for _ in range(100):
        off = 0.0
        for p in range(m):
            for q in range(p + 1, m):
                off += A[p, q] * A[p, q]
        diag = 0.0
        for p in range(m):
            diag += A[p, p] * A[p, p]
        if off <= 1e-32 * diag or off == 0.0:
            break
        for p in range(m):
            for q in range(p + 1, m):
                apq = A[p, q]
                if apq == 0.0:
                    continue
                theta = (A[q, q] - A[p, p]) / (2.0 * apq)
                t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(m):
                    akp = A[k, p]
                    akq = A[k, q]
                    A[k, p] = c * akp - s * akq
                    A[k, q] = s * akp + c * akq
                for k in range(m):
                    apk = A[p, k]
                    aqk = A[q, k]
                    A[p, k] = c * apk - s * aqk
                    A[q, k] = s * apk + c * aqk
                for k in range(m):
                    vkp = V[k, p]
                    vkq = V[k, q]
                    V[k, p] = c * vkp - s * vkq
                    V[k, q] = s * vkp + c * vkq
    wmax = 0.0
    for i in range(m):
        wmax = max(wmax, abs(A[i, i]))
    x = np.zeros(m)
    for i in range(m):
        w = A[i, i]
        if abs(w) > rcond * wmax:
            proj = 0.0
            for k in range(m):
                proj += V[k, i] * r[k]
            proj /= w
            for k in range(m):
                x[k] += V[k, i] * proj
    return x


# layout of the paper controller's command vector (SlipController.compiled_command)
CMD_X, CMD_XD, CMD_XDD = 0, 2, 4
CMD_KTV, CMD_KTP, CMD_KNV, CMD_KNP, CMD_KS, CMD_NINI, CMD_PHI = 6, 7, 8, 9, 10, 11, 12
CMD_LOGC, CMD_GAMMA, CMD_R, CMD_SIGMA_MIN, CMD_SIZE = 13, 14, 15, 16, 17


@njit(cache=True)
def paper_stage_rates(A, b, x, W, M, h, J, Jdot_v, J_t, Jt_dot_v, p_tip, y, cmd, hyp, rows,
                      mu_c, lam_c, mu_g, lam_g, consistent, C_eq, d_dot, plane_z, tau, yd):
    """One RK4 stage of the plant under the paper's same-step controller, in one call.

    The tip kinematics (Eq. 11), the slip-reducing normal force (Eq. 22-23, 25:
    Phi = max(Phi_grid, delta_s), N_des = N_ini + K_s Phi, r = c N_des^gamma,
    d_des = sqrt(R^2 - r^2), SlipController.output and SoftTip.d_of_N), the commanded
    acceleration (:func:`paper_command`), the exact torque (:func:`exact_torque`, Eq. 18-19)
    and :func:`stage_rates`. ``cmd`` holds the path's X_des, X'_des, X''_des at t, the gains and
    the tip's constants (CMD_* indices). Returns stage_rates' codes, or 3 where the controller
    must decide in Python (an N_des the tip cannot carry, a J_t that is not surely well
    conditioned): the caller then takes the generic path, which raises or damps.
    """
    n = J.shape[1] - 1
    return paper_stage_out(A, b, x, W, M, h, J, Jdot_v, J_t, Jt_dot_v, p_tip, y, cmd, hyp, rows,
                           mu_c, lam_c, mu_g, lam_g, consistent, C_eq, d_dot, plane_z, tau, yd,
                           np.empty(CTL_TAU0 + 5 * n))


# paper_stage_out's ``ctl`` vector: the tip twist s_c (3), the commanded acceleration a (3),
# N_des, then tau0 (n) and K (n, 4) row by row
CTL_S, CTL_A, CTL_NDES, CTL_TAU0 = 0, 3, 6, 7


@njit(cache=True)
def paper_stage_out(A, b, x, W, M, h, J, Jdot_v, J_t, Jt_dot_v, p_tip, y, cmd, hyp, rows,
                    mu_c, lam_c, mu_g, lam_g, consistent, C_eq, d_dot, plane_z, tau, yd, ctl):
    """:func:`paper_stage_rates`, also writing what a Solution and the controller's
    DriveOutput need into ``ctl`` (CTL_* indices): s_c, a, N_des, tau0 and K."""
    n = J.shape[1] - 1
    v_r = y[n : 2 * n]
    q_o = y[2 * n : 2 * n + 3]
    v_o = y[2 * n + 3 : 2 * n + 6]
    G = np.empty((3, 3))
    s_c = ctl[CTL_S : CTL_S + 3]
    tip_kinematics(J, p_tip, v_r, q_o, v_o, consistent, G, s_c)
    delta_s = math.sqrt(s_c[0] * s_c[0] + s_c[1] * s_c[1] + (lam_c * s_c[2]) * (lam_c * s_c[2]))
    Phi = max(cmd[CMD_PHI], delta_s)
    N_des = cmd[CMD_NINI] + cmd[CMD_KS] * Phi
    if not N_des > 0.0:
        return 3
    R = cmd[CMD_R]
    r = math.exp(cmd[CMD_LOGC] + cmd[CMD_GAMMA] * math.log(N_des))
    if r >= R:
        return 3
    d_des = math.sqrt((R - r) * (R + r))
    ctl[CTL_NDES] = N_des
    a = ctl[CTL_A : CTL_A + 3]
    rhs = np.empty(3)
    paper_command(cmd[CMD_X : CMD_X + 2], cmd[CMD_XD : CMD_XD + 2], cmd[CMD_XDD : CMD_XDD + 2],
                  q_o, v_o, v_r, p_tip, J_t, d_des, plane_z, cmd[CMD_KTV], cmd[CMD_KTP],
                  cmd[CMD_KNV], cmd[CMD_KNP], Jt_dot_v, a, rhs)
    qdd = np.empty(3)
    W3 = np.empty((3, 3))
    tau0 = ctl[CTL_TAU0 : CTL_TAU0 + n]
    K = ctl[CTL_TAU0 + n : CTL_TAU0 + 5 * n].reshape((n, 4))
    if not exact_torque(J_t, rhs, M, h, J, cmd[CMD_SIGMA_MIN], qdd, W3, tau0, K):
        return 3
    return stage_rates(A, b, x, W, M, h, J, Jdot_v, J_t, p_tip, y, G, s_c, tau0, K, hyp, rows,
                       mu_c, lam_c, mu_g, lam_g, consistent, C_eq, d_dot, tau, yd)


# indices of checks_pass's limits vector (softslip.simulator.Simulator._check_par)
CHK_N_MAX, CHK_QD_MAX, CHK_TAU_MAX, CHK_VO_MAX, CHK_R, CHK_BOTTOM, CHK_HALF_A, CHK_HALF_B = range(8)
CHK_SIZE = 8


@njit(cache=True)
def checks_pass(y, F_c, F_g, tau, d, d_dot, p_tip, lim, effort, torque_stop):
    """True when no per-step stop check of a grid sample would fire (softslip.simulator).

    A screen, not a second copy of the checks: it tests the same conditions as
    ``Simulator._check_stops`` and ``guards.check_sample`` (finite state, wrenches, torques and
    d; object speed, tip force N_max, joint speed and torque sanity bounds; d in (0, R); the
    contact radius below R_BOTTOM_OUT R; the URDF effort with ``torque_stop``; N_c > 0; the
    contact centre on the top face, with a relative 1e-12 margin since its trigonometry may
    differ from Python's by an ulp). Where it returns False, the Python checks run and decide,
    and name the stop.
    """
    n = tau.shape[0]
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return False
    for i in range(4):
        if not (math.isfinite(F_c[i]) and math.isfinite(F_g[i])):
            return False
    for i in range(n):
        if not math.isfinite(tau[i]) or abs(tau[i]) > lim[CHK_TAU_MAX]:
            return False
        if torque_stop and abs(tau[i]) > effort[i]:
            return False
        if abs(y[n + i]) > lim[CHK_QD_MAX]:
            return False
    if not (math.isfinite(d) and math.isfinite(d_dot)):
        return False
    for i in range(3):
        if abs(y[2 * n + 3 + i]) > lim[CHK_VO_MAX]:
            return False
    N_c = F_c[3]
    if N_c > lim[CHK_N_MAX] or not N_c > 0.0:
        return False
    R = lim[CHK_R]
    if not 0.0 < d < R:
        return False
    if math.sqrt(max(R * R - d * d, 0.0)) / R > lim[CHK_BOTTOM]:
        return False
    th = y[2 * n + 2]
    c, s = math.cos(th), math.sin(th)
    dx, dy = p_tip[0] - y[2 * n], p_tip[1] - y[2 * n + 1]
    xl, yl = c * dx + s * dy, -s * dx + c * dy
    margin = 1.0 - 1e-12
    return abs(xl) <= lim[CHK_HALF_A] * margin and abs(yl) <= lim[CHK_HALF_B] * margin


# the step loop's slip tests (softslip.simulator): a twist below V_EPS [m/s] has stopped; a
# trial step whose sliding twist turns by more than acos(sqrt(RESOLVED_COS2)) ~ 26 degrees
# is under-resolved
V_EPS = 1e-14
RESOLVED_COS2 = 0.81


@njit(cache=True)
def slip_dot(a, b, lam):
    """<a, b>_lambda = a_x b_x + a_y b_y + lambda^2 a_theta b_theta: the metric diag(1, 1,
    lambda^2) of sliding twists (Eq. 23's delta_s^2 for a = b)."""
    return a[0] * b[0] + a[1] * b[1] + lam * lam * a[2] * b[2]


@njit(cache=True)
def slip_unresolved(a0, a1, lam):
    """Whether a trial step did not resolve a sliding twist going from a0 to a1
    (Simulator._under_resolved): it turns by more than ~26 degrees (cos^2 below RESOLVED_COS2)
    or, continued through a reversal (a1 flipped when <a0, a1> < 0), changes by more than its
    own size, in the lambda metric."""
    n0 = slip_dot(a0, a0, lam)
    n1 = slip_dot(a1, a1, lam)
    dot = slip_dot(a0, a1, lam)
    sgn = 1.0 if dot >= 0.0 else -1.0
    d0 = sgn * a1[0] - a0[0]
    d1 = sgn * a1[1] - a0[1]
    d2 = sgn * a1[2] - a0[2]
    dd = d0 * d0 + d1 * d1 + lam * lam * d2 * d2
    return dot * dot < RESOLVED_COS2 * n0 * n1 or dd > n0


@njit(cache=True)
def slip_stops(a0, a1, lam):
    """Whether a sliding twist going from a0 to a1 over a trial step may reverse or stop in it
    (Simulator._find_event's candidates): <a0, a1>_lambda <= 0, or |a1|_lambda < V_EPS."""
    return slip_dot(a0, a1, lam) <= 0.0 or math.sqrt(slip_dot(a1, a1, lam)) < V_EPS


@njit(cache=True)
def ellipsoid_load_ratio(f0, f1, f2, N, mu, lam):
    """EllipsoidLaw.load_ratio, the same arithmetic: (f_x^2 + f_y^2 + (m_z/lambda)^2) / (mu N)^2
    (B^2, compared with 1 by Table 1); inf for a load with no capacity mu N <= 0, 0 without
    load."""
    cap = mu * N
    if cap <= 0.0:
        return math.inf if (f0 != 0.0 or f1 != 0.0 or f2 != 0.0) else 0.0
    m = f2 / lam
    return (f0 * f0 + f1 * f1 + m * m) / (cap * cap)


# the result arrays record_row writes, in its ``rec`` tuple's order (softslip.results, plus
# the simulator's diagnostics)
RECORD_KEYS = ("t", "q", "v", "q_o", "v_o", "x_des", "F_c", "F_g", "tau", "delta_s", "N_des",
               "state_c", "state_g", "B_c", "B_g", "a_cmd", "tip_acc", "s_c", "lam_c", "energy",
               "p_tip")


@njit(cache=True)
def record_row(k, t, y, F_c, F_g, tau, s_c, lam_c, B_c, B_g, state_c, state_g, d, d_dot,
               impulse_loss, x_des, N_des, a_cmd, qdd, J_t, Jt_dot_v, p_tip, rec):
    """Write grid point k of a run with a finger into the result arrays ``rec``
    (RECORD_KEYS' order): the state y = [q_r, q_r', q_o, q_o', energy integrals] with d, d'
    appended to q, q'; the wrenches, torques, sliding twist s_c and delta_s (Eq. 23), the
    load ratios, modes, the controller's x_des, N_des and commanded acceleration, the tip
    acceleration J_t q_r'' + J_t' q_r' and position, and the kinetic energy removed so far by
    plastic impulses."""
    (r_t, r_q, r_v, r_qo, r_vo, r_xdes, r_Fc, r_Fg, r_tau, r_ds, r_Ndes, r_stc, r_stg, r_Bc,
     r_Bg, r_a, r_tacc, r_sc, r_lamc, r_E, r_p) = rec
    n = tau.shape[0]
    r_t[k] = t
    for i in range(n):
        r_q[k, i] = y[i]
        r_v[k, i] = y[n + i]
        r_tau[k, i] = tau[i]
    r_q[k, n] = d
    r_v[k, n] = d_dot
    for i in range(3):
        r_qo[k, i] = y[2 * n + i]
        r_vo[k, i] = y[2 * n + 3 + i]
        r_sc[k, i] = s_c[i]
        r_a[k, i] = a_cmd[i]
        r_p[k, i] = p_tip[i]
        acc = 0.0
        for j in range(n):
            acc += J_t[i, j] * qdd[j]
        r_tacc[k, i] = acc + Jt_dot_v[i]
    for i in range(4):
        r_Fc[k, i] = F_c[i]
        r_Fg[k, i] = F_g[i]
        r_E[k, i] = y[2 * n + 6 + i]
    r_E[k, 4] = impulse_loss
    r_xdes[k, 0] = x_des[0]
    r_xdes[k, 1] = x_des[1]
    r_Ndes[k] = N_des
    r_stc[k] = state_c
    r_stg[k] = state_g
    r_Bc[k] = B_c
    r_Bg[k] = B_g
    r_lamc[k] = lam_c
    m = lam_c * s_c[2]
    r_ds[k] = math.sqrt(s_c[0] * s_c[0] + s_c[1] * s_c[1] + m * m)


@njit(cache=True)
def ellipse_path(t, par, out):
    """Eq. 27 at t [s] (EllipsePath._values, the same operations): ``out[0:6]`` = [x, y, x',
    y', x'', y''] for ``par`` = [A, B, a0, a1, a2, a3] with x = A sqrt(1 - (y/B)^2),
    y = a0 + a1 t + a2 t^2 + a3 t^3; NaN where Eq. 27 is undefined (|y| >= |B|)."""
    A, B, a0, a1, a2, a3 = par[0], par[1], par[2], par[3], par[4], par[5]
    y = a0 + t * (a1 + t * (a2 + t * a3))
    yd = a1 + t * (2 * a2 + 3 * a3 * t)
    ydd = 2 * a2 + 6 * a3 * t
    B2 = B * B
    u = 1.0 - y * y / B2
    if u <= 0.0:
        for i in range(6):
            out[i] = math.nan
        return
    su = math.sqrt(u)
    ud = -2.0 * y * yd / B2
    udd = -2.0 * (yd * yd + y * ydd) / B2
    out[0] = A * su
    out[1] = y
    out[2] = A * ud / (2.0 * su)
    out[3] = yd
    out[4] = A * (udd / (2.0 * su) - ud * ud / (4.0 * u * su))
    out[5] = ydd


@njit(cache=True)
def min_jerk(tau):
    """s, s', s'' of the quintic 10 t^3 - 15 t^4 + 6 t^5 on [0, 1], clamped outside
    (softslip.control.paths._min_jerk, the same operations)."""
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    u = 1 - tau
    s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau)
    sd = 30 * (tau * tau) * (u * u)
    sdd = 60 * tau * u * (1 - 2 * tau)
    return s, sd, sdd


@njit(cache=True)
def path_values(t, par, out):
    """The built-in paths at t [s], the same floats as their ``evaluate``: ``out[0:6]`` =
    [X_des (2), X_des' (2), X_des'' (2)] for ``par`` = Path.compiled_parameters(): [1, A, B,
    a0 ... a3] Eq. 27 (:func:`ellipse_path`); [2, T, p0 (2), p1 (2)] a line in T s with the
    minimum-jerk law (:func:`min_jerk`); [3, T, centre (2), r, phi0, phi1] an arc."""
    kind = par[0]
    if kind == 1.0:
        ellipse_path(t, par[1:], out)
        return
    T = par[1]
    s, sd, sdd = min_jerk(t / T)
    if kind == 2.0:
        for i in range(2):
            dp = par[4 + i] - par[2 + i]
            out[i] = par[2 + i] + s * dp
            out[2 + i] = (sd / T) * dp
            out[4 + i] = (sdd / (T * T)) * dp
        return
    r, phi0, phi1 = par[4], par[5], par[6]
    dphi = phi1 - phi0
    phi = phi0 + s * dphi
    w = sd * dphi / T
    al = sdd * dphi / (T * T)
    c, si = math.cos(phi), math.sin(phi)
    out[0] = par[2] + r * c
    out[1] = par[3] + r * si
    out[2] = -r * si * w
    out[3] = r * c * w
    out[4] = -r * si * al - r * c * w * w
    out[5] = r * c * al - r * si * w * w


@njit(cache=True)
def path_table(ts, par, out):
    """:func:`path_values` at each time of ``ts`` [s] into the rows of ``out`` (len(ts), 6):
    Path.evaluate_many and Path.sample of the built-in paths, the same floats as ``evaluate``."""
    for i in range(ts.shape[0]):
        path_values(ts[i], par, out[i])


@njit(cache=True)
def _sweep(px, py, x, y, j, stop, step, best):
    """The smallest of ``best`` and the squared distances from (x, y) to the points j, j +
    step, ... (up to, not including, stop) of :func:`nearest_distances`' sorted points; stops
    at the first point whose x gap alone exceeds the best so far (the rest are farther)."""
    while j != stop:
        dx = px[j] - x
        if dx * dx > best:
            break
        dy = py[j] - y
        d2 = dx * dx + dy * dy
        if d2 < best:
            best = d2
        j += step
    return best


@njit(cache=True)
def nearest_distances(px, py, qx, qy, out):
    """out[i] = the Euclidean distance [m] from the query point (qx[i], qy[i]) to the nearest
    of the points (px, py), which are sorted by px (ascending, finite): the summary's path
    deviation. Exact, not approximate: a sweep outward from the query's place in px, each way
    (:func:`_sweep`), that stops where the x gap alone exceeds the best distance so far; the
    distance is the k-d tree's, sqrt(dx^2 + dy^2) summed in that order. A NaN query gives inf."""
    n = px.shape[0]
    for i in range(qx.shape[0]):
        x, y = qx[i], qy[i]
        lo, hi = 0, n
        while lo < hi:  # the first index with px >= x
            mid = (lo + hi) // 2
            if px[mid] < x:
                lo = mid + 1
            else:
                hi = mid
        best = _sweep(px, py, x, y, lo, n, 1, math.inf)
        out[i] = math.sqrt(_sweep(px, py, x, y, lo - 1, -1, -1, best))


@njit(cache=True)
def rk4_point(y, k, c, out):
    """out = y + c k: an RK4 stage's state (the same IEEE operations as numpy's y + c * k)."""
    for i in range(y.shape[0]):
        out[i] = y[i] + c * k[i]


@njit(cache=True)
def rk4_combine(y, k1, k2, k3, k4, h6, out):
    """out = y + h6 (k1 + 2 k2 + 2 k3 + k4), h6 = h / 6: the classical RK4 step, evaluated in
    numpy's order for ``y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)``."""
    for i in range(y.shape[0]):
        out[i] = y[i] + h6 * (((k1[i] + 2.0 * k2[i]) + 2.0 * k3[i]) + k4[i])
