"""Scenarios: TOML parameter files that build a system, a controller and a start state.

A scenario holds every parameter of a run apart from what the URDFs hold (the design card puts
the finger's Table-2 lengths, masses and inertias, and the box's, in ``models/``): the soft tip,
friction (with the rough bands of Eq. 28), the controller gains and N_ini, the path, the time
step and duration, the options (slip kinematics, F_c reading), an optional plant/model mismatch
and an optional uncertainty study. Every field is checked on load; an error names the file, the
key, the value and the valid range. See docs/scenarios.md for the full schema
(generated from :data:`SCHEMA` by ``python -m softslip.schema_docs``).
"""

from __future__ import annotations

import copy
import math
import os
import re
import sys
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import ScenarioError

_POS = "a finite number > 0"
_NONNEG = "a finite number >= 0"


def _num(v: Any) -> bool:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    if isinstance(v, int):  # math.isfinite(10**400) raises OverflowError
        return abs(v) <= sys.float_info.max
    return math.isfinite(v)


def _pos(v):
    return _num(v) and v > 0


def _nonneg(v):
    return _num(v) and v >= 0


def _vec(n):
    def check(v):
        return isinstance(v, list) and len(v) == n and all(_num(x) for x in v)

    check.json_schema = {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}
    return check


def _numlist(v):
    return isinstance(v, list) and all(_num(x) for x in v)


def _str(v):
    return isinstance(v, str) and len(v) > 0 and "\0" not in v


#: A scenario name: one or more plain identifiers joined by "/" (a study sample is STUDY/LABEL).
#: Each part starts with a letter, digit or "_" and holds only letters, digits and "_ - . + %";
#: at most NAME_MAX_LEN characters in all. So a name never is absolute, "." or "..", and the
#: default output folder results/NAME is always below results/.
NAME_PART = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+%-]*")
NAME_MAX_LEN = 120
#: Scenario files larger than this are refused before parsing [bytes].
SCENARIO_MAX_BYTES = 1024 * 1024


def _name(v):
    return (
        isinstance(v, str)
        and 0 < len(v) <= NAME_MAX_LEN
        and all(NAME_PART.fullmatch(part) for part in v.split("/"))
    )


def _factors(v):
    return isinstance(v, list) and all(_num(x) and 1e-3 <= x <= 1e3 for x in v)


def _one_of(*options):
    def check(v):
        return v in options

    check.json_schema = {"enum": list(options)}
    return check


def _int_pos(v):
    return isinstance(v, int) and not isinstance(v, bool) and v > 0


def _int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def _bool(v):
    return isinstance(v, bool)


def _table(v):
    return isinstance(v, dict) and all(_num(x) for x in v.values())


def _regions(v):
    return isinstance(v, list) and all(isinstance(r, dict) for r in v)


# JSON Schema of each check (softslip.schema_docs writes docs/scenario.schema.json from SCHEMA);
# a check without one is described by its default's type only
_num.json_schema = {"type": "number"}
_pos.json_schema = {"type": "number", "exclusiveMinimum": 0}
_nonneg.json_schema = {"type": "number", "minimum": 0}
_numlist.json_schema = {"type": "array", "items": {"type": "number"}}
_str.json_schema = {"type": "string", "minLength": 1}
_int_pos.json_schema = {"type": "integer", "minimum": 1}
_int.json_schema = {"type": "integer"}
_bool.json_schema = {"type": "boolean"}
_table.json_schema = {"type": "object", "additionalProperties": {"type": "number"}}
_regions.json_schema = {
    "type": "array",
    "items": {
        "type": "object",
        "properties": {k: {"type": "number"} for k in ("y_min", "y_max", "mu")},
        "required": ["y_min", "y_max", "mu"],
        "additionalProperties": False,
    },
}

# friction laws of [tip] law / [ground] law (softslip.contact.registry); a law's parameters live
# in the sub-table [tip.NAME] / [ground.NAME] (a SCHEMA section with a dotted name, see SUBTABLES)
LAWS = ("ellipsoid", "patch", "lugre")
_LAW_VALID = "'ellipsoid', 'patch' or 'lugre' (friction law, docs/friction-laws.md)"


def _law(v):
    """A friction law's name: a built-in one, or one registered with contact.register_law."""
    if v in LAWS:
        return True
    from .contact.registry import law_names  # imported where used (start-up time)

    return isinstance(v, str) and v in law_names()


_law.json_schema = {"enum": list(LAWS)}

# section -> key -> (check, description of the valid values, default or REQUIRED)
REQUIRED = object()
SCHEMA: dict[str, dict[str, tuple]] = {
    "": {
        "name": (
            _name,
            f"a plain name of at most {NAME_MAX_LEN} characters: letters, digits and _ - . + % "
            "(not starting with . - + or %), parts joined by '/'",
            REQUIRED,
        ),
        "description": (lambda v: isinstance(v, str), "a string", ""),
    },
    "finger": {
        "urdf": (_str, "a URDF path (relative to the scenario file or models/)", None),
        "robot": (_str, "an example-robot-data robot name", None),
        "tip_frame": (_str, "the name of the frame at the tip centre", REQUIRED),
        "base_xyz": (_vec(3), "3 finite numbers [m]", [0.0, 0.0, 0.0]),
        "base_rpy": (_vec(3), "3 finite numbers [rad]", [0.0, 0.0, 0.0]),
        "locked_joints": (_table, "a table joint name = value", {}),
        "ik_seed": (_numlist, "a list of joint angles [rad], one per actuated joint", REQUIRED),
        "n_actuated": (_int_pos, "a whole number > 0", None),
        "actuated": (lambda v: isinstance(v, list) and v and all(_str(x) for x in v),
                     "a list of joint names (the joints left after locking, in any order)", None),
        "inertia": (_one_of("strict", "repair"), "'strict' or 'repair'", "strict"),
    },
    "tip": {
        "R": (_pos, _POS + " [m]", REQUIRED),
        "c": (_pos, _POS + " [m N^-gamma]", REQUIRED),
        "gamma": (_pos, _POS, REQUIRED),
        "k": (_pos, _POS, REQUIRED),
        "C_eq": (_nonneg, _NONNEG + " [N s/m]", REQUIRED),
        "mu": (_nonneg, _NONNEG + " (tip/object friction coefficient mu_c)", REQUIRED),
        "N_max": (_pos, _POS + " [N] (tip force limit; the run stops beyond it)", 50.0),
        "law": (_law, _LAW_VALID, "ellipsoid"),
    },
    "object": {
        "urdf": (_str, "a URDF path of a planar object (joints x, y, theta)", "models/box.urdf"),
    },
    "ground": {
        "mu": (_nonneg, _NONNEG + " (object/ground friction coefficient mu_g)", REQUIRED),
        "regions": (_regions, "a list of tables {y_min, y_max, mu} (Eq. 28)", []),
        "law": (_law, _LAW_VALID, "ellipsoid"),
    },
    "controller": {
        "N_ini": (_pos, _POS + " [N]", REQUIRED),
        "K_Tv": (_nonneg, _NONNEG + " [1/s]", 10.0),
        "K_Tp": (_nonneg, _NONNEG + " [1/s^2]", 100.0),
        "K_Nv": (_nonneg, _NONNEG + " [1/s]", 20.0),
        "K_Np": (_nonneg, _NONNEG + " [1/s^2]", 100.0),
        "K_s": (_nonneg, _NONNEG + " [N s/m]", 20.0),
        "reading": (_one_of("same-step", "delayed"), "'same-step' or 'delayed'", "same-step"),
        "K_post": (_nonneg, _NONNEG + " [1/s^2]", 10.0),
        "torque_limits": (_one_of("record", "stop"), "'record' or 'stop'", "record"),
        # controller.kind selects the drive (docs/scenarios.md): "paper" (Eq. 15-25) or "robust"
        # (control/robust.py: explicit PI force control in the normal direction)
        "kind": (_one_of("paper", "robust"), "'paper' or 'robust'", "paper"),
        "K_Fp": (_nonneg, _NONNEG + " [m/s^2 per N] (robust: proportional force gain)", 1.0),
        "K_Fi": (_nonneg, _NONNEG + " [m/s^3 per N] (robust: integral force gain)", 20.0),
        "dob_bandwidth": (_nonneg, _NONNEG + " [rad/s] (robust: disturbance observer; 0: off)",
                          500.0),
        "noise_force_std": (_nonneg, _NONNEG + " [N] (robust: sensor noise on f_x, f_y, N_c)", 0.0),
        "noise_moment_std": (_nonneg, _NONNEG + " [N m] (robust: sensor noise on M_c)", 0.0),
        "noise_seed": (_int, "a whole number (robust: seed of the sensor noise)", 0),
    },
    "path": {
        "kind": (_one_of("ellipse", "line", "circle"), "'ellipse', 'line' or 'circle'", REQUIRED),
        "A": (_num, "a finite number [m]", None),
        "B": (lambda v: _num(v) and v != 0, "a finite non-zero number [m]", None),
        "a": (_vec(4), "4 finite numbers (a0..a3 of Eq. 27, SI)", None),
        "p0": (_vec(2), "2 finite numbers [m]", None),
        "p1": (_vec(2), "2 finite numbers [m]", None),
        "center": (_vec(2), "2 finite numbers [m]", None),
        "radius": (_pos, _POS + " [m]", None),
        "phi0": (_num, "a finite number [rad]", None),
        "phi1": (_num, "a finite number [rad]", None),
        "duration": (_pos, _POS + " [s]", None),
    },
    "sim": {
        "dt": (_pos, _POS + " [s]", REQUIRED),
        "t_end": (_pos, _POS + " [s]", REQUIRED),
        "slip_kinematics": (
            _one_of("consistent", "paper"),
            "'consistent' or 'paper'",
            "consistent",
        ),
        "incipient_rule": (
            _one_of("paper", "max-dissipation"),
            "'paper' or 'max-dissipation'",
            "max-dissipation",
        ),
        "g": (_pos, _POS + " [m/s^2]", 9.81),
    },
    "plant": {
        "link_length_scale": (_factors, "a list of factors in [1e-3, 1e3], one per link", None),
        "link_mass_scale": (_factors, "a list of factors in [1e-3, 1e3], one per link", None),
        "object_mass_scale": (_pos, _POS, 1.0),
    },
    "mujoco": {  # the MuJoCo twin (softslip.mujoco, docs/mujoco.md); ignored by softslip itself
        "ground": (_one_of("single", "native"), "'single' or 'native'", "single"),
        "solref": (lambda v: _vec(2)(v) and all(x > 0 for x in v),
                   "2 numbers > 0: [timeconst s, dampratio] (default: MuJoCo's [0.02, 1])", None),
        "tip_solref": (lambda v: _vec(2)(v) and all(x > 0 for x in v),
                       "2 numbers > 0: [timeconst s, dampratio] (default: [0.02, 1])", None),
        "solimp": (lambda v: _vec(5)(v) and 0 < v[0] < 1 and 0 < v[1] < 1 and v[2] > 0
                   and 0 < v[3] < 1 and v[4] >= 1,
                   "5 numbers [dmin, dmax in (0, 1), width > 0 m, midpoint in (0, 1), power >= 1]",
                   None),
        "impratio": (lambda v: _num(v) and v >= 1, "a finite number >= 1", 10.0),
        "integrator": (_one_of("Euler", "implicit", "implicitfast", "RK4"),
                       "'Euler', 'implicit', 'implicitfast' or 'RK4'", "implicitfast"),
        "noslip_iterations": (lambda v: _int(v) and v >= 0, "a whole number >= 0", 0),
        "tip_N": (_pos, _POS + " [N] (lambda_c and the tip sphere; default: controller.N_ini)",
                  None),
        "dt": (_pos, _POS + " [s] (default: sim.dt)", None),
    },
    "study": {  # checked in depth by softslip.study.definition (docs/studies.md)
        "kind": (
            _one_of("uncertainty", "grid", "random"),
            "'grid', 'random' or 'uncertainty'",
            REQUIRED,
        ),
        "samples": (_int_pos, "a whole number > 0", 20),
        "seed": (lambda v: _int(v) and 0 <= v < 2**63, "a whole number in [0, 2^63)", 0),
        "range": (lambda v: _num(v) and 0 < v < 1, "a number in (0, 1)", 0.1),
        "one_at_a_time": (_bool, "true or false", True),
        "grid": (
            lambda v: isinstance(v, dict),
            "a table of scenario keys -> lists of values (kind = 'grid')",
            None,
        ),
        "random": (
            lambda v: isinstance(v, dict),
            "a table of scenario keys -> {dist = 'uniform', lo, hi} or "
            "{dist = 'normal', mean, std} (kind = 'random')",
            None,
        ),
    },
}
# sections that a scenario may leave out (the others are required)
# the patch law's options (softslip.contact.patch; both contacts take the same keys)
def _nodes(v):
    return _int(v) and 2 <= v <= 2000


def _far(v):
    return _num(v) and v > 1


_nodes.json_schema = {"type": "integer", "minimum": 2, "maximum": 2000}
_far.json_schema = {"type": "number", "exclusiveMinimum": 1}
_PATCH_SECTION = {
    "n_radial": (_nodes, "a whole number in [2, 2000] (Gauss nodes per radial piece of the "
                 "disc's rule; tip only)", 48),
    "n_far": (_nodes, "a whole number in [2, 2000] (far-field Gauss nodes per direction)", 16),
    "far": (_far, "a finite number > 1 (the ICR counts as far beyond this many patch radii)",
            4.0),
}
SCHEMA["tip.patch"] = _PATCH_SECTION
SCHEMA["ground.patch"] = dict(_PATCH_SECTION)
# the LuGre law's parameters (softslip.contact.lugre), per unit normal force
_LUGRE_SECTION = {
    "sigma0": (_pos, _POS + " [1/m] (bristle stiffness per unit normal force)", 1.0e4),
    "sigma1": (_nonneg, _NONNEG + " [s/m] (bristle damping per unit normal force)", 60.0),
    "sigma2": (_nonneg, _NONNEG + " [s/m] (viscous friction per unit normal force)", 0.0),
    "mu_s": (_nonneg, _NONNEG + ", >= mu (static coefficient; default: mu, no Stribeck drop)",
             None),
    "v_s": (_pos, _POS + " [m/s] (Stribeck speed, on |s'|_lambda)", 1.0e-3),
    "alpha": (_pos, _POS + " (Stribeck exponent; 2 in the reference)", 2.0),
    "passive_damping": (_bool, "true or false (sigma1 attenuated to stay passive)", True),
}
SCHEMA["tip.lugre"] = _LUGRE_SECTION
SCHEMA["ground.lugre"] = dict(_LUGRE_SECTION)
#: sections with a dotted name are sub-tables: "tip.patch" is [tip.patch], i.e. raw["tip"]["patch"];
#: optional, validated like a section and stored as params["tip"]["patch"]; given only with the
#: matching law ([tip] law = "patch"), and filled with its defaults when that law is chosen
#: without it (so a run's resolved parameters name every parameter of its law).
SUBTABLES = tuple(s for s in SCHEMA if "." in s)
OPTIONAL_SECTIONS = ("plant", "study", "object", "mujoco", *SUBTABLES)
# JSON Schema of the checks written inline in SCHEMA
SCHEMA["finger"]["actuated"][0].json_schema = {
    "type": "array", "items": {"type": "string", "minLength": 1}, "minItems": 1
}
SCHEMA["path"]["B"][0].json_schema = {"type": "number", "not": {"const": 0}}
_positive_pair = {
    "type": "array", "items": {"type": "number", "exclusiveMinimum": 0}, "minItems": 2, "maxItems": 2
}
SCHEMA["mujoco"]["solref"][0].json_schema = _positive_pair
SCHEMA["mujoco"]["tip_solref"][0].json_schema = _positive_pair
SCHEMA["mujoco"]["solimp"][0].json_schema = {
    "type": "array", "items": {"type": "number"}, "minItems": 5, "maxItems": 5
}
SCHEMA["mujoco"]["impratio"][0].json_schema = {"type": "number", "minimum": 1}
SCHEMA["mujoco"]["noslip_iterations"][0].json_schema = {"type": "integer", "minimum": 0}
SCHEMA["study"]["range"][0].json_schema = {
    "type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1
}
PATH_KEYS = {
    "ellipse": ("A", "B", "a"),
    "line": ("p0", "p1", "duration"),
    "circle": ("center", "radius", "phi0", "phi1", "duration"),
}


@dataclass
class Scenario:
    """A validated scenario. ``params`` has every section with defaults filled in."""

    name: str
    params: dict
    source: str

    def __getitem__(self, section: str) -> dict:
        return self.params[section]

    def with_overrides(self, overrides: Mapping[str, Any]) -> Scenario:
        """A copy with dotted-key overrides applied (``{"sim.dt": 5e-4}``) and re-validated."""
        raw = copy.deepcopy(self.params)
        for key, value in overrides.items():
            section, _, field = key.rpartition(".")
            if section not in SCHEMA or section == "":
                if not section and key in SCHEMA[""]:
                    raw[key] = value
                    continue
                raise ScenarioError(
                    f"{self.source}: --set {key}: unknown section {section!r}; sections: "
                    f"{sorted(s for s in SCHEMA if s)}"
                )
            if section in SUBTABLES:  # tip.patch.n_radial -> raw["tip"]["patch"]["n_radial"]
                parent, child = section.split(".", 1)
                raw.setdefault(parent, {}).setdefault(child, {})[field] = value
                continue
            raw.setdefault(section, {})[field] = value
        raw = {k: v for k, v in raw.items() if v is not None}
        for where in ("tip", "ground"):  # an override of the law drops the other laws' tables
            if f"{where}.law" in overrides and isinstance(raw.get(where), dict):
                law = raw[where].get("law")
                for sub in SUBTABLES:
                    parent, child = sub.split(".", 1)
                    given = any(k.startswith(sub + ".") for k in overrides)
                    if parent == where and child != law and not given:
                        raw[where].pop(child, None)
        return validate(strip_none(raw), self.source)


def strip_none(raw: dict) -> dict:
    """A copy of a parameter tree without the keys whose value is None (unset options)."""
    out = {}
    for key, value in raw.items():
        if isinstance(value, dict):  # a section, or a law's sub-table inside one ([tip.lugre])
            out[key] = strip_none(value)
        elif value is not None:
            out[key] = value
    return out


def _show(value: Any, limit: int = 80) -> str:
    """repr of a value for a one-line message: shortened; never raises (huge ints, deep lists)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**300:
        return f"<an integer of about {int(value.bit_length() * 0.30103)} digits>"
    try:
        text = repr(value)
    except (ValueError, RecursionError):
        return f"<a {type(value).__name__} too large to show>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _err(source: str, section: str, key: str, value: Any, valid: str) -> ScenarioError:
    where = f"[{section}] {key}" if section else key
    return ScenarioError(f"{source}: {where} = {_show(value)} is invalid: must be {valid}")


def validate(raw: Mapping[str, Any], source: str) -> Scenario:
    """Check every key of a parsed scenario; fill defaults; return a Scenario."""
    params: dict[str, Any] = {}
    for key in raw:
        if key not in SCHEMA[""] and (key not in SCHEMA or key in SUBTABLES):
            raise ScenarioError(
                f"{source}: unknown key {key!r}; top-level keys: {sorted(SCHEMA[''])}, "
                f"sections: {sorted(s for s in SCHEMA if s)}"
            )
    for section, spec in SCHEMA.items():
        if section == "":
            table = {k: v for k, v in raw.items() if k in SCHEMA[""]}
        elif section in SUBTABLES:
            parent, child = section.split(".", 1)
            table = raw.get(parent, {}).get(child) if isinstance(raw.get(parent), dict) else None
            if table is None:
                if params[parent]["law"] != child:
                    continue
                table = {}  # the chosen law without its table: the table's defaults
            if not isinstance(table, dict):
                raise ScenarioError(f"{source}: [{section}] must be a table, got {_show(table)}")
        else:
            table = raw.get(section)
            optional = section in OPTIONAL_SECTIONS
            if table is None:
                if optional:
                    if section == "object":
                        table = {}
                    else:
                        continue
                else:
                    raise ScenarioError(f"{source}: missing section [{section}]")
            if not isinstance(table, dict):
                raise ScenarioError(f"{source}: [{section}] must be a table, got {_show(table)}")
        for key in table:
            if key not in spec and f"{section}.{key}" not in SUBTABLES:
                raise ScenarioError(
                    f"{source}: unknown key {key!r} in [{section}]; valid keys: {sorted(spec)}"
                )
        out = {}
        for key, (check, valid, default) in spec.items():
            if key in table:
                value = table[key]
                if (
                    isinstance(value, int)
                    and not isinstance(value, bool)
                    and valid.startswith("a finite")
                    and _num(value)
                ):
                    value = float(value)
                if not check(value):
                    raise _err(source, section, key, table[key], valid)
                out[key] = value
            elif default is REQUIRED:
                where = f"[{section}] " if section else ""
                raise ScenarioError(f"{source}: missing required key {where}{key} ({valid})")
            else:
                out[key] = copy.deepcopy(default)
        if section == "":
            params.update(out)
        elif section in SUBTABLES:
            parent, child = section.split(".", 1)
            params[parent][child] = out
        else:
            params[section] = out
    _cross_checks(params, source)
    return Scenario(name=params["name"], params=params, source=source)


def _cross_checks(p: dict, source: str) -> None:
    f = p["finger"]
    if (f["urdf"] is None) == (f["robot"] is None):
        raise ScenarioError(f"{source}: [finger] needs exactly one of 'urdf' or 'robot'")
    kind = p["path"]["kind"]
    for key in PATH_KEYS[kind]:
        if p["path"][key] is None:
            raise ScenarioError(f"{source}: [path] kind = {kind!r} needs key {key!r}")
    extra = [
        k
        for k, v in p["path"].items()
        if k != "kind" and v is not None and k not in PATH_KEYS[kind]
    ]
    if extra:
        raise ScenarioError(f"{source}: [path] keys {extra} do not apply to kind = {kind!r}")
    for i, region in enumerate(p["ground"]["regions"]):
        for key in region:
            if key not in ("y_min", "y_max", "mu"):
                raise ScenarioError(
                    f"{source}: [ground] regions[{i}] has unknown key {key!r}; valid: y_min, y_max, mu"
                )
        for key in ("y_min", "y_max", "mu"):
            if key not in region or not _num(region[key]):
                raise _err(
                    source, "ground", f"regions[{i}].{key}", region.get(key), "a finite number"
                )
        if not region["y_min"] < region["y_max"]:
            raise _err(source, "ground", f"regions[{i}]", region, "a band with y_min < y_max")
        if region["mu"] < 0:
            raise _err(source, "ground", f"regions[{i}].mu", region["mu"], _NONNEG)
    sim = p["sim"]
    if sim["dt"] > sim["t_end"]:
        raise _err(source, "sim", "dt", sim["dt"], f"<= t_end = {sim['t_end']} s")
    if sim["t_end"] / sim["dt"] > 5e7:
        raise _err(source, "sim", "dt", sim["dt"], "at least t_end / 5e7 (too many steps)")
    if sim["dt"] > 0.1:
        raise _err(source, "sim", "dt", sim["dt"], "<= 0.1 s")
    c = p["controller"]
    if c["kind"] == "paper":
        for key in ("noise_force_std", "noise_moment_std"):
            if c[key] != 0:
                raise _err(source, "controller", key, c[key], "0 with kind = 'paper' (sensor "
                           "noise is an option of kind = 'robust')")
    if p["tip"]["gamma"] >= 1:
        raise _err(source, "tip", "gamma", p["tip"]["gamma"], "< 1 (power law r = c N^gamma)")
    for sub in SUBTABLES:  # a law's sub-table only with that law
        parent, child = sub.split(".", 1)
        if child in p[parent] and p[parent]["law"] != child:
            raise ScenarioError(
                f"{source}: [{sub}] is given but [{parent}] law = {p[parent]['law']!r}; "
                f"set [{parent}] law = {child!r} or remove [{sub}]"
            )
    for where in ("tip", "ground"):  # LuGre's static coefficient is at least the Coulomb one
        sub = p[where].get("lugre")
        if sub is None or sub["mu_s"] is None:
            continue
        mu = p[where]["mu"]
        if sub["mu_s"] < mu or (mu == 0 and sub["mu_s"] != 0):
            raise _err(source, f"{where}.lugre", "mu_s", sub["mu_s"], f">= [{where}] mu = {mu!r}")


# ---------------------------------------------------------------------------- loading
def builtin_dir() -> Path:
    """Folder of the built-in scenarios."""
    return Path(str(resources.files("softslip") / "scenarios"))


def builtin_names() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(p.stem for p in builtin_dir().glob("*.toml"))


def load_scenario(name_or_path: str | os.PathLike) -> Scenario:
    """Load a built-in scenario by name, or a TOML file by path."""
    text = os.fspath(name_or_path)
    if "\0" in text or not text.strip():
        raise ScenarioError(f"scenario {text!r}: not a valid file name or built-in scenario name")
    path = Path(text)
    if not path.is_file():
        candidate = builtin_dir() / f"{text}.toml"
        if candidate.is_file():
            path = candidate
        else:
            raise ScenarioError(
                f"no scenario file {text!r} and no built-in scenario of that name; "
                f"built-in: {', '.join(builtin_names())}"
            )
    try:
        size = path.stat().st_size
        if size > SCENARIO_MAX_BYTES:
            raise ScenarioError(
                f"{path}: {size} bytes; a scenario file can have at most {SCENARIO_MAX_BYTES} "
                "bytes (softslip.scenario.SCENARIO_MAX_BYTES)"
            )
        raw = loads_toml(path.read_text(encoding="utf-8"), str(path))
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read: {exc}") from exc
    return validate(raw, str(path))


def loads_toml(text: str, where: str) -> dict[str, Any]:
    """tomllib.loads with every failure as one ScenarioError line naming ``where``.

    Besides bad TOML this covers what tomllib raises past its own checks: a nesting deeper than
    the interpreter's recursion limit (RecursionError) and an integer of more than 4300 digits
    (ValueError from Python's int-string limit).
    """
    if "\0" in text:
        raise ScenarioError(f"{where}: bad TOML: a NUL character (U+0000) is not allowed")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: bad TOML: {exc}") from exc
    except RecursionError as exc:
        raise ScenarioError(f"{where}: bad TOML: arrays or tables nested too deeply") from exc
    except (ValueError, OverflowError, MemoryError) as exc:
        raise ScenarioError(f"{where}: bad TOML: {' '.join(str(exc).split())}") from exc


def parse_set(items: list[str]) -> dict[str, Any]:
    """``["sim.dt=5e-4", "controller.reading=delayed"]`` -> dotted-key overrides (TOML values)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ScenarioError(f"--set {item!r}: expected key=value, e.g. controller.N_ini=0.5")
        if "\0" in item:
            raise ScenarioError(f"--set {item!r}: a NUL character is not allowed")
        try:
            parsed = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            parsed = value
        except (RecursionError, ValueError, OverflowError, MemoryError) as exc:
            raise ScenarioError(
                f"--set {item[:60]!r}: the value cannot be read: {type(exc).__name__}: "
                f"{' '.join(str(exc).split())[:200]}"
            ) from exc
        out[key.strip()] = parsed
    return out


def resolve_model_path(value: str, source: str) -> Path:
    """A URDF path from a scenario: relative to the scenario file, else to softslip's models/."""
    from .models import models_dir

    p = Path(value).expanduser()
    if p.is_absolute():
        return p
    base = Path(source).parent
    if (base / p).is_file():
        return (base / p).resolve()
    if p.parts and p.parts[0] == "models":
        return models_dir().joinpath(*p.parts[1:])
    return (base / p).resolve()
