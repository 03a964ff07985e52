"""Compiled kernels that call the native Pinocchio pass (softslip.robot.native).

Imported only once :func:`softslip.robot.native.load` has loaded the library (this module's
import does it first): the kernels name the C function ``ss_plant_terms``, which numba's linker
resolves in the loaded library, also when the machine code comes from numba's on-disk cache.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from ._kernels import CTL_TAU0, finger_rows, paper_stage_out, rk4_combine, rk4_point, terms_views
from .robot import native

if native.load() is None:  # pragma: no cover - the importer checks first
    raise ImportError(f"the native Pinocchio pass is {native.status()}")

_i8 = types.int64
# void ss_plant_terms(plant, q, v, Mr, nle, J6, acc, w, p_tip): addresses as int64
_plant_terms = types.ExternalFunction("ss_plant_terms", types.void(*([_i8] * 9)))


@njit(cache=True)
def plant_terms(handle, q, v, Mr, nle, J6, acc, w, p_tip):
    """One Pinocchio pass at (q, v) (pin_terms.cpp): CRBA M_r (n, n, symmetric), RNEA's
    nonlinear effects h_r (n), the tip frame's LOCAL_WORLD_ALIGNED Jacobian (6, n), classical
    acceleration [a, alpha] (6), angular velocity (3) and position (3). Arrays C-contiguous
    float64."""
    _plant_terms(
        handle, q.ctypes.data, v.ctypes.data, Mr.ctypes.data, nle.ctypes.data, J6.ctypes.data,
        acc.ctypes.data, w.ctypes.data, p_tip.ctypes.data,
    )


@njit(cache=True)
def finger_pass(handle, q, v, from_plane, z_or_d, d_dot, buf, Mr, nle, J6, acc, w, p_tip):
    """Finger.compute's pass: the Pinocchio terms, then Eq. 29's rows into the terms' buffer
    (softslip._kernels.finger_rows); returns (d, d')."""
    plant_terms(handle, q, v, Mr, nle, J6, acc, w, p_tip)
    return finger_rows(J6, acc, w, p_tip, Mr, nle, v, from_plane, z_or_d, d_dot, buf)


# SoftTip constants of paper_rk4's ``tip`` vector
TIP_C_EQ, TIP_R, TIP_LOG_C, TIP_INV_GAMMA, TIP_LAM, TIP_LAM_RATIO, TIP_LAM_R, TIP_SIZE = range(8)


@njit(cache=True)
def paper_stage(handle, buf, Mr, nle, J6, acc, w, p, ys, cmd, hyp, rows, A, b, x, W, tip, mu_c,
                mu_g, lam_g, consistent, plane_z, tau, yd, ctl, dd, fresh):
    """One evaluation of the plant under the paper controller at the state ys, frozen Table-1
    hypotheses (an RK4 stage, or System.solve with ``frozen``): Finger.compute (the Pinocchio
    pass, Eq. 29's rows, the soft tip's row C_eq d' - N_el(d) of Eq. 14 with d = z_tip - W
    from Eq. 12.3), lambda_c = lambda/r * r(d) (Eq. 13) and
    softslip._kernels.paper_stage_out (the rates in yd, Eq. 26's solution in x, the
    controller's output in ``ctl``). Writes dd = [d, d', lambda_c]. Returns its code, or 4 for
    a d outside (0, R) (the Python path stops the run and names it). Without ``fresh`` the
    finger's buffer already holds the terms of ys, with d, d' in dd[0], dd[1]: no pass."""
    n = Mr.shape[0]
    if fresh:
        d, d_dot = finger_pass(handle, ys[0:n], ys[n : 2 * n], True, plane_z, 0.0, buf, Mr, nle,
                               J6, acc, w, p)
        dd[0] = d
        dd[1] = d_dot
    else:
        d = dd[0]
        d_dot = dd[1]
    R = tip[TIP_R]
    if not (0.0 < d < R):
        return 4
    M, h, J, Jdot_v, J_t, Jt_dot_v, p_tip, _ = terms_views(buf, n)
    # SoftTip.N_el (Eq. 14), the same operations
    s = (R - d) * (R + d)
    N_el = math.exp((0.5 * math.log(s) - tip[TIP_LOG_C]) * tip[TIP_INV_GAMMA])
    C_eq = tip[TIP_C_EQ]
    h[n] = C_eq * d_dot - N_el
    lam_c = tip[TIP_LAM]
    if math.isnan(lam_c):  # SoftTip.lambda_c of the tip contact's SoftTip: ratio * r_of_d(d)
        R_l = tip[TIP_LAM_R]
        lam_c = tip[TIP_LAM_RATIO] * math.sqrt((R_l - d) * (R_l + d))
    dd[2] = lam_c
    return paper_stage_out(A, b, x, W, M, h, J, Jdot_v, J_t, Jt_dot_v, p_tip, ys, cmd, hyp, rows,
                           mu_c, lam_c, mu_g, lam_g, consistent, C_eq, d_dot, plane_z, tau, yd,
                           ctl)


@njit(cache=True)
def paper_rk4(handle, buf, Mr, nle, J6, acc, w, p, y, k1, fresh_k1, k1_pass, h, cmd_start, cmd_mid,
              cmd_end, hyp, rows, A, b, x, W, tip, mu_c, mu_g, lam_g, consistent, plane_z, tau,
              k2, k3, k4, ys, y1, dd):
    """One classical RK4 step (softslip.simulator) under frozen Table-1 hypotheses and the
    paper controller.

    The same operations, in the same order, as Simulator._rk4 over System.stage_rates: with
    ``fresh_k1`` the first stage at y (``cmd_start``: the path at t) written into k1, else k1
    as given (the step start's reused rates; ``k1_pass`` False: the buffer holds y's terms,
    d and d' in dd, as for :func:`paper_stage`); the stage states y + (h/2) k1, y + (h/2) k2,
    y + h k3 (:func:`softslip._kernels.rk4_point`), each one :func:`paper_stage`
    (``cmd_mid``: the path at t + h/2; ``cmd_end``: at t + h), then
    y1 = y + h/6 (k1 + 2 k2 + 2 k3 + k4). Returns (code, Pinocchio passes, stages solved):
    code 0 with y1 written, or the first failing stage's code (the caller then takes the Python stages,
    which decide, damp or stop the run as before). ``dd``: [d, d', lambda_c] of the last pass.
    """
    ctl = np.empty(CTL_TAU0 + 5 * Mr.shape[0])
    passes = 0  # Pinocchio passes
    solved = 0  # stages solved
    if fresh_k1:
        passes += 1 if k1_pass else 0
        code = paper_stage(handle, buf, Mr, nle, J6, acc, w, p, y, cmd_start, hyp, rows, A, b, x,
                           W, tip, mu_c, mu_g, lam_g, consistent, plane_z, tau, k1, ctl, dd, k1_pass)
        if code:
            return code, passes, solved
        solved += 1
    for stage in range(3):
        # stage states y + (h/2) k1, y + (h/2) k2, y + h k3 with the path at t + h/2, t + h/2, t + h
        if stage == 0:
            rk4_point(y, k1, 0.5 * h, ys)
            k, cmd = k2, cmd_mid
        elif stage == 1:
            rk4_point(y, k2, 0.5 * h, ys)
            k, cmd = k3, cmd_mid
        else:
            rk4_point(y, k3, h, ys)
            k, cmd = k4, cmd_end
        passes += 1
        code = paper_stage(handle, buf, Mr, nle, J6, acc, w, p, ys, cmd, hyp, rows, A, b, x, W,
                           tip, mu_c, mu_g, lam_g, consistent, plane_z, tau, k, ctl, dd, True)
        if code:
            return code, passes, solved
        solved += 1
    rk4_combine(y, k1, k2, k3, k4, h / 6.0, y1)
    return 0, passes, solved
