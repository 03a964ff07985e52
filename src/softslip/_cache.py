"""softslip's per-user cache folder (what a later process may reuse, never a result).

``$SOFTSLIP_CACHE_DIR`` if set (``off`` disables every cache), else ``$XDG_CACHE_HOME/softslip``
or ``~/.cache/softslip``. Entries are written atomically (softslip.results.atomic_write_bytes), and a
missing, unreadable or corrupt entry is recomputed, never trusted.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path


def cache_dir() -> Path | None:
    """The cache folder, or None when ``SOFTSLIP_CACHE_DIR=off``."""
    root = os.environ.get("SOFTSLIP_CACHE_DIR")
    if root == "off":
        return None
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "softslip")
    return Path(root)


def build_once(path: Path, what: str, build: Callable[[], None]) -> None:
    """Run ``build``, which must write ``path`` atomically, unless ``path`` exists: once per
    cache, whatever the number of processes. A lock file beside ``path`` serialises them (a
    study's workers starting together): a second process waits, then finds the file.
    ``what`` ("the native Pinocchio pass (... about a minute)") is said on a terminal."""
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.parent / (path.name + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.is_file():
            return
        if sys.stderr.isatty():
            print(f"softslip: compiling {what}...", file=sys.stderr, flush=True)
        build()
