"""One planar contact: friction coefficient, limit-surface shape rule and current state.

The same class serves both interfaces of the paper: tip/object (a disc whose lambda_c follows
N through r, Eq. 13) and object/ground (a rectangle with a fixed lambda_g, or a friction field
mu(x, y) such as Eq. 28's rough band).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ..errors import ParameterError
from .base import ContactState, FrictionLaw
from .ellipsoid import EllipsoidLaw


def _check(name: str, value: float, *, positive: bool) -> float:
    value = float(value)
    bad = not math.isfinite(value) or (value <= 0 if positive else value < 0)
    if bad:
        rng = "> 0" if positive else ">= 0"
        raise ParameterError(f"{name} must be a finite number {rng}, got {value!r}")
    return value


@dataclass(frozen=True)
class FrictionRegion:
    """A band y_min < y < y_max [m] of the ground with its own friction coefficient (Eq. 28)."""

    y_min: float
    y_max: float
    mu: float

    def __post_init__(self) -> None:
        _check("ground region mu", self.mu, positive=False)
        if not (
            math.isfinite(self.y_min) and math.isfinite(self.y_max) and self.y_min < self.y_max
        ):
            raise ParameterError(
                f"ground region needs finite y_min < y_max, got {self.y_min!r}, {self.y_max!r}"
            )


@dataclass
class Contact:
    """A planar contact with a limit surface (Eq. 1-7).

    Attributes:
        name: "tip" or "ground" (used in messages and records).
        mu: friction coefficient outside any region [-].
        law: the friction law (default: the ellipsoid of Eq. 1).
        lam: fixed lambda [m], or None when ``lam_of`` gives it from the state.
        lam_of: callable returning lambda [m] (e.g. lambda_c(r(d)) for the soft tip).
        regions: friction bands (Eq. 28), tested on the object's y.
        state: the current ContactState.
    """

    name: str
    mu: float
    law: FrictionLaw = field(default_factory=EllipsoidLaw)
    lam: float | None = None
    lam_of: Callable[..., float] | None = None
    regions: Sequence[FrictionRegion] = ()
    state: ContactState = ContactState.STATIONARY

    def __post_init__(self) -> None:
        self.mu = _check(f"{self.name} friction coefficient mu", self.mu, positive=False)
        if self.lam is not None:
            self.lam = _check(f"{self.name} limit-surface lambda [m]", self.lam, positive=True)
        elif self.lam_of is None:
            raise ParameterError(f"{self.name} contact needs lam or lam_of")
        self.regions = tuple(self.regions)

    def mu_at(self, y: float) -> float:
        """Friction coefficient at the object's position y [m] (Eq. 28)."""
        for region in self.regions:
            if region.y_min < y < region.y_max:
                return region.mu
        return self.mu
