"""The friction-law interface of the contact layer (Table 1, Eq. 7).

A friction law turns the state of one planar contact into the Table-1 coefficients of Eq. 7,
``beta_1 X'' + [beta_21 I_3, beta_22] F = 0`` with ``F = [f_x, f_y, m_z, N]``. The system
assembly (softslip.system) writes these rows and never looks inside the law, so that another law
(e.g. a planar LuGre model with pre-sliding and stiction) plugs in without touching it.
"""

from __future__ import annotations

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
