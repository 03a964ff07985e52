"""Where the shipped URDF files live (the top-level ``models/`` folder of the repository)."""

from __future__ import annotations

from pathlib import Path

from .errors import ModelError

_REPO_MODELS = Path(__file__).resolve().parents[2] / "models"


def models_dir() -> Path:
    """The folder that holds the shipped URDFs (``models/``)."""
    if _REPO_MODELS.is_dir():
        return _REPO_MODELS
    raise ModelError(f"softslip's models folder was not found at {_REPO_MODELS}")


def model_path(name: str) -> Path:
    """Absolute path of a shipped URDF, e.g. ``model_path(name)`` with a file name from models/."""
    path = models_dir() / name
    if not path.is_file():
        available = sorted(p.name for p in models_dir().glob("*.urdf"))
        raise ModelError(f"no shipped model {name!r} in {models_dir()}; available: {available}")
    return path
