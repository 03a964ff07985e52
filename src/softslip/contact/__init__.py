"""The planar limit-surface contact layer (Eq. 1-7, Table 1)."""

from .base import ContactState, FrictionLaw, Table1Row
from .contact import Contact, FrictionRegion
from .ellipsoid import EllipsoidLaw
from .lugre import LuGreLaw
from .registry import make_law

__all__ = ["Contact", "ContactState", "EllipsoidLaw", "FrictionLaw", "FrictionRegion", "LuGreLaw", "Table1Row", "make_law"]
