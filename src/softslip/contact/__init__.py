"""The planar limit-surface contact layer (Eq. 1-7, Table 1)."""

from .base import ContactState, FrictionLaw, Table1Row
from .contact import Contact, FrictionRegion
from .ellipsoid import EllipsoidLaw

__all__ = ["Contact", "ContactState", "EllipsoidLaw", "FrictionLaw", "FrictionRegion", "Table1Row"]
