"""Compiled arithmetic of the friction laws beyond the ellipsoid (numba, nopython, cached on disk).

The ellipsoid's Table-1 rows run inside softslip._kernels (``ellipsoid_row``). This module holds
the other laws' inner arithmetic, called from their FrictionLaw methods (the interface and the
system assembly are unchanged):

* the ``patch`` law (softslip.contact.patch): the patch wrench U(s) and support function h(s) of a
  scaled twist (:func:`patch_U`: the rectangle's closed-form fan, the disc's ring integrals with
  complete elliptic integrals, the far-field product rules), the gauge of a wrench by Newton's
  method on a plane (:func:`patch_gauge`), and the Table-1 numbers of a hypothesis
  (:func:`patch_row`);
* the ``lugre`` law (softslip.contact.lugre): the bristle rate, relaxation rate and Table-1 row
  (:func:`lugre_rate`, :func:`lugre_decay`, :func:`lugre_row`).

Each kernel performs the operations of the numpy code it replaces, in the same order where that
code is scalar; sums over quadrature nodes run as plain loops (numpy's dot products sum in
another order) and the plane basis of the gauge is a Householder reflection (the numpy code took
it from an SVD), so results agree to round-off (tests/contact/test_law_kernels.py, against the
numpy reference code in softslip.contact.patch and softslip.contact.lugre). The complete elliptic
integrals E(m) and K(1 - p) use the rational-log approximations of Cephes (S. L. Moshier, the
coefficients scipy.special.ellipe / ellipkm1 evaluate), so they agree with scipy to an ulp.

A shape is passed as two arrays (softslip.contact.patch._Shape.kernel_data): ``prm`` (PRM_*
indices: kind, the far-field radius squared, node counts, the shape's constants) and ``nodes``
(the far-field nodes and weights, then the disc's radial rules, concatenated). The gauge's warm
start (the last twist and Hessian, body frame) lives in a float array ``warm`` (WARM_* indices)
owned by the shape.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# contact modes (softslip.contact.ContactState values)
STATIONARY, INCIPIENT, SLIPPAGE = 0, 1, 2

# prm layout of a patch shape
PRM_KIND, PRM_FAR2, PRM_NF, PRM_NR, PRM_AREA, PRM_R, PRM_C, PRM_K, PRM_A, PRM_CORNERS = (
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9)
PRM_SIZE = 17
KIND_RECTANGLE, KIND_DISC = 0, 1
# warm-start layout: [has twist, twist (3), has Hessian, Hessian (9, row-major)], body frame
WARM_HAS_Y, WARM_Y, WARM_HAS_J, WARM_J, WARM_SIZE = 0, 1, 4, 5, 14

_MACHEP = 1.11022302462515654042e-16
_LOG4 = 1.3862943611198906188
# Cephes ellpk (K as a function of m1 = 1 - m) and ellpe (E as a function of m1)
_KP = (
    1.37982864606273237150e-4, 2.28025724005875567385e-3, 7.97404013220415179367e-3,
    9.85821379021226008714e-3, 6.87489687449949877925e-3, 6.18901033637687613229e-3,
    8.79078273952743772254e-3, 1.49380448916805252718e-2, 3.08851465246711995998e-2,
    9.65735902811690126535e-2, 1.38629436111989062502e0)
_KQ = (
    2.94078955048598507511e-5, 9.14184723865917226571e-4, 5.94058303753167793257e-3,
    1.54850516649762399335e-2, 2.39089602715924892727e-2, 3.01204715227604046988e-2,
    3.73774314173823228969e-2, 4.88280347570998239232e-2, 7.03124996963957469739e-2,
    1.24999999999870820058e-1, 4.99999999999999999821e-1)
_EP = (
    1.53552577301013293365e-4, 2.50888492163602060990e-3, 8.68786816565889628429e-3,
    1.07350949056076193403e-2, 7.77395492516787092951e-3, 7.58395289413514708519e-3,
    1.15688436810574127319e-2, 2.18317996015557253103e-2, 5.68051945617860553470e-2,
    4.43147180560990850618e-1, 1.00000000000000000299e0)
_EQ = (
    3.27954898576485872656e-5, 1.00962792679356715133e-3, 6.50609489976927491433e-3,
    1.68862163993311317300e-2, 2.61769742454493659583e-2, 3.34833904888224918614e-2,
    4.27180926518931511717e-2, 5.85936634471101055642e-2, 9.37499997197644278445e-2,
    2.49999999999888314361e-1)


@njit(cache=True)
def _horner(x, c):
    s = c[0]
    for i in range(1, len(c)):
        s = s * x + c[i]
    return s


@njit(cache=True)
def ellipkm1(p):
    """K(1 - p), the complete elliptic integral of the first kind at parameter m = 1 - p (0 <= p <= 1)."""
    if p > _MACHEP:
        return _horner(p, _KP) - math.log(p) * _horner(p, _KQ)
    if p == 0.0:
        return math.inf
    return _LOG4 - 0.5 * math.log(p)


@njit(cache=True)
def ellipe(m):
    """E(m), the complete elliptic integral of the second kind (0 <= m <= 1)."""
    x = 1.0 - m
    if x <= 0.0:
        return 1.0
    return _horner(x, _EP) - math.log(x) * (x * _horner(x, _EQ))


# --------------------------------------------------------------------------- patch: U and h
@njit(cache=True)
def _far(prm, nodes, vx, vy, w, U):
    """The far-field product rule: U = int p v / |v|, h = int p |v| (weights sum to 1)."""
    nf = int(prm[PRM_NF])
    xf, yf, wf = nodes[0:nf], nodes[nf : 2 * nf], nodes[2 * nf : 3 * nf]
    u0 = u1 = u2 = h = 0.0
    for i in range(nf):
        ux = vx - w * yf[i]
        uy = vy + w * xf[i]
        sp = math.hypot(ux, uy)
        dx, dy = ux / sp, uy / sp
        u0 += wf[i] * dx
        u1 += wf[i] * dy
        u2 += wf[i] * (xf[i] * dy - yf[i] * dx)
        h += wf[i] * sp
    U[0], U[1], U[2] = u0, u1, u2
    return h


@njit(cache=True)
def _fan_rectangle(prm, px, py, out):
    """out = (int e dA, int |x - P| dA) / area over the rectangle (closed form per edge)."""
    ex = ey = ir = 0.0
    c = PRM_CORNERS
    for i in range(4):
        j = (i + 1) % 4
        ax, ay = prm[c + 2 * i], prm[c + 2 * i + 1]
        bx, by = prm[c + 2 * j], prm[c + 2 * j + 1]
        L = math.hypot(bx - ax, by - ay)
        tx, ty = (bx - ax) / L, (by - ay) / L
        nx, ny = ty, -tx
        apx, apy = ax - px, ay - py
        h = apx * nx + apy * ny
        sA = apx * tx + apy * ty
        sB = sA + L
        RA, RB = math.hypot(sA, h), math.hypot(sB, h)
        ct = 0.5 * h * (RB - RA)
        ex += ct * tx
        ey += ct * ty
        ah = abs(h)
        if ah > 1e-300:  # else P is on the edge's line: a degenerate triangle
            das = math.asinh(sB / ah) - math.asinh(sA / ah)
            cn = 0.5 * h * h * das
            ex += cn * nx
            ey += cn * ny
            ir += h / 6.0 * (sB * RB - sA * RA + h * h * das)
    area = prm[PRM_AREA]
    out[0], out[1], out[2] = ex / area, ey / area, ir / area


@njit(cache=True)
def _q(u, k):
    """((1 - rho^k) / (1 - rho))^(1/k) at rho = 1 - u."""
    v = -math.expm1(k * math.log1p(-u)) / u if u > 0.0 else k
    return v ** (1.0 / k)


@njit(cache=True)
def _ring(rho, wt, c, with_e, acc):
    """Add one radial node's ring integrals (elliptic integrals) to acc = [Irho, Ie_par]."""
    s = rho + c
    m = min(4.0 * rho * c / (s * s), 1.0)
    Em = ellipe(m)
    acc[0] += wt * (rho * 4.0 * s * Em)
    if with_e:
        dr = rho - c
        t = dr / s
        if dr == 0.0:
            ring_e = 2.0 * (0.0 - s * Em) / c
        else:
            ring_e = 2.0 * (dr * ellipkm1(t * t) - s * Em) / c
        acc[1] += wt * (rho * ring_e)


@njit(cache=True)
def _fan_disc(prm, nodes, px, py, out):
    """out = (int p e dA (2), int p |x - P| dA) over the disc (elliptic ring integrals)."""
    nf, nr = int(prm[PRM_NF]), int(prm[PRM_NR])
    o = 3 * nf
    vA, wA = nodes[o : o + nr], nodes[o + nr : o + 2 * nr]
    vB, wB = nodes[o + 2 * nr : o + 3 * nr], nodes[o + 3 * nr : o + 4 * nr]
    uC, wC = nodes[o + 4 * nr : o + 5 * nr], nodes[o + 5 * nr : o + 6 * nr]
    r, C, k, a = prm[PRM_R], prm[PRM_C], prm[PRM_K], prm[PRM_A]
    cR = math.hypot(px, py)
    c = cR / r
    with_e = not c < 1e-12
    rho = np.empty(2 * nr)
    wts = np.empty(2 * nr)
    if 1e-12 <= c < 1.0:
        m = 2 * nr
        for i in range(nr):
            v = vA[i]
            rA = c * v * (2.0 - v)
            rho[i] = rA
            wts[i] = wA[i] * 2.0 * c * (1.0 - v) * C * (1.0 - rA**k) ** a
            v = vB[i]
            uB = (1.0 - c) * v * (2.0 - v)
            rho[nr + i] = 1.0 - uB
            wts[nr + i] = (wB[i] * 2.0 * (1.0 - c) * (1.0 - v) * C * ((1.0 - c) * (2.0 - v)) ** a
                           * _q(uB, k))
    else:
        m = nr
        for i in range(nr):
            rho[i] = 1.0 - uC[i]
            wts[i] = wC[i] * C * _q(uC[i], k)
    acc = np.zeros(2)
    for i in range(m):
        _ring(rho[i], wts[i], c, with_e, acc)
    out[2] = acc[0] * r
    if not with_e:
        out[0] = out[1] = 0.0
    else:
        out[0] = acc[1] * px / cR
        out[1] = acc[1] * py / cR


@njit(cache=True)
def shape_U(prm, nodes, vx, vy, w, U):
    """U (written) and h (returned) of the shape for the scaled twist (vx, vy, w), body frame.

    softslip.contact.patch._Shape.wrench: the limit-surface point with outward normal s, per
    unit mu N, in normalised units (w = lambda omega); the friction wrench of s is -U.
    """
    if w == 0.0:
        speed = math.hypot(vx, vy)
        U[0], U[1], U[2] = vx / speed, vy / speed, 0.0
        return speed
    Px, Py = -vy / w, vx / w
    if Px * Px + Py * Py > prm[PRM_FAR2]:
        return _far(prm, nodes, vx, vy, w, U)
    fan = np.empty(3)
    if prm[PRM_KIND] == KIND_RECTANGLE:
        _fan_rectangle(prm, Px, Py, fan)
    else:
        _fan_disc(prm, nodes, Px, Py, fan)
    sgn = 1.0 if w > 0.0 else -1.0
    U[0] = sgn * -fan[1]
    U[1] = sgn * fan[0]
    U[2] = sgn * (Px * fan[0] + Py * fan[1] + fan[2])
    return abs(w) * fan[2]


@njit(cache=True)
def patch_U(prm, nodes, cth, sth, y0, y1, y2, U):
    """U and h for a scaled twist y in the world frame, the patch turned by (cos, sin) of its yaw."""
    if cth == 1.0 and sth == 0.0:
        return shape_U(prm, nodes, y0, y1, y2, U)
    vx, vy = cth * y0 + sth * y1, -sth * y0 + cth * y1
    h = shape_U(prm, nodes, vx, vy, y2, U)
    u0, u1 = U[0], U[1]
    U[0], U[1] = cth * u0 - sth * u1, sth * u0 + cth * u1
    return h


# --------------------------------------------------------------------------- patch: gauge
@njit(cache=True)
def _norm3(v):
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


@njit(cache=True)
def _plane_basis(w, Q):
    """Q (3 x 2): an orthonormal basis of the plane w . y = 0 (Householder reflection of w)."""
    n = _norm3(w)
    u0, u1, u2 = w[0] / n, w[1] / n, w[2] / n
    # H = I - 2 v v^T / (v . v) with v = u + sign(u0) e1 maps u to -sign(u0) e1; its columns
    # 2 and 3 are orthonormal and orthogonal to u
    sg = 1.0 if u0 >= 0.0 else -1.0
    v0, v1, v2 = u0 + sg, u1, u2
    vv = v0 * v0 + v1 * v1 + v2 * v2
    f = 2.0 / vv
    Q[0, 0], Q[1, 0], Q[2, 0] = -f * v0 * v1, 1.0 - f * v1 * v1, -f * v2 * v1
    Q[0, 1], Q[1, 1], Q[2, 1] = -f * v0 * v2, -f * v1 * v2, 1.0 - f * v2 * v2


@njit(cache=True)
def _inv3(B, out):
    """out = B^-1 (3 x 3, adjugate); False if B is singular."""
    c00 = B[1, 1] * B[2, 2] - B[1, 2] * B[2, 1]
    c01 = B[1, 2] * B[2, 0] - B[1, 0] * B[2, 2]
    c02 = B[1, 0] * B[2, 1] - B[1, 1] * B[2, 0]
    det = B[0, 0] * c00 + B[0, 1] * c01 + B[0, 2] * c02
    if det == 0.0 or not math.isfinite(det):
        return False
    out[0, 0] = c00 / det
    out[1, 0] = c01 / det
    out[2, 0] = c02 / det
    out[0, 1] = (B[0, 2] * B[2, 1] - B[0, 1] * B[2, 2]) / det
    out[1, 1] = (B[0, 0] * B[2, 2] - B[0, 2] * B[2, 0]) / det
    out[2, 1] = (B[0, 1] * B[2, 0] - B[0, 0] * B[2, 1]) / det
    out[0, 2] = (B[0, 1] * B[1, 2] - B[0, 2] * B[1, 1]) / det
    out[1, 2] = (B[0, 2] * B[1, 0] - B[0, 0] * B[1, 2]) / det
    out[2, 2] = (B[0, 0] * B[1, 1] - B[0, 1] * B[1, 0]) / det
    return True


@njit(cache=True)
def _hessian_plane(prm, nodes, cth, sth, y, Q, J):
    """J = dU/dy (3 x 3) from central differences along Q's columns (U is of degree 0, so
    dU/dy y = 0 and J = [dU Q, 0] [Q, y]^-1). False if [Q, y] is singular."""
    eps = 1e-6 * _norm3(y)
    JQ = np.empty((3, 2))
    Up = np.empty(3)
    Um = np.empty(3)
    for j in range(2):
        for side in range(2):  # y + eps Q_j, then y - eps Q_j (one call site: less to compile)
            e = eps if side == 0 else -eps
            patch_U(prm, nodes, cth, sth, y[0] + e * Q[0, j], y[1] + e * Q[1, j],
                    y[2] + e * Q[2, j], Up if side == 0 else Um)
        for i in range(3):
            JQ[i, j] = (Up[i] - Um[i]) / (2.0 * eps)
    B = np.empty((3, 3))
    for i in range(3):
        B[i, 0], B[i, 1], B[i, 2] = Q[i, 0], Q[i, 1], y[i]
    Bi = np.empty((3, 3))
    if not _inv3(B, Bi):
        return False
    for i in range(3):
        for k in range(3):
            J[i, k] = JQ[i, 0] * Bi[0, k] + JQ[i, 1] * Bi[1, k]
    return True


@njit(cache=True)
def _rotation(cth, sth):
    """T = [[c, -s, 0], [s, c, 0], [0, 0, 1]]: the patch's yaw, body to world."""
    T = np.zeros((3, 3))
    T[0, 0], T[0, 1], T[1, 0], T[1, 1], T[2, 2] = cth, -sth, sth, cth, 1.0
    return T


@njit(cache=True)
def _remember(warm, cth, sth, y, J, has_J):
    """Keep y (and J) in the body frame as the next gauge's warm start (T: the patch's yaw)."""
    warm[WARM_HAS_Y] = 1.0
    warm[WARM_Y] = cth * y[0] + sth * y[1]
    warm[WARM_Y + 1] = -sth * y[0] + cth * y[1]
    warm[WARM_Y + 2] = y[2]
    warm[WARM_HAS_J] = 1.0 if has_J else 0.0
    if has_J:  # T^T J T
        T = _rotation(cth, sth)
        for i in range(3):
            for k in range(3):
                s = 0.0
                for a in range(3):
                    for b in range(3):
                        s += T[a, i] * J[a, b] * T[b, k]
                warm[WARM_J + 3 * i + k] = s


@njit(cache=True)
def _recall(warm, cth, sth, y, J):
    """(has y, has J): the warm start in the world frame, written into y and J."""
    if warm[WARM_HAS_Y] == 0.0:
        return False, False
    b0, b1 = warm[WARM_Y], warm[WARM_Y + 1]
    y[0], y[1], y[2] = cth * b0 - sth * b1, sth * b0 + cth * b1, warm[WARM_Y + 2]
    if warm[WARM_HAS_J] == 0.0:
        return True, False
    T = _rotation(cth, sth)
    for i in range(3):
        for k in range(3):
            s = 0.0
            for a in range(3):
                for b in range(3):
                    s += T[i, a] * warm[WARM_J + 3 * a + b] * T[k, b]
            J[i, k] = s
    return True, True


@njit(cache=True)
def patch_gauge(prm, nodes, cth, sth, warm, w, y_out):
    """g, the gauge of the scaled wrench w (per mu N, m / lambda); the normal y there in y_out.

    g = 1 / min {h(y) : w . y = 1}: Newton's method on the plane with a backtracking line search
    on h (convex), from the warm start (the law's last twist, rescaled onto the plane) or the
    ellipsoid's normal w / |w|^2, to |grad| <= 1e-12 |U|; the Hessian (central differences) is
    reused while the gradient falls by 4x per step (softslip.contact.patch.PatchLaw.gauge).
    Updates the warm start. w = 0: g = 0 and y = 0.
    """
    ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    if ww == 0.0:
        for i in range(3):
            y_out[i] = 0.0
        return 0.0
    y0 = np.empty(3)
    for i in range(3):
        y0[i] = w[i] / ww
    Q = np.empty((3, 2))
    _plane_basis(w, Q)
    z0 = z1 = 0.0
    yw = np.empty(3)
    J = np.empty((3, 3))
    has_y, has_J = _recall(warm, cth, sth, yw, J)
    wy = w[0] * yw[0] + w[1] * yw[1] + w[2] * yw[2]
    if has_y and wy > 0.0:
        d0, d1, d2 = yw[0] / wy - y0[0], yw[1] / wy - y0[1], yw[2] / wy - y0[2]
        z0 = Q[0, 0] * d0 + Q[1, 0] * d1 + Q[2, 0] * d2
        z1 = Q[0, 1] * d0 + Q[1, 1] * d1 + Q[2, 1] * d2
    else:
        has_J = False
    y = np.empty(3)
    U = np.empty(3)
    Un = np.empty(3)
    for i in range(3):
        y[i] = y0[i] + Q[i, 0] * z0 + Q[i, 1] * z1
    h = patch_U(prm, nodes, cth, sth, y[0], y[1], y[2], U)
    g_old = math.inf
    for _ in range(60):
        for i in range(3):
            y[i] = y0[i] + Q[i, 0] * z0 + Q[i, 1] * z1
        g0 = Q[0, 0] * U[0] + Q[1, 0] * U[1] + Q[2, 0] * U[2]
        g1 = Q[0, 1] * U[0] + Q[1, 1] * U[1] + Q[2, 1] * U[2]
        gn = math.sqrt(g0 * g0 + g1 * g1)
        if gn <= 1e-12 * _norm3(U):
            break
        if not has_J or gn > 0.25 * g_old:
            has_J = _hessian_plane(prm, nodes, cth, sth, y, Q, J)
        g_old = gn
        s0 = s1 = 0.0
        ok = False
        if has_J:
            # H = Q^T J Q, symmetrised; step = -H^-1 grad
            H = np.empty((2, 2))
            for a in range(2):
                for b in range(2):
                    s = 0.0
                    for i in range(3):
                        for k in range(3):
                            s += Q[i, a] * J[i, k] * Q[k, b]
                    H[a, b] = s
            h01 = 0.5 * (H[0, 1] + H[1, 0])
            det = H[0, 0] * H[1, 1] - h01 * h01
            if det != 0.0 and math.isfinite(det):
                s0 = -(H[1, 1] * g0 - h01 * g1) / det
                s1 = -(H[0, 0] * g1 - h01 * g0) / det
                ok = g0 * s0 + g1 * s1 < 0.0
        if not ok:  # not a descent direction: a gradient step of the twist's size
            f = _norm3(y) / max(gn, 1e-300)
            s0, s1 = -g0 * f, -g1 * f
        slope = g0 * s0 + g1 * s1
        t = 1.0
        found = False
        hn = 0.0
        for _ in range(40):
            a0, a1 = z0 + t * s0, z1 + t * s1
            hn = patch_U(prm, nodes, cth, sth, y0[0] + Q[0, 0] * a0 + Q[0, 1] * a1,
                         y0[1] + Q[1, 0] * a0 + Q[1, 1] * a1,
                         y0[2] + Q[2, 0] * a0 + Q[2, 1] * a1, Un)
            if hn <= h + 1e-4 * t * slope:
                found = True
                break
            t *= 0.5
        if not found:
            break
        z0 += t * s0
        z1 += t * s1
        for i in range(3):
            U[i] = Un[i]
        h = hn
        for i in range(3):
            y[i] = y0[i] + Q[i, 0] * z0 + Q[i, 1] * z1
        if t * math.sqrt(s0 * s0 + s1 * s1) <= 1e-15 * _norm3(y):
            break
    for i in range(3):
        y[i] = y0[i] + Q[i, 0] * z0 + Q[i, 1] * z1
    _remember(warm, cth, sth, y, J, has_J)
    for i in range(3):
        y_out[i] = y[i]
    return 1.0 / h


@njit(cache=True)
def patch_unit_wrench(prm, nodes, cth, sth, warm, s, lam, out):
    """out = the friction wrench per unit mu N of the sliding twist s: [f_x, f_y, m_z]; False
    for a zero twist. Keeps -y (the friction wrench's normal) as the gauge's warm start."""
    y0, y1, y2 = s[0], s[1], lam * s[2]
    if not (y0 != 0.0 or y1 != 0.0 or y2 != 0.0):
        return False
    U = np.empty(3)
    patch_U(prm, nodes, cth, sth, y0, y1, y2, U)
    # the warm start's twist becomes -y; its Hessian is kept (dU/dy is even in y)
    warm[WARM_HAS_Y] = 1.0
    warm[WARM_Y] = cth * -y0 + sth * -y1
    warm[WARM_Y + 1] = -sth * -y0 + cth * -y1
    warm[WARM_Y + 2] = -y2
    out[0], out[1], out[2] = -U[0], -U[1], -lam * U[2]
    return True


@njit(cache=True)
def patch_row(prm, nodes, cth, sth, warm, mode, ref, has_ref, s, mu, lam, out):
    """Table 1's numbers [beta_1, beta_21, beta_22 (3)] of a patch contact's hypothesis.

    Slippage: -mu times the unit wrench of the twist continued through a reversal against the
    step's reference twist (softslip.system._continued); incipient: -mu f_bar / g(f_bar)
    (ref = f_bar); stationary: [1, 0, 0, 0, 0]. False where the law's method must report (a
    zero twist or stationary wrench): the caller then calls it.
    """
    if mode == STATIONARY:
        out[0], out[1], out[2], out[3], out[4] = 1.0, 0.0, 0.0, 0.0, 0.0
        return True
    out[0], out[1] = 0.0, 1.0
    if mode == INCIPIENT:
        w = np.empty(3)
        w[0], w[1], w[2] = ref[0], ref[1], ref[2] / lam
        if not (w[0] != 0.0 or w[1] != 0.0 or w[2] != 0.0):
            return False
        if mu == 0.0:
            out[2] = out[3] = out[4] = 0.0
            return True
        y = np.empty(3)
        g = patch_gauge(prm, nodes, cth, sth, warm, w, y)
        k = -mu / g
        out[2], out[3], out[4] = k * ref[0], k * ref[1], k * ref[2]
        return True
    # slippage, continued through a reversal (system._continued)
    sc = np.empty(3)
    sc[0], sc[1], sc[2] = s[0], s[1], s[2]
    if has_ref:
        dot = s[0] * ref[0] + s[1] * ref[1] + lam * lam * s[2] * ref[2]
        if dot < 0.0:
            sc[0], sc[1], sc[2] = -s[0], -s[1], -s[2]
        elif dot == 0.0 and not (s[0] != 0.0 or s[1] != 0.0 or s[2] != 0.0):
            sc[0], sc[1], sc[2] = ref[0], ref[1], ref[2]
    f = np.empty(3)
    if not patch_unit_wrench(prm, nodes, cth, sth, warm, sc, lam, f):
        return False
    out[2], out[3], out[4] = -mu * f[0], -mu * f[1], -mu * f[2]
    return True


# --------------------------------------------------------------------------- LuGre
# prm layout of a LuGre law
LG_SIGMA0, LG_SIGMA1, LG_SIGMA2, LG_MUS_RATIO, LG_VS, LG_ALPHA, LG_PASSIVE, LG_GMIN = range(8)
LG_SIZE = 8


@njit(cache=True)
def _lugre_speed(s, lam):
    return math.sqrt(s[0] * s[0] + s[1] * s[1] + (lam * s[2]) * (lam * s[2]))


@njit(cache=True)
def lugre_g(prm, speed, mu):
    """The Stribeck curve g(|s'|_lambda) (softslip.contact.lugre.LuGreLaw.g)."""
    g = mu * (1.0 + (prm[LG_MUS_RATIO] - 1.0)
              * math.exp(-((speed / prm[LG_VS]) ** prm[LG_ALPHA])))
    return max(g, prm[LG_GMIN])


@njit(cache=True)
def lugre_decay(prm, s, mu, lam):
    """a = sigma0 |s'|_lambda / g [1/s], the bristle's relaxation rate."""
    speed = _lugre_speed(s, lam)
    return prm[LG_SIGMA0] * speed / lugre_g(prm, speed, mu)


@njit(cache=True)
def lugre_rate(prm, z, s, mu, lam, out):
    """out = z' = A s' - a z (A = diag(1, 1, lambda^2))."""
    a = lugre_decay(prm, s, mu, lam)
    out[0] = s[0] - a * z[0]
    out[1] = s[1] - a * z[1]
    out[2] = lam * lam * s[2] - a * z[2]


@njit(cache=True)
def lugre_row(prm, z, s, mu, lam, out):
    """Table 1's prescribed-wrench numbers: [0, 1, sigma0 z + sigma1' z' + sigma2 A s']."""
    speed = _lugre_speed(s, lam)
    g = lugre_g(prm, speed, mu)
    s0, s1, s2 = prm[LG_SIGMA0], prm[LG_SIGMA1], prm[LG_SIGMA2]
    a = s0 * speed / g
    if prm[LG_PASSIVE] != 0.0:
        s1 = s1 / (1.0 + s1 * speed / (4.0 * g))
    out[0], out[1] = 0.0, 1.0
    w0, w1, w2 = s[0], s[1], lam * lam * s[2]
    out[2] = s0 * z[0] + s1 * (w0 - a * z[0]) + s2 * w0
    out[3] = s0 * z[1] + s1 * (w1 - a * z[1]) + s2 * w1
    out[4] = s0 * z[2] + s1 * (w2 - a * z[2]) + s2 * w2
