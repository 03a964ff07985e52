"""Modules imported on first use: what a command that does not simulate never loads."""

from __future__ import annotations

from types import ModuleType

_KERNELS: ModuleType | None = None


def kernels() -> ModuleType:
    """softslip._kernels (numba's compiled step arithmetic), imported on first use: building or
    inspecting a finger or a controller needs no numba."""
    global _KERNELS
    if _KERNELS is None:
        from . import _kernels as k

        _KERNELS = k
    return _KERNELS
