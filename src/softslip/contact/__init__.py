"""The planar limit-surface contact layer (Eq. 1-7, Table 1)."""

from .base import ContactState, FrictionLaw, Table1Row
from .contact import Contact, FrictionRegion
from .ellipsoid import EllipsoidLaw
from .lugre import LuGreLaw
from .patch import PatchLaw, PatchSpec
from .registry import law_names, make_law, register_law

__all__ = [
    "Contact",
    "ContactState",
    "EllipsoidLaw",
    "FrictionLaw",
    "FrictionRegion",
    "LuGreLaw",
    "PatchLaw",
    "PatchSpec",
    "Table1Row",
    "law_names",
    "make_law",
    "register_law",
]
