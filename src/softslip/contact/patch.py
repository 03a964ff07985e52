"""The exact limit surface of a pressure patch (the ``patch`` law).

A planar patch with pressure p(x) (total N) sliding with twist s = (v_x, v_y, omega) feels the
Coulomb wrench

    f = -mu int p(x) v(x) / |v(x)| dA,   m_z = int x x df,   v(x) = (v_x - omega y, v_y + omega x),

about the patch centre (Goyal, Ruina and Papadopoulos, "Planar sliding with dry friction",
Wear 143, 1991). Its image over all twists is the exact limit surface of the patch: convex,
with the support function h(s) = mu int p |v| dA (the dissipation power per unit N) and the
maximum-dissipation (normality) rule f(s) = -grad h(s). The ellipsoid of Eq. 1 approximates it;
both have the same pure-translation force mu N and, with lambda from Eq. 13 (the pressure-weighted
mean distance from the centre), the same pure-spin moment mu N lambda (tests/test_patch_law.py).

Two patches (docs/friction-laws.md):

* ``rectangle``: the object's footprint a x b under uniform pressure (the ground). With the
  instantaneous rotation centre (ICR) P = (-v_y, v_x) / omega, v(x)/|v(x)| is the unit vector
  perpendicular to x - P, and the integral over the rectangle splits into the four signed
  triangles (P, corner_i, corner_i+1). On each triangle the integral is elementary (closed form
  in sqrt and asinh, :func:`_fan_moments`), wherever P lies (inside, on an edge, outside): no
  quadrature error and no trouble with the singular direction field at P. When P is far from the
  patch (|P| > ``far`` times the half-diagonal, a nearly pure translation, where the fan's terms
  cancel), a tensor Gauss-Legendre rule (``n_far`` x ``n_far`` nodes) over the rectangle is used;
  the integrand is analytic there and the rule converges geometrically (measured in
  docs/friction-laws.md).
* ``disc``: the soft tip's disc of radius r(N) with the pressure of Eq. 13,
  p(rho) = C (1 - (rho/r)^k)^(1/k) (k = 2: Hertz; k -> infinity: uniform), whose mean distance
  from the centre is lambda_c = (3/4) Gamma(3/k)^2 / (Gamma(2/k) Gamma(4/k)) r. The ring
  integrals around the centre are complete elliptic integrals (with m = 4 rho c / (rho + c)^2,
  c = |P|): int |x - P| dphi = 4 (rho + c) E(m) and int (x - P) . P_hat / |x - P| dphi =
  2 ((rho - c) K(m) - (rho + c) E(m)) / c, so only the radial integral is numerical: split at
  rho = c (the ring through the ICR, where K has its log singularity), with a quadratic grading
  towards rho = c and a Gauss-Jacobi weight (1 - rho)^(1/k) at the rim (``n_radial`` nodes per
  piece). Far ICR: a polar product rule over the disc.

The patch shape is stored in normalised coordinates in which its own lambda (Eq. 13) is 1; the
law scales it by the ``lam`` the system passes (lambda_c(r(d)) at the tip, lambda_g at the ground),
so the tip's patch follows N through r(N) with nothing recomputed but a scale, and lam keeps its
meaning for every law. The rectangle is fixed to the object: :meth:`PatchLaw.at_pose` turns it with
the object's yaw (the disc is round and ignores it).

Table 1 (softslip.system) asks three things of a law; the patch law answers them exactly:

* slippage: the wrench above (beta_22 = -f / N);
* the stationary test: the load ratio B = g(f / N)^2 (squared, as the ellipsoid's B of Table 1 is),
  with g the gauge of the limit surface, g(w) = max_s (w . s) / h(s) = 1 / min {h(s) : w . s = 1}:
  a smooth convex minimisation over a plane, solved by Newton's method in scaled coordinates
  (v_x, v_y, lambda omega) from the ellipsoid's normal (the Hessian of h by central differences
  of the closed-form gradient; converged to 1e-12 of |grad|). g < 1: strictly inside (stuck);
* incipient slip: along f_bar on the surface, f = mu N f_bar / g(f_bar) (Table 1, column 3); with
  the maximum-dissipation rule (:meth:`PatchLaw.max_dissipation_wrench`) the wrench f whose
  sliding acceleration s'' = a0 + G f has exactly f as its patch wrench, f = -mu N grad h(s''),
  solved by Newton's method on s'' from the ellipsoid's answer.

The nodes are precomputed at construction. The law's calls run compiled (softslip._law_kernels:
the wrench U(s) and h(s), the gauge's Newton solve with its warm start, the Table-1 numbers of a
hypothesis); the shapes' vectorised numpy code (:meth:`_Shape.wrench`, :meth:`_Shape.fan`) stays
as the reference they are tested against, and the maximum-dissipation Newton solve stays numpy
around the compiled wrench.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _lazy
from ..errors import ParameterError
from ..limit_surface import lambda_c_ratio, lambda_g
from .base import FrictionLaw, Table1Row

# scipy.special is imported where used: it costs about 0.35 s of a process's start-up, and
# only the patch law (not the default ellipsoid) needs it
_ZERO3 = np.zeros(3)
# the kernels' layout of a shape (softslip._law_kernels PRM_*, WARM_SIZE; a test checks them)
_PRM_KIND, _PRM_FAR2, _PRM_NF, _PRM_NR, _PRM_AREA, _PRM_R, _PRM_C, _PRM_K, _PRM_A = range(9)
_PRM_CORNERS, _PRM_SIZE, _WARM_SIZE = 9, 17, 14


def _f64(a) -> np.ndarray:
    """a as a C-contiguous float64 array (one compiled specialisation of each kernel)."""
    return np.ascontiguousarray(a, dtype=np.float64)


def _gauss01(n: int, alpha: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on [0, 1] for int_0^1 v^alpha f(v) dv (Gauss-Jacobi; alpha = 0: Legendre)."""
    from scipy.special import roots_jacobi, roots_legendre

    if alpha == 0.0:
        x, w = roots_legendre(n)
        return 0.5 * (x + 1.0), 0.5 * w
    x, w = roots_jacobi(n, 0.0, alpha)  # weight (1 + x)^alpha on [-1, 1]
    return 0.5 * (x + 1.0), w / 2.0 ** (alpha + 1.0)


# --------------------------------------------------------------------------- shapes
class _Shape:
    """A centrally symmetric patch in normalised coordinates (its lambda = 1), total load 1."""

    round: bool = False
    radius: float  # bounding radius
    far: float
    xf: np.ndarray  # far-field nodes and weights (sum of weights = 1)
    yf: np.ndarray
    wf: np.ndarray

    def fan(self, P: np.ndarray) -> tuple[np.ndarray, float]:
        """(int p e dA, int p |x - P| dA) with e = (x - P) / |x - P|, for an ICR P near the patch."""
        raise NotImplementedError

    def _prm(self, kind: int) -> np.ndarray:
        prm = np.zeros(_PRM_SIZE)
        prm[_PRM_KIND] = kind
        prm[_PRM_FAR2] = (self.far * self.radius) ** 2
        prm[_PRM_NF] = self.xf.size
        return prm

    def _set_kernel_data(self, prm: np.ndarray, nodes: tuple[np.ndarray, ...]) -> None:
        """What the compiled kernels take (softslip._law_kernels): the shape's constants, its
        nodes and weights in one array, and the gauge's warm start (body frame)."""
        self.prm = prm
        self.nodes = np.ascontiguousarray(np.concatenate(nodes), dtype=np.float64)
        self.warm = np.zeros(_WARM_SIZE)

    def wrench(self, vx: float, vy: float, w: float) -> tuple[np.ndarray, float]:
        """(U, h): the limit-surface point with outward normal s = (vx, vy, w) and h(s) = U . s.

        Per unit mu N, in normalised units (w is lambda omega, U[2] is m_z / (mu N lambda)); the
        friction wrench of the sliding twist s is -U.
        """
        if w == 0.0:
            speed = math.hypot(vx, vy)
            return np.array([vx / speed, vy / speed, 0.0]), speed  # centrally symmetric: m = 0
        Px, Py = -vy / w, vx / w
        if Px * Px + Py * Py > (self.far * self.radius) ** 2:
            ux = vx - w * self.yf
            uy = vy + w * self.xf
            sp = np.hypot(ux, uy)
            dx, dy = ux / sp, uy / sp
            wf = self.wf
            U = np.array([wf @ dx, wf @ dy, wf @ (self.xf * dy - self.yf * dx)])
            return U, float(wf @ sp)
        Ie, Irho = self.fan(np.array([Px, Py]))
        sgn = 1.0 if w > 0.0 else -1.0
        # v / |v| = sign(omega) z x e; U = int p [z x e; x x (z x e)] sign(omega)
        U = sgn * np.array([-Ie[1], Ie[0], Px * Ie[0] + Py * Ie[1] + Irho])
        return U, abs(w) * Irho


class _Rectangle(_Shape):
    """Uniform pressure on an a x b rectangle, scaled to lambda = 1 (closed-form fan)."""

    def __init__(self, a: float, b: float, far: float = 4.0, n_far: int = 16) -> None:
        s = 1.0 / lambda_g(a, b)
        self.p, self.q = 0.5 * a * s, 0.5 * b * s
        self.radius = math.hypot(self.p, self.q)
        self.far = far
        self.area = 4.0 * self.p * self.q
        p, q = self.p, self.q
        self.corners = ((p, -q), (p, q), (-p, q), (-p, -q))  # counter-clockwise
        from scipy.special import roots_legendre

        x, w = roots_legendre(n_far)
        X, Y = np.meshgrid(p * x, q * x, indexing="ij")
        self.xf, self.yf = X.ravel(), Y.ravel()
        self.wf = np.outer(w, w).ravel() / 4.0
        prm = self._prm(0)
        prm[_PRM_AREA] = self.area
        prm[_PRM_CORNERS : _PRM_CORNERS + 8] = np.array(self.corners).ravel()
        self._set_kernel_data(prm, (self.xf, self.yf, self.wf))

    def fan(self, P: np.ndarray) -> tuple[np.ndarray, float]:
        return _fan_moments(self.corners, P, self.area)


def _fan_moments(corners: np.ndarray, P: np.ndarray, area: float) -> tuple[np.ndarray, float]:
    """int e dA / area and int |x - P| dA / area over a convex polygon (CCW corners), exactly.

    Sum over the signed triangles (P, A, B) of each edge A -> B: with t the edge's unit tangent,
    n its outward normal, h = (A - P) . n (signed), and s the coordinate along the edge from
    the foot of P, x - P = h n + s t, and in polar coordinates about P (dphi = h ds / (s^2+h^2))
    int e dA = (h/2) [n h asinh(s/|h|) + t sqrt(s^2 + h^2)],
    int |x - P| dA = (h/6) [s sqrt(s^2 + h^2) + h^2 asinh(s/|h|)], both between s_A and s_B.
    (A few scalar operations per edge: plain Python is faster than numpy for four edges.)
    """
    px, py = float(P[0]), float(P[1])
    ex = ey = ir = 0.0
    n = len(corners)
    for i in range(n):
        ax, ay = corners[i]
        bx, by = corners[(i + 1) % n]
        L = math.hypot(bx - ax, by - ay)
        tx, ty = (bx - ax) / L, (by - ay) / L
        nx, ny = ty, -tx
        apx, apy = ax - px, ay - py
        h = apx * nx + apy * ny
        sA = apx * tx + apy * ty
        sB = sA + L
        RA, RB = math.hypot(sA, h), math.hypot(sB, h)
        ct = 0.5 * h * (RB - RA)
        ex += ct * tx
        ey += ct * ty
        ah = abs(h)
        if ah > 1e-300:  # else P is on the edge's line: a degenerate triangle
            das = math.asinh(sB / ah) - math.asinh(sA / ah)
            cn = 0.5 * h * h * das
            ex += cn * nx
            ey += cn * ny
            ir += h / 6.0 * (sB * RB - sA * RA + h * h * das)
    return np.array([ex / area, ey / area]), ir / area


class _Disc(_Shape):
    """The tip's disc with p ~ (1 - (rho/r)^k)^(1/k) (Eq. 13), scaled to lambda = 1."""

    round = True

    def __init__(self, k: float, n_radial: int = 48, far: float = 4.0, n_far: int = 24) -> None:
        self.k = float(k)
        self.r = 1.0 / lambda_c_ratio(k)  # disc radius in units of lambda
        self.radius = self.r
        self.far = far
        a = 1.0 / self.k
        # normalisation: int_0^1 (1 - rho^k)^(1/k) 2 pi rho drho = (2 pi / k) B(2/k, 1 + 1/k)
        from scipy.special import beta as _beta

        self.C = 1.0 / (2.0 * math.pi / self.k * _beta(2.0 / self.k, 1.0 + a))  # p on the unit disc
        self.vA, self.wA = _gauss01(n_radial)  # [0, c]: rho = c v (2 - v)
        self.vB, self.wB = _gauss01(n_radial, a)  # [c, 1]: 1 - rho = (1 - c) v (2 - v), weight v^a
        self.uC, self.wC = _gauss01(n_radial, a)  # [0, 1] for c >= 1: 1 - rho = u, weight u^a
        # far field: rho = 1 - u (Gauss-Jacobi), trapezoid in phi
        u, wu = _gauss01(n_far, a)
        rho = 1.0 - u
        phi = (np.arange(2 * n_far) + 0.5) * (math.pi / n_far)
        R, PH = np.meshgrid(rho, phi, indexing="ij")
        W = np.outer(wu * self._q(u) * rho, np.full(phi.size, math.pi / n_far))
        self.xf = (self.r * R * np.cos(PH)).ravel()
        self.yf = (self.r * R * np.sin(PH)).ravel()
        self.wf = (self.C * W).ravel()
        prm = self._prm(1)
        prm[_PRM_NR] = n_radial
        prm[_PRM_R], prm[_PRM_C], prm[_PRM_K], prm[_PRM_A] = self.r, self.C, self.k, a
        self._set_kernel_data(prm, (self.xf, self.yf, self.wf, self.vA, self.wA, self.vB,
                                    self.wB, self.uC, self.wC))

    def _q(self, u: np.ndarray) -> np.ndarray:
        """((1 - rho^k) / (1 - rho))^(1/k) at rho = 1 - u (smooth; k at the rim)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            val = -np.expm1(self.k * np.log1p(-u)) / u
        return np.where(u > 0.0, val, self.k) ** (1.0 / self.k)

    def fan(self, P: np.ndarray) -> tuple[np.ndarray, float]:
        cR = math.hypot(P[0], P[1])
        c = cR / self.r  # ICR distance in units of the disc radius
        C, a = self.C, 1.0 / self.k
        if 1e-12 <= c < 1.0:
            rA = c * self.vA * (2.0 - self.vA)
            wA = self.wA * 2.0 * c * (1.0 - self.vA) * C * (1.0 - rA**self.k) ** a
            uB = (1.0 - c) * self.vB * (2.0 - self.vB)
            rB = 1.0 - uB
            # (1 - rho)^a = (1 - c)^a v^a (2 - v)^a: v^a is the Gauss-Jacobi weight
            wB = (self.wB * 2.0 * (1.0 - c) * (1.0 - self.vB) * C
                  * ((1.0 - c) * (2.0 - self.vB)) ** a * self._q(uB))
            rho = np.concatenate([rA, rB])
            wts = np.concatenate([wA, wB])
        else:
            rho = 1.0 - self.uC
            wts = self.wC * C * self._q(self.uC)
        s = rho + c
        m = np.minimum(4.0 * rho * c / (s * s), 1.0)
        from scipy.special import ellipe, ellipkm1

        Em = ellipe(m)
        Irho = float(wts @ (rho * 4.0 * s * Em)) * self.r  # int p |x - P| dA (radius-1 disc) x r
        if c < 1e-12:
            return np.zeros(2), Irho
        dr = rho - c
        # K from 1 - m = ((rho - c) / (rho + c))^2, exact near the ring through the ICR
        with np.errstate(invalid="ignore"):  # dr = 0: K = inf, and (rho - c) K -> 0
            Km = ellipkm1((dr / s) ** 2)
            ring_e = 2.0 * (np.where(dr == 0.0, 0.0, dr * Km) - s * Em) / c
        Ie_par = float(wts @ (rho * ring_e))
        return Ie_par * np.asarray(P) / cR, Irho


# --------------------------------------------------------------------------- the law
@dataclass(frozen=True)
class PatchSpec:
    """What a patch law integrates over (scenario sub-tables ``[tip.patch]``, ``[ground.patch]``).

    Attributes:
        shape: "rectangle" (uniform pressure on a x b) or "disc" (Eq. 13's profile, exponent k).
        a, b: rectangle sides [m] (the footprint; only the aspect ratio matters, lam sets the size).
        k: pressure-profile exponent of the disc [-].
        n_radial: Gauss nodes per radial piece of the disc's near-field rule.
        n_far: far-field nodes per direction (rectangle: n_far^2 Gauss-Legendre; disc: n_far
            radial x 2 n_far angular).
        far: the ICR counts as far beyond ``far`` times the patch's bounding radius.
    """

    shape: str
    a: float = 0.2
    b: float = 0.15
    k: float = 3.0
    n_radial: int = 48
    n_far: int = 16
    far: float = 4.0

    def __post_init__(self) -> None:
        if self.shape not in ("rectangle", "disc"):
            raise ParameterError(f"patch shape must be 'rectangle' or 'disc', got {self.shape!r}")
        for name in ("a", "b", "k", "far"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(f"patch {name} must be a finite number > 0, got {v!r}")
        if self.far <= 1.0:
            raise ParameterError(f"patch far must be > 1 (a multiple of the radius), got {self.far!r}")
        for name in ("n_radial", "n_far"):
            v = getattr(self, name)
            if not (isinstance(v, int) and not isinstance(v, bool) and 2 <= v <= 2000):
                raise ParameterError(f"patch {name} must be a whole number in [2, 2000], got {v!r}")

    def build(self) -> _Shape:
        if self.shape == "rectangle":
            return _Rectangle(self.a, self.b, far=self.far, n_far=self.n_far)
        return _Disc(self.k, n_radial=self.n_radial, far=self.far, n_far=self.n_far)


class PatchLaw(FrictionLaw):
    """The exact Coulomb limit surface of a pressure patch (module docstring).

    Args:
        spec: the patch (:class:`PatchSpec`), or build one with :meth:`rectangle` / :meth:`disc`.
        theta: yaw of the patch [rad] (the object's, see :meth:`at_pose`).
    """

    def __init__(self, spec: PatchSpec, theta: float = 0.0, _shape: _Shape | None = None) -> None:
        self.spec = spec
        self.shape = _shape if _shape is not None else spec.build()
        self.theta = float(theta)
        self._c, self._s = math.cos(self.theta), math.sin(self.theta)

    @classmethod
    def rectangle(cls, a: float, b: float, **options) -> PatchLaw:
        """Uniform pressure over an a x b [m] footprint (the ground)."""
        return cls(PatchSpec("rectangle", a=a, b=b, **options))

    @classmethod
    def disc(cls, k: float = 3.0, **options) -> PatchLaw:
        """The soft tip's disc with Eq. 13's pressure exponent k (radius from lam)."""
        return cls(PatchSpec("disc", k=k, **options))

    def __repr__(self) -> str:
        return f"PatchLaw({self.spec!r}, theta={self.theta!r})"

    def __reduce__(self):  # the warm start is not pickled: a copy starts cold
        return (PatchLaw, (self.spec, self.theta))

    def at_pose(self, q: np.ndarray) -> PatchLaw:
        if self.shape.round:
            return self
        theta = float(q[2])
        if theta == self.theta:
            return self
        return PatchLaw(self.spec, theta, self.shape)

    # --- frames and scaling ------------------------------------------------------------
    def _U(self, y: np.ndarray) -> tuple[np.ndarray, float]:
        """(U, h) for a scaled twist y = (v_x, v_y, lam omega) in the world frame (compiled:
        softslip._law_kernels.patch_U)."""
        U = np.empty(3)
        sh = self.shape
        h = _lazy.law_kernels().patch_U(
            sh.prm, sh.nodes, self._c, self._s, float(y[0]), float(y[1]), float(y[2]), U
        )
        return U, h

    def _U_reference(self, y: np.ndarray) -> tuple[np.ndarray, float]:
        """:meth:`_U` by the numpy code of the shape (:meth:`_Shape.wrench`): the tests' reference."""
        if self.theta == 0.0:
            return self.shape.wrench(float(y[0]), float(y[1]), float(y[2]))
        c, s = self._c, self._s
        vx, vy = c * y[0] + s * y[1], -s * y[0] + c * y[1]
        U, h = self.shape.wrench(vx, vy, float(y[2]))
        return np.array([c * U[0] - s * U[1], s * U[0] + c * U[1], U[2]]), h

    def _dU(self, y: np.ndarray) -> np.ndarray:
        """dU/dy (3 x 3) by central differences (step 1e-6 |y|)."""
        eps = 1e-6 * float(np.linalg.norm(y))
        J = np.empty((3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = eps
            J[:, j] = (self._U(y + e)[0] - self._U(y - e)[0]) / (2.0 * eps)
        return J

    def unit_wrench(self, s_dot: np.ndarray, lam: float) -> np.ndarray:
        """Friction wrench per unit mu N of the sliding twist s_dot: [f_x, f_y, m_z / 1] [-, -, m].

        The friction wrench -U is the surface point with normal -y: -y is kept as the next
        gauge's warm start (softslip._law_kernels.patch_unit_wrench).
        """
        out = np.empty(3)
        sh = self.shape
        s = np.asarray(s_dot, dtype=np.float64)
        if not _lazy.law_kernels().patch_unit_wrench(
            sh.prm, sh.nodes, self._c, self._s, sh.warm, s, float(lam), out
        ):
            raise ParameterError("the slippage law needs a non-zero sliding twist (Eq. 5)")
        return out

    def gauge(self, w: np.ndarray) -> tuple[float, np.ndarray]:
        """(g, y): the gauge of a scaled wrench w (per mu N, m / lam) and the normal there.

        g = 1 / min {h(y) : w . y = 1} (module docstring): Newton's method on the plane with a
        backtracking line search on h (convex), from the law's last twist (its last slippage
        twist or gauge solution, rescaled onto the plane) or else the ellipsoid's normal
        w / |w|^2, to |grad| <= 1e-12 |U|. The Hessian dU/dy (central differences along the
        plane; U is homogeneous of degree 0, so dU/dy y = 0) is reused from the last solve
        while the gradient falls fast enough (by 4x per step), recomputed otherwise. Since h is
        stationary at the minimum, the start changes 1 / h only at rounding level. Compiled:
        softslip._law_kernels.patch_gauge.
        """
        y = np.empty(3)
        sh = self.shape
        g = _lazy.law_kernels().patch_gauge(
            sh.prm, sh.nodes, self._c, self._s, sh.warm, np.asarray(w, dtype=np.float64), y
        )
        return g, y

    def table1_numbers(self, out, mode, ref, s, mu, lam, z=None) -> bool:
        """Table 1's numbers of a hypothesis, compiled (softslip._law_kernels.patch_row); False
        where :meth:`slippage` / :meth:`incipient` must report (a zero twist or wrench)."""
        sh = self.shape
        has_ref = ref is not None
        return _lazy.law_kernels().patch_row(
            sh.prm, sh.nodes, self._c, self._s, sh.warm, int(mode),
            _f64(ref if has_ref else s), has_ref, _f64(s), float(mu), float(lam), out,
        )

    # --- Table 1 -------------------------------------------------------------------------
    def slippage(self, s_dot: np.ndarray, mu: float, lam: float) -> Table1Row:
        return Table1Row(0.0, 1.0, -mu * self.unit_wrench(s_dot, lam))

    def stationary(self) -> Table1Row:
        return Table1Row(1.0, 0.0, _ZERO3)

    def incipient(self, f_bar: np.ndarray, mu: float, lam: float) -> Table1Row:
        f_bar = np.asarray(f_bar, dtype=float)
        w = np.array([f_bar[0], f_bar[1], f_bar[2] / lam])
        if not (w[0] or w[1] or w[2]):
            raise ParameterError("the incipient-slip row needs a non-zero stationary wrench")
        if mu == 0.0:
            return Table1Row(0.0, 1.0, _ZERO3.copy())
        g = self.gauge(w)[0]
        return Table1Row(0.0, 1.0, (-mu / g) * f_bar)

    def load_ratio(self, f: np.ndarray, N: float, mu: float, lam: float) -> float:
        cap = mu * N
        if cap <= 0.0:
            return math.inf if (f[0] or f[1] or f[2]) else 0.0
        g = self.gauge(np.array([f[0], f[1], f[2] / lam]) / cap)[0]
        return g * g

    def wrench(self, s_dot: np.ndarray, N: float, mu: float, lam: float) -> np.ndarray:
        return (mu * N) * self.unit_wrench(s_dot, lam)

    def max_dissipation_wrench(self, a0, G, mu, N, lam):
        """The wrench f on the patch's limit surface with f = -mu N grad h(a0 + G f).

        Newton's method on the scaled slip acceleration y = D s'' (D = diag(1, 1, lam)),
        ``y - D a0 + mu N D G D U(y) = 0``, from the ellipsoid's answer, with a backtracking line
        search on the residual. When the wrench that holds the contact, -G^-1 a0, is on the
        surface already (B <= 1 + 1e-8: a located stick-to-slip event, s'' = 0 to rounding) it
        is the answer. None if Newton fails (the system keeps the stationary wrench's direction).
        """
        mu_N = mu * N
        if not mu_N > 0.0:
            return None
        D = np.array([1.0, 1.0, lam])
        a = D * np.asarray(a0, dtype=float)
        # f = mu N (U_x, U_y, lam U_m) with sign -: f = -mu N diag(1, 1, lam) U(y)
        # s'' = a0 + G f  ->  y = D s'' = a - mu N D G D U(y)
        Gs = mu_N * (D[:, None] * np.asarray(G, dtype=float) * D[None, :])

        def phi(y):
            U = self._U(y)[0]
            return y - a + Gs @ U, U

        # the wrench that holds the contact (s'' = 0) on the surface already: a located
        # stick-to-slip event; the slip acceleration is 0 to rounding and the answer is it
        try:
            f_hold = -np.linalg.solve(np.asarray(G, dtype=float), np.asarray(a0, dtype=float))
        except np.linalg.LinAlgError:
            f_hold = None
        if f_hold is not None and np.any(f_hold):
            B = self.load_ratio(f_hold, N, mu, lam)
            if B <= 1.0 + 1e-8:
                return f_hold / math.sqrt(B)
        f_e = FrictionLaw.max_dissipation_wrench(self, a0, G, mu, N, lam)
        y = a.copy() if f_e is None else D * (np.asarray(a0) + np.asarray(G) @ f_e)
        if not np.any(y):
            return None
        F, U = phi(y)
        scale = float(np.linalg.norm(a)) + float(np.abs(Gs).max())
        for _ in range(50):
            nF = float(np.linalg.norm(F))
            if nF <= 1e-12 * scale:
                return -mu_N * D * U
            J = np.eye(3) + Gs @ self._dU(y)
            try:
                step = -np.linalg.solve(J, F)
            except np.linalg.LinAlgError:
                return None
            t = 1.0
            for _ in range(30):
                yn = y + t * step
                if np.any(yn):
                    Fn, Un = phi(yn)
                    if float(np.linalg.norm(Fn)) < (1.0 - 1e-4 * t) * nF:
                        break
                t *= 0.5
            else:
                return None
            y, F, U = yn, Fn, Un
        return None
