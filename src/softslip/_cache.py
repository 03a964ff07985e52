"""softslip's per-user cache folder (what a later process may reuse, never a result).

``$SOFTSLIP_CACHE_DIR`` if set (``off`` disables every cache), else ``$XDG_CACHE_HOME/softslip``
or ``~/.cache/softslip``. Entries are written atomically (softslip.results.atomic_write_bytes), and a
missing, unreadable or corrupt entry is recomputed, never trusted.
"""

from __future__ import annotations

import os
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
