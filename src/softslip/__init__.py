"""softslip: planar slippage of a robotic soft finger manipulating an object.

A reference implementation of Fakhari, Kao and Keshmiri, "Modeling and control of planar
slippage in object manipulation using robotic soft fingers", ROBOMECH Journal 6:15 (2019), on
Pinocchio. The data flow reads like the physics: a scenario (softslip.scenario) builds a system
(softslip.build: finger, object, ground, contacts); a controller (softslip.control) acts on it;
a simulator (softslip.simulator) steps it; the result flows to a summary (softslip.results),
figures (softslip.figures) and a browser replay (softslip_viz).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .errors import (
    KinematicsError,
    ModelError,
    OutputError,
    ParameterError,
    ResultError,
    ScenarioError,
    SimulationError,
    SoftslipError,
    SoftslipWarning,
    URDFError,
)

# The public names load on first use (PEP 562), so that `softslip --help` and `softslip list`
# do not pay for Pinocchio, numpy and scipy (docs/performance.md, "Start-up").
_LAZY = {
    "Contact": ".contact",
    "ContactState": ".contact",
    "EllipsoidLaw": ".contact",
    "FrictionLaw": ".contact",
    "FrictionRegion": ".contact",
    "PatchLaw": ".contact",
    "make_law": ".contact",
    "lambda_c": ".limit_surface",
    "lambda_c_ratio": ".limit_surface",
    "lambda_g": ".limit_surface",
    "B_c_matrix": ".planar_object",
    "B_matrix": ".planar_object",
    "PlanarObject": ".planar_object",
    "load_object": ".planar_object",
    "Finger": ".robot",
    "load_finger": ".robot",
    "InitialState": ".simulator",
    "RunResult": ".simulator",
    "Simulator": ".simulator",
    "System": ".system",
    "SoftTip": ".tip",
    "run": ".api",
    "Result": ".result",
    "load_run": ".result",
}

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from .api import run
    from .contact import (
        Contact,
        ContactState,
        EllipsoidLaw,
        FrictionLaw,
        FrictionRegion,
        PatchLaw,
        make_law,
    )
    from .limit_surface import lambda_c, lambda_c_ratio, lambda_g
    from .planar_object import B_c_matrix, B_matrix, PlanarObject, load_object
    from .result import Result, load_run
    from .robot import Finger, load_finger
    from .simulator import InitialState, RunResult, Simulator
    from .system import System
    from .tip import SoftTip


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'softslip' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__version__ = "0.1.0"

__all__ = [
    "B_c_matrix",
    "B_matrix",
    "Contact",
    "ContactState",
    "EllipsoidLaw",
    "Finger",
    "FrictionLaw",
    "FrictionRegion",
    "InitialState",
    "KinematicsError",
    "ModelError",
    "OutputError",
    "ParameterError",
    "PatchLaw",
    "PlanarObject",
    "Result",
    "ResultError",
    "RunResult",
    "ScenarioError",
    "SimulationError",
    "Simulator",
    "SoftTip",
    "SoftslipError",
    "SoftslipWarning",
    "System",
    "URDFError",
    "lambda_c",
    "lambda_c_ratio",
    "lambda_g",
    "load_finger",
    "load_object",
    "load_run",
    "make_law",
    "run",
]
