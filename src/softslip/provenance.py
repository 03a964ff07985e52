"""Reproducibility metadata of a run (summary.json ``provenance``).

What a reader needs to reproduce a run folder or to tell two folders apart:

* ``softslip``: the installed version, and ``git`` (commit, dirty flag) when softslip runs from a
  checkout of its repository (an editable install); ``null`` from a wheel;
* ``timestamp_utc`` (ISO 8601), ``platform`` (OS, machine), ``python`` (version, implementation,
  executable);
* ``dependencies``: the version of every installed distribution whose modules are imported in
  the process when the run is written - softslip's own requirements (pin, numpy,
  example-robot-data, ...) and whatever else they pulled in (eigenpy, coal, trimesh, ...). That is
  "every dependency that touched the run", measured rather than listed by hand. Always listed
  besides: the libraries of summary.json's ``versions`` (pin, numpy, scipy,
  example-robot-data), imported or not (a paper run imports no scipy since 2026-12-20), and
  numba and llvmlite when the kernels ran ahead-of-time compiled (softslip._aot);
* ``command_line``: ``sys.argv`` of the process (the CLI call, or the Python script);
* ``scenario_sha256``: SHA-256 of the resolved scenario (every parameter with its defaults
  filled in), serialised as canonical JSON (sorted keys, no whitespace, floats by ``repr``), so
  two runs with the same hash ran the same parameters whatever their TOML looked like;
* ``env``: the environment variables that change numerics (``OPENBLAS_CORETYPE``,
  ``OMP_NUM_THREADS``, ...), when set.
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import json
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

_NUMERIC_ENV = (
    "OPENBLAS_CORETYPE",
    "OPENBLAS_NUM_THREADS",
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "PYTHONHASHSEED",
)


def scenario_hash(params: dict[str, Any]) -> str:
    """SHA-256 (hex) of the resolved scenario parameters as canonical JSON."""
    text = json.dumps(params, sort_keys=True, separators=(",", ":"), default=str, allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@functools.lru_cache(maxsize=1)
def _metadata_entries() -> dict[str, tuple[str, str]]:
    """Normalised distribution name -> (sys.path entry, ``*.dist-info`` / ``*.egg-info`` name),
    the first on sys.path, as importlib.metadata finds it."""
    import re

    found: dict[str, tuple[str, str]] = {}
    for entry in sys.path:
        try:
            names = sorted(n for n in os.listdir(entry or ".") if n.endswith(("dist-info", "egg-info")))
        except OSError:
            continue
        for name in names:
            dist = re.sub(r"[-_.]+", "-", name.rsplit(".", 1)[0].split("-")[0]).lower()
            found.setdefault(dist, (entry or ".", name))
    return found


@functools.cache
def installed_version(name: str) -> str:
    """``importlib.metadata.version(name)``, read from the one metadata file (a directory
    scan once per process instead of importlib.metadata's import, 60 ms, and its search per
    call). Raises importlib.metadata.PackageNotFoundError (an ImportError) when not installed."""
    import re

    found = _metadata_entries().get(re.sub(r"[-_.]+", "-", name).lower())
    if found is not None:
        base = os.path.join(*found)
        if found[1].endswith(".dist-info"):
            meta = os.path.join(base, "METADATA")
        else:
            meta = os.path.join(base, "PKG-INFO") if os.path.isdir(base) else base
        try:
            with open(meta, encoding="utf-8") as f:
                for line in f:
                    if line.startswith("Version:"):
                        return line.partition(":")[2].strip()
                    if not line.strip():
                        break
        except OSError:
            pass
    from importlib import metadata

    return metadata.version(name)


def _installed_fingerprint() -> str:
    """SHA-256 of what decides the module -> distribution map: the interpreter, and every
    ``*.dist-info`` / ``*.egg-info`` entry on sys.path with its modification time (an install,
    upgrade or removal changes the folder's entries)."""
    parts = [sys.version, sys.prefix]
    for entry in sys.path:
        try:
            with os.scandir(entry or ".") as it:
                for e in it:
                    if e.name.endswith((".dist-info", ".egg-info")):
                        parts.append(f"{entry}/{e.name}:{e.stat().st_mtime_ns}")
        except OSError:
            continue
    return hashlib.sha256("\n".join(sorted(parts)).encode()).hexdigest()


@functools.lru_cache(maxsize=1)
def _module_distributions() -> dict[str, list[str]]:
    """Top-level module -> distributions, like ``importlib.metadata.packages_distributions``,
    also for cmeel wheels (pin, eigenpy, coal, example-robot-data), whose modules are installed
    under ``cmeel.prefix/lib/pythonX.Y/site-packages/`` and reached through a .pth file.

    Building the map reads every installed distribution's file list (about 0.7 s with this
    project's dependencies), so it is kept in softslip's cache folder (softslip._cache) under
    a fingerprint of the installed distributions (:func:`_installed_fingerprint`), and rebuilt
    whenever anything is installed, upgraded or removed, or the entry is unreadable.
    """
    from ._cache import cache_dir
    from .results import atomic_write_bytes

    root = cache_dir()
    entry = root / "module-distributions" / f"{_installed_fingerprint()}.json" if root else None
    if entry is not None:
        try:
            cached = json.loads(entry.read_text())
            if isinstance(cached, dict) and all(
                isinstance(v, list) and all(isinstance(d, str) for d in v)
                for v in cached.values()
            ):
                return cached
        except (OSError, ValueError):
            pass
    mapping = _scan_module_distributions()
    if entry is not None:
        try:
            entry.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(entry, json.dumps(mapping, sort_keys=True).encode())
        except OSError:  # a read-only or full cache folder: the map is still right
            pass
    return mapping


def _scan_module_distributions() -> dict[str, list[str]]:
    """The map of :func:`_module_distributions`, read from the installed distributions."""
    from importlib import metadata

    mapping: dict[str, list[str]] = {k: list(v) for k, v in metadata.packages_distributions().items()}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        for f in dist.files or ():
            parts = f.parts
            if len(parts) > 4 and parts[0] == "cmeel.prefix" and parts[3] == "site-packages":
                mod = parts[4].partition(".")[0]
                if mod and name not in mapping.setdefault(mod, []):
                    mapping[mod].append(name)
    return mapping


def dependency_versions() -> dict[str, str]:
    """Versions of the installed distributions whose top-level modules are imported now."""
    mapping = _module_distributions()
    top = {name.partition(".")[0] for name in list(sys.modules)}
    dists: set[str] = set()
    for mod in top:
        dists.update(mapping.get(mod, ()))
    if "example-robot-data-loaders" in dists:  # its robots (URDFs, meshes) are a data-only dist
        dists.add("example-robot-data")
    # the libraries that shape softslip's numbers (summary.json "versions"), imported by this
    # run or not: a paper run no longer imports scipy, and both blocks name the same versions
    dists.update(("pin", "numpy", "scipy", "example-robot-data"))
    aot = sys.modules.get("softslip._aot")
    if aot is not None and aot._MODE == "aot":  # numba compiled the kernels, ahead of time
        dists.update(("numba", "llvmlite"))
    out = {}
    for dist in sorted(dists, key=str.lower):
        try:
            out[dist] = installed_version(dist)
        except ImportError:  # pragma: no cover - a stale mapping (PackageNotFoundError)
            continue
    return out


def checkout_root() -> Path | None:
    """The repository folder when softslip is imported from a checkout (src/softslip), else None."""
    pkg = Path(__file__).resolve().parent
    root = pkg.parents[1]
    if pkg.parent.name == "src" and (root / "pyproject.toml").is_file() and (root / ".git").exists():
        return root
    return None


@functools.lru_cache(maxsize=1)
def git_state() -> dict[str, Any] | None:
    """Commit and dirty flag of the checkout softslip runs from; None outside a checkout."""
    root = checkout_root()
    if root is None:
        return None
    try:
        commit = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None, "note": "git not available"}
    return {"commit": commit, "dirty": bool(dirty)}


def provenance(params: dict[str, Any]) -> dict[str, Any]:
    """The reproducibility block of summary.json for a run of the resolved ``params``."""
    from . import __version__

    return {
        "softslip": __version__,
        "git": git_state(),
        "timestamp_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "platform": {
            "system": platform.system(),
            "release": platform.release(),
            "machine": platform.machine(),
            "platform": platform.platform(),
        },
        "python": {
            "version": platform.python_version(),
            "implementation": platform.python_implementation(),
            "executable": sys.executable,
        },
        "dependencies": dependency_versions(),
        "command_line": list(sys.argv),
        "scenario_sha256": scenario_hash(params),
        "env": {k: os.environ[k] for k in _NUMERIC_ENV if k in os.environ},
    }
