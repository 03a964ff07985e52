"""Fingers: loading, validation, and the Pinocchio dynamics with the soft-tip DOF."""

from .finger import Finger, FingerTerms
from .loader import load_finger, resolve_source

__all__ = ["Finger", "FingerTerms", "load_finger", "resolve_source"]
