"""The robust controller's part of ``softslip paper``: Scenario 3 side by side, sensor checks.

Runs ``paper-s3-robust`` (the same plants as ``paper-s3``: the study keys are the same) and
``paper-s1-robust`` with the delayed reading and with sensor noise of 1 % and 5 % of N_ini;
draws one figure; renders the report section. Called from :mod:`softslip.paper` in three
places (run, figure, report). The controller: :mod:`softslip.control.robust`.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np

from .build import build
from .runner import run_scenario, run_study
from .scenario import load_scenario

NOISE_LEVELS = (0.01, 0.05)  # of N_ini
SENSOR_KEYS = ("peak_delta_s", "final_N_c", "peak_N_c", "max_tracking_error_m", "slip_stop_time_s")

REASONS = {
    "chattering": (
        "the tip contact chatters (more than 400 stick/slip events in one step): the load ratio "
        "B_c comes back to 1 while the tangential loop still cancels the measured friction "
        "(Eq. 18), so the finger is a position source tangentially and a slow slip onset is "
        "resolved as repeated stick/slip switches"
    ),
    "lift-off": (
        "N_c reached zero: a transient force error (the observer's lag behind a fast change of "
        "the model error) larger than N_c; the tip's damper turns an upward speed of N_c / C_eq "
        "into lift-off"
    ),
    "top face": "the tip slid off the object's top face: the slip lasted too long",
    "d range": "the tip's deformation left (0, R): the normal loop diverged",
    "not run": "the start state could not be built for this plant",
    "other": "see the status",
}


def failure_reason(status: str) -> str:
    """A short mechanism for a failed sample's status (REASONS)."""
    s = status.lower()
    if "chatter" in s:
        return REASONS["chattering"]
    if "lift-off" in s:
        return REASONS["lift-off"]
    if "top face" in s:
        return REASONS["top face"]
    if "valid range (0, r" in s:
        return REASONS["d range"]
    if s.startswith("not run"):
        return REASONS["not run"]
    return REASONS["other"]


def _failure_time(status: str) -> float | None:
    m = re.search(r"t = ([0-9.eE+-]+) s", status)
    return float(m.group(1)) if m else None


def noise_overrides(level: float) -> dict[str, Any]:
    """Sensor noise of ``level`` x N_ini on the forces, level x N_ini x lambda_c(N_ini) on M_c."""
    sc = load_scenario("paper-s1-robust")
    N_ini = sc["controller"]["N_ini"]
    tip = build(sc).plant.tip
    lam = tip.lambda_c(tip.d_of_N(N_ini))
    return {
        "controller.noise_force_std": level * N_ini,
        "controller.noise_moment_std": level * N_ini * lam,
        "controller.noise_seed": 1,
    }


def run_robust(out: Path) -> dict[str, Any]:
    """The robust Scenario-3 study and the S1 sensor checks, under ``out``."""
    out = Path(out)
    folder = out / "paper-s3-robust"
    study = run_study(load_scenario("paper-s3-robust"), folder)
    study["folder"] = str(folder)
    cases: list[tuple[str, dict[str, Any]]] = [
        ("same-step", {}),
        ("delayed", {"controller.reading": "delayed"}),
    ]
    cases += [(f"noise {100 * lv:g} %", noise_overrides(lv)) for lv in NOISE_LEVELS]
    sensor = {}
    for label, ov in cases:
        sc = load_scenario("paper-s1-robust").with_overrides(ov) if ov else load_scenario(
            "paper-s1-robust"
        )
        slug = label.replace(" ", "").replace("%", "pct")
        summary = run_scenario(sc, out / "robust-sensor" / slug).summary
        sensor[label] = {
            "status": summary["status"],
            "overrides": ov,
            "dt": summary["dt"],
            "metrics": summary["metrics"],
        }
    return {"study": study, "sensor": sensor}


def _num(x: Any) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if np.isfinite(v) else None


def robust_figure(paper_study: dict, robust_study: dict, path: Path) -> Path:
    """Per sample, both controllers: max tracking error [m] and peak N_c [N] (log scales)."""
    from .figures import FAIL_COLOR, OK_COLOR, _new_figure, _save, _tag

    by = {s["label"]: s for s in robust_study["samples"]}
    labels = [s["label"] for s in paper_study["samples"] if s["label"] in by]
    pa = {s["label"]: s for s in paper_study["samples"]}
    fig = _new_figure((7.2, 5.8))
    axes = fig.subplots(2, 1, sharex=True)
    x = np.arange(len(labels))
    panels = (("max_tracking_error_m", "max tracking error [m]"), ("peak_N_c", "peak N_c [N]"))
    for ax, (key, ylabel) in zip(axes, panels):
        for dx, rows, color, name in (
            (-0.2, pa, "0.6", "paper (Eq. 15-25)"),
            (0.2, by, OK_COLOR, "robust"),
        ):
            vals = [_num(rows[lab].get(key)) for lab in labels]
            failed = [rows[lab]["status"] != "ok" for lab in labels]
            h = [v if v is not None else np.nan for v in vals]
            ax.bar(x + dx, h, width=0.38, color=color, label=name, zorder=2)
            fx = [xi + dx for xi, f in zip(x, failed) if f]
            if fx:  # at the foot of the axis: a failed run may have no value to draw
                ax.plot(fx, [0.03] * len(fx), "x", color=FAIL_COLOR, ms=7, mew=2, zorder=3,
                        transform=ax.get_xaxis_transform(), clip_on=False)
        ax.set_yscale("log")
        ax.set_ylabel(ylabel + " (log)")
        ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    axes[0].axhline(0.01, color="0.3", lw=0.8, ls=":", label="10 mm")
    axes[1].axhline(10.0, color="0.3", lw=0.8, ls=":", label="10 N")
    axes[0].plot([], [], "x", color=FAIL_COLOR, ms=7, mew=2, ls="none", label="failed (status ≠ ok)")
    axes[0].legend(fontsize=7, loc="best", framealpha=0.85)
    axes[1].set_xticks(x, labels, rotation=60, ha="right", fontsize=7)
    axes[1].set_xlabel("uncertainty sample (paper-s3's plants)")
    n_p = sum(1 for lab in labels if pa[lab]["status"] == "ok")
    n_r = sum(1 for lab in labels if by[lab]["status"] == "ok")
    fig.suptitle(
        f"Scenario 3, ±10 %: paper controller {n_p}/{len(labels)} ok, robust {n_r}/{len(labels)}",
        fontsize=11,
    )
    _tag(fig, "paper-s3 and paper-s3-robust")
    return _save(fig, path)


def _f(x: Any, digits: int = 4) -> str:
    v = _num(x)
    return "—" if v is None else f"{v:.{digits}g}"


def render_robust(data: dict[str, Any], fig_rel: str) -> list[str]:
    """The report section (markdown lines)."""
    rob = data.get("s3_robust")
    if not rob:
        return []
    paper = {s["label"]: s for s in data["s3"]["paper"]["samples"]}
    rows = rob["study"]["samples"]
    L: list[str] = []
    w = L.append
    n_r = sum(1 for s in rows if s["status"] == "ok")
    n_p = sum(1 for s in rows if paper.get(s["label"], {}).get("status") == "ok")
    w("## Scenario 3 with the robust controller")
    w("")
    w(
        "`controller.kind = \"robust\"` (`src/softslip/control/robust.py`, scenarios "
        "`paper-s1-robust`, `paper-s2-mu0.3-robust`, `paper-s3-robust`) keeps Eq. 18's feedback "
        "linearisation on the nominal model, the tangential loop on the object (Eq. 21), δ_s "
        "(Eq. 22) and the grip law N_des = N_ini + K_s Φ (Eq. 23), and adds (1) a joint-space "
        "disturbance observer (Ohnishi; Schrijver & van Dijk 2002) that measures, every grid "
        "step, the torque the nominal model misses, M_n q'' + h_n − J_c,nᵀ F_meas − τ, and "
        "subtracts it, and (2) explicit force feedback with integral action in the normal "
        "direction (hybrid position/force control, Raibert & Craig 1981; integral force "
        "control, Volpe & Khosla 1993) in parallel with Eq. 24 (Chiaverini & Sciavicco 1993), "
        "closed on the normal force measured from the tip's deformation with the nominal tip "
        "law (Eq. 14) against a reference model of Eq. 24's nominal closed loop, so that with "
        "an exact model it acts exactly as the paper's controller. It reads only q, q', q'', "
        "the tip's d and d', the wrench sensor, the object pose and the tip's slip, and uses "
        "its own nominal model."
    )
    w("")
    w(
        f"Same {len(rows)} plants as the paper's study: paper controller **{n_p}/{len(rows)}** ok, "
        f"robust controller **{n_r}/{len(rows)}** ok."
    )
    w("")
    w(
        "| sample | status (paper) | status (robust) | peak N_c paper [N] | peak N_c robust [N] | "
        "max tracking error paper [m] | max tracking error robust [m] | final δ_s robust [m/s] |"
    )
    w("|---|---|---|---|---|---|---|---|")
    for s in rows:
        p = paper.get(s["label"], {})
        fd = _num(s.get("final_delta_s"))
        w(
            f"| {s['label']} | {p.get('status', '—')} | {s['status']} | {_f(p.get('peak_N_c'))} | "
            f"{_f(s.get('peak_N_c'))} | {_f(p.get('max_tracking_error_m'))} | "
            f"{_f(s.get('max_tracking_error_m'))} | {_f(fd)} |"
        )
    w("")
    w(f"![Scenario 3: paper and robust controllers per sample]({fig_rel}/fig_s3_robust.png)")
    w("")
    failed = [s for s in rows if s["status"] != "ok"]
    w("### Remaining failures of the robust controller")
    w("")
    if not failed:
        w(
            "None: every plant finishes. The failure mode seen while choosing the design (a fast "
            "force loop without the reference model): " + REASONS["chattering"] + "."
        )
    for s in failed:
        w(f"* **{s['label']}** ({s['status']}): {failure_reason(s['status'])}.")
    w("")
    sens = rob["sensor"]
    base = sens.get("same-step", {}).get("metrics", {})
    w("### Sensor: delayed reading and noise (paper-s1-robust, dt = 1 ms)")
    w("")
    w(
        "Noise: Gaussian on all four wrench components, one sample per grid step, standard "
        "deviation p·N_ini on f_x, f_y, N_c and p·N_ini·λ_c(N_ini) on M_c (seeded). The paper's "
        "controller with the delayed reading lifts off at dt = 1 ms (next section). The delayed "
        "reading holds the tangential wrench of the previous grid step and adds the nominal "
        "friction law's change since that sample while the tip slides (a one-step predictor, "
        "control/robust.py); the normal force is read from the deformation and is never late."
    )
    w("")
    head = " | ".join(f"{k} (Δ vs same-step)" for k in SENSOR_KEYS)
    w(f"| case | status | {head} |")
    w("|---|---|" + "---|" * len(SENSOR_KEYS))
    for label, r in sens.items():
        m = r["metrics"]
        cells = []
        for k in SENSOR_KEYS:
            v, b = _num(m.get(k)), _num(base.get(k))
            rel = f" ({100 * (v - b) / abs(b):+.1f} %)" if v is not None and b else ""
            cells.append(f"{_f(v)}{rel}")
        w(f"| {label} | {r['status']} | " + " | ".join(cells) + " |")
    w("")
    return L


def load_json(path: Path) -> dict:
    return json.loads(Path(path).read_text())
