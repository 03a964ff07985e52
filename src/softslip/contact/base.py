"""The friction-law interface of the contact layer (Table 1, Eq. 7).

A friction law turns the state of one planar contact into the Table-1 coefficients of Eq. 7,
``beta_1 X'' + [beta_21 I_3, beta_22] F = 0`` with ``F = [f_x, f_y, m_z, N]``. The system
assembly (softslip.system) writes these rows and never looks inside the law, so that another law
(e.g. a planar LuGre model with pre-sliding and stiction) plugs in without touching it.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from enum import IntEnum

import numpy as np


class ContactState(IntEnum):
    """The three states of a planar contact (Eq. 5, Table 1)."""

    STATIONARY = 0
    INCIPIENT = 1
    SLIPPAGE = 2


@dataclass(frozen=True)
class Table1Row:
    """Coefficients of one contact's rows in Eq. 7 / Eq. 26.

    Attributes:
        beta_1: 1 (stationary: the sliding acceleration is zero) or 0.
        beta_21: 0 (stationary) or 1 (the friction wrench is prescribed).
        beta_22: (3,) vector multiplying the normal force N.
    """

    beta_1: float
    beta_21: float
    beta_22: np.ndarray


class FrictionLaw(ABC):
    """A planar friction law on a limit surface of shape ``lam`` [m] (Eq. 3).

    Laws with internal state (LAWS_CONTRACT item 3; e.g. the planar LuGre law,
    softslip.contact.lugre) set ``n_states`` > 0 and ``hybrid = False`` and implement
    :meth:`rate`, :meth:`decay_rate`, :meth:`state_row` (and :meth:`initial_state`). Then:

    * the simulator appends the law's ``n_states`` states to its state vector (after the energy
      integrals: tip first, then ground) and integrates them with the rest, with ``rate`` as
      their derivative. ``decay_rate`` is the stiff linear part ``a`` of ``z' = r(z) ~ -a z``:
      the simulator treats it exactly (exponential time differencing, ETD-RK4 of Cox and
      Matthews, with ``a`` frozen at the step start; softslip.simulator);
    * the system writes the contact's rows from :meth:`state_row` (always a prescribed wrench,
      beta_1 = 0, beta_21 = 1, beta_22 from the state and the sliding twist) and never runs
      Table 1's stationary/incipient switching for it; no slip-to-stick events are located;
    * the records show :meth:`observed_state` of the contact.

    A hybrid law (the default, ``n_states = 0``) never has these methods called.

    Besides the five Table-1 methods a law may override (defaults in this class):

    * :meth:`at_pose`: the law as seen at the object's pose (a patch fixed to the object turns
      with it); default: the law itself.
    * :meth:`max_dissipation_wrench`: the incipient-slip wrench of the maximum-dissipation rule
      (softslip.system measures the contact's a0 and G, the law solves for f); default: the
      ellipsoid of Eq. 1.
    * :meth:`table1_numbers`: the Table-1 numbers of a hypothesis written straight into the
      assembly's row (a compiled fast path, e.g. the patch and LuGre laws'); default: none, the
      system then asks the Table-1 methods above.
    """

    #: internal states per contact (e.g. 3 bristle deflections for LuGre)
    n_states: int = 0
    #: True: Table-1 switching (stationary / incipient / slippage); False: prescribed wrench
    hybrid: bool = True

    def initial_state(self, s_dot: np.ndarray, mu: float, lam: float) -> np.ndarray:
        """The internal state at the start of a run, given the contact's sliding twist."""
        return np.zeros(self.n_states)

    def rate(self, z: np.ndarray, s_dot: np.ndarray, mu: float, lam: float) -> np.ndarray:
        """dz/dt of the internal state at sliding twist s_dot."""
        return np.zeros(self.n_states)

    def decay_rate(self, z: np.ndarray, s_dot: np.ndarray, mu: float, lam: float) -> float:
        """The stiff relaxation rate a >= 0 [1/s] of the internal state (exact in the integrator)."""
        return 0.0

    def state_row(self, z: np.ndarray, s_dot: np.ndarray, mu: float, lam: float) -> Table1Row:
        """The contact's Eq. 7 row from its internal state (non-hybrid laws only)."""
        raise NotImplementedError(f"{type(self).__name__} has no internal state (hybrid law)")

    def observed_state(self, s_dot: np.ndarray, lam: float, state: ContactState) -> ContactState:
        """The state written to the records (default: the Table-1 state itself)."""
        return state

    def spring_damper(self, N: float) -> tuple[float, float]:
        """The law's pre-sliding tangential stiffness k [N/m] and damping c [N s/m] at normal
        force N [N]: the simulator caps its trial steps so that explicit RK4 resolves the
        resulting modes (softslip.simulator, ``_law_step_limit``). (0, 0): no internal dynamics."""
        return 0.0, 0.0

    def table1_numbers(
        self, out: np.ndarray, mode: int, ref: np.ndarray | None, s: np.ndarray, mu: float,
        lam: float, z: np.ndarray | None = None,
    ) -> bool:
        """Write the numbers [beta_1, beta_21, beta_22 (3)] of Eq. 7 for the hypothesis ``mode``
        (ContactState) into ``out`` (5,) and return True; or return False, and the system takes
        the row from :meth:`stationary` / :meth:`incipient` / :meth:`slippage` (or
        :meth:`state_row`), which also report bad input. ``ref``: the incipient hypothesis'
        stationary wrench f_bar, or a slippage hypothesis' reference twist at the step start
        (the twist is continued through a reversal against it, softslip.system._continued), or
        None; ``s``: the contact's sliding twist; ``z``: the law's internal state or None.
        The numbers must equal the methods' (this is only a faster way to the same row).
        """
        return False

    def at_pose(self, q: np.ndarray) -> FrictionLaw:
        """The law for a contact patch fixed to an object at pose q = (x, y, theta) [m, m, rad].

        The system calls it for the ground contact (the object's footprint) before every use.
        Default: ``self`` (a law whose limit surface does not turn with the object).
        """
        return self

    def max_dissipation_wrench(
        self, a0: np.ndarray, G: np.ndarray, mu: float, N: float, lam: float
    ) -> np.ndarray | None:
        """Incipient-slip wrench f [N, N, N m] on the limit surface that opposes the slip
        acceleration it produces: ``s'' = a0 + G f`` and f is the law's wrench of the sliding
        twist s'' (maximum dissipation, Eq. 4's normality). None if there is no such f (the
        system then keeps the stationary wrench's direction, Table 1).

        a0 (3,) is the contact's sliding acceleration at zero friction wrench, G (3, 3) its
        mobility (softslip.system measures both). This default is the ellipsoid of Eq. 1,
        ``f^T W^-1 f = (mu N)^2`` with W = diag(1, 1, lambda^2): ``f(nu) = -(G + nu W^-1)^-1 a0``
        and nu solves ``f^T W^-1 f = (mu N)^2`` by bisection in log nu. (For a symmetric positive
        semi-definite G this is the projection of the stationary wrench onto the ellipsoid in the
        metric of G.)
        """
        mu_N = mu * N
        if not mu_N > 0.0:
            return None
        Winv = np.diag([1.0, 1.0, 1.0 / (lam * lam)])

        def f_of(nu):
            try:
                return -np.linalg.solve(G + nu * Winv, a0)
            except np.linalg.LinAlgError:
                return None

        def phi(nu):
            f = f_of(nu)
            return None if f is None else float(f @ Winv @ f) - mu_N * mu_N

        g_scale = max(float(np.abs(G).max()), float(np.abs(a0).max()) / mu_N, 1e-300)
        lo, hi = math.log(1e-12 * g_scale), math.log(1e12 * g_scale)
        p_hi = phi(math.exp(hi))
        if p_hi is None or p_hi > 0.0:
            return None
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            p = phi(math.exp(mid))
            if p is None:
                return None
            if p > 0.0:
                lo = mid
            else:
                hi = mid
            if hi - lo < 1e-12:
                break
        f = f_of(math.exp(hi))
        return None if f is None or not np.all(np.isfinite(f)) else f

    @abstractmethod
    def slippage(self, s_dot: np.ndarray, mu: float, lam: float) -> Table1Row:
        """Table 1, column 'slippage': the wrench opposing the sliding twist s_dot."""

    @abstractmethod
    def stationary(self) -> Table1Row:
        """Table 1, column '1st assumption: stationary'."""

    @abstractmethod
    def incipient(self, f_bar: np.ndarray, mu: float, lam: float) -> Table1Row:
        """Table 1, column '2nd assumption: incipient slip', along the stationary wrench f_bar."""

    @abstractmethod
    def load_ratio(self, f: np.ndarray, N: float, mu: float, lam: float) -> float:
        """B of Table 1: the wrench's size relative to the limit surface (< 1 inside)."""

    @abstractmethod
    def wrench(self, s_dot: np.ndarray, N: float, mu: float, lam: float) -> np.ndarray:
        """The friction wrench [f_x, f_y, m_z] of a sliding contact (Eq. 5)."""
