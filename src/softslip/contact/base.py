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
    """A planar friction law on a limit surface of shape ``lam`` [m] (Eq. 3)."""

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
