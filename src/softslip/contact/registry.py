"""Friction laws by name: the factory that scenarios and slide_and_spin build a law with.

``make_law(name, params, where, **context)`` builds the law of one contact from its scenario
sub-table (``[tip.patch]``, ``[ground.patch]``, ...). ``where`` is "tip" or "ground"; ``context``
carries what the law may need from the rest of the scenario:

* ``footprint = (a, b)`` [m]: the object's footprint (ground);
* ``k``: the tip's pressure-profile exponent of Eq. 13 (tip);
* ``mu``: the contact's Coulomb coefficient mu_c (the LuGre law's ``mu_s`` is absolute).

A law module registers itself with one line, ``register_law("name", factory)``; a factory has the
signature ``factory(params: dict, where: str, **context) -> FrictionLaw`` and ignores context keys
it does not use. Built in: "ellipsoid" (Eq. 1, the default), "patch" (softslip.contact.patch) and
"lugre" (softslip.contact.lugre).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..errors import ParameterError
from .base import FrictionLaw
from .ellipsoid import EllipsoidLaw

LawFactory = Callable[..., FrictionLaw]
_LAWS: dict[str, LawFactory] = {}
WHERE = ("tip", "ground")


def register_law(name: str, factory: LawFactory) -> None:
    """Make ``make_law(name, ...)`` build a law with ``factory(params, where, **context)``."""
    _LAWS[name] = factory


def law_names() -> list[str]:
    """Names of the registered friction laws."""
    return sorted(_LAWS)


def make_law(
    name: str, params: Mapping[str, Any] | None = None, where: str = "ground", **context: Any
) -> FrictionLaw:
    """The friction law ``name`` for the contact ``where`` ("tip" or "ground").

    Raises:
        ParameterError: unknown law or contact, or a bad parameter (the message names it).
    """
    if where not in WHERE:
        raise ParameterError(f"friction law contact must be one of {WHERE}, got {where!r}")
    factory = _LAWS.get(name)
    if factory is None:
        raise ParameterError(
            f"[{where}] law = {name!r} is not a friction law; known: {', '.join(law_names())}"
        )
    return factory(dict(params or {}), where, **context)


def _ellipsoid(params: dict, where: str, **_context: Any) -> FrictionLaw:
    if params:
        raise ParameterError(f"[{where}] law = 'ellipsoid' takes no parameters, got {sorted(params)}")
    return EllipsoidLaw()


#: [tip.patch] / [ground.patch] keys: name -> (default, description)
PATCH_KEYS = {
    "n_radial": (48, "Gauss nodes per radial piece of the disc's rule (tip)"),
    "n_far": (16, "far-field Gauss nodes per direction"),
    "far": (4.0, "the ICR is far beyond this many patch radii (then the far-field rule is used)"),
}


def _patch(params: dict, where: str, **context: Any) -> FrictionLaw:
    from .patch import PatchLaw, PatchSpec

    unknown = sorted(set(params) - set(PATCH_KEYS))
    if unknown:
        raise ParameterError(
            f"[{where}.patch] unknown key(s) {unknown}; valid keys: {sorted(PATCH_KEYS)}"
        )
    options = {k: params.get(k, d) for k, (d, _) in PATCH_KEYS.items()}
    try:
        if where == "ground":
            footprint = context.get("footprint")
            if footprint is None:
                raise ParameterError("[ground] law = 'patch' needs the object's footprint (a, b)")
            spec = PatchSpec("rectangle", a=float(footprint[0]), b=float(footprint[1]), **options)
        else:
            spec = PatchSpec("disc", k=float(context.get("k", 3.0)), **options)
    except ParameterError as exc:
        raise ParameterError(f"[{where}.patch] {exc}") from exc
    return PatchLaw(spec)


def _lugre(params: dict, where: str, **context: Any) -> FrictionLaw:
    """[*.lugre] keys: sigma0, sigma1, sigma2, mu_s (absolute; None: = mu), v_s, alpha, ..."""
    from .lugre import LuGreLaw

    mu = context.get("mu")
    p = dict(params)
    mu_s = p.pop("mu_s", None)
    ratio = 1.0
    try:
        if mu_s is not None and mu is not None:
            if mu == 0.0:
                if mu_s != 0.0:
                    raise ParameterError(
                        f"mu_s = {mu_s!r} needs mu > 0 (mu_s / mu is the Stribeck ratio)"
                    )
            elif mu_s < mu:
                raise ParameterError(
                    f"mu_s = {mu_s!r} must be >= the Coulomb coefficient mu = {mu!r}"
                )
            else:
                ratio = mu_s / mu
        return LuGreLaw(mu_s_ratio=ratio, **p)
    except (ParameterError, TypeError) as exc:
        raise ParameterError(f"[{where}.lugre] {exc}") from exc


register_law("ellipsoid", _ellipsoid)
register_law("patch", _patch)
register_law("lugre", _lugre)
