"""Slide the paper's box (Table 2) on the ground with a few initial twists.

Prints each stop time next to its closed form (pure translation v0 / (mu g), pure spin
omega0 I / (mu m g lambda_g), matched inertia s0 / (mu g)) or, for a mixed twist on the real box,
next to an independent solve_ivp solution of Eq. 5, and saves a figure of the twist histories.

python examples/slide_and_spin.py [--out slide_and_spin.png] [--mu 0.1] [--dt 1e-3]
"""

import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from softslip.models import model_path  # noqa: E402
from softslip.planar_object import load_object  # noqa: E402
from softslip.slide import slide_and_spin  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="slide_and_spin.png", help="figure file")
parser.add_argument("--mu", type=float, default=0.1, help="ground friction coefficient")
parser.add_argument("--dt", type=float, default=1e-3, help="time step [s]")
args = parser.parse_args()

box = load_object(model_path("box.urdf"))
m, I, g, lam, mu = box.mass, box.I_o, box.g, box.lambda_g, args.mu
lam_matched = math.sqrt(I / m)  # I / m = lambda^2: the twist keeps its direction


def eq5_stop(twist, lam):
    """Stop time of Eq. 5 by solve_ivp (independent of softslip's integrator)."""

    def rhs(_t, y):
        vx, vy, w = y[3:]
        s = math.sqrt(vx * vx + vy * vy + lam * lam * w * w)
        return [vx, vy, w, -mu * g * vx / s, -mu * g * vy / s, -mu * m * g * lam**2 * w / (I * s)]

    def stopped(_t, y):
        return math.sqrt(y[3] ** 2 + y[4] ** 2 + (lam * y[5]) ** 2) - 1e-13

    stopped.terminal, stopped.direction = True, -1
    sol = solve_ivp(rhs, (0, 100), [0, 0, 0, *twist], method="DOP853", rtol=1e-12, atol=1e-15,
                    events=stopped)
    return float(sol.t_events[0][0])


cases = [
    ("translation 0.2 m/s", (0.2, 0.0, 0.0), lam, 0.2 / (mu * g)),
    ("spin 4 rad/s", (0.0, 0.0, 4.0), lam, 4.0 * I / (mu * m * g * lam)),
    ("mixed, I/m = lambda^2", (0.1, 0.05, 3.0), lam_matched,
     math.sqrt(0.1**2 + 0.05**2 + (lam_matched * 3.0) ** 2) / (mu * g)),
    ("mixed, paper box", (0.1, 0.05, 3.0), lam, None),
    ("mixed, paper box", (0.03, -0.08, -5.0), lam, None),
]

fig, axes = plt.subplots(1, 2, figsize=(11, 4))
print(f"box: m = {m} kg, I = {I:.4e} kg m^2, lambda_g = {lam:.5f} m, mu = {mu}, dt = {args.dt} s")
print(f"{'case':24s} {'twist':>22s} {'stop [s]':>10s} {'reference [s]':>14s} {'rel. error':>10s}")
for label, twist, lam_case, closed in cases:
    ref = closed if closed is not None else eq5_stop(twist, lam_case)
    res = slide_and_spin(twist, mu=mu, obj=box, lam=lam_case, dt=args.dt, t_end=ref + 0.05)
    kind = "closed form" if closed is not None else "solve_ivp"
    err = abs(res.stop_time - ref) / ref
    print(f"{label:24s} {str(twist):>22s} {res.stop_time:10.6f} {ref:14.6f} {err:10.1e}  "
          f"({kind})")
    speed = (res.v_o[:, 0] ** 2 + res.v_o[:, 1] ** 2) ** 0.5
    (line,) = axes[0].plot(res.t, speed, label=f"{label} {twist}")
    axes[1].plot(res.t, abs(res.v_o[:, 2]), color=line.get_color())
    axes[0].axvline(res.stop_time, color=line.get_color(), lw=0.6, ls=":")
axes[0].set(xlabel="t [s]", ylabel="|v| [m/s]", title="translation")
axes[1].set(xlabel="t [s]", ylabel="|omega| [rad/s]", title="rotation (stop together)")
axes[0].legend(fontsize=7)
fig.tight_layout()
fig.savefig(args.out, dpi=120)
print(f"figure: {args.out}")
