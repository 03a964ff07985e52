"""Structural guards of the step loop's cost (docs/performance.md): counts, not timings.

The step loop's cost is set by how many Pinocchio passes (Finger.compute) and Eq. 26 solves it
makes per grid step, and by whether it allocates Python objects that outlive a step. These
tests count both on a short paper-s1 run, and check that the reuse which keeps the counts low
gives exactly what a fresh computation gives.
"""

from __future__ import annotations

import gc
import tracemalloc

import numpy as np
import pytest

from softslip.build import build
from softslip.scenario import load_scenario
from softslip.simulator import Simulator

# RK4 needs 4 stages per trial step; one more solve at the step's end tests the stationary
# contacts' load ratio and is reused as the next grid solve (and its rates as the next first
# stage, in the compiled step loop); one more Pinocchio pass gives the step end's sliding
# twist, and another the projected state's terms. Over paper-s1's 2 s the code before the reuse
# (99d3309) made 9.1 passes and 5.9 solves per step, the native pass (e2c9763) 5.6 and 5.6, the
# compiled step loop 5.9 and 5.0. The bounds leave room for sub-steps (about 4 % of paper-s1's
# steps are split, most of them in the first 0.3 s); a lost reuse of the step end's solve would
# add one solve per step.
MAX_COMPUTES_PER_STEP = 6.5
MAX_SOLVES_PER_STEP = 6.0


@pytest.fixture(scope="module")
def setup():
    return build(load_scenario("paper-s1").with_overrides({"sim.t_end": 0.3}))


def _run(setup, t_end=None):
    sim = Simulator(setup.system, setup.controller)
    return sim, sim.run(setup.x0, setup.dt, t_end or setup.t_end)


def test_pinocchio_passes_and_solves_per_grid_step() -> None:
    setup = build(load_scenario("paper-s1"))
    finger, system = setup.system.finger, setup.system
    c0, s0 = finger.n_compute, system.n_solves
    _, run = _run(setup)
    assert run.ok, run.status
    computes = (finger.n_compute - c0) / run.n_steps
    solves = (system.n_solves - s0) / run.n_steps
    # at least the 3 fresh RK4 stages per step (the first reuses the step start's solve)
    assert 3.0 <= solves <= MAX_SOLVES_PER_STEP, solves
    assert 3.0 <= computes <= MAX_COMPUTES_PER_STEP, computes


def test_reused_terms_equal_a_fresh_pass(setup) -> None:
    """The simulator's remembered terms are those of a fresh Pinocchio pass at that state."""
    sim = Simulator(setup.system, setup.controller)
    n = sim.n
    rng = np.random.default_rng(3)
    q = setup.x0.q_r + 0.05 * rng.standard_normal(n)
    v = 0.3 * rng.standard_normal(n)
    first = sim._terms_at(q, v)
    snapshot = {k: np.array(val, copy=True) for k, val in vars(first).items()}
    again = sim._terms_at(q.copy(), v.copy())  # same state: no new pass
    count = setup.system.finger.n_compute
    assert again is first
    # another caller moves the finger's shared terms: the simulator must notice
    setup.system.finger.compute(q + 0.1, v, plane_z=setup.system.plane_z)
    fresh = sim._terms_at(q, v)
    assert setup.system.finger.n_compute == count + 2
    for key, val in snapshot.items():
        np.testing.assert_array_equal(np.asarray(getattr(fresh, key)), val, err_msg=key)


def test_first_stage_reuse_equals_a_fresh_solve(setup) -> None:
    """The step start's Table-1 solve gives bit for bit the first RK4 stage's rates."""
    sim = Simulator(setup.system, setup.controller)
    sim.drive.reset()
    sim.drive.bind(setup.system.finger)
    y = np.zeros(sim.size)
    n = sim.n
    y[:n] = setup.x0.q_r
    y[2 * n : 2 * n + 3] = setup.x0.q_o
    y[n] = 0.01  # a moving finger: the tip slides
    stuck = [False, True]
    sim._from_cache = False
    sol, modes, fbars, _ = sim._eval(0.0, y, stuck)
    sim._remember_start(0.0, y, sol, modes, fbars)
    frozen = (modes, fbars, setup.system.ground.mu_at(y[2 * n + 1]))
    reused = sim._first_stage(0.0, y, tuple(stuck), frozen)
    fresh = sim._deriv(0.0, y, tuple(stuck), frozen)
    np.testing.assert_array_equal(reused, fresh)


def test_no_python_objects_outlive_a_step(setup) -> None:
    """Memory still held after a run grows with the records only, not with hidden per-step
    objects: twice the steps keep less than the records' own growth plus 64 bytes per step."""
    sizes = {}
    for t_end in (0.1, 0.2):
        gc.collect()
        tracemalloc.start()
        sim, run = _run(setup, t_end)
        gc.collect()
        current, _ = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        records = sum(a.nbytes for a in run.arrays.values())
        sizes[t_end] = (current, records, run.n_steps, len(run.extra["events"]))
        del sim, run
    (c1, r1, n1, e1), (c2, r2, n2, e2) = sizes[0.1], sizes[0.2]
    extra_steps = n2 - n1
    held_growth = c2 - c1
    record_growth = r2 - r1
    assert extra_steps == n1
    assert held_growth <= record_growth + 64 * extra_steps + 400 * (e2 - e1), (
        held_growth,
        record_growth,
    )


def test_rk4_stages_take_the_compiled_path_without_python_solutions(monkeypatch) -> None:
    """The RK4 stages under frozen hypotheses are compiled: the steps without hybrid events
    in one call where the finger's Pinocchio pass is native (System.paper_run), a trial step's
    three stages in one call on the other steps (System.paper_rk4), else one call each
    (System.stage_rates); no Solution object and no Table-1 procedure in Python. Only the grid
    points that the step loop takes in Python build a Solution (its Table-1 solve), far fewer
    than one per step; every other Eq. 26 solve of paper-s1 is a compiled stage."""
    from softslip.system import System

    setup = build(load_scenario("paper-s1"))
    counts = {"solve": 0, "stage": 0}
    solve, stage, rk4 = System.solve, System.stage_rates, System.paper_rk4
    run_steps = System.paper_run

    def counted_solve(self, *a, **k):
        counts["solve"] += k.get("stage") is None  # a Solution, not a compiled stage
        return solve(self, *a, **k)

    def counted_stage(self, *a, **k):
        counts["stage"] += 1
        out = stage(self, *a, **k)
        assert out is not None  # the compiled path never gave up on this run
        return out

    def counted_rk4(self, *a, **k):
        out = rk4(self, *a, **k)
        assert out is not None  # the compiled trial step never gave up on this run
        counts["stage"] += 3
        return out

    def counted_run(self, *a, **k):
        before = self.n_solves
        out = run_steps(self, *a, **k)
        assert out is not None  # the compiled steps never gave up on this run
        counts["stage"] += self.n_solves - before
        return out

    monkeypatch.setattr(System, "solve", counted_solve)
    monkeypatch.setattr(System, "stage_rates", counted_stage)
    monkeypatch.setattr(System, "paper_rk4", counted_rk4)
    monkeypatch.setattr(System, "paper_run", counted_run)
    _, run = _run(setup)
    assert run.ok, run.status
    per_step_solutions = counts["solve"] / run.n_steps
    per_step_stages = counts["stage"] / run.n_steps
    # 4 stages per trial step (the step end's solve is the next grid solve, so the first stage
    # is solved again under that step's hypotheses) and the step end's solve; more on split
    # steps and in the event locators (5.8 per step over paper-s1's 2 s)
    assert 4.0 <= per_step_stages <= 6.0, per_step_stages
    assert per_step_solutions <= 0.3, per_step_solutions
