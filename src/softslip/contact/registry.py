"""Friction laws by name: ``make_law(name, params, where)`` (LAWS_CONTRACT item 5).

``name`` is a scenario's ``[tip] law`` / ``[ground] law``; ``params`` the law's validated
sub-table (``[tip.lugre]`` ...) or None; ``where`` ("tip" or "ground") names the contact in
messages. Each law registers one builder in ``_BUILDERS``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..errors import ParameterError
from .base import FrictionLaw
from .ellipsoid import EllipsoidLaw
from .lugre import LuGreLaw


def _lugre(params: Mapping[str, Any] | None, mu: float | None) -> FrictionLaw:
    """[*.lugre] keys: sigma0, sigma1, sigma2, mu_s (absolute; None: = mu), v_s, alpha."""
    p = dict(params or {})
    mu_s = p.pop("mu_s", None)
    ratio = 1.0
    if mu_s is not None and mu is not None:
        if mu == 0.0:
            if mu_s != 0.0:
                raise ParameterError(f"mu_s = {mu_s!r} needs mu > 0 (mu_s / mu is the Stribeck ratio)")
        elif mu_s < mu:
            raise ParameterError(f"mu_s = {mu_s!r} must be >= the Coulomb coefficient mu = {mu!r}")
        else:
            ratio = mu_s / mu
    return LuGreLaw(mu_s_ratio=ratio, **p)


_BUILDERS: dict[str, Callable[[Mapping[str, Any] | None, float | None], FrictionLaw]] = {
    "ellipsoid": lambda params, mu: EllipsoidLaw(),
    "lugre": _lugre,  # s2-15l
}


def make_law(
    name: str, params: Mapping[str, Any] | None = None, where: str = "contact", mu: float | None = None
) -> FrictionLaw:
    """The friction law ``name`` built from its parameter table (mu: the contact's mu_c)."""
    try:
        builder = _BUILDERS[name]
    except KeyError:
        raise ParameterError(
            f"{where} law = {name!r} is unknown; valid: {sorted(_BUILDERS)}"
        ) from None
    try:
        return builder(params, mu)
    except (ParameterError, TypeError) as exc:
        raise ParameterError(f"{where} law {name!r}: {exc}") from exc
