"""softslip's per-user cache folder (what a later process may reuse, never a result).

``$SOFTSLIP_CACHE_DIR`` if set (``off`` disables every cache), else ``$XDG_CACHE_HOME/softslip``
or ``~/.cache/softslip``. Entries are written atomically (a temporary file, then a rename), and a
missing, unreadable or corrupt entry is recomputed, never trusted.
"""

from __future__ import annotations

import os
import tempfile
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


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary sibling and a rename (errors propagate)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
