"""Run scenario 1 of the paper through the Python API and print what happened.

python examples/run_paper_s1.py [--out results/paper-s1]
"""

import argparse
from pathlib import Path

from softslip.runner import run_scenario
from softslip.scenario import load_scenario

parser = argparse.ArgumentParser()
parser.add_argument("--out", type=Path, default=None)
args = parser.parse_args()

scenario = load_scenario("paper-s1")  # or a path to your own TOML file
run = run_scenario(scenario, args.out, progress=True)
m = run.summary["metrics"]
print(f"status: {run.summary['status']}")
print(
    f"slip: peak delta_s {m['peak_delta_s']:.4f} m/s at {m['peak_delta_s_time_s']:.3f} s, "
    f"stops at {m['slip_stop_time_s']:.3f} s"
)
print(f"normal force: 0.05 N -> {m['final_N_c']:.3f} N")
print(f"tracking: max |X_des - X_o| = {m['max_tracking_error_m'] * 1e3:.2f} mm")
