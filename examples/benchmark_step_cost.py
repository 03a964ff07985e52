"""Benchmark: cost of one integration step of the coupled finger-object-ground system.

Runs paper-s1 (2 s, dt = 1 ms, same-step controller) and, in the same process, the sliding box
alone, then prints wall time, grid steps, and microseconds per step and per Eq. 26 solve. Run it
on a quiet machine, several times; compare ratios measured in one run, not absolute times
across machines.

    python examples/benchmark_step_cost.py [--repeat 3]
"""

import argparse
import time

from softslip.build import build
from softslip.scenario import load_scenario
from softslip.simulator import Simulator
from softslip.slide import slide_and_spin
from softslip.system import System

parser = argparse.ArgumentParser()
parser.add_argument("--repeat", type=int, default=3)
args = parser.parse_args()

counter = {"solves": 0}
_solve = System._assemble_and_solve


def counted(self, *a, **k):
    counter["solves"] += 1
    return _solve(self, *a, **k)


System._assemble_and_solve = counted
setup = build(load_scenario("paper-s1"))
best = None
for _ in range(args.repeat):
    counter["solves"] = 0
    sim = Simulator(setup.system, setup.controller)
    t0 = time.perf_counter()
    run = sim.run(setup.x0, setup.dt, setup.t_end)
    wall = time.perf_counter() - t0
    if best is None or wall < best[0]:
        best = (wall, run.n_steps, counter["solves"], run.status)
wall, steps, solves, status = best
print(f"paper-s1 coupled: {status}; {wall:.3f} s for {steps} steps of 1 ms -> "
      f"{1e6 * wall / steps:.0f} us/step, {solves / steps:.1f} solves/step, "
      f"{1e6 * wall / solves:.1f} us/solve (best of {args.repeat})")
best_box = None
for _ in range(args.repeat):
    counter["solves"] = 0
    t0 = time.perf_counter()
    r = slide_and_spin([0.5, 0.2, 3.0], dt=1e-3, t_end=2.0)
    wall_b = time.perf_counter() - t0
    if best_box is None or wall_b < best_box[0]:
        best_box = (wall_b, r.run.n_steps, counter["solves"])
wall_b, steps_b, solves_b = best_box
print(f"box alone: {1e6 * wall_b / steps_b:.0f} us/step, {1e6 * wall_b / solves_b:.1f} us/solve; "
      f"coupled/box step-cost ratio {wall / steps / (wall_b / steps_b):.1f}")
