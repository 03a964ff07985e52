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


_LAW_KERNELS: ModuleType | None = None


def law_kernels() -> ModuleType:
    """softslip._law_kernels (the patch and LuGre laws' compiled arithmetic), imported on first
    use: building a law or a scenario needs no numba."""
    global _LAW_KERNELS
    if _LAW_KERNELS is None:
        from . import _law_kernels as k

        _LAW_KERNELS = k
    return _LAW_KERNELS
