"""The LuGre law's numbers for docs/friction-laws.md: slide stop times, dt convergence, and the
paper-s1 / paper-s2-mu0.3 metrics with lugre at each contact. Prints markdown tables.

    python benchmarks/lugre_numbers.py [--skip-scenarios]

Slides: the paper's box (models/box.urdf), mu = 0.1, sigma1 critical for the box's bristle
mode (2 sqrt(sigma0 m / N)); the ellipsoid's stop is its located event, LuGre's the first time
|v|_lambda falls to 1e-3 of its start or its twist reverses (softslip.slide). Scenarios: default [*.lugre] tables (sigma0 = 1e4 1/m, sigma1 = 60 s/m, no Stribeck
drop), dt and t_end of the scenario. gross_slip_end_s: the last time the tip's recorded state
is slippage (LuGre: |s'|_lambda above its stick_speed, 1 mm/s); slip_stop_time_s (the result
contract's) uses 1e-6 m/s, which LuGre's pre-sliding creep (~1e-5 m/s) always exceeds.
solves_per_step: solves of Eq. 26 per grid step (the cost, independent of the machine's load).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from softslip.contact import LuGreLaw
from softslip.models import model_path
from softslip.planar_object import load_object
from softslip.slide import slide_and_spin

MU = 0.1
TWISTS = [(0.1, 0.0, 0.0), (0.0, 0.0, 2.0), (0.1, 0.0, 2.0), (0.05, 0.08, -3.0), (0.2, 0.1, -0.5)]
SIGMA0 = (1e3, 1e4, 1e5, 1e6)


def slides() -> None:
    box = load_object(model_path("box.urdf"))
    print("## Slide and spin: stop time [s], ellipsoid vs LuGre (mu = 0.1, box)\n")
    print("Cells: LuGre stop time, (relative difference to the ellipsoid's located stop), and the")
    print("largest final-pose difference [m or rad]. sigma1 critical for the box.\n")
    runs = [(s0, dt) for s0 in SIGMA0 for dt in (1e-3, 2.5e-4) if not (s0 >= 1e6 and dt > 5e-4)]
    print("| twist (v_x, v_y, omega) | ellipsoid T (dt 1e-3) | "
          + " | ".join(f"s0={s0:g}, dt={dt:g}" for s0, dt in runs) + " |")
    print("|" + "---|" * (2 + len(runs)))
    for tw in TWISTS:
        ell = slide_and_spin(tw, mu=MU)
        cells = [str(tw), f"{ell.stop_time:.5f}"]
        for s0, dt in runs:
            law = LuGreLaw(sigma0=s0, sigma1=2.0 * math.sqrt(s0 * box.mass / box.weight))
            r = slide_and_spin(tw, mu=MU, law=law, dt=dt, t_end=1.5 * ell.stop_time)
            rel = (r.stop_time - ell.stop_time) / ell.stop_time
            dq = np.abs(r.q_o[-1] - ell.q_o[-1]).max()
            cells.append(f"{r.stop_time:.5f} ({rel:+.1e}; {dq:.1e})")
        print("| " + " | ".join(cells) + " |")


def convergence() -> None:
    box = load_object(model_path("box.urdf"))
    print("\n## Convergence in dt (twist (0.3, 0.1, 3.0), t_end 0.5 s; reference dt = 1.25e-4 s)\n")
    print("| sigma0 | dt [s] | final pose error [m, rad] | stop-time error [s] | sub-steps | wall [s] |")
    print("|---|---|---|---|---|---|")
    for s0 in (1e4, 1e5):
        law = LuGreLaw(
            sigma0=s0, sigma1=2.0 * math.sqrt(s0 * box.mass / box.weight), mu_s_ratio=1.2
        )
        res = {}
        for dt in (2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4):
            t0 = time.perf_counter()
            r = slide_and_spin((0.3, 0.1, 3.0), mu=MU, law=law, dt=dt, t_end=0.5)
            res[dt] = (r.q_o[-1].copy(), r.stop_time, r.run.extra["n_substeps"],
                       time.perf_counter() - t0)
        q_ref, t_ref = res[1.25e-4][:2]
        for dt, (q, T, ns, wall) in res.items():
            if dt == 1.25e-4:
                continue
            print(f"| {s0:g} | {dt:g} | {np.abs(q - q_ref).max():.2e} | {T - t_ref:+.2e} | {ns} "
                  f"| {wall:.2f} |")


KEYS = ("status", "object_path_length_m", "rms_tracking_error_m", "max_path_deviation_m",
        "peak_delta_s", "slip_stop_time_s", "final_N_c", "peak_N_c", "peak_abs_M_c")


def scenarios() -> None:
    from softslip.runner import run_scenario
    from softslip.scenario import load_scenario

    for name in ("paper-s1", "paper-s2-mu0.3"):
        print(f"\n## {name}: metrics with lugre at each contact (default [*.lugre])\n")
        cols = ("ellipsoid", "tip", "ground", "tip,ground")
        print("| metric | " + " | ".join(f"lugre: {c}" if c != "ellipsoid" else c for c in cols)
              + " |")
        print("|" + "---|" * (1 + len(cols)))
        rows: dict[str, list[str]] = {
            k: [] for k in (*KEYS, "gross_slip_end_s", "solves_per_step", "n_substeps", "wall_s")
        }
        for where in cols:
            sc = load_scenario(name)
            ov = {f"{w}.law": "lugre" for w in where.split(",") if w != "ellipsoid"}
            t0 = time.perf_counter()
            out = run_scenario(sc.with_overrides(ov) if ov else sc)
            wall = time.perf_counter() - t0
            m = {**out.summary["metrics"], "status": out.summary["status"]}
            a = out.result.arrays
            sl = np.flatnonzero(a["state_c"] != 0)
            m["gross_slip_end_s"] = float(a["t"][sl[-1]]) if sl.size else 0.0
            m["wall_s"] = wall
            m["solves_per_step"] = out.setup.system.n_solves / max(out.result.n_steps, 1)
            m["n_substeps"] = out.result.extra["n_substeps"]
            for k in rows:
                v = m.get(k)
                rows[k].append(f"{v:.5g}" if isinstance(v, float) else str(v))
        for k, vals in rows.items():
            print(f"| {k} | " + " | ".join(vals) + " |")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--skip-scenarios", action="store_true")
    args = p.parse_args()
    slides()
    convergence()
    if not args.skip_scenarios:
        scenarios()


if __name__ == "__main__":
    main()
