"""The integrator's event branches and the run's stop checks, each reached on purpose.

Every branch is reached by a constructed situation and its own counter or status is asserted:
the stick-to-slip crossing located inside a step, the projection at a located slip-to-stick
event, the 90-degree-turn test of a located crossing, the sub-step limit (chattering), and each
stop of ``Simulator._check_stops`` (bottom-out, d outside (0, R), the contact centre off the
top face, divergence). The stop checks are called on a real solution of the paper's system with
one quantity moved across its bound, so each guard is shown to fire just past its bound and not
just before it.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from softslip import simulator as simulator_module
from softslip.contact import Contact, ContactState
from softslip.control import Gains, LinePath, SlipController
from softslip.errors import ParameterError
from softslip.simulator import R_BOTTOM_OUT, InitialState, Simulator, _Stop
from softslip.system import System

STAT = int(ContactState.STATIONARY)
SLIP = int(ContactState.SLIPPAGE)


# ---------------------------------------------------------------------------- stick to slip
def test_ramped_push_locates_its_stick_to_slip_crossing_inside_the_step(make_coupled,
                                                                        sliding_push):
    """N_c grows with the slip (Eq. 22), so the ground's load ratio B_g rises through 1 inside a
    grid step. The crossing is located there (one stick-to-slip event) and the box starts to
    slide at that instant: at the next grid point it is already in slippage and moving. Were
    the crossing not located, the whole step would be taken as stationary with B_g > 1 and the
    box would only go incipient at the grid point, still at rest."""
    cs = make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.1)
    run = sliding_push(cs, v_tip=(0.03, 0.0, 0.0), K_s=20.0, dt=1e-3, t_end=0.05)
    a = run.arrays
    assert run.ok, run.status
    assert run.extra["n_stick_to_slip_events"] == 1
    sg = a["state_g"]
    k = int(np.argmax(sg != STAT))
    assert 0 < k and a["B_g"][k - 1] < 1.0
    assert sg[k] == SLIP  # not incipient: it started sliding between t_k-1 and t_k
    assert np.all(a["v_o"][k - 1] == 0.0) and np.linalg.norm(a["v_o"][k, :2]) > 0.0


# ---------------------------------------------------------------------------- slip to stick
@pytest.fixture()
def sliding_box(box):
    """The paper's box alone on the ground (mu_g = 0.1), thrown with a twist that translates
    and spins: it decelerates along a curve in twist space and sticks once."""
    system = System(box, Contact("ground", mu=0.1, lam=box.lambda_g))
    x0 = InitialState(np.zeros(0), np.zeros(0), np.zeros(3), np.array([0.05, 0.02, 1.0]),
                      stuck=(False, False))
    return system, x0


def test_a_located_stick_event_zeroes_the_slip_at_the_event(sliding_box):
    """At the located slip-to-stick instant the stuck contact's twist is exactly zero (the
    plastic-impulse projection), before the rest of the grid step is integrated. The states
    that start the sub-steps after the event are watched through Simulator._start_hypotheses
    (every accepted advance inside a grid step goes through it)."""
    system, x0 = sliding_box
    sim = Simulator(system)
    starts = []
    original = sim._start_hypotheses

    def watch(t, y, stuck, c, count=True):
        starts.append((t, y.copy(), tuple(stuck)))
        return original(t, y, stuck, c, count)

    sim._start_hypotheses = watch
    run = sim.run(x0, 1e-3, 0.15)
    assert run.ok, run.status
    assert run.n_events == 1 and len(run.extra["events"]) == 1
    t_event, which = run.extra["events"][0]
    assert which == (1,)
    at_event = [y for t, y, stuck in starts if t == t_event]
    assert at_event, "no sub-step started at the event"
    assert np.all(at_event[0][3:6] == 0.0), at_event[0][3:6]
    # and from then on the box is at rest in the records
    a = run.arrays
    k = int(np.searchsorted(a["t"], t_event))
    assert np.all(a["v_o"][k:] == 0.0) and np.all(a["state_g"][k:] == STAT)
    assert np.all(a["state_g"][:k] == SLIP)


def test_a_crossing_that_turns_the_twist_is_not_taken_for_a_stop(sliding_box):
    """The event function <s'(0), s'(tau)>_lambda = 0 also vanishes when the twist turns by 90
    degrees. Simulator._turned tells the two apart by what is left of the twist at the located
    instant: more than 0.1 |s'(0)| (in the lambda metric) is a turn."""
    system, _ = sliding_box
    sim = Simulator(system)
    lam = system.obj.lambda_g

    def y_with(v_o):
        y = np.zeros(sim.size)
        y[3:6] = v_o
        return y

    s0 = sim._slips(y_with([0.1, 0.0, 0.0]))
    turned = {
        "90 degrees, same size": [0.0, 0.1, 0.0],
        "90 degrees, 20 % left": [0.0, 0.02, 0.0],
        "into spin, 50 % left in the lambda metric": [0.0, 0.0, 0.05 / lam],
    }
    stopped = {
        "5 % left": [0.0, 0.005, 0.0],
        "9 % left, all spin": [0.0, 0.0, 0.009 / lam],
        "at rest": [0.0, 0.0, 0.0],
    }
    for name, v in turned.items():
        assert sim._turned((0.5e-3, y_with(v), [1]), s0), name
    for name, v in stopped.items():
        assert not sim._turned((0.5e-3, y_with(v), [1]), s0), name


def test_more_sub_steps_than_the_limit_stop_the_run_as_chattering(sliding_box, monkeypatch):
    """A grid step that needs more trials than MAX_SUBSTEPS stops the run with a status naming
    it; the records up to that step are kept. With the limit at 2 every plain step (one trial)
    still passes, and the first step that has to split (the halvings before the stop at
    t ~ 0.096 s, or the event itself) stops the run."""
    system, x0 = sliding_box
    full = Simulator(system).run(x0, 1e-3, 0.15)
    assert full.ok and full.extra["n_substeps"] > 0
    monkeypatch.setattr(simulator_module, "MAX_SUBSTEPS", 2)
    run = Simulator(system).run(x0, 1e-3, 0.15)
    assert "more than 2 sub-steps or events in one step (chattering contact)" in run.status
    t_stop = float(run.status.split("t = ")[1].split(" s")[0])
    a = run.arrays
    assert a["t"][-1] == pytest.approx(t_stop, abs=1e-12)
    assert 0.05 < t_stop < full.extra["events"][0][0]
    for key in ("q_o", "v_o", "F_g"):
        np.testing.assert_array_equal(a[key], full.arrays[key][: len(a["t"])])


# ---------------------------------------------------------------------------- friction bands
def test_a_band_the_box_never_reaches_changes_nothing(box, sliding_box):
    """The thrown box of the tests above sticks 0.1 s in, a few cm from the origin; a band
    5 m away must not change its records by a bit, nor its one stick event. (Survivor of the
    sampled mutmut run: the band search of a trial that ends in a stick event bounded by the
    event's state instead of its time; it raised inside the run.)"""
    from softslip.contact import FrictionRegion

    system, x0 = sliding_box
    banded = System(box, Contact("ground", mu=0.1, lam=box.lambda_g,
                                 regions=(FrictionRegion(5.0, 6.0, 0.3),)))
    plain = Simulator(system).run(x0, 1e-3, 0.15)
    run = Simulator(banded).run(x0, 1e-3, 0.15)
    assert plain.ok and run.ok, (plain.status, run.status)
    assert run.n_events == plain.n_events == 1
    assert run.extra["n_friction_region_events"] == 0
    for key, arr in plain.arrays.items():
        np.testing.assert_array_equal(run.arrays[key], arr, err_msg=key)


def test_a_box_sliding_across_a_band_edge_20_m_out_meets_the_closed_form(box):
    """Pure translation in +y from 1 cm before the edge y = 20 m of a band (20, 30) m with
    mu = 0.3 (0.1 outside): a constant deceleration mu_1 g up to the edge (located inside its
    grid step), mu_2 g after it, then a stop: v(t) and y(t) are piecewise parabolas. RK4 is
    exact on each piece, so the records meet the closed form to the event tolerance (1e-12 s)
    times the speeds and the round-off of y ~ 20 (ulp 3.6e-15 m): the bounds, 1e-9, leave a
    margin of 1e3 over that. The state lands just past the edge (1e-15 |b|, above half an ulp
    of 20 m): a nudge lost below the float spacing there keeps the rest of that grid step on
    mu_1, which moves the stop by ~1e-4 m. (Survivors of the sampled mutmut run: the nudge
    without its |b| scale, or divided by it.)"""
    from softslip.contact import FrictionRegion

    mu1, mu2, v0, gap = 0.1, 0.3, 0.3, 0.01
    system = System(box, Contact("ground", mu=mu1, lam=box.lambda_g,
                                 regions=(FrictionRegion(20.0, 30.0, mu2),)))
    x0 = InitialState(np.zeros(0), np.zeros(0), np.array([0.0, 20.0 - gap, 0.0]),
                      np.array([0.0, v0, 0.0]), stuck=(False, False))
    run = Simulator(system).run(x0, 1e-3, 0.2)
    assert run.ok, run.status
    assert run.extra["n_friction_region_events"] == 1 and run.n_events == 1
    a1, a2 = mu1 * box.g, mu2 * box.g
    t1 = (v0 - math.sqrt(v0 * v0 - 2.0 * a1 * gap)) / a1  # reaches the edge
    v1 = v0 - a1 * t1
    t_stop = t1 + v1 / a2
    t = run.arrays["t"]
    v = np.where(t < t1, v0 - a1 * t, np.maximum(v1 - a2 * (t - t1), 0.0))
    y = np.where(t < t1, 20.0 - gap + v0 * t - 0.5 * a1 * t * t,
                 20.0 + v1 * np.minimum(t - t1, t_stop - t1)
                 - 0.5 * a2 * np.minimum(t - t1, t_stop - t1) ** 2)
    assert t[-1] > t_stop + 0.05  # the run ends at rest
    np.testing.assert_allclose(run.arrays["v_o"][:, 1], v, rtol=0, atol=1e-9)
    np.testing.assert_allclose(run.arrays["q_o"][:, 1], y, rtol=0, atol=1e-9)
    assert np.all(run.arrays["q_o"][:, [0, 2]] == 0.0) and np.all(run.arrays["v_o"][:, [0, 2]] == 0.0)


# ---------------------------------------------------------------------------- stop checks
@pytest.fixture()
def held_tip(make_coupled):
    """The paper's finger pressing on the box at its start pose (N_ini = 0.5 N), both contacts
    stuck, and a Simulator for it: ``(sim, y, sol, R)`` at t = 0."""
    cs = make_coupled(N_ini=0.5)
    xy = (float(cs.qo0[0]), float(cs.qo0[1]))
    ctrl = SlipController(path=LinePath(xy, xy, 1.0), N_ini=cs.N_ini, gains=Gains(K_s=0.0))
    sim = Simulator(cs.system, ctrl)
    ctrl.reset()
    ctrl.bind(cs.finger)
    y = np.concatenate([cs.q0, np.zeros(3), cs.qo0, np.zeros(3), np.zeros(4)])
    sol = sim._eval(0.0, y, [True, True])[0]
    sim._check_stops(0.0, y, sol)  # the start state passes every check
    return sim, y, sol, cs.tip.R


def _with(sol, **fields):
    out = copy.copy(sol)
    for k, v in fields.items():
        setattr(out, k, v)
    return out


def test_tip_bottom_out_stops_just_past_a_contact_radius_of_0_99_R(held_tip):
    """r = sqrt(R^2 - d^2) (the hemisphere cut by the plane): r = 0.99 R at
    d = R sqrt(1 - 0.99^2) = 0.14107 R. Just above that d the run goes on, just below it stops."""
    sim, y, sol, R = held_tip
    d_edge = R * math.sqrt(1.0 - R_BOTTOM_OUT**2)
    sim._check_stops(0.0, y, _with(sol, d=d_edge * 1.001))
    with pytest.raises(_Stop, match=r"tip bottomed out: contact radius r = 0\.99\d* R"):
        sim._check_stops(0.0, y, _with(sol, d=d_edge * 0.999))
    with pytest.raises(_Stop, match="bottomed out"):
        sim._check_stops(0.0, y, _with(sol, d=0.05 * R))


@pytest.mark.parametrize("d_over_R", [1.0, 1.0001, 0.0, -0.01])
def test_d_outside_0_R_stops_the_run(held_tip, d_over_R):
    sim, y, sol, R = held_tip
    with pytest.raises(_Stop, match=r"tip distance d = .* outside \(0, R = 0\.02 m\)"):
        sim._check_stops(0.0, y, _with(sol, d=d_over_R * R))


def test_the_contact_centre_leaving_the_top_face_stops_the_run(held_tip):
    """The box is a x b = 0.20 x 0.15 m; the tip centre starts over its centre. Moving the box
    by 0.099 m along x keeps the contact on the face (|x| < a/2 = 0.1), by 0.101 m does not; a
    quarter turn of the box puts an x offset of 0.08 m across the face (|y| > b/2 = 0.075)."""
    sim, y, sol, R = held_tip
    io = sim._sl[2]
    p = sol.terms.p_tip
    for shift, leaves in ((0.099, False), (0.101, True), (-0.101, True)):
        y2 = y.copy()
        y2[io] = [p[0] - shift, p[1], 0.0]
        if leaves:
            with pytest.raises(_Stop, match="left the object's top face"):
                sim._check_stops(0.0, y2, sol)
        else:
            sim._check_stops(0.0, y2, sol)
    y2 = y.copy()
    y2[io] = [p[0] - 0.08, p[1], 0.0]
    sim._check_stops(0.0, y2, sol)  # 0.08 < a/2 along the box's x
    y2[io.start + 2] = math.pi / 2  # now along the box's y: 0.08 > b/2
    with pytest.raises(_Stop, match="left the object's top face"):
        sim._check_stops(0.0, y2, sol)


def test_a_non_finite_state_or_wrench_is_named_a_divergence(held_tip):
    sim, y, sol, R = held_tip
    y2 = y.copy()
    y2[sim._sl[1].start + 1] = math.nan  # joint 2 speed
    with pytest.raises(_Stop, match=r"diverged at t = 0 s: state component 4 is nan"):
        sim._check_stops(0.0, y2, sol)
    F_c = sol.F_c.copy()
    F_c[2] = math.inf
    with pytest.raises(Exception, match=r"diverged at t = 0 s: F_c\[2\] = inf \(a non-finite"):
        sim._check_stops(0.0, y, _with(sol, F_c=F_c))


# ---------------------------------------------------------------------------- reuse of the grid solve
def test_reusing_the_grid_solve_for_the_first_stage_saves_solves_and_changes_nothing():
    """SlipController declares step_start_keeps_output, so the simulator reuses the grid point's
    solve of Eq. 26 for the first RK4 stage. The records must be bit-identical to a run that
    solves again, and at least half of the grid steps must save a solve (measured: 87 of 100
    for this run; the others start from a cached solve already). Found by the sampled mutmut
    run of simulator.py: a misspelt flag name survived, since only speed depends on it."""
    from softslip.build import build
    from softslip.scenario import load_scenario

    class SolvesAgain(SlipController):
        step_start_keeps_output = False

    class PythonLoop(Simulator):
        def _run_kernel_for(self, n_steps):
            return None  # the Python step loop for both (the compiled run keeps it likewise)

    runs = {}
    for cls in (SlipController, SolvesAgain):
        s = build(load_scenario("paper-s1").with_overrides({"sim.t_end": 0.1}))
        c = s.controller
        ctrl = cls(path=c.path, N_ini=c.N_ini, gains=c.gains, reading=c.reading)
        s.system.n_solves = 0
        run = PythonLoop(s.system, ctrl).run(s.x0, s.dt, s.t_end)
        assert run.ok, run.status
        runs[cls] = (run, s.system.n_solves)
    (reused, n_reused), (again, n_again) = runs[SlipController], runs[SolvesAgain]
    for key, arr in reused.arrays.items():
        np.testing.assert_array_equal(arr, again.arrays[key], err_msg=key)
    assert n_again - n_reused >= 0.5 * reused.n_steps, (n_reused, n_again)


@pytest.mark.parametrize("mu_g", [0.01, 0.5])
@pytest.mark.parametrize("reading", ["same-step", "delayed"])
def test_the_solve_cache_changes_nothing(make_coupled, reading, mu_g):
    """The simulator keeps the last solve and reuses it when time, state, contact flags and the
    controller's version match. With the delayed sensor the controller's output changes at
    every step end (it bumps its version), so a kept solve is stale there. Either way the
    records must be bit-identical to a simulator that keeps nothing.

    A solve is kept only at a step end with a stationary contact. With mu_g = 0.5 the box stays
    stuck under the sliding tip for the whole run (asserted), so every step ends on a kept
    solve: a reuse that ignored the controller's version (delayed reading: the stale F_c of
    t_k-1 in tau) changes the records (survivor of the seed-16 mutmut run)."""
    from softslip.control import Gains, LinePath
    from softslip.simulator import InitialState

    class KeepsNothing(Simulator):
        @property
        def _cache(self):
            return None

        @_cache.setter
        def _cache(self, value):
            pass

    cs = make_coupled(N_ini=0.05, mu_c=0.5, mu_g=mu_g)
    xy = (float(cs.qo0[0]), float(cs.qo0[1]))
    terms = cs.system.finger_terms(cs.q0, np.zeros(cs.finger.n))[0]
    v_r = np.linalg.solve(terms.J_t, np.array([0.03, 0.0, 0.0]))
    x0 = InitialState(cs.q0, v_r, cs.qo0, np.zeros(3), stuck=(False, True))
    runs = {}
    for cls in (Simulator, KeepsNothing):
        ctrl = SlipController(path=LinePath(xy, xy, 1.0), N_ini=cs.N_ini, gains=Gains(K_s=20.0),
                              reading=reading)
        run = cls(cs.system, ctrl).run(x0, 1e-3, 0.05)
        assert run.ok, run.status
        runs[cls] = run
    if reading == "delayed":
        assert ctrl.version >= 50  # one bump per step end
    a = runs[Simulator].arrays
    if mu_g == 0.5:
        assert np.all(a["state_g"] == STAT) and np.all(a["state_c"][1:] == SLIP)
        assert np.ptp(a["F_c"][:, 0]) > 0.0  # the delayed reading changes from step to step
    for key, arr in runs[Simulator].arrays.items():
        np.testing.assert_array_equal(arr, runs[KeepsNothing].arrays[key], err_msg=key)



def test_the_records_hold_the_state_and_eq23_of_the_recorded_slip():
    """paper-s1 for 0.2 s: the recorded joint velocities are the time derivative of the recorded
    joint angles (central differences: error O(dt^2 q''') ~ 1e-6 rad/s here, bound 1e-3 of the
    largest |q'|), and delta_s is Eq. 23 of the recorded slip twist and lambda_c, to round-off."""
    from softslip.build import build
    from softslip.scenario import load_scenario

    s = build(load_scenario("paper-s1").with_overrides({"sim.t_end": 0.2}))
    run = Simulator(s.system, s.controller).run(s.x0, s.dt, s.t_end)
    assert run.ok, run.status
    a = run.arrays
    n = s.system.finger.n
    q, v, dt = a["q"][:, :n], a["v"][:, :n], float(a["t"][1] - a["t"][0])
    fd = (q[2:] - q[:-2]) / (2.0 * dt)
    assert np.abs(v).max() > 1e-3
    np.testing.assert_allclose(v[1:-1], fd, rtol=0, atol=1e-3 * np.abs(v).max())
    s_c, lam = a["s_c"], a["lam_c"]
    spin = np.abs(lam * s_c[:, 2])
    assert spin.max() > 1e-6  # the spin term of Eq. 23 is exercised
    eq23 = np.sqrt(s_c[:, 0] ** 2 + s_c[:, 1] ** 2 + (lam * s_c[:, 2]) ** 2)
    np.testing.assert_allclose(a["delta_s"], eq23, rtol=1e-12, atol=1e-15)
    for key in ("lam_c", "s_c", "delta_s", "q", "v", "F_c", "tau"):
        assert a[key].dtype == np.float64, key


def test_a_step_longer_than_the_run_is_refused_naming_both(box):
    system = System(box, Contact("ground", mu=0.3, lam=box.lambda_g))
    x0 = InitialState(np.zeros(0), np.zeros(0), np.zeros(3), np.zeros(3), stuck=(False, True))
    with pytest.raises(ParameterError, match=r"dt = 0\.1 s must not exceed t_end = 0\.05 s"):
        Simulator(system, None).run(x0, 0.1, 0.05)


def test_a_contact_declared_stuck_at_the_start_starts_at_zero_slip(box):
    """InitialState.stuck = (.., True): the object's ground contact is stuck, so the start state is
    projected onto zero object twist (the plastic impulse of the stick projection) whatever v_o
    it was given; not stuck, the object keeps its v_o and slides."""
    system = System(box, Contact("ground", mu=0.3, lam=box.lambda_g))
    v_o = np.array([0.2, 0.0, 1.0])
    stuck = Simulator(system, None).run(
        InitialState(np.zeros(0), np.zeros(0), np.zeros(3), v_o, stuck=(False, True)), 1e-3, 0.01)
    free = Simulator(system, None).run(
        InitialState(np.zeros(0), np.zeros(0), np.zeros(3), v_o, stuck=(False, False)), 1e-3, 0.01)
    assert stuck.ok and free.ok
    np.testing.assert_array_equal(stuck.arrays["v_o"][0], 0.0)
    np.testing.assert_array_equal(free.arrays["v_o"][0], v_o)


def test_a_run_with_a_progress_bar_is_the_run_without_one(box):
    """progress=True only draws a bar (tqdm, on stderr): the records are bit-identical."""
    system = System(box, Contact("ground", mu=0.3, lam=box.lambda_g))
    x0 = InitialState(np.zeros(0), np.zeros(0), np.zeros(3), np.array([0.2, 0.0, 1.0]),
                      stuck=(False, False))
    with_bar = Simulator(system, None).run(x0, 1e-3, 0.01, progress=True)
    without = Simulator(system, None).run(x0, 1e-3, 0.01)
    for key, arr in without.arrays.items():
        np.testing.assert_array_equal(with_bar.arrays[key], arr, err_msg=key)


def test_a_finger_without_a_drive_is_refused(make_coupled):
    """A finger needs joint torques from somewhere: Simulator names what is missing."""
    with pytest.raises(ParameterError, match="a system with a finger needs a drive"):
        Simulator(make_coupled().system, None)


def test_a_kept_solutions_terms_are_a_full_copy_that_later_passes_leave_alone(make_coupled):
    """The solution kept for the next grid step holds a copy of the finger's terms
    (simulator._copy_terms): every field equal to the pass it copies, and no array shared with
    the finger's reused buffer, so the next Finger.compute cannot change it."""
    import dataclasses

    cs = make_coupled()
    fin = cs.system.finger
    rng = np.random.default_rng(2)
    t = fin.compute(cs.q0, rng.normal(size=3), 0.0165, -0.01)
    kept = simulator_module._copy_terms(t)
    before = {f.name: copy.deepcopy(getattr(t, f.name)) for f in dataclasses.fields(t)}
    fin.compute(cs.q0 + 0.1, rng.normal(size=3), 0.0160, 0.02)  # overwrites t's buffer
    for f in dataclasses.fields(t):
        got, want = getattr(kept, f.name), before[f.name]
        if isinstance(want, np.ndarray):
            assert isinstance(got, np.ndarray) and got.shape == want.shape, f.name
            np.testing.assert_array_equal(got, want, err_msg=f.name)
        else:
            assert got == want, f.name


def test_with_the_box_stuck_every_grid_step_starts_from_the_kept_solve(make_coupled):
    """The setting of test_the_solve_cache_changes_nothing with mu_g = 0.5 and the same-step
    reading: every step ends with the ground stationary and the controller's output unchanged,
    so each grid step after the first starts from the solve kept at the previous step's end
    (one Table-1 solve less per step; the records are the same, as that test shows)."""
    from softslip.control import Gains, LinePath
    from softslip.simulator import InitialState

    class CountsHits(Simulator):
        hits = 0

        def _run_kernel_for(self, n_steps):
            return None  # the step loop's own grid points (the compiled run keeps it likewise)

        def _eval(self, *args, **kw):
            out = super()._eval(*args, **kw)
            type(self).hits += self._from_cache
            return out

    cs = make_coupled(N_ini=0.05, mu_c=0.5, mu_g=0.5)
    xy = (float(cs.qo0[0]), float(cs.qo0[1]))
    terms = cs.system.finger_terms(cs.q0, np.zeros(cs.finger.n))[0]
    v_r = np.linalg.solve(terms.J_t, np.array([0.03, 0.0, 0.0]))
    x0 = InitialState(cs.q0, v_r, cs.qo0, np.zeros(3), stuck=(False, True))
    ctrl = SlipController(path=LinePath(xy, xy, 1.0), N_ini=cs.N_ini, gains=Gains(K_s=20.0))
    run = CountsHits(cs.system, ctrl).run(x0, 1e-3, 0.05)
    assert run.ok, run.status
    assert np.all(run.arrays["state_g"] == STAT)
    assert CountsHits.hits >= run.n_steps - 1, (CountsHits.hits, run.n_steps)


def test_a_tip_bristle_whose_relaxation_rate_jumps_over_a_trial_is_unresolved(make_coupled):
    """Simulator._law_unresolved with LuGre at the tip only (the ground hybrid): ETD-RK4 takes
    the start's relaxation rate a0 exactly and the change |a(y1) - a0| h explicitly, so a
    trial whose end slides the tip fast while its start is at rest is refused (halved); the
    same trial with no change of rate is accepted."""
    from softslip.control import ConstantTorque
    from softslip.simulator import LAW_RESOLVE_AH, Simulator

    cs = make_coupled()
    from softslip.contact import LuGreLaw

    cs.system.tip.law = LuGreLaw()
    sim = Simulator(cs.system, ConstantTorque(np.zeros(3)))
    assert sim._zsl[0] is not None and sim._zsl[1] is None
    n = cs.finger.n
    y0 = np.zeros(sim.size)
    y0[:n], y0[2 * n : 2 * n + 3] = cs.q0, cs.qo0
    y1 = y0.copy()
    y1[2 * n + 3] = 0.5  # the box slides at 0.5 m/s under the resting tip
    from softslip.contact import ContactState

    frozen = ((ContactState.SLIPPAGE, ContactState.STATIONARY), (None, None))
    a0 = sim._decays(y0, frozen)[0][1]
    a1 = sim._decays(y1, frozen)[0][1]
    h = 2.0 * LAW_RESOLVE_AH / abs(a1 - a0)
    assert sim._law_unresolved(y0, y1, h, frozen)
    assert not sim._law_unresolved(y0, y0, h, frozen)


def test_a_tip_listed_stuck_starts_at_zero_slip(make_coupled):
    """InitialState.stuck: a contact listed there starts at zero sliding velocity (the start
    state is projected: zero to round-off in the recorded twist, which is recomputed from the
    joint and object velocities), whatever slip the given velocities carry (0.02 m/s here)."""
    cs = make_coupled(N_ini=0.2, mu_c=1.0)
    terms = cs.system.finger_terms(cs.q0, np.zeros(cs.finger.n))[0]
    v_r = np.linalg.solve(terms.J_t, np.array([0.02, -0.01, 0.0]))  # the tip slides over the box
    ctrl = SlipController(path=LinePath(tuple(cs.qo0[:2]), tuple(cs.qo0[:2]), 1.0),
                          N_ini=cs.N_ini)
    for stuck_tip in (False, True):
        x0 = InitialState(cs.q0, v_r, cs.qo0, np.zeros(3), stuck=(stuck_tip, True))
        run = Simulator(cs.system, ctrl).run(x0, 1e-3, 2e-3)
        s0 = run.arrays["s_c"][0]
        if stuck_tip:
            assert np.abs(s0).max() <= 1e-14, s0
        else:
            assert np.abs(s0[:2]).max() > 1e-3, s0


def test_sticking_the_object_alone_removes_exactly_its_kinetic_energy(box):
    """Simulator._project for the object alone with its ground contact stuck: the plastic
    impulse zeroes the object's twist and returns the kinetic energy it removes,
    0.5 v^T M_o v with M_o = diag(m, m, I_o) (the energy record's impulse column)."""
    from softslip.contact import Contact
    from softslip.system import System

    sim = Simulator(System(box, Contact("ground", mu=0.1, lam=box.lambda_g)))
    y = np.zeros(sim.size)
    v = np.array([0.1, -0.05, 0.7])
    y[3:6] = v
    loss = sim._project(y, [False, True])
    assert loss == pytest.approx(0.5 * (box.mass * (v[0] ** 2 + v[1] ** 2) + box.I_o * v[2] ** 2),
                                 rel=1e-14)
    assert np.all(y[3:6] == 0.0)
