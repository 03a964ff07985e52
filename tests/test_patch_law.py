"""The ``patch`` law: the exact limit surface of a pressure patch (softslip.contact.patch).

Oracles, none of which reads the law's own quadrature:

* closed forms: pure translation gives mu N against the velocity and no moment; pure spin gives
  mu N lambda with lambda of Eq. 13 (lambda_g of the rectangle, lambda_c = ratio(k) r of the disc),
  i.e. the ellipsoid's values;
* scipy's adaptive ``quad`` of the Coulomb integral (nested, with the ICR as a break point);
* a brute-force Coulomb sum over a 200 x 150 midpoint grid of the footprint, integrated in time
  with scipy's ``solve_ivp`` (the slide acceptance test of issue 15);
* convexity facts: the gauge of a point of the surface is 1 and scales linearly; a wrench just
  inside is stuck and one just outside slips; friction power is never positive.
"""

from __future__ import annotations

import inspect
import math
import pickle

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from softslip.contact import EllipsoidLaw, PatchLaw, PatchSpec, make_law, register_law
from softslip.contact.base import FrictionLaw
from softslip.contact.patch import _Disc, _Rectangle
from softslip.errors import ParameterError
from softslip.limit_surface import lambda_c_ratio, lambda_g
from softslip.slide import slide_and_spin

A, B = 0.20, 0.15  # the paper's box footprint [m]
LAM_G = lambda_g(A, B)
MU = 0.1
G = 9.81


def _rect_quad(s, a=A, b=B):
    """Coulomb wrench per unit mu N of the uniform a x b rectangle, by nested adaptive quad."""
    vx, vy, w = s
    icr = (-vy / w, vx / w) if w else (math.inf, math.inf)

    def comp(i):
        def inner(y):
            def f(x):
                ux, uy = vx - w * y, vy + w * x
                sp = math.hypot(ux, uy)
                if sp == 0.0:
                    return 0.0
                d = (ux / sp, uy / sp, (x * uy - y * ux) / sp)
                return -d[i]

            pts = [icr[0]] if -a / 2 < icr[0] < a / 2 else None
            return quad(f, -a / 2, a / 2, points=pts, epsabs=1e-13, epsrel=1e-11, limit=200)[0]

        pts = [icr[1]] if -b / 2 < icr[1] < b / 2 else None
        return quad(inner, -b / 2, b / 2, points=pts, epsabs=1e-13, epsrel=1e-11, limit=200)[0]

    return np.array([comp(i) for i in range(3)]) / (a * b)


def _disc_quad(s, k, r):
    """The same for the disc of radius r with p ~ (1 - (rho/r)^k)^(1/k), polar about the centre."""
    vx, vy, w = s
    norm = 2 * math.pi * quad(lambda t: (1 - t**k) ** (1 / k) * t, 0, 1, epsabs=1e-15)[0]
    c = math.hypot(vx, vy) / abs(w) / r if w else math.inf
    phi0 = math.atan2(vx / w, -vy / w) if w else 0.0

    def comp(i):
        def inner(t):
            def f(phi):
                x, y = r * t * math.cos(phi), r * t * math.sin(phi)
                ux, uy = vx - w * y, vy + w * x
                sp = math.hypot(ux, uy)
                if sp == 0.0:
                    return 0.0
                return -(ux / sp, uy / sp, (x * uy - y * ux) / sp)[i]

            return quad(f, phi0 - math.pi, phi0 + math.pi, points=[phi0], epsabs=1e-13,
                        epsrel=1e-11, limit=200)[0] * (1 - t**k) ** (1 / k) * t

        pts = [c] if 0 < c < 1 else None
        return quad(inner, 0, 1, points=pts, epsabs=1e-13, epsrel=1e-11, limit=200)[0]

    return np.array([comp(i) for i in range(3)]) / norm


# ---------------------------------------------------------------- agreement with the ellipsoid
@pytest.mark.parametrize("k", [2.0, 3.0, 10.0])
def test_pure_translation_and_pure_spin_agree_with_the_ellipsoid(k):
    """With lambda from Eq. 13 the two laws give the same wrench at the two poles of the surface."""
    ell = EllipsoidLaw()
    r = 0.0042
    cases = [(PatchLaw.rectangle(A, B), LAM_G), (PatchLaw.disc(k), lambda_c_ratio(k) * r)]
    for law, lam in cases:
        for s in ([0.3, -0.4, 0.0], [0.0, 0.0, 2.5], [0.0, 0.0, -7.0], [-1e-3, 0.0, 0.0]):
            s = np.array(s)
            fp = law.wrench(s, 2.0, 0.3, lam)
            fe = ell.wrench(s, 2.0, 0.3, lam)
            np.testing.assert_allclose(fp, fe, rtol=1e-11, atol=1e-14 * lam)
    # lambda itself: the pure-spin moment over mu N is the closed form of Eq. 13
    assert -PatchLaw.rectangle(A, B).wrench(np.array([0, 0, 1.0]), 1, 1, LAM_G)[2] == (
        pytest.approx(LAM_G, rel=1e-13))


def test_mixed_twists_differ_from_the_ellipsoid_by_percent():
    """Off the poles the exact surface is not the ellipsoid (Goyal et al.): a fact, not a bug."""
    law, ell = PatchLaw.rectangle(A, B), EllipsoidLaw()
    s = np.array([0.05, 0.0, 0.05 / LAM_G])  # |v| = lambda |omega|
    fp, fe = law.wrench(s, 1, 1, LAM_G), ell.wrench(s, 1, 1, LAM_G)
    gap = np.linalg.norm(fp - fe) / np.linalg.norm(fe)
    assert 0.02 < gap < 0.2, gap
    # and the ellipsoid's wrench lies outside the exact surface there (B = 1.087: the exact
    # surface is 4 % smaller between the poles, so the ellipsoid stops a mixed slide sooner)
    assert 1.02 < law.load_ratio(fe, 1, 1, LAM_G) < 1.2


# ---------------------------------------------------------------- against adaptive quadrature
RECT_TWISTS = [(0.1, 0.0, 2.0), (0.05, 0.08, -3.0), (0.2, 0.1, -0.5), (0.01, 0.002, 0.3),
               (0.3, -0.1, 2.0), (0.0, 0.1, 5.0), (0.075, 0.0, 1.0)]  # last: ICR on an edge


@pytest.mark.parametrize("s", RECT_TWISTS)
def test_rectangle_wrench_matches_adaptive_quadrature(s):
    law = PatchLaw.rectangle(A, B)
    f = law.wrench(np.array(s), 1.0, 1.0, LAM_G)
    ref = _rect_quad(s)
    np.testing.assert_allclose(f, ref, rtol=0, atol=2e-9)


@pytest.mark.parametrize(
    "k, c",
    [(3.0, c) for c in (0.0, 0.3, 0.9, 0.999, 1.0, 1.001, 1.5, 3.9, 4.5, 20.0)]
    + [(2.0, c) for c in (0.5, 0.999, 1.5)],
)
@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")  # the reference's
def test_disc_wrench_matches_adaptive_quadrature(k, c):
    """ICR at distance c r from the centre: inside, on and just off the rim, and far away."""
    r = 0.005
    law = PatchLaw.disc(k)
    lam = lambda_c_ratio(k) * r
    w = 2.0
    s = np.array([0.6 * c * r * w, 0.8 * c * r * w, w])  # |v| = c r |w|
    f = law.wrench(s, 1.0, 1.0, lam)
    ref = _disc_quad(s, k, r)
    scale = np.array([1.0, 1.0, r])
    # measured worst 4e-8 (c = 0.999, where the rim and the ICR's ring nearly meet)
    np.testing.assert_allclose(f / scale, ref / scale, rtol=0, atol=2e-7)


def test_quadrature_converges_in_the_node_count():
    """Disc near field: error vs a 400-node reference falls with n_radial; far field: with n_far."""
    ref = _Disc(3.0, n_radial=400)
    errs = []
    for n in (4, 8, 16, 32, 48):
        d = _Disc(3.0, n_radial=n)
        e = 0.0
        for c in (0.2, 0.7, 0.95, 1.2, 2.5):
            P = np.array([c * d.r, 0.0])
            Ie, Ir = d.fan(P)
            Ie0, Ir0 = ref.fan(P)
            e = max(e, float(np.abs(Ie - Ie0).max()), abs(Ir - Ir0))
        errs.append(e)
    assert all(b < a for a, b in zip(errs, errs[1:])), errs
    assert errs[-1] < 1e-7, errs  # the default n_radial = 48
    # far field (ICR just beyond far = 4 radii): tensor Gauss-Legendre on the rectangle
    far_errs = []
    for n in (2, 4, 8, 16):
        rect = _Rectangle(A, B, n_far=n)
        P = np.array([4.01 * rect.radius, 0.0])
        s = (P[1], -P[0], 1.0)  # ICR (-v_y, v_x) / w = P in normalised units (w = 1)
        near = rect.fan(P)  # closed form at the same ICR
        U, _ = rect.wrench(*s)
        U_exact = np.array([-near[0][1], near[0][0], P @ near[0] + near[1]])
        far_errs.append(float(np.abs(U - U_exact).max()))
    assert all(b < a or b < 1e-13 for a, b in zip(far_errs, far_errs[1:])), far_errs
    assert far_errs[-1] < 1e-12, far_errs


# ---------------------------------------------------------------- the stationary test
@pytest.mark.parametrize("shape", ["rectangle", "disc"])
def test_gauge_is_exact_and_the_stationary_test_consistent(shape):
    rng = np.random.default_rng(7)
    law = PatchLaw.rectangle(A, B) if shape == "rectangle" else PatchLaw.disc(3.0)
    lam = LAM_G if shape == "rectangle" else 0.0031
    mu, N = 0.4, 1.7
    for _ in range(40):
        s = rng.normal(size=3) * np.array([1, 1, 1 / lam]) * 10.0 ** rng.uniform(-3, 0, size=3)
        f = law.wrench(s, N, mu, lam)
        law2 = PatchLaw(law.spec)  # a cold law: no warm start from the slippage call
        assert law2.load_ratio(f, N, mu, lam) == pytest.approx(1.0, abs=1e-10)
        assert law2.load_ratio(0.5 * f, N, mu, lam) == pytest.approx(0.25, abs=1e-10)
        assert law2.load_ratio((1 - 1e-6) * f, N, mu, lam) < 1.0  # strictly inside: stuck
        assert law2.load_ratio((1 + 1e-6) * f, N, mu, lam) > 1.0  # just outside: slips
        # the incipient row puts any stationary wrench on the surface, along itself
        fbar = rng.normal(size=3) * np.array([1, 1, lam])
        F = -N * law2.incipient(fbar, mu, lam).beta_22
        assert law2.load_ratio(F, N, mu, lam) == pytest.approx(1.0, abs=1e-10)
        assert np.cross(F, fbar) == pytest.approx(np.zeros(3), abs=1e-12 * np.linalg.norm(F))


@pytest.mark.parametrize("shape", ["rectangle", "disc"])
def test_max_dissipation_wrench_is_the_patch_wrench_of_the_slip_it_makes(shape):
    rng = np.random.default_rng(3)
    law = PatchLaw.rectangle(A, B) if shape == "rectangle" else PatchLaw.disc(3.0)
    lam = LAM_G if shape == "rectangle" else 0.0031
    mu, N = 0.3, 2.0
    D = np.diag([1, 1, 1 / lam])
    for _ in range(10):
        M = rng.normal(size=(3, 3))
        Gm = D @ (M @ M.T + 0.2 * np.eye(3)) @ D  # a mobility: symmetric positive definite
        a0 = D @ rng.normal(size=3) * 5.0
        f = law.max_dissipation_wrench(a0, Gm, mu, N, lam)
        assert f is not None
        sdd = a0 + Gm @ f
        np.testing.assert_allclose(law.wrench(sdd, N, mu, lam), f, rtol=0,
                                   atol=1e-10 * mu * N * max(1.0, lam))
        # it dissipates: the wrench opposes the slip it produces
        assert f @ sdd < 0.0


# ---------------------------------------------------------------- slide: brute force
def _brute_force_slide(twist, obj, mu=MU, nx=200, ny=150):
    """Stop time and pose of the box by a Coulomb sum over an nx x ny midpoint grid, solve_ivp."""
    a, b = obj.a, obj.b
    xs = (np.arange(nx) + 0.5) / nx * a - a / 2
    ys = (np.arange(ny) + 0.5) / ny * b - b / 2
    X, Y = (g.ravel() for g in np.meshgrid(xs, ys, indexing="ij"))
    m, inertia, g = obj.mass, obj.I_o, obj.g
    dm = mu * m * g / X.size  # each point carries mu N / n

    def rhs(_t, y):
        th, vx, vy, w = y[2], y[3], y[4], y[5]
        c, s = math.cos(th), math.sin(th)
        bx, by = c * vx + s * vy, -s * vx + c * vy  # body-frame velocity of the COM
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
    assert sol.status == 1
    return float(sol.t_events[0][0]), sol.y_events[0][0][:3]


FIVE_TWISTS = [(0.2, 0.1, 0.0), (0.0, 0.0, 5.0), (0.1, 0.0, 2.0), (0.05, 0.08, -3.0),
               (0.2, 0.1, -0.5)]  # pure translation, pure spin, three mixed (test_slide.py's)


@pytest.mark.parametrize("twist", FIVE_TWISTS)
def test_slide_stop_time_matches_a_brute_force_coulomb_sum(box, twist):
    t_ref, pose_ref = _brute_force_slide(twist, box)
    res = slide_and_spin(twist, mu=MU, obj=box, dt=1e-3, law="patch")
    assert res.run.ok and res.stopped
    rel = abs(res.stop_time - t_ref) / t_ref
    # issue 15 asks for 0.5 %; measured worst 3e-5 (the grid's own error dominates)
    assert rel < 5e-3, (twist, res.stop_time, t_ref)
    assert rel < 5e-4, (twist, res.stop_time, t_ref)
    np.testing.assert_allclose(res.q_o[-1, :2], pose_ref[:2], rtol=0, atol=2e-5)
    assert res.q_o[-1, 2] == pytest.approx(pose_ref[2], abs=2e-4)


# ---------------------------------------------------------------- invariants in random runs
def test_invariants_at_every_step_of_random_slides(box, box_with_inertia):
    """Slippage: B = 1 (on the surface); friction power <= 0; after the stop: at rest, B < 1."""
    rng = np.random.default_rng(11)
    for _ in range(4):
        obj = box_with_inertia(box, box.I_o * 10.0 ** rng.uniform(-0.5, 0.5))
        twist = rng.normal(size=3) * np.array([0.1, 0.1, 3.0])
        res = slide_and_spin(twist, mu=0.2, obj=obj, dt=2e-3, law="patch",
                             pose=(0.0, 0.0, rng.uniform(-3, 3)))
        assert res.run.ok and res.stopped
        a = res.run.arrays
        sliding = a["state_g"] == 2
        assert sliding.sum() >= 10
        np.testing.assert_allclose(a["B_g"][sliding], 1.0, rtol=0, atol=1e-9)
        power = np.einsum("ij,ij->i", a["F_g"][:, :3], a["v_o"])
        assert np.all(power <= 1e-15), power.max()
        assert np.all(a["B_g"][~sliding] < 1.0)
        assert np.all(np.diff(a["energy"][:, 2]) <= 1e-15)  # friction work never rises


def test_invariants_at_every_step_with_a_finger(monkeypatch):
    """paper-s1 (short) with the patch law at both contacts and the maximum-dissipation rule:
    B = 1 in slippage, B < 1 stuck, contact power F . s <= 0 at the tip and at the ground; the
    law's own max-dissipation solve runs and always finds its wrench, on the surface."""
    from softslip.api import resolve
    from softslip.runner import run_scenario

    found = []
    solve = PatchLaw.max_dissipation_wrench

    def spy(self, a0, Gm, mu, N, lam):
        f = solve(self, a0, Gm, mu, N, lam)
        found.append(None if f is None else PatchLaw(self.spec, self.theta).load_ratio(
            f, N, mu, lam))
        return f

    monkeypatch.setattr(PatchLaw, "max_dissipation_wrench", spy)
    out = run_scenario(resolve("paper-s1", tip={"law": "patch"}, ground={"law": "patch"},
                               sim={"t_end": 0.4, "incipient_rule": "max-dissipation"}))
    assert out.result.status == "ok"
    assert found and None not in found
    np.testing.assert_allclose(found, 1.0, rtol=0, atol=1e-9)
    a = out.result.arrays
    for side, s_key in (("c", "s_c"), ("g", "v_o")):
        state, Bv = np.asarray(a[f"state_{side}"]), np.asarray(a[f"B_{side}"])
        F = np.asarray(a[f"F_{side}"])[:, :3]
        slip = state == 2
        np.testing.assert_allclose(Bv[slip], 1.0, rtol=0, atol=1e-8)
        assert np.all(Bv[state == 0] < 1.0)
        power = np.einsum("ij,ij->i", F, np.asarray(a[s_key]))
        assert np.all(power[slip] <= 1e-12), side
    assert (np.asarray(a["state_c"]) == 2).any()  # the tip slips in scenario 1


# ---------------------------------------------------------------- plumbing
def test_make_law_and_errors_name_the_key():
    assert isinstance(make_law("ellipsoid", {}, "tip"), EllipsoidLaw)
    law = make_law("patch", {"n_radial": 24}, "tip", k=2.0)
    assert isinstance(law, PatchLaw) and law.spec.shape == "disc" and law.spec.k == 2.0
    g = make_law("patch", None, "ground", footprint=(0.3, 0.1))
    assert g.spec.shape == "rectangle" and (g.spec.a, g.spec.b) == (0.3, 0.1)
    with pytest.raises(ParameterError, match=r"\[tip\] law = 'bogus'.*ellipsoid.*patch"):
        make_law("bogus", {}, "tip")
    with pytest.raises(ParameterError, match=r"\[ground.patch\] unknown key.*'nodes'"):
        make_law("patch", {"nodes": 3}, "ground", footprint=(0.2, 0.1))
    with pytest.raises(ParameterError, match=r"\[tip.patch\].*n_radial"):
        make_law("patch", {"n_radial": 1}, "tip", k=3.0)
    with pytest.raises(ParameterError, match="footprint"):
        make_law("patch", {}, "ground")
    with pytest.raises(ParameterError, match="shape"):
        PatchSpec("triangle")


def test_a_registered_law_is_built_by_name():
    class Half(EllipsoidLaw):
        pass

    register_law("test-half", lambda params, where, **ctx: Half())
    try:
        assert isinstance(make_law("test-half", {}, "ground"), Half)
    finally:
        from softslip.contact import registry

        registry._LAWS.pop("test-half")


def test_patch_law_pickles_and_runs_the_same():
    law = PatchLaw.rectangle(A, B).at_pose(np.array([0, 0, 0.4]))
    copy = pickle.loads(pickle.dumps(law))
    s = np.array([0.1, -0.02, 1.3])
    assert np.array_equal(copy.wrench(s, 1, 0.2, LAM_G), PatchLaw(law.spec, 0.4).wrench(
        s, 1, 0.2, LAM_G))
    r1 = slide_and_spin((0.1, 0.0, 2.0), law="patch", dt=2e-3)
    r2 = slide_and_spin((0.1, 0.0, 2.0), law=copy.at_pose(np.zeros(3)), dt=2e-3)
    assert r1.stop_time == r2.stop_time


def test_the_rectangle_turns_with_the_object():
    """A translation along the footprint's long side, turned by 90 degrees, is along its short side."""
    law = PatchLaw.rectangle(A, B)
    s = np.array([0.05, 0.0, 0.7])
    f0 = law.wrench(s, 1, 1, LAM_G)
    turned = law.at_pose(np.array([0, 0, math.pi / 2]))
    s_rot = np.array([0.0, 0.05, 0.7])
    f1 = turned.wrench(s_rot, 1, 1, LAM_G)
    np.testing.assert_allclose([f1[1], -f1[0], f1[2]], f0, atol=1e-14)
    # the disc is round: no pose
    d = PatchLaw.disc(3.0)
    assert d.at_pose(np.array([0, 0, 1.0])) is d


def test_the_system_assembly_has_no_law_specific_branches():
    """softslip.system writes Table-1 rows and never looks at which law it has (issue 15)."""
    import ast

    import softslip.system as system
    from softslip.contact.registry import law_names

    tree = ast.parse(inspect.getsource(system))
    docstrings = {id(n.body[0].value) for n in ast.walk(tree)
                  if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef)) and n.body
                  and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    laws = set(law_names()) | {"lugre"}
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            assert node.func.id not in ("isinstance", "type", "issubclass"), ast.unparse(node)
        if isinstance(node, ast.Name | ast.Attribute):
            name = node.id if isinstance(node, ast.Name) else node.attr
            assert not name.endswith("Law"), ast.unparse(node)  # no law class named
            assert name not in ("spec", "__class__"), ast.unparse(node)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
            assert node.value not in laws, node.value  # no law compared by name
    # the ellipsoid metric of the max-dissipation rule lives in the law, not in System
    assert "f @ Winv @ f" not in inspect.getsource(system.System._max_dissipation)
    assert "max_dissipation_wrench" in inspect.getsource(system.System._max_dissipation)
    # the default of the base class is the ellipsoid's rule, so old laws keep working
    assert "max_dissipation_wrench" not in EllipsoidLaw.__dict__
    assert FrictionLaw.at_pose(EllipsoidLaw(), np.zeros(3)) is not None


# ---------------------------------------------------------------- scenarios
def _scenario_text(extra_tip="", extra_ground=""):
    import re

    from softslip.scenario import builtin_dir

    text = (builtin_dir() / "paper-s1.toml").read_text()
    text = re.sub(r"^\[tip\][^\n]*\n", lambda m: m.group(0) + extra_tip, text, count=1, flags=re.M)
    return re.sub(r"^\[ground\][^\n]*\n", lambda m: m.group(0) + extra_ground, text, count=1,
                  flags=re.M)


@pytest.mark.parametrize(
    "tip, ground, match",
    [
        ('law = "bogus"\n', "", r"\[tip\] law = 'bogus' is invalid: must be 'ellipsoid', 'patch' or 'lugre'"),
        ("", "law = 3\n", r"\[ground\] law = 3 is invalid"),
        ('law = "patch"\npatch = { n_radial = 1 }\n', "",
         r"\[tip.patch\] n_radial = 1 is invalid: must be a whole number in \[2, 2000\]"),
        ("", 'law = "patch"\npatch = { far = 0.5 }\n', r"\[ground.patch\] far = 0.5 is invalid"),
        ("", 'law = "patch"\npatch = { nodes = 3 }\n', r"unknown key 'nodes' in \[ground.patch\]"),
        ("", "patch = { n_far = 8 }\n", r"\[ground.patch\] is given but \[ground\] law = "
         r"'ellipsoid'"),
        ('law = "patch"\npatch = 3\n', "", r"\[tip.patch\] must be a table"),
    ],
)
def test_bad_law_keys_are_named(tmp_path, tip, ground, match):
    from softslip.errors import ScenarioError
    from softslip.scenario import load_scenario

    path = tmp_path / "bad.toml"
    path.write_text(_scenario_text(tip, ground))
    with pytest.raises(ScenarioError, match=match) as info:
        load_scenario(path)
    assert str(path) in str(info.value)


def test_law_keys_reach_the_system(tmp_path):
    from softslip.build import build
    from softslip.scenario import load_scenario

    path = tmp_path / "patch.toml"
    path.write_text(_scenario_text('law = "patch"\npatch = { n_radial = 24 }\n',
                                   'law = "patch"\n'))
    setup = build(load_scenario(path))
    tip, gnd = setup.system.tip.law, setup.system.ground.law
    assert isinstance(tip, PatchLaw) and tip.spec.shape == "disc" and tip.spec.n_radial == 24
    assert tip.spec.k == 3.0  # the tip's Eq. 13 exponent
    assert isinstance(gnd, PatchLaw) and (gnd.spec.a, gnd.spec.b) == (
        setup.system.obj.a, setup.system.obj.b)
    default = build(load_scenario("paper-s1"))
    assert isinstance(default.system.tip.law, EllipsoidLaw)
    assert isinstance(default.system.ground.law, EllipsoidLaw)


def test_every_builtin_scenario_runs_with_the_patch_law_at_either_contact():
    from softslip.api import resolve
    from softslip.runner import run_scenario
    from softslip.scenario import builtin_names

    for name in builtin_names():
        for tip, ground in (("patch", "ellipsoid"), ("ellipsoid", "patch")):
            sc = resolve(name, tip={"law": tip}, ground={"law": ground}, study=None,
                         sim={"t_end": 0.01})
            out = run_scenario(sc)
            assert out.result.status == "ok", (name, tip, ground, out.result.status)


@pytest.fixture(scope="module")
def paper_s1_ellipsoid():
    from softslip.api import run

    return run("paper-s1", sim={"t_end": PAPER_T})


PAPER_T = 0.6  # s: the slip phase of scenario 1 and its end (the 2-s runs: docs/friction-laws.md)


@pytest.mark.parametrize("tip, ground", [("patch", "ellipsoid"), ("ellipsoid", "patch"),
                                         ("patch", "patch")])
def test_paper_s1_runs_with_the_patch_law(paper_s1_ellipsoid, tip, ground):
    """Issue 15: paper-s1 to status ok with the patch law at each contact and at both.

    Kept to the first 0.6 s (the tip slips, the controller raises N_c until it sticks) so each
    case stays under ~10 s; ``python -m softslip.friction_report`` runs the full 2 s of paper-s1
    and paper-s2-mu0.3 for every pair of laws and tabulates them in docs/friction-laws.md.
    """
    from softslip.api import run

    r = run("paper-s1", tip={"law": tip}, ground={"law": ground}, sim={"t_end": PAPER_T})
    assert r.status == "ok"
    m, m0 = r.summary["metrics"], paper_s1_ellipsoid.summary["metrics"]
    # the same task is done: tracking and the slip episode within a few percent of the
    # ellipsoid's (the laws differ off the poles of the surface only)
    assert m["rms_tracking_error_m"] == pytest.approx(m0["rms_tracking_error_m"], rel=0.05)
    assert m["peak_delta_s"] == pytest.approx(m0["peak_delta_s"], rel=0.05)
    assert m["slip_stop_time_s"] == pytest.approx(m0["slip_stop_time_s"], rel=0.05, abs=2e-3)


def test_the_friction_report_covers_every_registered_law(monkeypatch, tmp_path):
    """docs/friction-laws.md's generator takes the laws from the registry: a law registered
    later (as `lugre` was) appears in every table without a change to the generator."""
    from softslip import friction_report as fr
    from softslip.contact import registry

    class Other(EllipsoidLaw):
        pass

    register_law("other", lambda params, where, **ctx: Other())
    monkeypatch.setattr(fr, "SLIDE_TWISTS", fr.SLIDE_TWISTS[:3])
    monkeypatch.setattr(fr, "PAPER_SCENARIOS", ("paper-s1",))
    try:
        assert fr.main(["--quick", "--docs", str(tmp_path)]) == 0
    finally:
        registry._LAWS.pop("other")
    page = (tmp_path / "friction-laws.md").read_text()
    assert "other stop [s]" in page and "patch stop [s]" in page
    assert "| other | patch | ok |" in page and "| patch | other | ok |" in page
    assert (tmp_path / "figures" / "friction-laws-slide.png").stat().st_size > 10_000
    assert "lugre stop [s]" in page and "| lugre | patch | ok |" in page  # the built-in third law


def test_set_reaches_a_law_sub_table():
    """--set tip.patch.n_radial=24 (Scenario.with_overrides) and api overrides by sub-table."""
    from softslip.api import resolve
    from softslip.errors import ScenarioError
    from softslip.scenario import load_scenario

    sc = load_scenario("paper-s1").with_overrides({"tip.law": "patch", "tip.patch.n_radial": 24})
    assert sc.params["tip"]["law"] == "patch" and sc.params["tip"]["patch"]["n_radial"] == 24
    sc = resolve("paper-s1", ground={"law": "patch"}, **{"ground.patch": {"n_far": 8}})
    assert sc.params["ground"]["patch"] == {"n_radial": 48, "n_far": 8, "far": 4.0}
    with pytest.raises(ScenarioError, match=r"\[tip.patch\] n_far = 1 is invalid"):
        load_scenario("paper-s1").with_overrides({"tip.law": "patch", "tip.patch.n_far": 1})


@pytest.mark.parametrize("shape", ["rectangle", "disc"])
def test_max_dissipation_converges_for_ill_conditioned_mobilities(shape):
    """Newton's method with its line search, from the ellipsoid's answer, on 150 incipient
    contacts (the holding wrench -G^-1 a0 outside the surface, load ratio B > 1.05) whose
    mobility G has a condition number up to 1e9: every one converges to the wrench of the slip
    it makes. (Known limitation, docs/testing.md: for a barely incipient contact Newton can
    fail, 4 of 1200 draws of this generator without the B filter, all with B < 1.02; the system
    then falls back to the stationary wrench's direction. B <= 1 + 1e-8, a located
    stick-to-slip event, is exact.)
    Tolerance: Newton stops at a residual of 1e-12 scale in the scaled slip y = diag(1, 1, lam)
    s'' (scale = |y_free| + mu N |D G D|_max, PatchLaw.max_dissipation_wrench), which turns y's
    direction by up to that over |y|; the wrench is mu N times a unit vector of that direction,
    so it errs by up to about mu N 1e-12 scale / |y| (measured: 0.56 of that at worst). The
    bound allows 3 times that, plus 1e-12 mu N.
    """
    rng = np.random.default_rng(5)
    law = PatchLaw.rectangle(A, B) if shape == "rectangle" else PatchLaw.disc(3.0)
    lam = LAM_G if shape == "rectangle" else 0.0031
    mu, N = 0.3, 2.0
    D = np.diag([1, 1, 1 / lam])
    n, worst = 0, 0.0
    while n < 150:
        Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        ev = np.exp(rng.uniform(0.0, math.log(10 ** rng.uniform(0, 9)), 3))
        Gm = D @ (Q * ev) @ Q.T @ D
        a0 = D @ rng.normal(size=3) * 10 ** rng.uniform(-2, 2)
        if law.load_ratio(-np.linalg.solve(Gm, a0), N, mu, lam) <= 1.05:
            continue  # held (B <= 1), or barely incipient: see the docstring
        n += 1
        f = law.max_dissipation_wrench(a0, Gm, mu, N, lam)
        assert f is not None, (Gm, a0)
        sdd = a0 + Gm @ f
        Dv = np.array([1.0, 1.0, lam])
        scale = np.linalg.norm(Dv * a0) + mu * N * np.abs(Dv[:, None] * Gm * Dv).max()
        tol = mu * N * (1e-12 + 3 * 1e-12 * scale / np.linalg.norm(Dv * sdd))
        err = np.abs(law.wrench(sdd, N, mu, lam) - f).max()
        worst = max(worst, err / tol)
        assert err <= tol, (err, tol)
    print(f"{shape}: largest error / bound = {worst:.3g}")


def test_load_ratio_without_capacity_is_infinite_for_any_wrench_and_zero_for_none():
    law = PatchLaw.rectangle(A, B)
    for f in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1e-3]):
        assert law.load_ratio(np.array(f), 0.0, MU, LAM_G) == math.inf
        assert law.load_ratio(np.array(f), 1.0, 0.0, LAM_G) == math.inf
    assert law.load_ratio(np.zeros(3), 0.0, MU, LAM_G) == 0.0


def test_the_incipient_row_of_a_zero_wrench_is_refused_by_name():
    with pytest.raises(ParameterError, match="incipient-slip row needs a non-zero stationary"):
        PatchLaw.rectangle(A, B).incipient(np.zeros(3), MU, LAM_G)


@pytest.mark.parametrize("k", [2.0, 3.0, 8.0])
def test_building_a_disc_patch_warns_nothing(k):
    """The disc's pressure weights divide 0 by 0 at the centre and replace it by the limit:
    no RuntimeWarning reaches the user."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        law = PatchLaw.disc(k)
        law.wrench(np.array([0.1, 0.0, 3.0]), 1.0, MU, 0.003)
