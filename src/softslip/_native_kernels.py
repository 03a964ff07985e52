"""Compiled kernels that call the native Pinocchio pass (softslip.robot.native).

Imported only once :func:`softslip.robot.native.load` has loaded the library (this module's
import does it first): the kernels name the C function ``ss_plant_terms``, which numba's linker
resolves in the loaded library, also when the machine code comes from numba's on-disk cache.
"""

from __future__ import annotations

import math

import numpy as np

from ._aot import external, njit
from ._kernels import (
    CMD_PHI,
    CTL_A,
    CTL_NDES,
    CTL_S,
    CTL_TAU0,
    SLIPPAGE,
    STATIONARY,
    checks_pass,
    ellipsoid_load_ratio,
    finger_rows,
    paper_stage_out,
    path_values,
    project,
    record_row,
    rk4_combine,
    rk4_point,
    slip_dot,
    slip_stops,
    slip_unresolved,
    terms_views,
    tip_kinematics,
)
from .robot import native

if native.load() is None:  # pragma: no cover - the importer checks first
    raise ImportError(f"the native Pinocchio pass is {native.status()}")

# void ss_plant_terms(plant, q, v, Mr, nle, J6, acc, w, p_tip): addresses as int64 (None in
# softslip._aot's AOT mode, where the compiled kernels have it built in)
_plant_terms = external("ss_plant_terms", 9)
if _plant_terms is not None:  # JIT mode: numba's linker resolves ss_plant_terms in the library
    import llvmlite.binding as llvm

    llvm.load_library_permanently(native.library_file())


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


# paper_trial's codes: the trial is accepted; the general step loop takes the grid step
# (from its start); the trial did not resolve a sliding twist (the step loop halves it)
TRIAL_DONE, TRIAL_GENERAL, TRIAL_UNRESOLVED = 0, 1, 2


@njit(cache=True)
def paper_trial(handle, buf, Mr, nle, J6, acc, w, p, y, k1, fresh_k1, k1_pass, h, cmd_start,
                cmd_mid, cmd_end, cmd_next, hyp, rows, A, b, x, W, tip, mu_c, mu_g, lam_g,
                consistent, plane_z, tau, k2, k3, k4, ys, y1, dd, ctl, s_c0, lam_c0, held_c,
                held_g, M3, edges):
    """A trial step [t, t + h] under the paper controller that has no hybrid event, in one
    call: the compiled form of a trial of the step loop (Simulator._grid_step) that is
    accepted as it is, or that is halved because it did not resolve a sliding twist.

    In the loop's order: :func:`paper_rk4` (y1); the Pinocchio pass at y1 and its sliding
    twist (Eq. 11, Simulator._slips); for each sliding contact, the resolution test
    (softslip._kernels.slip_unresolved) and the reversal test (slip_stops); no edge of an
    Eq. 28 friction band between the object's y at t and at t + h (``edges``: every band's
    y_min and y_max); the plastic-impulse projection of the contacts held stationary
    (softslip._kernels.project, ``held_c``, ``held_g``) with its kinetic-energy loss; and the
    frozen solve at the projected y1 (:func:`paper_stage` with ``cmd_next``, the path at the
    trial's end time; its solution in x, ``ctl`` and dd, its rates in k2), which the caller
    tests for the stationary contacts' load ratios and keeps as the next trial's start solve.
    ``s_c0``, ``lam_c0``: the tip's sliding twist and lambda_c at y (the start solution's).

    Returns (code, Pinocchio passes, stages solved, loss [J]): TRIAL_DONE with y1 written;
    TRIAL_UNRESOLVED where a sliding twist is not resolved (the loop's ``bad``: it halves the
    trial); TRIAL_GENERAL where the trial asks for more than an accepted step (a stage the
    Python path must take, d outside (0, R) at y1, a slip that may reverse or stop, a band
    edge, a singular projection): the step loop then takes the grid step from its start, and
    decides, locates or stops as it does for every step.
    """
    n = Mr.shape[0]
    code, passes, solved = paper_rk4(handle, buf, Mr, nle, J6, acc, w, p, y, k1, fresh_k1,
                                     k1_pass, h, cmd_start, cmd_mid, cmd_end, hyp, rows, A, b,
                                     x, W, tip, mu_c, mu_g, lam_g, consistent, plane_z, tau, k2,
                                     k3, k4, ys, y1, dd)
    if code:
        return TRIAL_GENERAL, passes, solved, 0.0
    # the sliding twists at y1 (Simulator._slips): one pass there
    d, d_dot = finger_pass(handle, y1[0:n], y1[n : 2 * n], True, plane_z, 0.0, buf, Mr, nle, J6,
                           acc, w, p)
    passes += 1
    dd[0] = d
    dd[1] = d_dot
    R = tip[TIP_R]
    if not (0.0 < d < R):
        return TRIAL_GENERAL, passes, solved, 0.0
    M, _, J, _, _, _, p_tip, _ = terms_views(buf, n)
    q_o1 = y1[2 * n : 2 * n + 3]
    G = np.empty((3, 3))
    s_c1 = np.empty(3)
    tip_kinematics(J, p_tip, y1[n : 2 * n], q_o1, y1[2 * n + 3 : 2 * n + 6], consistent, G, s_c1)
    stops = False  # Simulator._under_resolved, then _find_event's candidates
    for c in range(2):
        if int(hyp[c, 0]) != SLIPPAGE:
            continue
        if c == 0:
            a0, a1, lam = s_c0, s_c1, lam_c0
        else:
            a0, a1, lam = y[2 * n + 3 : 2 * n + 6], y1[2 * n + 3 : 2 * n + 6], lam_g
        if slip_unresolved(a0, a1, lam):
            return TRIAL_UNRESOLVED, passes, solved, 0.0
        stops = stops or slip_stops(a0, a1, lam)
    if stops:
        return TRIAL_GENERAL, passes, solved, 0.0
    ya, yb = y[2 * n + 1], y1[2 * n + 1]
    lo, hi = min(ya, yb), max(ya, yb)
    for e in edges:
        if lo <= e <= hi:
            return TRIAL_GENERAL, passes, solved, 0.0
    loss = 0.0
    if held_c or held_g:
        loss = project(M, M3, J, G, held_c, held_g, y1)
        if math.isnan(loss):
            return TRIAL_GENERAL, passes, solved, 0.0
    fresh = held_c or held_g  # the projection changed the velocities: a new pass
    passes += 1 if fresh else 0
    code = paper_stage(handle, buf, Mr, nle, J6, acc, w, p, y1, cmd_next, hyp, rows, A, b, x,
                       W, tip, mu_c, mu_g, lam_g, consistent, plane_z, tau, k2, ctl, dd, fresh)
    if code:
        return TRIAL_GENERAL, passes, solved, 0.0
    return TRIAL_DONE, passes, solved + 1, loss


# paper_run's ``state`` vector: the controller's running maximum Phi (Eq. 22), the kinetic
# energy removed by plastic impulses so far [J], the controller's F_prev (Eq. 19's delayed
# reading: the grid wrench of the last step taken), the trial halvings (Simulator's
# n_substeps)
RUN_PHI, RUN_LOSS, RUN_FPREV, RUN_SUBSTEPS, RUN_SIZE = 0, 1, 2, 6, 7
# Simulator's step-loop constants (the compiled loop takes the same decisions)
EVENT_TOL = 1e-12
MAX_SUBSTEPS = 400
MIN_SUBSTEP = 1.0 / 256.0


@njit(cache=True)
def _command(cmd, path_par, table, k, t):
    """The controller's command vector's path entries (CMD_X, CMD_XD, CMD_XDD) at time t: the
    compiled path (``path_par``, softslip._kernels.path_values) or the table's row k (a path
    without a compiled form, at a grid-aligned time only)."""
    if path_par.shape[0]:
        path_values(t, path_par, cmd)
    else:
        for i in range(6):
            cmd[i] = table[k, i]


@njit(cache=True)
def paper_run(k0, n_steps, dt, y, k1, fresh_k1, current, plant, sys_bufs, consts, work, cmds,
              path_par, paths, state, s_c0, lam_c0, held_c, held_g, M3, edges, checks, kept,
              rec):
    """Grid steps k0, k0 + 1, ... of the paper's controlled plant in one call, as long as
    each is a sequence of accepted trials with no hybrid event (:func:`paper_trial`): the
    stationary contacts stay inside their limit surfaces at each trial's end (the
    ellipsoid's load ratio B < 1, softslip._kernels.ellipsoid_load_ratio), an unresolved
    sliding twist is resolved by halving the trial (down to dt / 128; the step loop keeps
    the halved length for the rest of the grid step), and each new grid point passes the
    per-step checks (softslip._kernels.checks_pass).

    The order is the step loop's (Simulator.run, Simulator._grid_step): a trial's end solve
    (frozen) is the next trial's start solve, and the grid solution at a grid point (the
    hypotheses are unchanged: no event, no incipient contact); at each grid point t_k = k dt
    the checks; the record (softslip._kernels.record_row); the controller's step start,
    Phi = max(Phi, delta_s) (Eq. 22-23, SlipController.step_start); the trials of the step;
    its step end (F_prev, SlipController.step_end). Grid point k0 has been taken by the
    caller (its solution gave ``s_c0``, ``lam_c0`` and the start's rates ``k1`` unless
    ``fresh_k1``; ``current``: the finger's buffer holds y's terms).

    ``plant``: (handle, finger buffer, Pinocchio scratch (6 arrays)); ``sys_bufs``: (hyp,
    rows, A, b, x, W, tau) of System; ``consts``: (tip constants, mu_c, mu_g, lam_g,
    consistent, plane_z); ``work``: the RK4 buffers (k1, k2, k3, k4, stage state, y1, dd,
    ctl); ``cmds``: four command vectors (the controller's gains and constants filled in);
    ``path_par``: Path.compiled_parameters() (softslip._kernels.path_values), or empty: then
    ``paths`` gives the path's [X, X', X''] at k dt (n_steps + 1 rows), k dt + dt/2 and
    k dt + dt (n_steps rows), and a halved trial goes back to the step loop; ``state``: RUN_* entries, updated;
    ``checks``: (limits, effort, stop on torque limit); ``kept``: (x, ctl, dd, tau, finger
    buffer, X_des) of the last grid solution, written here; ``rec``: the result arrays
    (record_row).

    Returns (j, Pinocchio passes, stages solved): y holds y(t_j) and ``kept`` its solution
    for j > k0; grid points k0 + 1 ... j - 1 are recorded, and grid point j is the caller's
    (j = n_steps + 1: the run is done; j = k0: the first step needs the general step loop).
    """
    handle, buf, Mr, nle, J6, acc, w, p = plant
    hyp, rows, A, b, x, W, tau = sys_bufs
    tip, mu_c, mu_g, lam_g, consistent, plane_z = consts
    k1_buf, k2, k3, k4, ys, y1, dd, ctl = work
    c0, c1, c2, c3 = cmds
    P0, Pm, Pe = paths
    lim, effort, torque_stop = checks
    kx, kctl, kdd, ktau, kbuf, kxd = kept
    n = Mr.shape[0]
    f0 = n + 7
    mode_c, mode_g = int(hyp[0, 0]), int(hyp[1, 0])
    s_c = s_c0.copy()
    lam_c = lam_c0
    s_prev_c = np.empty(3)  # the references of the trial just taken
    s_prev_g = np.empty(3)
    y_start = np.empty_like(y)
    passes = 0
    solved = 0
    k = k0
    reuse = not fresh_k1  # k1_buf holds the start's rates
    if reuse:
        k1_buf[:] = k1
    while True:
        # ---- the grid step [t_k, t_k+1]: trials as Simulator._grid_step takes them
        t = k * dt
        t_next = (k + 1) * dt
        y_start[:] = y  # a grid step handed back restarts from here
        loss_start, sub_start = state[RUN_LOSS], state[RUN_SUBSTEPS]
        t_loc, h_left, h_try = t, dt, dt
        done = False
        for _ in range(MAX_SUBSTEPS):
            if h_left <= EVENT_TOL:
                done = True
                break
            h = min(h_try, h_left)
            if h <= dt * MIN_SUBSTEP:
                break  # the finest sub-step: the step loop decides
            if h != dt and path_par.shape[0] == 0:
                break  # no path value off the grid
            last = h_left - h <= EVENT_TOL
            t1 = t_next if last else t_loc + h
            c0[CMD_PHI] = c1[CMD_PHI] = c2[CMD_PHI] = c3[CMD_PHI] = state[RUN_PHI]
            _command(c0, path_par, P0, k, t_loc)
            _command(c1, path_par, Pm, k, t_loc + 0.5 * h)
            _command(c2, path_par, Pe, k, t_loc + h)
            _command(c3, path_par, P0, k + 1, t1)
            code, ps, sv, loss = paper_trial(
                handle, buf, Mr, nle, J6, acc, w, p, y, k1_buf, not reuse, not current, h, c0,
                c1, c2, c3, hyp, rows, A, b, x, W, tip, mu_c, mu_g, lam_g, consistent, plane_z,
                tau, k2, k3, k4, ys, y1, dd, ctl, s_c, lam_c, held_c, held_g, M3, edges)
            passes += ps
            solved += sv
            reuse = True  # k1_buf: the start's rates, for a halved retry
            current = False
            if code == TRIAL_UNRESOLVED:
                h_try = 0.5 * h
                state[RUN_SUBSTEPS] += 1.0
                continue
            if code != TRIAL_DONE:
                break
            lam_c1 = dd[2]
            if mode_c == STATIONARY and not ellipsoid_load_ratio(
                    x[f0], x[f0 + 1], x[f0 + 2], x[f0 + 3], mu_c, lam_c1) < 1.0:
                break
            if mode_g == STATIONARY and not ellipsoid_load_ratio(
                    x[f0 + 4], x[f0 + 5], x[f0 + 6], x[f0 + 7], mu_g, lam_g) < 1.0:
                break
            # the trial is accepted: its end solve starts the next trial (Table 1 there stops
            # at its first solve, which is this one: Simulator._keep_end_solve)
            state[RUN_LOSS] += loss
            for i in range(y.shape[0]):
                y[i] = y1[i]
            t_loc += h
            h_left -= h
            # the finger's buffer holds the end's terms (its last pass); the start's rates of
            # the next trial are the end's (in k2) where that trial's first stage solves the
            # same Eq. 26: the same time and Phi, and rows (a sliding contact's row from its
            # own twist, which the end's row is unless the twist turned against the start's)
            current = True
            s_prev_c[:] = hyp[0, 2:5]
            s_prev_g[:] = hyp[1, 2:5]
            s_c[:] = ctl[CTL_S : CTL_S + 3]
            lam_c = lam_c1
            reuse = True
            if mode_c == SLIPPAGE:
                reuse = slip_dot(s_c, s_prev_c, lam_c) > 0.0
                hyp[0, 2:5] = s_c  # the next trial's reference: the twist at its start
                hyp[0, 5] = 0.0
            if mode_g == SLIPPAGE:
                reuse = reuse and slip_dot(y[2 * n + 3 : 2 * n + 6], s_prev_g, lam_g) > 0.0
                hyp[1, 2:5] = y[2 * n + 3 : 2 * n + 6]
                hyp[1, 5] = 0.0
            if reuse:
                k1_buf[:] = k2
        if not done:
            # hand grid step k back (more than MAX_SUBSTEPS trials, the finest sub-step, an
            # event, a stop): the step loop takes it from y(t_k), and decides or names it
            y[:] = y_start
            state[RUN_LOSS], state[RUN_SUBSTEPS] = loss_start, sub_start
            return k, passes, solved
        # ---- the step end (the controller's F_prev is grid point k's F_c) and grid point k+1
        if k > k0:
            for i in range(4):
                state[RUN_FPREV + i] = kx[f0 + i]
        kx[:] = x
        kctl[:] = ctl
        kdd[:] = dd
        ktau[:] = tau
        kbuf[:] = buf
        kxd[0], kxd[1] = c3[0], c3[1]  # the path at t_k+1
        k += 1
        M, _, _, _, J_t, Jt_dot_v, p_tip, _ = terms_views(kbuf, n)
        F_c, F_g = kx[f0 : f0 + 4], kx[f0 + 4 : f0 + 8]
        if not checks_pass(y, F_c, F_g, ktau, kdd[0], kdd[1], p_tip, lim, effort, torque_stop):
            return k, passes, solved
        B_c = ellipsoid_load_ratio(F_c[0], F_c[1], F_c[2], F_c[3], mu_c, lam_c)
        B_g = ellipsoid_load_ratio(F_g[0], F_g[1], F_g[2], F_g[3], mu_g, lam_g)
        record_row(k, k * dt, y, F_c, F_g, ktau, s_c, lam_c, B_c, B_g, mode_c, mode_g, kdd[0],
                   kdd[1], state[RUN_LOSS], kxd, kctl[CTL_NDES],
                   kctl[CTL_A : CTL_A + 3], kx[0:n], J_t, Jt_dot_v, p_tip, rec)
        if k == n_steps:
            return k + 1, passes, solved
        m = lam_c * s_c[2]
        delta_s = math.sqrt(s_c[0] * s_c[0] + s_c[1] * s_c[1] + m * m)
        if delta_s > state[RUN_PHI]:
            state[RUN_PHI] = delta_s
