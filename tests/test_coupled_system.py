"""The coupled finger-object-ground system (Eq. 26) under the hybrid integrator.

* Invariants at every recorded step of randomised closed-loop runs: both friction wrenches inside
  their limit surfaces, friction power never positive, and in slippage the wrench on the surface
  and anti-parallel to the sliding twist in the lambda metric (Eq. 4-5).
* Energy balance under constant joint torques (no controller): the change of finger kinetic +
  gravity + tip elastic energy + object kinetic energy equals the work of the torques plus the
  friction and damper work minus the kinetic energy removed by the stick projections, with an
  error that shrinks with dt.
* The rank-deficient case: with both contacts stationary Eq. 26 is singular for this finger
  (joints 2 and 3 move the contact point only radially and do not spin it, so J[:3, :3] has rank
  2 and the split of the tip's azimuthal force and spin moment is statically indeterminate);
  with the same-step controller F_c leaves the finger rows altogether. System.solve must
  regularise, stay finite and end with one contact incipient.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from softslip.contact import ContactState, EllipsoidLaw, FrictionRegion
from softslip.control import ConstantTorque, EllipsePath, SlipController
from softslip.errors import ParameterError
from softslip.simulator import InitialState, Simulator
from softslip.system import System

STAT, INC, SLIP = ContactState.STATIONARY, ContactState.INCIPIENT, ContactState.SLIPPAGE
LAW = EllipsoidLaw()


def _closed_loop(cs, t_end, dt, reading="same-step"):
    ctrl = SlipController(path=EllipsePath(), N_ini=cs.N_ini, reading=reading)
    x0 = InitialState(cs.q0, np.zeros(3), cs.qo0, np.zeros(3))
    return Simulator(cs.system, ctrl).run(x0, dt, t_end)


def _check_contact(F, s, N, mu, lam, state, where):
    """Eq. 1, 4, 5 for one contact at every record. F (n, 3) wrench, s (n, 3) sliding twist."""
    size2 = F[:, 0] ** 2 + F[:, 1] ** 2 + (F[:, 2] / lam) ** 2
    cap2 = (mu * N) ** 2
    assert np.all(size2 <= cap2 * (1 + 1e-9)), f"{where}: wrench outside the limit surface"
    power = np.einsum("ij,ij->i", F, s)
    assert np.all(power <= 1e-12), f"{where}: friction power {power.max():.3g} W > 0"
    sl = state == SLIP
    if np.any(sl):
        assert np.allclose(size2[sl], cap2[sl], rtol=1e-9, atol=0), f"{where}: slip off surface"
        speed = np.sqrt(s[sl, 0] ** 2 + s[sl, 1] ** 2 + (lam[sl] * s[sl, 2]) ** 2)
        expected = -(mu * N)[sl, None] * np.column_stack(
            [s[sl, 0], s[sl, 1], lam[sl] ** 2 * s[sl, 2]]) / speed[:, None]
        err = np.abs(F[sl] - expected).max(axis=1) / (mu * N)[sl]
        assert err.max() < 1e-9, f"{where}: slip wrench not along -W s/|s| ({err.max():.2e})"
    inc = state == INC
    if np.any(inc):
        assert np.allclose(size2[inc], cap2[inc], rtol=1e-9, atol=0), f"{where}: incipient off"
    st = state == STAT
    if np.any(st):
        assert np.all(size2[st] < cap2[st]), f"{where}: stationary with B >= 1"
    return int(sl.sum()), int(inc.sum()), int(st.sum())


@pytest.mark.parametrize("rule", ["paper", "max-dissipation"])
def test_friction_invariants_on_randomised_closed_loop_runs(make_coupled, rule):
    rng = np.random.default_rng(20190715)
    counts = np.zeros((2, 3), dtype=int)
    n_ok = 0
    for trial in range(5):
        N_ini = float(rng.uniform(0.05, 1.0))
        mu_c = float(rng.uniform(0.3, 1.0))
        mu_g = float(rng.uniform(0.05, 0.3))
        band = FrictionRegion(-0.075, -0.06, float(rng.uniform(0.05, 0.4)))  # Eq. 28 style
        cs = make_coupled(N_ini=N_ini, mu_c=mu_c, mu_g=mu_g, regions=(band,), incipient_rule=rule)
        run = _closed_loop(cs, t_end=0.3, dt=1e-3)
        n_ok += run.ok
        a = run.arrays
        assert len(a["t"]) >= 2, run.status
        where = f"trial {trial} (N_ini={N_ini:.3f}, mu_c={mu_c:.3f}, mu_g={mu_g:.3f})"
        # tip: wrench on the finger against the tip's sliding twist over the object
        n = len(a["t"])
        counts[0] += _check_contact(a["F_c"][:, :3], a["s_c"], a["F_c"][:, 3],
                                    np.full(n, mu_c), a["lam_c"], a["state_c"], where + " tip")
        # ground: wrench on the object against its twist; mu from the band at the object's y
        mu_at = np.array([cs.ground.mu_at(y) for y in a["q_o"][:, 1]])
        counts[1] += _check_contact(a["F_g"][:, :3], a["v_o"], a["F_g"][:, 3], mu_at,
                                    np.full(n, cs.obj.lambda_g), a["state_g"], where + " ground")
        # normal forces: N_c > 0, N_g = m g + N_c
        assert np.all(a["F_c"][:, 3] > 0)
        np.testing.assert_allclose(a["F_g"][:, 3], cs.obj.mass * cs.obj.g + a["F_c"][:, 3],
                                   rtol=1e-12)
        # cumulative friction work never increases over a step (columns 1, 2 of the record).
        # Under the paper's rule an incipient wrench lies along the stationary wrench, not
        # against the slip it starts (model notes), so there steps that start slip are exempt.
        for col, name, state in ((1, "tip", a["state_c"]), (2, "ground", a["state_g"])):
            step_work = np.diff(a["energy"][:, col])
            if rule == "paper":
                starts_slip = (state[:-1] == INC) | ((state[:-1] == STAT) & (state[1:] != STAT))
                step_work = np.where(starts_slip, 0.0, step_work)
            k = int(np.argmax(step_work))
            assert step_work[k] <= 1e-12, (f"{where}: {name} friction did {step_work[k]:.3g} J "
                                           f"of positive work over step {k}")
    assert n_ok >= 4, "most randomised runs should finish"
    assert counts[0, 0] > 0 and counts[1, 0] > 0, "slippage must be exercised at both contacts"
    print(f"\ninvariants: records (slip, incipient, stationary) tip {counts[0].tolist()}, "
          f"ground {counts[1].tolist()}; {n_ok}/5 runs ok")


# ---------------------------------------------------------------- energy balance
def _mechanical_energy(finger, obj, a, k):
    q4, v4 = a["q"][k], a["v"][k]
    v_o = a["v_o"][k]
    return (finger.kinetic_energy(q4, v4) + finger.potential_energy(q4[:3])
            + finger.tip.elastic_energy(q4[3])
            + 0.5 * (obj.mass * (v_o[:2] @ v_o[:2]) + obj.I_o * v_o[2] ** 2))


def _balance_error(finger, obj, a, n_samples=40):
    e = a["energy"]
    E0 = _mechanical_energy(finger, obj, a, 0)
    worst = 0.0
    ks = np.unique(np.linspace(0, len(a["t"]) - 1, n_samples).astype(int))
    for k in ks:
        work = float((e[k, :4] - e[0, :4]).sum() - (e[k, 4] - e[0, 4]))
        worst = max(worst, abs(_mechanical_energy(finger, obj, a, k) - E0 - work))
    return worst, float(np.abs(e[-1, :4]).sum())


def test_energy_balance_under_constant_torques(make_coupled, paper_finger):
    """Open loop (C_eq = 300 N s/m is stiff): tau = g(q) - J_c^T [0, 0, 0, N] + J_t^T f_push.

    The tip starts sliding over the box and the box sliding on the ground, so that tip friction,
    ground friction (until the box sticks, a located event with its projection), the damper and
    the torques all do work.
    """
    N = 0.3
    cs = make_coupled(N_ini=N, mu_c=0.3, mu_g=0.1)
    terms = cs.system.finger_terms(cs.q0, np.zeros(3))[0]
    tau = (terms.h[:3] - terms.J[:, :3].T @ np.array([0.0, 0.0, 0.0, N])
           + terms.J_t.T @ np.array([0.05, 0.02, 0.0]))
    v_r = np.linalg.solve(terms.J_t, np.array([0.02, 0.01, 0.0]))
    x0 = InitialState(cs.q0, v_r, cs.qo0, np.array([0.01, 0.0, 0.2]), stuck=(False, False))
    errors = {}
    for dt in (1e-4, 5e-5):
        run = Simulator(cs.system, ConstantTorque(tau)).run(x0, dt, 0.05)
        assert run.ok, run.status
        a = run.arrays
        assert np.any(a["state_g"] == STAT) and np.any(a["state_g"] == SLIP)
        assert np.all(a["state_c"] == SLIP)
        errors[dt], scale = _balance_error(paper_finger, cs.obj, a)
        # every dissipative channel is non-positive
        assert a["energy"][-1, 1] < 0 and a["energy"][-1, 2] < 0 and a["energy"][-1, 3] < 0
        assert a["energy"][-1, 4] >= 0
    ratio = errors[1e-4] / errors[5e-5]
    print(f"\nenergy balance: |error| {errors[1e-4]:.3e} J at dt = 1e-4, {errors[5e-5]:.3e} J at "
          f"5e-5 (ratio {ratio:.2f}, order {math.log2(ratio):.2f}); work scale {scale:.3e} J")
    assert errors[5e-5] < 1e-6 * scale
    assert ratio > 2.0  # at least first order; measured ~2.8 (the stick is a sub-step event)


# ---------------------------------------------------------------- rank-deficient case
def _start_solve(cs, reading, frozen=None):
    ctrl = SlipController(path=EllipsePath(), N_ini=cs.N_ini, reading=reading)
    ctrl.bind(cs.finger)
    system = cs.system
    v0 = np.zeros(3)
    terms = system.finger_terms(cs.q0, v0)[0]
    out = ctrl.output(0.0, cs.q0, v0, cs.qo0, v0, terms, system.plane_z,
                      (np.zeros(3), cs.tip.lambda_c(terms.d)))
    return system.solve(cs.q0, v0, cs.qo0, v0, out.tau0, out.K, (True, True), frozen), out, terms


def test_finger_cannot_separate_azimuthal_force_from_spin_moment(make_coupled):
    """The structural reason for the rank deficiency: rank J[:3, :3] = 2 at the paper's start."""
    cs = make_coupled(N_ini=0.05)
    terms = cs.system.finger_terms(cs.q0, np.zeros(3))[0]
    sv = np.linalg.svd(terms.J[:3, :3], compute_uv=False)
    assert sv[-1] < 1e-12 * sv[0]
    assert np.all(terms.J[2, 1:3] == 0.0)  # pitch joints do not spin the tip


@pytest.mark.parametrize("rule", ["paper", "max-dissipation"])
def test_both_stationary_same_step_is_regularised_and_resolved(make_coupled, rule):
    cs = make_coupled(N_ini=0.05, incipient_rule=rule)
    # the exact-model same-step controller removes F_c from the finger rows: tau = tau0 - J_c^T F
    (sol_ss, _, _), out, terms = _start_solve(cs, "same-step", frozen=((STAT, STAT), (None, None)))
    np.testing.assert_array_equal(out.K, -terms.J[:, :3].T)
    assert sol_ss.regularised
    assert np.all(np.isfinite(sol_ss.qdd)) and np.all(np.isfinite(sol_ss.F_c))
    assert max(sol_ss.B_c, sol_ss.B_g) > 1.0  # a position source cannot be held by friction
    # Table 1 then makes exactly one contact incipient, finite and on its surface
    (sol, modes, _), _, _ = _start_solve(cs, "same-step")
    assert sorted(modes) == [STAT, INC], modes
    assert sol.regularised  # its first pass (both stationary) had to be regularised
    for arr in (sol.qdd, sol.qodd, sol.F_c, sol.F_g, sol.tau):
        assert np.all(np.isfinite(arr))
    B_inc = sol.B_c if modes[0] == INC else sol.B_g
    B_st = sol.B_g if modes[0] == INC else sol.B_c
    assert B_inc == pytest.approx(1.0, rel=1e-9) and B_st < 1.0
    # Eq. 19 holds in the same-step solve: the tip-centre acceleration is the command
    tip_acc = terms.J_t @ sol.qdd[:3] + terms.Jt_dot_v
    np.testing.assert_allclose(tip_acc, out.a, rtol=1e-8, atol=1e-10)


def test_both_stationary_delayed_reading_is_also_rank_deficient(make_coupled):
    """The delayed sensor makes the finger a torque source (K = 0), but the indeterminacy is
    geometric (rank J[:3, :3] = 2): the system must still be detected singular and regularised
    (the brief expected 'not singular' here; it is not), and stay finite."""
    cs = make_coupled(N_ini=0.05)
    (sol_ss, _, _), out, _ = _start_solve(cs, "delayed", frozen=((STAT, STAT), (None, None)))
    assert np.all(out.K == 0.0)
    assert sol_ss.regularised
    assert np.all(np.isfinite(sol_ss.F_c)) and np.all(np.isfinite(sol_ss.qdd))
    (sol, modes, _), _, _ = _start_solve(cs, "delayed")
    assert sorted(modes) == [STAT, INC], modes
    assert np.all(np.isfinite(sol.F_c)) and np.all(np.isfinite(sol.qdd))


def test_paper_rule_incipient_direction_agrees_with_the_slip_that_follows(make_coupled):
    cs = make_coupled(N_ini=0.05, incipient_rule="paper")
    run = _closed_loop(cs, t_end=0.003, dt=1e-3)
    a = run.arrays
    assert a["state_c"][0] == INC and a["state_c"][1] == SLIP
    lam = a["lam_c"][0]
    w = np.array([1.0, 1.0, 1.0 / lam**2])  # the wrench metric of Eq. 1
    f0, f1 = a["F_c"][0, :3], a["F_c"][1, :3]
    cos = float(f0 @ (w * f1)) / math.sqrt(float(f0 @ (w * f0)) * float(f1 @ (w * f1)))
    assert cos > 0.9, cos


def test_system_rejects_bad_options(box, paper_finger):
    from softslip.contact import Contact

    ground = Contact("ground", mu=0.1, lam=box.lambda_g)
    tip = Contact("tip", mu=0.5, lam_of=paper_finger.tip.lambda_c)
    with pytest.raises(ParameterError, match="slip_kinematics"):
        System(box, ground, paper_finger, tip, slip_kinematics="sideways")
    with pytest.raises(ParameterError, match="finger"):
        System(box, ground, paper_finger, None)
    with pytest.raises(ParameterError, match="drive"):
        Simulator(System(box, ground, paper_finger, tip))


def test_max_dissipation_without_friction_capacity_falls_back_to_table_1s_wrench(make_coupled):
    """With mu N = 0 (a frictionless band, or N = 0) there is no ellipsoid to project on: the
    maximum-dissipation rule returns Table 1's stationary wrench f_bar itself, as floats, and
    never asks the system for a solve (``run`` and ``split`` are not called)."""
    system = make_coupled().system

    def never(*args):
        raise AssertionError("no solve is needed when mu N = 0")

    f_bar = system._max_dissipation(never, never, (INC, STAT), ([3, -4, 0], [0, 0, 0]), 0,
                                    0.01, 0.5, 0.0, system.tip.law)
    assert f_bar.dtype == float and f_bar.tolist() == [3.0, -4.0, 0.0]


def test_a_contact_at_exactly_zero_twist_is_stationary_whether_or_not_flagged_stuck(make_coupled):
    """At zero relative velocity slippage has no direction (Eq. 5 divides by the twist), so a
    contact whose twist is exactly zero is solved as stationary (Table 1), flagged stuck or not:
    the two solves agree to round-off."""
    cs = make_coupled()
    n = cs.finger.n
    args = (cs.q0, np.zeros(n), cs.qo0, np.zeros(3), np.zeros(n), np.zeros((n, 4)))
    flagged = cs.system.solve(*args, (True, True))[0]
    unflagged = cs.system.solve(*args, (False, False))[0]
    assert unflagged.state_c != SLIP and unflagged.state_g != SLIP
    assert (unflagged.state_c, unflagged.state_g) == (flagged.state_c, flagged.state_g)
    for name in ("qdd", "qodd", "F_c", "F_g"):
        np.testing.assert_allclose(getattr(unflagged, name), getattr(flagged, name),
                                   rtol=1e-12, atol=1e-15)


def test_a_ground_whose_lambda_comes_from_a_callable_solves_like_a_fixed_lambda(make_coupled,
                                                                                sliding_push):
    """Contact(lam_of=f) is the general form of lam (the tip's lambda_c depends on d); for the
    ground, f() = lambda_g must give the same solve as lam = lambda_g, bit for bit."""
    import dataclasses

    from softslip.contact import Contact

    cs = make_coupled(mu_g=0.01)
    fixed = sliding_push.first_solve(cs)[0]
    ground = Contact("ground", mu=0.01, lam_of=lambda: cs.obj.lambda_g)
    system = System(cs.obj, ground, cs.finger, cs.tip_contact)
    called = sliding_push.first_solve(dataclasses.replace(cs, system=system, ground=ground))[0]
    assert called.lam_g == fixed.lam_g == cs.obj.lambda_g
    for name in ("qdd", "qodd", "F_c", "F_g"):
        np.testing.assert_array_equal(getattr(called, name), getattr(fixed, name))


def test_the_reported_joint_torques_satisfy_the_fingers_equation_of_motion(make_coupled,
                                                                           sliding_push):
    """Eq. 26's finger rows: M q'' + h = tau + J_c^T F_c (F_c: the wrench on the finger). The
    torque a solve reports (and the records keep) is tau0 + K F_c of the same-step controller;
    it must equal M q'' + h - J_c^T F_c from the finger terms, an independent route (1e-9
    relative: round-off of the 4x4 solve, the rows are of order 0.1 N m)."""
    cs = make_coupled(mu_g=0.01)
    sol = sliding_push.first_solve(cs)[0]
    t, n = sol.terms, cs.finger.n
    assert np.abs(t.J[:, :n].T @ sol.F_c).max() > 1e-3  # the contact term matters
    rhs = t.M[:n, :] @ sol.qdd + t.h[:n] - t.J[:, :n].T @ sol.F_c
    np.testing.assert_allclose(sol.tau, rhs, rtol=1e-9, atol=1e-12)


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
def test_a_joint_without_inertia_or_effect_on_the_contact_is_a_singular_eq_26(make_coupled):
    """A joint with a zero column of M and of J (no inertia, no effect on the contact) leaves its
    acceleration undetermined: Eq. 26 has a zero column. The compiled elimination meets an exactly
    zero pivot and gives up; System.solve then hands the same system to LAPACK, whose
    LinAlgError the simulator reports as a singular system."""
    cs = make_coupled(N_ini=0.05)
    v0 = np.zeros(3)
    t = cs.system.finger_terms(cs.q0, v0)[0]
    M, J = t.M.copy(), t.J.copy()
    M[:, 1] = M[1, :] = 0.0
    J[:, 1] = 0.0
    terms = dataclasses.replace(t, M=M, J=J, h=t.h.copy(), Jdot_v=t.Jdot_v.copy(),
                                J_t=t.J_t.copy(), Jt_dot_v=t.Jt_dot_v.copy(),
                                p_tip=t.p_tip.copy(), omega=t.omega.copy())
    tau0, K = np.zeros(3), np.zeros((3, 4))
    for frozen in (((SLIP, SLIP), (np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))),
                   ((INC, STAT), (np.array([0.0, 0.02, 0.0]), np.zeros(3)))):
        with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
            cs.system.solve(cs.q0, v0, cs.qo0, v0, tau0, K, (False, False), frozen, terms=terms)


def test_n_solves_counts_each_solve_of_eq_26_once(make_coupled, monkeypatch):
    """System.n_solves (softslip bench's solves per step) against an independent count: every
    call of the compiled assembly and every compiled stage that solved Eq. 26 (a stage that gives
    up hands its state to the uncompiled path, which solves and counts it). Also: the paper
    controller's stages do not give up (a path that fed NaN into the compiled command would
    send every stage down the uncompiled path: the same numbers, several times slower)."""
    from softslip import _kernels

    counts = {"solved": 0, "paper_stage_rates": 0}

    def counting(name, solved_if):
        fn = getattr(_kernels, name)

        def wrapper(*args):
            code = fn(*args)
            counts["solved"] += solved_if(code)
            counts[name] = counts.get(name, 0) + solved_if(code)
            return code

        monkeypatch.setattr(_kernels, name, wrapper)

    counting("assemble_solve", lambda code: 1)
    counting("stage_rates", lambda code: code == 0)
    counting("paper_stage_rates", lambda code: code == 0)
    from softslip.robot import native

    compiled = ["paper_stage_rates"]
    if native.load() is not None:
        # the native pass's kernels: a whole RK4 step (its third result: the stages it solved),
        # the frozen solve of a step's end and the run of steps without events (its third
        # result: the stages it solved) (softslip._native_kernels)
        from softslip import _native_kernels

        for name, solved_if in (
            ("paper_rk4", lambda res: res[2]),
            ("paper_stage", lambda c: c == 0),
            ("paper_run", lambda res: res[2]),
        ):
            fn = getattr(_native_kernels, name)

            def wrapper(*args, fn=fn, name=name, solved_if=solved_if):
                res = fn(*args)
                counts["solved"] += solved_if(res)
                counts[name] = counts.get(name, 0) + solved_if(res)
                return res

            monkeypatch.setattr(_native_kernels, name, wrapper)
            compiled.append(name)
    cs = make_coupled(N_ini=0.05)
    run = _closed_loop(cs, t_end=0.02, dt=1e-3)
    assert run.ok, run.status
    assert counts["solved"] > 4 * 20  # at least one RK4 step of 4 stages per grid step
    assert cs.system.n_solves == counts["solved"]
    # the paper controller's RK4 stages stay compiled end to end (path, command, solve): at
    # least 4 per grid step solved by a compiled stage, none handed to the Python path
    assert sum(counts.get(name, 0) for name in compiled) >= 4 * 20

    # the same count on the Python step loop with Pinocchio's Python API pass, where every
    # stage goes through System.stage_rates (no native RK4 step, no compiled run)
    class PythonLoop(Simulator):
        def _run_kernel_for(self, n_steps):
            return None

    for key in counts:
        counts[key] = 0
    cs = make_coupled(N_ini=0.05)
    cs.system.finger._native_tried, cs.system.finger._native = True, None
    ctrl = SlipController(path=EllipsePath(), N_ini=cs.N_ini)
    x0 = InitialState(cs.q0, np.zeros(3), cs.qo0, np.zeros(3))
    run = PythonLoop(cs.system, ctrl).run(x0, 1e-3, 0.02)
    assert run.ok, run.status
    assert counts["solved"] > 4 * 20
    assert cs.system.n_solves == counts["solved"]


class _PythonRowsEllipsoid(EllipsoidLaw):
    """The ellipsoid as a user's law would plug in: no compiled rows, no table1_numbers fast
    path, so every Table-1 row comes from the law's own Python methods (system._law_row)."""

    compiled_rows = False


@pytest.mark.parametrize("where", ["tip", "ground", "both"])
def test_a_law_without_compiled_rows_gives_the_compiled_ellipsoids_run(make_coupled, where):
    """The same ellipsoid through the uncompiled row path at one contact or both: the run must
    be the compiled ellipsoid's to round-off (the rows agree to the last bits,
    test_kernels::test_compiled_ellipsoid_rows_are_the_laws_own_rows; 1e-9 allows their
    round-off to grow through 30 closed-loop steps)."""
    ref = _closed_loop(make_coupled(N_ini=0.2), t_end=0.03, dt=1e-3)
    cs = make_coupled(N_ini=0.2)
    if where in ("tip", "both"):
        cs.system.tip.law = _PythonRowsEllipsoid()
    if where in ("ground", "both"):
        cs.system.ground.law = _PythonRowsEllipsoid()
    run = _closed_loop(cs, t_end=0.03, dt=1e-3)
    assert run.ok and ref.ok, (run.status, ref.status)
    a, b = run.arrays, ref.arrays
    np.testing.assert_array_equal(a["state_c"], b["state_c"])
    np.testing.assert_array_equal(a["state_g"], b["state_g"])
    for key in ("q", "q_o", "v_o", "F_c", "F_g"):
        scale = max(np.abs(b[key]).max(), 1e-12)
        np.testing.assert_allclose(a[key], b[key], rtol=0, atol=1e-9 * scale, err_msg=key)


class _NoMaxDissipation(EllipsoidLaw):
    """A law that finds no maximum-dissipation wrench (FrictionLaw.max_dissipation_wrench
    returning None, as a Newton failure of the patch law does)."""

    def max_dissipation_wrench(self, a0, G, mu, N, lam):
        return None


def test_without_a_max_dissipation_wrench_the_incipient_contact_keeps_table_1s_direction(
        make_coupled):
    """incipient_rule = "max-dissipation" with a law that finds no such wrench falls back to
    Table 1's rule (the incipient wrench along the stationary one): the solve must then be the
    paper rule's solve exactly."""
    paper = make_coupled(N_ini=0.05, incipient_rule="paper")
    (sol_p, modes_p, _), _, _ = _start_solve(paper, "same-step")
    cs = make_coupled(N_ini=0.05, incipient_rule="max-dissipation")
    cs.system.tip.law = _NoMaxDissipation()
    cs.system.ground.law = _NoMaxDissipation()
    (sol, modes, _), _, _ = _start_solve(cs, "same-step")
    assert INC in modes and modes == modes_p
    np.testing.assert_array_equal(sol.F_c, sol_p.F_c)
    np.testing.assert_array_equal(sol.F_g, sol_p.F_g)


def test_an_incipient_grounds_max_dissipation_wrench_is_its_own_laws(make_coupled, box):
    """Max-dissipation for the ground contact must ask the ground's law (here the box's
    rectangular patch, turned with the object), not the tip's: with the tip held stationary
    (B_c < 1), changing the tip's law from the ellipsoid to a disc patch must leave the
    incipient ground wrench unchanged, and it lies on the ground patch's limit surface."""
    from softslip.contact import PatchLaw

    patch = PatchLaw.rectangle(box.a, box.b)
    F_g = {}
    for name, tip_law in (("ellipsoid", EllipsoidLaw()), ("disc", PatchLaw.disc(3.0))):
        cs = make_coupled(N_ini=0.3, mu_c=5.0, mu_g=0.01, incipient_rule="max-dissipation")
        cs.system.ground.law = patch
        cs.system.tip.law = tip_law
        (sol, modes, _), _, _ = _start_solve(cs, "same-step")
        assert modes == (STAT, INC), modes
        F_g[name] = sol.F_g.copy()
        B = patch.at_pose(cs.qo0).load_ratio(sol.F_g[:3], sol.F_g[3], 0.01, box.lambda_g)
        assert B == pytest.approx(1.0, abs=1e-8)
    np.testing.assert_allclose(F_g["disc"], F_g["ellipsoid"], rtol=1e-9, atol=0)


def test_a_push_on_the_object_enters_the_coupled_eq_26_linearly(make_coupled, box, paper_finger):
    """System.push (a constant external wrench on the object) with a finger in contact: under
    frozen hypotheses Eq. 26 is linear in its right-hand side, so the solution's change is
    linear in the push (doubling it doubles the change) and the object's Newton-Euler rows
    see it: pushed along +y, the object's y'' grows."""
    from softslip.contact import Contact

    cs = make_coupled(N_ini=0.2)  # the paper's start pose (tests/conftest.py)
    q0, qo0 = cs.q0, cs.qo0
    frozen = ((SLIP, SLIP), (np.array([1e-3, 0.0, 0.0]), np.array([1e-3, 0.0, 0.0])))
    v_o = np.array([1e-3, 0.0, 0.0])
    v0 = np.zeros(3)
    x, y_dd = {}, {}
    for k in (0.0, 1.0, 2.0):
        push = None if k == 0.0 else (0.0, k * 0.05, 0.0)
        system = System(box, Contact("ground", mu=0.1, lam=box.lambda_g), paper_finger,
                        Contact("tip", mu=0.5, lam_of=paper_finger.tip.lambda_c), push=push)
        sol = system.solve(q0, v0, qo0, v_o, np.zeros(3), np.zeros((3, 4)), (False, False),
                           frozen)[0]
        x[k] = np.concatenate([sol.qdd, sol.qodd, sol.F_c, sol.F_g])
        y_dd[k] = float(sol.qodd[1])
        assert np.all(np.isfinite(x[k])), k
    d1, d2 = x[1.0] - x[0.0], x[2.0] - x[0.0]
    np.testing.assert_allclose(d2, 2.0 * d1, rtol=0, atol=1e-9 * np.abs(d2).max())
    assert y_dd[1.0] > y_dd[0.0]  # pushed along +y, the object's y'' grows
