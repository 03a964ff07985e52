"""docs/scenarios.md and docs/scenario.schema.json, generated from :data:`softslip.scenario.SCHEMA`.

The scenario schema has one source of truth: ``SCHEMA`` in softslip/scenario.py (section -> key ->
(check, description, default)), which also validates every scenario on load. This module writes
its two documents:

* ``docs/scenarios.md``: one table per section (key, valid values, default) with the rules that
  span keys;
* ``docs/scenario.schema.json``: a JSON Schema (draft 2020-12) of a scenario file, for editors
  (Taplo / Even Better TOML: ``#:schema ./docs/scenario.schema.json`` on a TOML file's first line,
  or a ``[[schema]]`` entry in ``.taplo.toml``). The JSON types come from the checks'
  ``json_schema`` attribute (scenario.py); a check without one is typed by its default. The rules
  that span keys (exactly one of finger.urdf / finger.robot, the path keys of each kind,
  dt <= t_end) are in the descriptions; softslip's own validation enforces them.

Regenerate after changing SCHEMA (tests/test_schema_docs.py fails while they drift)::

    python -m softslip.schema_docs            # writes both files in the checkout's docs/
    python -m softslip.schema_docs --check    # exit 1 and name the stale files
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from .markdown import md_table
from .scenario import OPTIONAL_SECTIONS, REQUIRED, SCHEMA

SCHEMA_FILE = "scenario.schema.json"
DOC_FILE = "scenarios.md"

_INTRO = """\
# Scenario files

<!-- Generated from softslip.scenario.SCHEMA by `python -m softslip.schema_docs`; do not edit. -->

A scenario is a TOML file with every parameter of a run except what the URDFs hold (the finger's
and the box's lengths, masses and inertias live in `models/*.urdf`, as the design card asks).
Every key is checked on load: a bad value, an unknown key or a missing required key stops with an
error that names the file, the key, the value and what would be valid, and nothing is written.
Built-in scenarios live in `src/softslip/scenarios/` (`softslip list`); copy one to start.
Override any value on the command line with `--set section.key=value` (a TOML value).
Units are SI. Whole numbers are accepted where a number is asked for.

Editors that read JSON Schema (Taplo / Even Better TOML) check a scenario as you type with
[`scenario.schema.json`](scenario.schema.json): put `#:schema ./scenario.schema.json` (a path
relative to the TOML file) on its first line. Both files are generated from the schema that
validates scenarios (`softslip.scenario.SCHEMA`): `python -m softslip.schema_docs`.

Scenario files over 1 MiB (`softslip.scenario.SCENARIO_MAX_BYTES`) are refused unread; a file
with a NUL, arrays nested too deeply or an integer of more than 4300 digits is refused in one
line, like any other bad TOML (docs/conventions.md, "Limits").
"""

# rules that span keys (enforced by scenario._cross_checks), shown under each section's table
NOTES: dict[str, str] = {
    "": "",
    "finger": (
        "Exactly one of `urdf` and `robot`. `locked_joints` are fixed (Pinocchio's reduced "
        "model) first; `ik_seed` has one angle per remaining (actuated) joint, and `n_actuated` "
        "and `actuated` check those joints (a count, and their names). `inertia = \"repair\"` "
        "replaces a moving link's non-physical inertia tensor (not positive semi-definite, or "
        "breaking the triangle inequality) by the nearest physical one and lists the change in "
        "summary.json `model_repairs`."
    ),
    "tip": (
        "The soft hemispherical tip: radius `R`, contact-patch power law r = c N^gamma with "
        "`gamma` < 1 (Eq. 6), pressure-distribution exponent `k` (lambda_c, Eq. 13), "
        "equivalent damping `C_eq`, tip/object friction `mu`."
    ),
    "controller": (
        "Gains of the feedback linearisation and the hybrid position/force law (Eq. 20-25): "
        "a_T = X''_des + K_Tv (X'_des - X'_o) + K_Tp (X_des - X_o), a_N = K_Nv (0 - z_t') + "
        "K_Np (z_c + d_des - z_t), N_des = N_ini + K_s Phi (Phi the running maximum of delta_s, "
        "Eq. 22-23). `reading`: the measured contact wrench of Eq. 18 solved in the same step "
        "as the plant, or read from a sensor one step old. `K_post`: null-space posture gain "
        "(redundant fingers). `torque_limits`: torques beyond the URDF effort are recorded in "
        "summary.json `limits`, or stop the run."
    ),
    "ground": (
        "Each region is a band `y_min < y < y_max` with its own `mu` (Eq. 28). `law` (here and "
        "in `[tip]`): the friction law of the contact, the ellipsoidal limit surface of Eq. 1 "
        "(default) or the exact limit surface of the contact patch (`\"patch\"`, options in "
        "the sub-table `[ground.patch]` / `[tip.patch]`); docs/friction-laws.md."
    ),
    "path": (
        "`kind = \"ellipse\"` needs `A`, `B`, `a` (Eq. 27); `\"line\"` needs `p0`, `p1`, "
        "`duration`; `\"circle\"` needs `center`, `radius`, `phi0`, `phi1`, `duration`. Keys of "
        "another kind are refused."
    ),
    "sim": (
        "`dt` <= `t_end`, `dt` <= 0.1 s and `t_end` / `dt` <= 5e7. `slip_kinematics = "
        "\"paper\"` measures sliding against the object's COM velocity as the paper's Eq. 11 "
        "does; `\"consistent\"` against the object's material point under the tip (power "
        "consistent, docs/conventions.md). `incipient_rule`: how an incipient contact picks its "
        "state (the paper's Table 1, or maximum dissipation)."
    ),
    "plant": (
        "Optional: makes the simulated finger differ from the controller's model (scenario 3)."
    ),
    "study": (
        "Optional: turns the scenario into a set of runs. `softslip run paper-s3` is `softslip "
        "sweep paper-s3` on one worker: `samples.csv`, `samples.parquet`, `study.json`, figures, "
        "and run folders of the failed samples. `grid` and `random` are checked key by key by "
        "`softslip.study.definition` before any sample runs; see docs/studies.md."
    ),
    "mujoco": (
        "Optional: the MuJoCo twin's options (`softslip mujoco`, docs/mujoco.md); softslip's own "
        "simulator ignores this section."
    ),
    "object": "Optional section.",
    "tip.patch": (
        "Optional: options of `[tip] law = \"patch\"`, the exact limit surface of the tip's disc "
        "with the pressure of Eq. 13 (exponent `k`, radius r(N)); docs/friction-laws.md. Only "
        "with that law."
    ),
    "ground.patch": (
        "Optional: options of `[ground] law = \"patch\"`, the exact limit surface of the "
        "object's footprint under uniform pressure (closed form; `n_radial` is unused here); "
        "docs/friction-laws.md. Only with that law."
    ),
}


def _toml(value: Any) -> str:
    """A default as it would be written in TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    return str(value)


def _default_cell(default: Any) -> str:
    if default is REQUIRED:
        return "required"
    if default is None:
        return "unset"
    return f"`{_toml(default)}`"


def render_markdown() -> str:
    """docs/scenarios.md from SCHEMA."""
    lines = [_INTRO]
    for section, spec in SCHEMA.items():
        title = "Top level" if section == "" else f"`[{section}]`"
        if section in OPTIONAL_SECTIONS:
            title += " (optional)"
        lines += [f"## {title}", ""]
        rows = [
            (f"`{key}`", valid, _default_cell(default))
            for key, (_check, valid, default) in spec.items()
        ]
        lines += md_table(("key", "valid", "default"), rows)
        note = NOTES.get(section, "")
        if note:
            lines += ["", note]
        lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def _key_schema(check: Any, valid: str, default: Any) -> dict[str, Any]:
    frag: dict[str, Any] = dict(getattr(check, "json_schema", {}) or {})
    if not frag and default not in (None, REQUIRED):
        kind = {bool: "boolean", int: "integer", float: "number", str: "string",
                list: "array", dict: "object"}.get(type(default))
        if kind:
            frag["type"] = kind
    frag["description"] = valid
    if default not in (None, REQUIRED):
        frag["default"] = default
    return frag


def json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a scenario file, from SCHEMA."""
    props: dict[str, Any] = {}
    required: list[str] = []
    for key, (check, valid, default) in SCHEMA[""].items():
        props[key] = _key_schema(check, valid, default)
        if default is REQUIRED:
            required.append(key)
    for section, spec in SCHEMA.items():
        if section == "":
            continue
        sec_props = {k: _key_schema(c, v, d) for k, (c, v, d) in spec.items()}
        sec_req = [k for k, (_c, _v, d) in spec.items() if d is REQUIRED]
        sec: dict[str, Any] = {
            "type": "object",
            "properties": sec_props,
            "additionalProperties": False,
        }
        note = NOTES.get(section, "")
        if note:
            sec["description"] = note
        if sec_req:
            sec["required"] = sec_req
        if "." in section:  # a sub-table, e.g. [tip.patch] (scenario.SUBTABLES)
            parent, child = section.split(".", 1)
            props[parent]["properties"][child] = sec
            continue
        props[section] = sec
        if section not in OPTIONAL_SECTIONS:
            required.append(section)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://github.com/softslip/softslip/docs/scenario.schema.json",
        "title": "softslip scenario",
        "description": (
            "A softslip scenario file (TOML). Generated from softslip.scenario.SCHEMA by "
            "`python -m softslip.schema_docs`; softslip's own validation also checks the rules "
            "that span keys."
        ),
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": False,
    }


def render_json_schema() -> str:
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def outputs(docs: Path) -> dict[Path, str]:
    """The generated files and their text."""
    return {docs / DOC_FILE: render_markdown(), docs / SCHEMA_FILE: render_json_schema()}


def _default_docs() -> Path:
    from .provenance import checkout_root

    root = checkout_root()
    return (root / "docs") if root is not None else Path("docs")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m softslip.schema_docs",
        description="Write docs/scenarios.md and docs/scenario.schema.json from the schema.",
    )
    p.add_argument("--docs", type=Path, default=None, help="docs folder (default: the checkout's)")
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 if a file is stale")
    args = p.parse_args(argv)
    from .results import atomic_write_text

    docs = args.docs if args.docs is not None else _default_docs()
    stale = []
    for path, text in outputs(docs).items():
        current = path.read_text(encoding="utf-8") if path.is_file() else None
        if current == text:
            continue
        stale.append(path)
        if not args.check:
            atomic_write_text(path, text)
    if args.check and stale:
        print(
            "stale (run python -m softslip.schema_docs): " + ", ".join(map(str, stale)),
            file=sys.stderr,
        )
        return 1
    for path in stale:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
