"""Errors of the replay package. Both derive from :class:`softslip.errors.SoftslipError`."""

from __future__ import annotations

from softslip.errors import SoftslipError


class ReplayError(SoftslipError):
    """A run folder cannot be replayed.

    The folder, a file, or an array is missing, a file is corrupt, or its content breaks the
    run-folder contract (see ``docs/replay.md``). The message names the folder or file and what is
    wrong with it.
    """


class ServerError(SoftslipError):
    """The private meshcat server could not be started or stopped working."""
