"""The sliding box twinned: softslip's limit surface against MuJoCo's condim-4 elliptic cone.

With friction (mu, mu, mu lambda_g) MuJoCo's elliptic cone is the paper's ellipsoid (Eq. 1), so
with the ``single`` ground contact the two engines must agree on the stop time (1 %) and the
final pose (1 mm, 0.01 rad) of five initial twists: pure translation, pure spin and three mixed
twists, one of them spin-dominant. The ``native`` corner contacts share the translation's closed
form (the stop of a pure translation does not depend on how the pressure is spread) but not the
spin's (the corners' lever arms are longer than lambda_g).

Stiction: a constant push strictly inside the limit surface for 1 s. softslip holds the box
exactly; MuJoCo's soft constraints let it creep. The drift is measured here, and the numbers in
docs/mujoco.md must be the measured ones.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from softslip.contact import Contact
from softslip.models import model_path
from softslip.planar_object import load_object
from softslip.simulator import InitialState, Simulator
from softslip.slide import slide_and_spin
from softslip.system import System

MU = 0.1
G = 9.81
TWISTS = {
    "translation": (0.3, 0.0, 0.0),
    "spin": (0.0, 0.0, 4.0),
    "mixed": (0.2, 0.1, 2.0),
    "spin-dominant": (0.05, -0.05, 6.0),
    "mixed-reverse": (0.25, 0.1, -1.0),
}
DOCS = Path(__file__).resolve().parents[2] / "docs" / "mujoco.md"


@pytest.mark.parametrize("name", list(TWISTS))
def test_single_contact_matches_softslip(name):
    twist = TWISTS[name]
    a = slide_and_spin(twist, mu=MU, dt=1e-3, t_end=1.0)
    b = slide_and_spin(twist, mu=MU, dt=1e-3, t_end=1.0, engine="mujoco", ground="single")
    assert math.isfinite(a.stop_time) and math.isfinite(b.stop_time)
    assert b.stop_time == pytest.approx(a.stop_time, rel=0.01)
    assert np.linalg.norm(b.q_o[-1, :2] - a.q_o[-1, :2]) < 1e-3
    assert abs(b.q_o[-1, 2] - a.q_o[-1, 2]) < 0.01
    # while it slides, the ground wrench lies on MuJoCo's cone = the ellipsoid of Eq. 1 (the box
    # hops by fractions of a micrometre: MuJoCo's elliptic cone trades normal force for friction,
    # so only some steps have a contact), and the mean normal force carries the weight
    obj = load_object(model_path("box.urdf"))
    F = b.F_g[: int(0.9 * b.stop_time / 1e-3)]
    on = F[:, 3] > 0
    assert on.any()
    load = np.sqrt(F[on, 0] ** 2 + F[on, 1] ** 2 + (F[on, 2] / obj.lambda_g) ** 2) / (MU * F[on, 3])
    assert np.allclose(load, 1.0, atol=1e-6)
    assert F[:, 3].mean() == pytest.approx(obj.weight, rel=0.02)


def test_native_contact_translation_closed_form():
    v0 = 0.3
    b = slide_and_spin((v0, 0.0, 0.0), mu=MU, dt=1e-3, t_end=1.0, engine="mujoco",
                       ground="native")
    assert b.stop_time == pytest.approx(v0 / (MU * G), rel=0.01)
    assert b.q_o[-1, 0] == pytest.approx(v0**2 / (2 * MU * G), rel=0.01)


def test_native_spin_stops_sooner_than_the_limit_surface():
    # four corners at the half-diagonal e = 0.125 m resist spin more than lambda_g = 0.0674 m
    obj = load_object(model_path("box.urdf"))
    w0 = 4.0
    b = slide_and_spin((0.0, 0.0, w0), mu=MU, dt=1e-3, t_end=1.0, engine="mujoco",
                       ground="native")
    e = math.hypot(obj.a, obj.b) / 2
    assert b.stop_time == pytest.approx(w0 * obj.I_o / (MU * obj.mass * G * e), rel=0.02)


def measured_drift(ground, impratio, noslip):
    from softslip.mujoco import slide_and_spin_mujoco

    push = (0.5 * MU * 0.1 * G, 0.0, 0.0)  # half the friction bound of the 0.1 kg box
    b = slide_and_spin_mujoco((0.0, 0.0, 0.0), mu=MU, dt=1e-3, t_end=1.0, applied=push,
                              ground=ground, impratio=impratio, noslip_iterations=noslip)
    return float(b.q_o[-1, 0] - b.q_o[0, 0])


def test_stiction_drift_is_measured_and_reported():
    text = DOCS.read_text(encoding="utf-8")
    rows = re.findall(
        r"^\| drift \| (single|native) \| (\d+) \| (\d+) \| ([0-9.eE+-]+) \|", text, re.M
    )
    assert {(g, int(i), int(n)) for g, i, n, _ in rows} >= {
        ("single", 1, 0), ("single", 10, 0), ("single", 10, 10)
    }, "docs/mujoco.md must report the drift for impratio 1 and 10 and with noslip"
    for ground, imp, ns, value in rows:
        drift = measured_drift(ground, int(imp), int(ns))
        assert drift >= 0.0  # the push never moves the box backwards
        assert drift * 1e6 == pytest.approx(float(value), rel=0.02, abs=1e-3), (ground, imp, ns)
    # the soft constraint creeps, and a larger impratio makes the friction stiffer
    d1, d10 = measured_drift("single", 1, 0), measured_drift("single", 10, 0)
    assert d1 > 0.0 and d10 > 0.0
    assert d10 == pytest.approx(d1 / 10, rel=0.05)  # friction impedance scales as 1/impratio
    assert abs(measured_drift("single", 10, 10)) < 1e-9  # noslip removes the creep


class PushedSystem(System):
    """The object alone with a constant generalised force ``push`` (f_x, f_y, m_z) on it.

    Eq. 12.2 for the object alone, M_o q_o'' - F_g = -h_o + push, with the Table-1 ground rows
    that softslip.system writes (the same _law_row / _write_law_rows).
    """

    push = np.zeros(3)

    def _assemble_and_solve(
        self, q_r, v_r, q_o, v_o, tau0, K, modes, fbars, t_pack, mu_g=None, zs=(None, None)
    ):
        from softslip.system import _law_row, _write_law_rows

        obj, gnd = self.obj, self.ground
        mu_g = gnd.mu_at(q_o[1]) if mu_g is None else mu_g
        A = np.zeros((7, 7))
        b = np.zeros(7)
        A[:3, :3] = obj._M3
        A[:4, 3:7] = -np.eye(4)
        b[:3] = self.push
        b[3] = -obj.weight
        _write_law_rows(A, _law_row(gnd.law, modes[1], fbars[1], v_o, mu_g, gnd.lam), 4, 0, 3)
        return np.linalg.solve(A, b), None, gnd.lam, mu_g, False


def _pushed_run(fraction):
    obj = load_object(model_path("box.urdf"))
    system = PushedSystem(obj, Contact("ground", mu=MU, lam=obj.lambda_g))
    system.push = np.array([fraction * MU * obj.mass * G, 0.0, 0.0])
    x0 = InitialState(None, None, np.zeros(3), np.zeros(3), stuck=(False, True))
    return Simulator(system).run(x0, 1e-3, 1.0), obj


def test_softslip_stiction_has_zero_drift():
    run, _ = _pushed_run(0.5)  # strictly inside the limit surface
    assert run.ok
    assert np.all(run.arrays["q_o"] == 0.0)
    assert np.all(run.arrays["state_g"] == 0)
    # the same harness beyond the limit slides at (push - mu m g) / m: it is a real push
    run, obj = _pushed_run(1.5)
    x_end = run.arrays["q_o"][-1, 0]
    assert x_end == pytest.approx(0.5 * (0.5 * MU * G) * 1.0**2, rel=1e-6)
