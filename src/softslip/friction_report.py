"""docs/friction-laws.md: the friction laws side by side (issue 15).

``python -m softslip.friction_report`` runs, for every law that :func:`softslip.contact.make_law`
knows (:func:`softslip.contact.law_names`; a law registered later, e.g. ``lugre``, is included
without a change here):

1. the patch law's quadrature: its error against a high-order reference as the node count grows;
2. the box sliding and spinning (softslip.slide.slide_and_spin) from seven twists (pure
   translation, pure spin and the five of tests/test_slide.py) under each law: stop time, final
   pose, path (figure), and the patch law against a brute-force Coulomb sum over a 200 x 150 grid
   of the footprint integrated with scipy's solve_ivp (the acceptance test of issue 15);
3. paper-s1 and paper-s2-mu0.3 with each law at each contact (every pair): the summary metrics
   side by side and a figure;

and writes docs/friction-laws.md and its figures (docs/figures/friction-laws-*.png) atomically.
``--quick`` runs a reduced version (short runs, coarse grids) to check the generator, not for
numbers. The slow part is the paper scenarios with the patch law at the tip (the disc's gauge is
solved at every step, compiled: softslip._law_kernels); 183 s in all on the shared 2-core
development machine under load 8 (about 10 minutes before the law kernels).
"""

from __future__ import annotations

import argparse
import io
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from .markdown import md_table

SLIDE_TWISTS = [
    ("pure translation", (0.2, 0.1, 0.0)),
    ("pure spin", (0.0, 0.0, 5.0)),
    ("mixed 1", (0.1, 0.0, 2.0)),
    ("mixed 2", (0.05, 0.08, -3.0)),
    ("mixed 3", (0.0, 0.1, 5.0)),
    ("mixed 4", (0.08, -0.03, 1.0)),
    ("mixed 5", (0.2, 0.1, -0.5)),
]
PAPER_SCENARIOS = ("paper-s1", "paper-s2-mu0.3")
PAPER_METRICS = [
    ("final_tracking_error_m", "final err [mm]", 1e3),
    ("rms_tracking_error_m", "rms err [mm]", 1e3),
    ("max_path_deviation_m", "max dev [mm]", 1e3),
    ("peak_delta_s", "peak δ_s [mm/s]", 1e3),
    ("slip_stop_time_s", "slip stop [s]", 1.0),
    ("peak_N_c", "peak N_c [N]", 1.0),
    ("peak_abs_M_c", "peak |M_c| [N mm]", 1e3),
    ("object_path_length_m", "object path [mm]", 1e3),
]
MU = 0.1


# ----------------------------------------------------------------------------- measurements
def convergence(quick: bool = False) -> dict[str, Any]:
    """Errors of the patch law's rules against references, as the node count grows."""
    from .contact.patch import _Disc, _Rectangle

    out: dict[str, Any] = {"disc": {}, "far": {}}
    cs = np.concatenate([np.linspace(0.01, 3.9, 12 if quick else 80),
                         [0.99, 0.999, 0.9999, 1.0001, 1.001, 1.01]])
    for k in (2.0, 3.0):
        ref = _Disc(k, n_radial=100 if quick else 400)
        rows = []
        for n in (8, 16, 24, 32, 48, 64):
            d = _Disc(k, n_radial=n)
            err = 0.0
            for c in cs:
                P = np.array([c * d.r, 0.0])
                (e1, _), r1 = d.fan(P)
                (e0, _), r0 = ref.fan(P)
                err = max(err, abs(e1 - e0), abs(r1 - r0) / d.r)
            rows.append((n, err))
        out["disc"][k] = rows
    # far field: the ICR just beyond far = 4 radii, against the near-field formula there
    for name in ("rectangle", "disc"):
        rows = []
        for n in (2, 4, 8, 12, 16, 24):
            shape = _Rectangle(0.2, 0.15, n_far=n) if name == "rectangle" else _Disc(
                3.0, n_radial=400, n_far=n)
            err = 0.0
            for ang in np.linspace(0.0, 2 * math.pi, 7, endpoint=False):
                P = 4.01 * shape.radius * np.array([math.cos(ang), math.sin(ang)])
                Ie, Ir = shape.fan(P)
                exact = np.array([-Ie[1], Ie[0], P @ Ie + Ir])
                U, _ = shape.wrench(P[1], -P[0], 1.0)
                err = max(err, float(np.abs(U - exact).max()))
            rows.append((n, err))
        out["far"][name] = rows
    return out


def brute_force_slide(twist, obj, mu: float = MU, nx: int = 200, ny: int = 150):
    """Stop time and pose at rest by a Coulomb sum over an nx x ny midpoint grid (solve_ivp)."""
    from scipy.integrate import solve_ivp

    a, b = obj.a, obj.b
    xs = (np.arange(nx) + 0.5) / nx * a - a / 2
    ys = (np.arange(ny) + 0.5) / ny * b - b / 2
    X, Y = (g.ravel() for g in np.meshgrid(xs, ys, indexing="ij"))
    m, inertia = obj.mass, obj.I_o
    dm = mu * m * obj.g / X.size

    def rhs(_t, y):
        th, vx, vy, w = y[2], y[3], y[4], y[5]
        c, s = math.cos(th), math.sin(th)
        bx, by = c * vx + s * vy, -s * vx + c * vy
        ux, uy = bx - w * Y, by + w * X
        sp = np.hypot(ux, uy)
        dx, dy = ux / sp, uy / sp
        fbx, fby = -dm * dx.sum(), -dm * dy.sum()
        mz = -dm * (X * dy - Y * dx).sum()
        return [vx, vy, w, (c * fbx - s * fby) / m, (s * fbx + c * fby) / m, mz / inertia]

    lam = obj.lambda_g

    def stopped(_t, y):
        return math.sqrt(y[3] ** 2 + y[4] ** 2 + (lam * y[5]) ** 2) - 1e-9

    stopped.terminal, stopped.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 10.0), [0.0, 0.0, 0.0, *twist], method="RK45", rtol=1e-9,
                    atol=1e-12, events=stopped)
    return float(sol.t_events[0][0]), sol.y_events[0][0][:3]


def slides(laws: list[str], quick: bool = False) -> dict[str, Any]:
    """Every law from every twist: stop time, pose at rest, path; plus the brute-force reference."""
    from .models import model_path
    from .planar_object import load_object
    from .slide import slide_and_spin

    obj = load_object(model_path("box.urdf"))
    dt = 5e-3 if quick else 1e-3
    box = {k: float(getattr(obj, k)) for k in ("a", "b", "mass", "I_o", "lambda_g")}
    out: dict[str, Any] = {"obj": box, "dt": dt, "runs": {}, "ref": {}, "notes": {}}
    for label, twist in SLIDE_TWISTS:
        out["ref"][label] = brute_force_slide(twist, obj, nx=40 if quick else 200,
                                              ny=30 if quick else 150)
        for law in laws:
            start = time.perf_counter()
            try:
                res = slide_and_spin(twist, mu=MU, obj=obj, dt=dt, law=law)
            except Exception as exc:  # a law that cannot slide the box alone is reported
                out["notes"][law] = f"{type(exc).__name__}: {exc}"
                continue
            out["runs"][(law, label)] = {
                "stop": res.stop_time, "pose": res.q_o[-1].copy(), "path": res.q_o.copy(),
                "t": res.t.copy(), "status": res.run.status, "wall": time.perf_counter() - start,
            }
    return out


def paper_runs(laws: list[str], quick: bool = False) -> dict[str, Any]:
    """paper-s1 and paper-s2-mu0.3 with every (tip law, ground law) pair."""
    from .api import resolve
    from .runner import run_scenario

    out: dict[str, Any] = {}
    for name in PAPER_SCENARIOS:
        for tip in laws:
            for ground in laws:
                over: dict[str, Any] = {"tip": {"law": tip}, "ground": {"law": ground}}
                if quick:
                    over["sim"] = {"t_end": 0.02}
                start = time.perf_counter()
                try:
                    o = run_scenario(resolve(name, **over))
                except Exception as exc:
                    out[(name, tip, ground)] = {"error": f"{type(exc).__name__}: {exc}"}
                    continue
                a = o.result.arrays
                err = np.linalg.norm(a["x_des"] - a["q_o"][:, :2], axis=1)
                # where the tip's rotation centre lies while it slips: c = |v| / (|omega| r)
                from .limit_surface import lambda_c_ratio

                slip = a["state_c"] == 2
                sc = a["s_c"][slip]
                r_c = a["lam_c"][slip] / lambda_c_ratio(o.setup.system.finger.tip.k)
                with np.errstate(divide="ignore", invalid="ignore"):
                    c_icr = np.hypot(sc[:, 0], sc[:, 1]) / (np.abs(sc[:, 2]) * r_c)
                out[(name, tip, ground)] = {
                    "status": o.result.status, "metrics": o.summary["metrics"],
                    "t": a["t"].copy(), "delta_s": a["delta_s"].copy(),
                    "N_c": a["F_c"][:, 3].copy(), "err": err,
                    "wall": time.perf_counter() - start,
                    "n_slip": int(slip.sum()),
                    "frac_icr_inside": float(np.mean(c_icr < 1.0)) if slip.any() else 0.0,
                    "frac_icr_near": float(np.mean(c_icr < 4.0)) if slip.any() else 0.0,
                }
    return out


# ----------------------------------------------------------------------------- figures
def _png(fig) -> bytes:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


_STYLE = {"ellipsoid": "-", "patch": "--", "lugre": ":"}


def slide_figure(sl: dict[str, Any], laws: list[str]) -> bytes:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 6.5), layout="constrained")
    axes = fig.subplots(2, 4).ravel()
    for ax, (label, twist) in zip(axes, SLIDE_TWISTS):
        for law in laws:
            run = sl["runs"].get((law, label))
            if run is None:
                continue
            p = run["path"]
            ax.plot(1e3 * p[:, 0], 1e3 * p[:, 1], _STYLE.get(law, "-."), label=law)
            ax.plot(1e3 * p[-1, 0], 1e3 * p[-1, 1], "o", ms=3, color=ax.lines[-1].get_color())
        ax.set_title(f"{label} {twist}", fontsize=8)
        ax.set_xlabel("x [mm]", fontsize=8)
        ax.set_ylabel("y [mm]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_aspect("equal", adjustable="datalim")
    ax = axes[-1]  # the spin angle of every twist
    for law in laws:
        for label, _ in SLIDE_TWISTS:
            run = sl["runs"].get((law, label))
            if run is not None:
                ax.plot(run["t"], np.degrees(run["path"][:, 2]), _STYLE.get(law, "-."), lw=0.8)
    ax.set_title("yaw θ(t), all twists (line style = law)", fontsize=8)
    ax.set_xlabel("t [s]", fontsize=8)
    ax.set_ylabel("θ [deg]", fontsize=8)
    ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7)
    fig.suptitle("Box (Table 2) sliding and spinning on the ground, μ = 0.1: the COM path "
                 "(dot: at rest) under each friction law", fontsize=10)
    return _png(fig)


def paper_figure(pr: dict[str, Any], laws: list[str]) -> bytes:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 7), layout="constrained")
    axes = fig.subplots(2, len(PAPER_SCENARIOS), squeeze=False)
    for j, name in enumerate(PAPER_SCENARIOS):
        for tip in laws:
            for ground in laws:
                r = pr.get((name, tip, ground))
                if r is None or "t" not in r:
                    continue
                lab = f"tip {tip} / ground {ground}"
                axes[0, j].plot(r["t"], 1e3 * r["delta_s"], lw=0.9, label=lab)
                axes[1, j].plot(r["t"], 1e3 * r["err"], lw=0.9, label=lab)
        axes[0, j].set_title(f"{name}: sliding speed δ_s at the tip", fontsize=9)
        axes[1, j].set_title(f"{name}: tracking error |X_des - X_o|", fontsize=9)
        axes[0, j].set_ylabel("δ_s [mm/s]")
        axes[1, j].set_ylabel("error [mm]")
        axes[1, j].set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=7)
    return _png(fig)


# ----------------------------------------------------------------------------- the page
def _f(x: float, digits: int = 5) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def _pole_curvature_lines(frac_near: float | None = None) -> list[str]:
    """How the moment grows with a little spin on a translation: exact patch vs ellipsoid."""
    from .contact import EllipsoidLaw, PatchLaw
    from .limit_surface import lambda_c_ratio, lambda_g

    eps = 1e-5
    rows = []
    r = 0.005
    cases = [("tip disc, k = 3, translation along x", PatchLaw.disc(3.0), lambda_c_ratio(3.0) * r,
              (1.0, 0.0)),
             ("ground 0.2 x 0.15 m, along the long side", PatchLaw.rectangle(0.2, 0.15),
              lambda_g(0.2, 0.15), (1.0, 0.0)),
             ("ground 0.2 x 0.15 m, along the short side", PatchLaw.rectangle(0.2, 0.15),
              lambda_g(0.2, 0.15), (0.0, 1.0))]
    for label, law, lam, (vx, vy) in cases:
        s = np.array([vx, vy, eps])
        m_p = -law.wrench(s, 1.0, 1.0, lam)[2] / eps
        m_e = -EllipsoidLaw().wrench(s, 1.0, 1.0, lam)[2] / eps
        rows.append((label, f"{m_p / lam**2:.4f}", f"{m_e / m_p:.3f}"))
    return [
        "Near pure translation the friction moment grows like dm/d(ω/|v|) = μN ⟨x⊥²⟩ on the "
        "exact surface (the pressure-weighted second moment across the motion) but like μN λ² "
        "on the ellipsoid. Computed by each law (⟨x⊥²⟩ in units of λ²):",
        "",
        *md_table(("patch", "exact ⟨x⊥²⟩ / λ²", "ellipsoid / exact"), rows),
        "",
        "So for a patch that slides with a little spin the ellipsoid's moment is too large by "
        "the factor in the last column."
        + ("" if frac_near is None or frac_near > 0.05 else
           f" In the paper scenarios the tip's rotation centre lies within 4 r of the disc in at "
           f"most {100 * frac_near:.1f} % of the slipping samples (table above): the tip slips "
           "nearly in translation, and the change of the peak tip moment |M_c| there is this "
           "effect."),
    ]


_TRACKING = ("final_tracking_error_m", "rms_tracking_error_m", "max_path_deviation_m",
             "object_path_length_m")
_CONTACT = ("peak_delta_s", "slip_stop_time_s", "peak_N_c", "peak_abs_M_c")


def law_costs(laws: list[str], n: int = 200, repeats: int = 5) -> str:
    """Side-by-side cost of one Table-1 evaluation (slippage row + load ratio) per law and patch."""
    from .contact import make_law
    from .limit_surface import lambda_c_ratio, lambda_g

    rng = np.random.default_rng(0)
    cases = {"tip": ({"k": 3.0}, lambda_c_ratio(3.0) * 0.005),
             "ground": ({"footprint": (0.2, 0.15)}, lambda_g(0.2, 0.15))}
    times: dict[tuple[str, str], list[float]] = {}
    work = {}
    for where, (_ctx, lam) in cases.items():
        tw = rng.normal(size=(n, 3)) * np.array([1.0, 1.0, 1.0 / lam])
        work[where] = (tw, lam, 0.97 * rng.uniform(0.5, 1.0, size=n))
    for _ in range(repeats):
        for where, (ctx, _lam) in cases.items():
            for law_name in laws:
                try:
                    law = make_law(law_name, None, where, **ctx)
                except Exception:
                    continue
                tw, lam_, scale = work[where]
                start = time.perf_counter()
                for s, k in zip(tw, scale):
                    row = law.slippage(s, 0.3, lam_)
                    law.load_ratio(-k * row.beta_22, 1.0, 0.3, lam_)
                times.setdefault((where, law_name), []).append(
                    (time.perf_counter() - start) / n)
    parts = []
    for where in cases:
        base = times.get((where, "ellipsoid"))
        for law_name in laws:
            t = times.get((where, law_name))
            if not t:
                continue
            med = float(np.median(t))
            ratio = f", {med / float(np.median(base)):.0f}x the ellipsoid" if base and (
                law_name != "ellipsoid") else ""
            parts.append(f"{where} {law_name} {1e6 * med:.0f} µs{ratio}")
    return "; ".join(parts)


def _paper_verdict(pr: dict[str, Any], laws: list[str]) -> list[str]:
    """The paper scenarios' verdict, written from the measured numbers."""
    heads = {k: h for k, h, _ in PAPER_METRICS}

    def worst(keys):
        best = (0.0, heads[keys[0]], "no change")
        for (name, tip, ground), r in pr.items():
            base = pr.get((name, "ellipsoid", "ellipsoid"), {}).get("metrics")
            if not base or "metrics" not in r:
                continue
            for k in keys:
                v, v0 = r["metrics"].get(k, math.nan), base.get(k, math.nan)
                if math.isfinite(v) and math.isfinite(v0) and v0 != 0.0:
                    rel = v / v0 - 1.0
                    if abs(rel) > abs(best[0]):
                        best = (rel, heads[k], f"{name}, tip {tip} / ground {ground}")
        return best

    t_rel, t_head, t_where = worst(_TRACKING)
    per = {k: worst((k,)) for k in _CONTACT}
    inside = [r["frac_icr_inside"] for r in pr.values() if "frac_icr_inside" in r]
    walls = {}
    for (_name, tip, ground), r in pr.items():
        if "wall" in r and "metrics" in r:
            walls.setdefault((tip, ground), []).append(r["wall"])
    base_wall = sum(walls.get(("ellipsoid", "ellipsoid"), [math.nan]))
    cost = ", ".join(f"tip {t} / ground {g}: {sum(w) / base_wall:.1f}x"
                     for (t, g), w in sorted(walls.items()) if (t, g) != ("ellipsoid",
                                                                          "ellipsoid"))
    contact = "; ".join(f"{per[k][1]} {100 * per[k][0]:+.1f} % ({per[k][2]})" for k in _CONTACT)
    micro = law_costs(laws)
    lines = [
        f"* **The paper's closed-loop scenarios: the tracking results depend little on the law.** "
        f"The controller closes the loop on the measured wrench, and the tracking metrics (final "
        f"and rms error, path deviation, object path) change by at most {100 * abs(t_rel):.2f} % "
        f"({t_head}, {t_where}) between any two laws.",
        f"* **The contact quantities do.** Largest changes against ellipsoid/ellipsoid: "
        f"{contact}."
        + (f" The tip's rotation centre lies inside the contact disc in "
           f"{100 * min(inside):.0f}-{100 * max(inside):.0f} % of the slipping samples: the tip "
           "spins about a point under itself, where neither pole of the surface applies and the "
           "ellipsoid and the exact disc surface differ."
           if inside and max(inside) >= 0.05 else "")
        + " For the tip's friction moment and force "
        "history, and for any patch that spins while it slides (pushing, in-hand rotation, the "
        "open-loop slide above), use the `patch` law; for the paper's tracking results the "
        "ellipsoid is good enough.",
        f"* **Cost.** Per Table-1 evaluation (a slippage row and a load ratio B of a wrench "
        f"near the surface, 200 fixed random twists, the laws interleaved, median of 5 "
        f"repeats): {micro}. The wall times in the tables above (and their ratios against "
        f"ellipsoid/ellipsoid, summed over both scenarios: {cost}) were taken one after another "
        "on a shared machine and are dominated by its load; the per-evaluation ratio is the "
        "one to read. The patch law's B is a Newton solve (warm-started), the ellipsoid's a "
        "formula. Both laws beyond the ellipsoid run compiled (softslip._law_kernels: the "
        "patch's quadrature, gauge and Table-1 rows; LuGre's rows and bristle rates), and an "
        "RK4 stage with either law stays one compiled kernel call of the step; `softslip bench` "
        "times paper-s1 with each law at each contact (docs/performance.md, 'Friction laws').",
    ]
    if "lugre" in laws:
        lines.append(
            "* **LuGre (`lugre`): the same limit surface, plus pre-sliding.** Its steady sliding "
            "wrench is the ellipsoid's, so the slide stop times above track the ellipsoid's; it "
            "differs where the bristles matter. A LuGre tip never sticks exactly: it creeps at "
            "about 1e-5 m/s under a held load, above the 1e-6 m/s threshold of `slip stop`, "
            "which therefore reads t_end for a LuGre tip (the 'slip stop' rows with a LuGre "
            "tip measure this creep, not a later end of gross slip). With the default sigma0 "
            "= 1e4 1/m the bristle compliance also lowers the tip's force and moment peaks "
            "where the slip reverses (paper-s2-mu0.3); they approach the hybrid law's as sigma0 "
            "grows (tests/test_lugre.py, benchmarks/lugre_numbers.py). Use `lugre` to study "
            "pre-sliding, stick-slip and Stribeck effects, and the hybrid laws when only gross "
            "slip matters."
        )
    return lines


def render(conv, sl, pr, laws: list[str], quick: bool, wall: float) -> str:
    from .contact.registry import law_names

    L: list[str] = [
        "# Friction laws: the ellipsoid, the exact patch limit surface"
        + (", LuGre" if "lugre" in laws else ""),
        "",
        "<!-- Generated by `python -m softslip.friction_report`; do not edit. -->",
        "",
        "Select a law per contact in a scenario: `[tip] law = \"patch\"`, `[ground] law = "
        "\"patch\"` (default `\"ellipsoid\"`, options in `[tip.patch]` / `[ground.patch]`, "
        "docs/scenarios.md); in Python `slide_and_spin(twist, law=\"patch\")` or "
        "`softslip.contact.make_law(name, params, where, **context)`.",
        "",
        f"Laws in this report: {', '.join(f'`{x}`' for x in laws)} (all that `make_law` knows: "
        f"{', '.join(law_names())})."
        + ("" if "lugre" in laws else " The planar LuGre law (`lugre`) is not registered in "
           "this build; the report includes it automatically once `make_law(\"lugre\", ...)` "
           "exists."),
        "",
    ]
    if quick:
        L += ["**Quick mode** (`--quick`): short runs and coarse grids; the numbers below only "
              "check the generator.", ""]
    L += [
        "## The laws",
        "",
        "* `ellipsoid` (Eq. 1, the paper's): f_x² + f_y² + (m_z/λ)² ≤ (μN)², λ from Eq. 13.",
        "* `patch`: the exact Coulomb limit surface of the contact patch, f = −μ∫p v/|v| dA "
        "(softslip/contact/patch.py). Ground: the object's footprint under uniform pressure; "
        "the wrench is in closed form (the footprint split into four signed triangles at the "
        "instantaneous rotation centre, sqrt and asinh terms), with a 16 × 16 Gauss–Legendre "
        "rule when the rotation centre is more than 4 half-diagonals away. Tip: the disc of "
        "radius r(N) with Eq. 13's pressure (1 − (ρ/r)^k)^(1/k); the ring integrals are complete "
        "elliptic integrals and the radial integral is Gauss–Legendre / Gauss–Jacobi split at "
        "the ring through the rotation centre (48 nodes per piece). The stationary test is the "
        "gauge of the convex surface, g(w) = 1/min{h(s): w·s = 1} with h the support function "
        "(the dissipation), by Newton's method; B = g² as for the ellipsoid. The incipient "
        "direction (maximum dissipation) solves f = −μN ∇h(a0 + G f) by Newton's method. Both "
        "laws agree exactly in pure translation and pure spin (tests/test_patch_law.py).",
        "",
        "## Quadrature convergence (patch law)",
        "",
        "Disc (tip), near field: the largest error of the normalised wrench moments over "
        "rotation-centre distances c ∈ [0.01, 3.9] r plus c = 0.99 … 1.01 r (where the ring through the "
        "rotation centre meets the rim), against the same rule with 400 nodes:",
        "",
    ]
    rows = []
    ks = sorted(conv["disc"])
    for i, (n, _) in enumerate(conv["disc"][ks[0]]):
        rows.append((str(n), *(f"{conv['disc'][k][i][1]:.1e}" for k in ks)))
    L += md_table(("n_radial", *(f"error, k = {k:g}" for k in ks)), rows)
    L += [
        "",
        "Far field (rotation centre at 4.01 radii, just beyond the switch), against the near-field "
        "formula at the same point (the rectangle's is exact):",
        "",
    ]
    names = sorted(conv["far"])
    rows = []
    for i, (n, _) in enumerate(conv["far"][names[0]]):
        rows.append((str(n), *(f"{conv['far'][nm][i][1]:.1e}" for nm in names)))
    L += md_table(("n_far", *(f"error, {nm}" for nm in names)), rows)
    L += [
        "",
        "The rectangle's near field has no quadrature error (closed form); tests/test_patch_law.py "
        "checks it against scipy's adaptive quad to 2e-9, the disc to 2e-7 (measured 4e-8 at "
        "c = 0.999 r), and the order of the errors above.",
        "",
    ]
    # ---------------- slide
    obj = sl["obj"]
    L += [
        "## The box sliding and spinning",
        "",
        f"The paper's box (a × b = {obj['a']:g} × {obj['b']:g} m, m = {obj['mass']:g} kg, "
        f"I = {obj['I_o']:.4g} kg m², λ_g = {obj['lambda_g']:.5f} m) on the ground with μ = {MU}, "
        f"`slide_and_spin(twist, law=...)`, dt = {sl['dt']:g} s. Reference: the Coulomb sum "
        "over a 200 × 150 grid of the footprint, integrated with scipy's solve_ivp (RK45, "
        "rtol 1e-9), written independently of softslip.",
        "",
    ]
    head = ["twist (v_x, v_y, ω)", "reference stop [s]"]
    for law in laws:
        head += [f"{law} stop [s]", f"{law} vs ref"]
    rows = []
    worst_patch = 0.0
    gaps = []
    for label, twist in SLIDE_TWISTS:
        t_ref = sl["ref"][label][0]
        row = [f"{label} {twist}", _f(t_ref, 6)]
        for law in laws:
            run = sl["runs"].get((law, label))
            if run is None:
                row += ["n/a", ""]
                continue
            rel = (run["stop"] - t_ref) / t_ref
            row += [_f(run["stop"], 6), f"{100 * rel:+.3f} %"]
            if law == "patch":
                worst_patch = max(worst_patch, abs(rel))
            if law == "ellipsoid":
                gaps.append((label, rel))
        rows.append(tuple(row))
    L += md_table(tuple(head), rows)
    L += ["", "Pose at rest (x [mm], y [mm], θ [deg]):", ""]
    rows = []
    pose_gap = []
    for label, twist in SLIDE_TWISTS:
        row = [f"{label} {twist}"]
        ref_pose = sl["ref"][label][1]
        row.append(f"{1e3 * ref_pose[0]:.3f}, {1e3 * ref_pose[1]:.3f}, "
                   f"{math.degrees(ref_pose[2]):.3f}")
        for law in laws:
            run = sl["runs"].get((law, label))
            if run is None:
                row.append("n/a")
                continue
            p = run["pose"]
            row.append(f"{1e3 * p[0]:.3f}, {1e3 * p[1]:.3f}, {math.degrees(p[2]):.3f}")
            if law == "ellipsoid":
                pose_gap.append((label, 1e3 * math.hypot(*(p[:2] - ref_pose[:2])),
                                 math.degrees(abs(p[2] - ref_pose[2]))))
        rows.append(tuple(row))
    L += md_table(("twist", "reference", *laws), rows)
    for law, note in sl["notes"].items():
        L += ["", f"`{law}` could not slide the box alone: {note}"]
    L += ["", "![paths](figures/friction-laws-slide.png)", ""]
    # ---------------- paper
    L += [
        "## paper-s1 and paper-s2-mu0.3 with each law at each contact",
        "",
        "Every (tip law, ground law) pair, full runs (2 s); the summary metrics of "
        "softslip.results.compute_metrics.",
        "",
    ]
    for name in PAPER_SCENARIOS:
        rows = []
        for tip in laws:
            for ground in laws:
                r = pr.get((name, tip, ground))
                if r is None:
                    continue
                if "error" in r:
                    rows.append((tip, ground, r["error"], *[""] * (len(PAPER_METRICS) + 1)))
                    continue
                m = r["metrics"]
                rows.append((tip, ground, r["status"],
                             *(_f(m.get(k, math.nan) * sc, 4) for k, _, sc in PAPER_METRICS),
                             f"{r['wall']:.0f}"))
        L += [f"### {name}", ""]
        L += md_table(("tip law", "ground law", "status", *(h for _, h, _ in PAPER_METRICS),
                       "wall [s]"), rows)
        L.append("")
    L += ["![paper scenarios](figures/friction-laws-paper.png)", ""]
    # ---------------- verdict
    L += ["## Where the ellipsoid is good enough, and where it is not", ""]
    if gaps:
        pure = [abs(r) for lab, r in gaps if lab.startswith("pure")]
        mixed = [(lab, r) for lab, r in gaps if lab.startswith("mixed")]
        worst_mixed = max(mixed, key=lambda x: abs(x[1])) if mixed else ("", 0.0)
        worst_pose = max(pose_gap, key=lambda x: x[1]) if pose_gap else ("", 0.0, 0.0)
        worst_angle = max(pose_gap, key=lambda x: x[2]) if pose_gap else ("", 0.0, 0.0)
        L += [
            f"* **Pure translation and pure spin: exact.** The ellipsoid's stop times differ from "
            f"the Coulomb reference by at most {100 * max(pure):.3f} % (the reference grid's own "
            "error); by construction both laws share these two poles of the limit surface.",
            f"* **Sliding and spinning at once: off by percent.** The ellipsoid stops the box "
            f"early by up to {100 * abs(worst_mixed[1]):.2f} % ({worst_mixed[0]}); its rest pose "
            f"is off by up to {worst_pose[1]:.2f} mm ({worst_pose[0]}) and "
            f"{worst_angle[2]:.2f}° ({worst_angle[0]}). Between the poles the exact surface is "
            "smaller than the ellipsoid (the ellipsoid's wrench of a twist with |v| = λ|ω| has "
            "B = 1.09 on the exact surface), so the ellipsoid over-predicts friction for "
            "combined motion. The `patch` law matches the reference within "
            f"{100 * worst_patch:.3f} % in every case.",
        ]
    if pr:
        L += ["", "Largest change of each paper metric against ellipsoid/ellipsoid, over the other "
              "law pairs, and where the tip's instantaneous rotation centre lay while the tip "
              "slipped (share of slipping samples with it inside the disc, c < 1, and within "
              "the near field, c < 4):", ""]
        rows = []
        for name in PAPER_SCENARIOS:
            base = pr.get((name, "ellipsoid", "ellipsoid"), {}).get("metrics")
            if not base:
                continue
            for k, head, _ in PAPER_METRICS:
                worst, where = 0.0, ""
                for (nm, tip, ground), r in pr.items():
                    if nm != name or "metrics" not in r or (tip, ground) == ("ellipsoid",
                                                                             "ellipsoid"):
                        continue
                    v, v0 = r["metrics"].get(k, math.nan), base.get(k, math.nan)
                    if math.isfinite(v) and math.isfinite(v0) and v0 != 0.0:
                        rel = v / v0 - 1.0
                        if abs(rel) > abs(worst):
                            worst, where = rel, f"{tip}/{ground}"
                rows.append((name, head, f"{100 * worst:+.2f} %", where))
        L += md_table(("scenario", "metric", "largest change", "tip/ground law"), rows)
        rows = []
        for (name, tip, ground), r in pr.items():
            if "n_slip" in r:
                rows.append((name, f"{tip}/{ground}", str(r["n_slip"]),
                             f"{100 * r['frac_icr_inside']:.1f} %",
                             f"{100 * r['frac_icr_near']:.1f} %"))
        L += ["", *md_table(("scenario", "tip/ground law", "slipping samples",
                             "ICR inside the disc", "ICR within 4 r"), rows)]
        near = [r["frac_icr_near"] for r in pr.values() if "frac_icr_near" in r]
        L += ["", *_pole_curvature_lines(max(near) if near else None)]
        L += ["", *_paper_verdict(pr, laws)]
    L += [
        "",
        f"Generated in {wall:.0f} s. Reproduce: `python -m softslip.friction_report` "
        "(writes this page and docs/figures/friction-laws-*.png).",
        "",
    ]
    return "\n".join(L)


def main(argv: list[str] | None = None) -> int:
    from .contact.registry import law_names
    from .results import atomic_write_bytes, atomic_write_text

    p = argparse.ArgumentParser(prog="python -m softslip.friction_report",
                                description="Write docs/friction-laws.md (issue 15).")
    p.add_argument("--docs", type=Path, default=None, help="docs folder (default: the checkout's)")
    p.add_argument("--quick", action="store_true", help="short runs, coarse grids (a smoke test)")
    p.add_argument("--laws", default=None, help="comma-separated laws (default: all registered)")
    p.add_argument("--save-data", type=Path, default=None,
                   help="also pickle the measurements here (to re-render with --from-data)")
    p.add_argument("--from-data", type=Path, default=None,
                   help="render from measurements saved with --save-data (runs nothing)")
    args = p.parse_args(argv)
    if args.docs is None:
        from .provenance import checkout_root

        root = checkout_root()
        args.docs = (root / "docs") if root is not None else Path("docs")
    import pickle

    if args.from_data is not None:
        data = pickle.loads(args.from_data.read_bytes())
        laws, conv, sl, pr, elapsed = (data[k] for k in ("laws", "conv", "sl", "pr", "wall"))
        args.quick = data["quick"]
    else:
        laws = args.laws.split(",") if args.laws else law_names()
        start = time.perf_counter()
        conv = convergence(args.quick)
        sl = slides(laws, args.quick)
        pr = paper_runs(laws, args.quick)
        elapsed = time.perf_counter() - start
        if args.save_data is not None:
            atomic_write_bytes(args.save_data, pickle.dumps(
                {"laws": laws, "conv": conv, "sl": sl, "pr": pr, "wall": elapsed,
                 "quick": args.quick}))
    page = render(conv, sl, pr, laws, args.quick, elapsed)
    (args.docs / "figures").mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(args.docs / "figures" / "friction-laws-slide.png", slide_figure(sl, laws))
    atomic_write_bytes(args.docs / "figures" / "friction-laws-paper.png", paper_figure(pr, laws))
    atomic_write_text(args.docs / "friction-laws.md", page)
    print(f"wrote {args.docs / 'friction-laws.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
