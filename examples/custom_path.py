"""Push the box along your own path: a circular arc, through the scenario API.

python examples/custom_path.py
"""

from softslip.runner import run_scenario
from softslip.scenario import load_scenario

scenario = load_scenario("paper-s1").with_overrides(
    {
        "path.kind": "circle",
        "path.A": None,
        "path.B": None,
        "path.a": None,  # drop the ellipse's keys
        "path.center": [0.22, 0.0],
        "path.radius": 0.08,
        "path.phi0": -2.0,
        "path.phi1": 0.5,
        "path.duration": 2.0,
        "controller.N_ini": 0.5,
        # the paper's scenarios use Table 1's incipient rule, which can chatter (docs/conventions.md)
        "sim.incipient_rule": "max-dissipation",
    }
)
run = run_scenario(scenario)
m = run.summary["metrics"]
print(
    run.summary["status"],
    f"max tracking error {m['max_tracking_error_m'] * 1e3:.2f} mm, "
    f"path length {m['path_length_m']:.3f} m",
)
