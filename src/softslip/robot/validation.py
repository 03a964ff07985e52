"""URDF checks that neither yourdfpy nor Pinocchio perform.

Both parsers accept physically meaningless files: negative, zero or NaN masses, inertia tensors
that are not positive semi-definite, zero or NaN joint axes, reversed joint limits. Pinocchio's
urdfdom parser goes further and, for several malformed elements (an ``<inertial>`` without
``<mass>``, an origin with two numbers, a ``nan`` in a vector), only logs an error and loads the
link with a zero inertia. :func:`validate_urdf` rejects all of these *before* the file reaches
Pinocchio, with a message that names the file, the link or joint, the element's line, the bad
value and what would be valid.

Units are the URDF's (SI): lengths in m, angles in rad, masses in kg, inertias in kg m^2, joint
efforts in N m (revolute) or N (prismatic), joint velocities in rad/s or m/s.

This module never imports Pinocchio.
"""

from __future__ import annotations

import difflib
import math
import os
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Collection, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn
from xml.parsers import expat

import numpy as np

from ..errors import ParameterError, URDFError

__all__ = [
    "AXIS_NORM_TOL",
    "INERTIA_EIGENVALUE_TOL",
    "INERTIA_TRIANGLE_TOL",
    "URDFFrameError",
    "URDFGeometryError",
    "URDFInertialError",
    "URDFJointError",
    "URDFNumericError",
    "URDFStructureError",
    "URDFSyntaxError",
    "validate_urdf",
]

AXIS_NORM_TOL: float = 1e-6
"""A non-fixed joint's axis is accepted when ``|norm(axis) - 1| <= AXIS_NORM_TOL`` (unitless)."""

INERTIA_EIGENVALUE_TOL: float = 1e-12
"""An inertia eigenvalue is accepted when ``>= -INERTIA_EIGENVALUE_TOL * max(1, trace)``."""

INERTIA_TRIANGLE_TOL: float = 1e-9
"""Principal moments are accepted when ``I_a + I_b >= I_c - INERTIA_TRIANGLE_TOL * trace``."""


class URDFSyntaxError(URDFError):
    """The file is missing or unreadable, is not well-formed XML, has no ``<robot>`` root, or
    yourdfpy cannot parse it."""


class URDFStructureError(URDFError):
    """Links and joints do not form a valid tree: missing or duplicate names, a joint whose parent
    or child link does not exist, a link with several parent joints, a cycle, several roots."""


class URDFInertialError(URDFError):
    """An ``<inertial>`` is invalid: mass not finite and > 0 kg, inertia entry missing or not
    finite, tensor not positive semi-definite, principal moments violating the triangle
    inequality, or a non-finite origin."""


class URDFJointError(URDFError):
    """A ``<joint>`` is invalid: unknown type, axis not a finite unit vector, bad limits, bad
    dynamics, safety controller, calibration or mimic element, or a non-finite origin."""


class URDFGeometryError(URDFError):
    """A ``<visual>`` or ``<collision>`` is invalid: missing or unknown geometry, missing, negative
    or non-finite sizes, a non-finite origin or mesh scale, a colour outside [0, 1]."""


class URDFNumericError(URDFError):
    """A NaN or infinite number in a numeric attribute that no more specific check covers
    (for example inside ``<transmission>`` or ``<gazebo>``)."""


class URDFFrameError(URDFError):
    """The model does not meet the caller's requirements: ``tip_frame`` or ``base_link`` is not a
    link, the tip is not below ``base_link``, or the chain has the wrong number of actuated
    joints."""


_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_GEOMETRY_TYPES = ("box", "cylinder", "sphere", "mesh")
# Attributes that hold numbers in URDF (and its common extensions); swept for NaN/inf everywhere.
_NUMERIC_ATTRS = frozenset(
    "xyz rpy value ixx ixy ixz iyy iyz izz lower upper effort velocity soft_lower_limit "
    "soft_upper_limit k_position k_velocity damping friction rising falling multiplier offset "
    "size radius length scale rgba mechanicalReduction".split()
)
# A number as urdfdom (std::istringstream, classic locale) reads it; Python's float() is looser
# (it accepts "1_000").
_NUMBER_RE = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_NONFINITE_RE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


@dataclass
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    elem: ET.Element
    mimic: str | None

    @property
    def actuated(self) -> bool:
        """Non-fixed and not a mimic joint."""
        return self.type != "fixed" and self.mimic is None


@dataclass
class _Doc:
    """The parsed file: its path, the element tree, and each element's line number."""

    path: str
    root: ET.Element
    lines: dict[ET.Element, int]
    links: dict[str, ET.Element] = field(default_factory=dict)
    joints: dict[str, _Joint] = field(default_factory=dict)

    def line(self, elem: ET.Element) -> int | None:
        return self.lines.get(elem)

    def fail(
        self, cls: type[URDFError], owner: str, elem: ET.Element | None, detail: str
    ) -> NoReturn:
        """Raise ``cls`` with ``'<path>: <owner>, <tag> (line n): <detail>'``."""
        where = owner
        if elem is not None:
            line = self.line(elem)
            if owner.split(" ", 1)[0] != elem.tag:  # not "link 'l1', <link>"
                where += f", <{elem.tag}>"
            where += f" (line {line})" if line is not None else ""
        raise cls(f"{self.path}: {where}: {detail}")


# --------------------------------------------------------------------------------------------
# Parsing
# --------------------------------------------------------------------------------------------


#: URDF files larger than this are refused before parsing [bytes] (a URDF of a robot hand is
#: about 100 KB; meshes are separate files). Parsing is linear in the file size below it.
URDF_MAX_BYTES = 16 * 1024 * 1024


def _parse_xml(path: Path) -> tuple[ET.Element, dict[ET.Element, int]]:
    """Parse with expat into an ElementTree, recording each element's line number.

    Refuses files over :data:`URDF_MAX_BYTES` and any entity declaration (a URDF has no use for
    a DTD; an external or expanding entity would read other files or blow up in the parsers
    that come after this one).
    """
    builder = ET.TreeBuilder()
    lines: dict[ET.Element, int] = {}
    parser = expat.ParserCreate()

    def entity(name, *args) -> None:
        raise URDFSyntaxError(
            f"{path}: declares the XML entity {name!r} at line {parser.CurrentLineNumber}; a URDF "
            "must not declare entities (remove the <!DOCTYPE ...> block)"
        )

    parser.EntityDeclHandler = entity

    def start(tag: str, attrs: dict[str, str]) -> None:
        lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    try:
        size = os.stat(path).st_size
        if size > URDF_MAX_BYTES:
            raise URDFSyntaxError(
                f"{path}: the URDF file has {size} bytes, more than the limit of {URDF_MAX_BYTES} "
                "(softslip.robot.validation.URDF_MAX_BYTES; meshes belong in their own files)"
            )
        with open(path, "rb") as fh:
            data = fh.read(URDF_MAX_BYTES + 1)
        # one Parse call on the whole document: expat's ParseFile feeds 64 KiB chunks and
        # re-scans a token that spans chunks from its start, which is quadratic in its length
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise URDFSyntaxError(
            f"{path}: not well-formed XML: {expat.ErrorString(exc.code)} at line {exc.lineno}, "
            f"column {exc.offset + 1}; a URDF must be a well-formed XML document"
        ) from exc
    except OSError as exc:
        raise URDFSyntaxError(f"{path}: cannot read the URDF file: {exc}") from exc
    return builder.close(), lines


def _is_number(token: str) -> bool:
    return _NUMBER_RE.fullmatch(token) is not None or _NONFINITE_RE.fullmatch(token) is not None


def _floats(
    doc: _Doc,
    cls: type[URDFError],
    owner: str,
    elem: ET.Element,
    attr: str,
    requirement: str,
    *,
    count: int | None = 1,
    default: tuple[float, ...] | None = None,
) -> tuple[float, ...]:
    """Read ``count`` finite numbers (any count >= 1 when ``count`` is None) from ``elem.attr``.

    A missing attribute gives ``default``, or an error when ``default`` is None. Every failure
    raises ``cls`` with ``requirement`` (which says what is valid) and the value found.
    """
    raw = elem.get(attr)
    if raw is None:
        if default is not None:
            return default
        doc.fail(cls, owner, elem, f"{requirement}; the attribute {attr!r} is missing")
    tokens = raw.split()
    if (count is None and not tokens) or (count is not None and len(tokens) != count):
        n = "at least 1" if count is None else str(count)
        doc.fail(
            cls,
            owner,
            elem,
            f"{requirement}; got {attr}={raw!r} ({len(tokens)} values, expected {n})",
        )
    if not all(_NUMBER_RE.fullmatch(t) for t in tokens):
        if all(_is_number(t) for t in tokens):
            doc.fail(cls, owner, elem, f"{requirement}; got {attr}={raw!r} (not finite)")
        doc.fail(cls, owner, elem, f"{requirement}; got {attr}={raw!r} (not a number)")
    values = tuple(float(t) for t in tokens)
    if not all(math.isfinite(v) for v in values):  # e.g. 1e999
        doc.fail(cls, owner, elem, f"{requirement}; got {attr}={raw!r} (overflows to infinity)")
    return values


def _check_origin(doc: _Doc, cls: type[URDFError], owner: str, parent: ET.Element) -> None:
    origin = parent.find("origin")
    if origin is None:
        return
    zero = (0.0, 0.0, 0.0)
    _floats(
        doc,
        cls,
        owner,
        origin,
        "xyz",
        "origin xyz must be 3 finite numbers (m)",
        count=3,
        default=zero,
    )
    _floats(
        doc,
        cls,
        owner,
        origin,
        "rpy",
        "origin rpy must be 3 finite numbers (rad)",
        count=3,
        default=zero,
    )


# --------------------------------------------------------------------------------------------
# Structure: names, parent/child links, tree
# --------------------------------------------------------------------------------------------


def _collect(doc: _Doc) -> None:
    root = doc.root
    if root.tag != "robot":
        doc.fail(
            URDFSyntaxError,
            "root element",
            root,
            f"the root element must be <robot>, got <{root.tag}>",
        )
    if not root.get("name"):
        doc.fail(
            URDFStructureError, "robot", root, "<robot> must have a non-empty 'name' attribute"
        )
    for elem in root.findall("link"):
        name = elem.get("name")
        if not name:
            doc.fail(URDFStructureError, "link", elem, "every <link> needs a non-empty 'name'")
        if name in doc.links:
            first = doc.line(doc.links[name])
            doc.fail(
                URDFStructureError,
                f"link {name!r}",
                elem,
                f"link names must be unique; {name!r} is already defined at line {first}",
            )
        doc.links[name] = elem
    if not doc.links:
        doc.fail(URDFStructureError, "robot", root, "a URDF must contain at least one <link>")
    for elem in root.findall("joint"):
        name = elem.get("name")
        if not name:
            doc.fail(URDFStructureError, "joint", elem, "every <joint> needs a non-empty 'name'")
        owner = f"joint {name!r}"
        if name in doc.joints:
            first = doc.line(doc.joints[name].elem)
            doc.fail(
                URDFStructureError,
                owner,
                elem,
                f"joint names must be unique; {name!r} is already defined at line {first}",
            )
        jtype = elem.get("type")
        if jtype not in _JOINT_TYPES:
            doc.fail(
                URDFJointError,
                owner,
                elem,
                f"type must be one of {', '.join(_JOINT_TYPES)}; got type={jtype!r}",
            )
        ends: dict[str, str] = {}
        for role in ("parent", "child"):
            found = elem.findall(role)
            if len(found) != 1 or not found[0].get("link"):
                doc.fail(
                    URDFStructureError,
                    owner,
                    elem,
                    f"a joint needs exactly one <{role} link='...'/>; found {len(found)} "
                    f"<{role}> element(s)" + ("" if len(found) != 1 else " without 'link'"),
                )
            ends[role] = found[0].get("link", "")
        mimic = elem.find("mimic")
        doc.joints[name] = _Joint(
            name=name,
            type=jtype,
            parent=ends["parent"],
            child=ends["child"],
            elem=elem,
            mimic=None if mimic is None else mimic.get("joint", ""),
        )


def _close_names(name: str, names: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, names, n=5, cutoff=0.5)
    shown = close or sorted(names)[:10]
    label = "close candidates" if close else "links are"
    more = "" if close or len(names) <= 10 else f", ... ({len(names)} in all)"
    return f"{label}: {', '.join(repr(n) for n in shown)}{more}"


def _check_tree(doc: _Doc) -> str:
    """Check parent/child links, cycles, one parent per link, one root; return the root link."""
    for joint in doc.joints.values():
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in doc.links:
                elem = joint.elem.find(role)
                doc.fail(
                    URDFStructureError,
                    f"joint {joint.name!r}",
                    elem,
                    f"{role} link {link!r} does not exist; a joint's {role} must name a "
                    f"<link> of the file ({_close_names(link, list(doc.links))})",
                )

    children: dict[str, list[_Joint]] = {name: [] for name in doc.links}
    parents: dict[str, list[_Joint]] = {name: [] for name in doc.links}
    for joint in doc.joints.values():
        children[joint.parent].append(joint)
        parents[joint.child].append(joint)

    # Cycles first (a cycle usually also gives some link two parents: name the cycle instead).
    state: dict[str, int] = {}  # 1: on the DFS stack, 2: finished
    for start in doc.links:
        if start in state:
            continue
        state[start] = 1
        stack: list[tuple[str, Iterator[_Joint]]] = [(start, iter(children[start]))]
        via: list[_Joint] = []  # via[i] is the joint from stack[i] to stack[i + 1]
        while stack:
            link, it = stack[-1]
            joint = next(it, None)
            if joint is None:
                state[link] = 2
                stack.pop()
                if via:
                    via.pop()
                continue
            child = joint.child
            if state.get(child) == 1:
                k = [s[0] for s in stack].index(child)
                cycle = [*via[k:], joint]
                loop = " -> ".join([*(j.parent for j in cycle), child])
                doc.fail(
                    URDFStructureError,
                    f"joint {joint.name!r}",
                    joint.elem,
                    "links and joints must form a tree, but the joints "
                    f"{', '.join(repr(j.name) for j in cycle)} form a cycle (links {loop})",
                )
            if child not in state:
                state[child] = 1
                stack.append((child, iter(children[child])))
                via.append(joint)

    for link, pj in parents.items():
        if len(pj) > 1:
            doc.fail(
                URDFStructureError,
                f"link {link!r}",
                doc.links[link],
                "each link must be the child of at most one joint; it is the child of "
                f"{', '.join(repr(j.name) for j in pj)}",
            )
    roots = [link for link, pj in parents.items() if not pj]
    if len(roots) != 1:  # 0 is impossible without a cycle
        doc.fail(
            URDFStructureError,
            "robot",
            doc.root,
            "the links must form a single tree with exactly one root link (a link that is "
            f"no joint's child); found {len(roots)} roots: "
            f"{', '.join(repr(r) for r in roots)}",
        )
    return roots[0]


# --------------------------------------------------------------------------------------------
# Inertials
# --------------------------------------------------------------------------------------------


def _check_inertial(
    doc: _Doc, link: str, inertial: ET.Element, strict: bool = True, tensor_checks: bool = True
) -> None:
    """Check one ``<inertial>``; ``strict=False`` (a link that does not move with the actuated
    chain) only requires a finite mass >= 0 kg and finite entries."""
    owner = f"link {link!r}"
    cls = URDFInertialError
    _check_origin(doc, cls, owner, inertial)
    mass_req = "mass must be a finite number > 0 kg" if strict else (
        "mass must be a finite number >= 0 kg")
    mass_el = inertial.find("mass")
    if mass_el is None:
        doc.fail(cls, owner, inertial, f"{mass_req}; the <inertial> has no <mass value='...'/>")
    (mass,) = _floats(doc, cls, owner, mass_el, "value", mass_req)
    if not (mass > 0.0 if strict else mass >= 0.0):
        doc.fail(cls, owner, mass_el, f"{mass_req}; got value={mass_el.get('value')!r}")

    inertia_el = inertial.find("inertia")
    if inertia_el is None:
        doc.fail(
            cls,
            owner,
            inertial,
            "an <inertial> must contain <inertia ixx ixy ixz iyy iyz izz/> (kg m^2)",
        )
    v = {
        k: _floats(doc, cls, owner, inertia_el, k, f"inertia {k} must be a finite number (kg m^2)")[
            0
        ]
        for k in _INERTIA_KEYS
    }
    # URDF gives the six independent entries, so the tensor is symmetric by construction.
    tensor = np.array(
        [
            [v["ixx"], v["ixy"], v["ixz"]],
            [v["ixy"], v["iyy"], v["iyz"]],
            [v["ixz"], v["iyz"], v["izz"]],
        ]
    )
    if not (strict and tensor_checks):
        return
    trace = float(np.trace(tensor))
    eig = np.linalg.eigvalsh(tensor)  # ascending
    given = ", ".join(f"{k}={v[k]:g}" for k in _INERTIA_KEYS)
    shown = "[" + ", ".join(f"{e:.6g}" for e in eig) + "]"
    if eig[0] < -INERTIA_EIGENVALUE_TOL * max(1.0, trace):
        doc.fail(
            cls,
            owner,
            inertia_el,
            "the inertia tensor must be symmetric positive semi-definite (every eigenvalue "
            f">= -{INERTIA_EIGENVALUE_TOL:g} * max(1, trace) kg m^2); got {given}, "
            f"eigenvalues {shown} kg m^2",
        )
    a, b, c = (float(e) for e in eig)
    if a + b < c - INERTIA_TRIANGLE_TOL * trace:
        doc.fail(
            cls,
            owner,
            inertia_el,
            "the principal moments of inertia must satisfy the triangle inequality "
            f"I_a + I_b >= I_c (tolerance {INERTIA_TRIANGLE_TOL:g} * trace); got {given}, "
            f"principal moments {shown} kg m^2, {a:.6g} + {b:.6g} < {c:.6g}",
        )


# --------------------------------------------------------------------------------------------
# Joints
# --------------------------------------------------------------------------------------------


def _units(jtype: str) -> tuple[str, str, str]:
    """(position, effort, velocity) units of a joint type."""
    if jtype == "prismatic":
        return "m", "N", "m/s"
    if jtype in ("revolute", "continuous"):
        return "rad", "N m", "rad/s"
    return "rad or m", "N m or N", "rad/s or m/s"


def _check_joint(doc: _Doc, joint: _Joint) -> None:
    owner = f"joint {joint.name!r}"
    cls = URDFJointError
    elem = joint.elem
    pos_u, eff_u, vel_u = _units(joint.type)
    _check_origin(doc, cls, owner, elem)

    axis = elem.find("axis")
    if axis is not None:
        req = (
            f"axis must be a unit vector: 3 finite numbers with |norm - 1| <= {AXIS_NORM_TOL:g}"
            if joint.type != "fixed"
            else "axis xyz must be 3 finite numbers"
        )
        xyz = _floats(doc, cls, owner, axis, "xyz", req, count=3, default=(1.0, 0.0, 0.0))
        norm = math.sqrt(sum(x * x for x in xyz))
        if joint.type != "fixed" and not abs(norm - 1.0) <= AXIS_NORM_TOL:
            doc.fail(cls, owner, axis, f"{req}; got xyz={axis.get('xyz')!r} (norm {norm:.9g})")

    limit = elem.find("limit")
    if limit is None:
        if joint.type in ("revolute", "prismatic"):
            doc.fail(
                cls,
                owner,
                elem,
                f"a {joint.type} joint must have <limit lower upper effort velocity/> "
                f"(lower <= upper in {pos_u}, effort >= 0 {eff_u}, velocity >= 0 {vel_u})",
            )
    else:
        lower_req = f"limit lower must be a finite number ({pos_u})"
        upper_req = f"limit upper must be a finite number ({pos_u})"
        (lower,) = _floats(doc, cls, owner, limit, "lower", lower_req, default=(0.0,))
        (upper,) = _floats(doc, cls, owner, limit, "upper", upper_req, default=(0.0,))
        if lower > upper:
            doc.fail(
                cls,
                owner,
                limit,
                f"limit lower must be <= upper ({pos_u}); got lower={lower:g} > upper={upper:g}",
            )
        for key, unit in (("effort", eff_u), ("velocity", vel_u)):
            req = f"limit {key} must be a finite number >= 0 {unit}"
            (value,) = _floats(doc, cls, owner, limit, key, req)
            if value < 0.0:
                doc.fail(cls, owner, limit, f"{req}; got {key}={limit.get(key)!r}")

    dynamics = elem.find("dynamics")
    if dynamics is not None:
        for key, unit in (("damping", f"{eff_u} per {vel_u}"), ("friction", eff_u)):
            req = f"dynamics {key} must be a finite number >= 0 ({unit})"
            (value,) = _floats(doc, cls, owner, dynamics, key, req, default=(0.0,))
            if value < 0.0:
                doc.fail(cls, owner, dynamics, f"{req}; got {key}={dynamics.get(key)!r}")

    safety = elem.find("safety_controller")
    if safety is not None:
        for key, default in (
            ("soft_lower_limit", (0.0,)),
            ("soft_upper_limit", (0.0,)),
            ("k_position", (0.0,)),
            ("k_velocity", None),
        ):
            _floats(
                doc,
                cls,
                owner,
                safety,
                key,
                f"safety_controller {key} must be a finite number",
                default=default,
            )

    calibration = elem.find("calibration")
    if calibration is not None:
        for key in ("rising", "falling"):
            _floats(
                doc,
                cls,
                owner,
                calibration,
                key,
                f"calibration {key} must be a finite number ({pos_u})",
                default=(0.0,),
            )

    mimic = elem.find("mimic")
    if mimic is not None:
        target = joint.mimic or ""
        if target not in doc.joints or target == joint.name:
            doc.fail(
                cls,
                owner,
                mimic,
                "mimic joint must name another joint of the file; got "
                f"joint={mimic.get('joint')!r}",
            )
        if doc.joints[target].type == "fixed":
            doc.fail(
                cls, owner, mimic, f"mimic joint must name a non-fixed joint; {target!r} is fixed"
            )
        _floats(
            doc,
            cls,
            owner,
            mimic,
            "multiplier",
            "mimic multiplier must be a finite number",
            default=(1.0,),
        )
        _floats(
            doc, cls, owner, mimic, "offset", "mimic offset must be a finite number", default=(0.0,)
        )


# --------------------------------------------------------------------------------------------
# Visuals, collisions, materials
# --------------------------------------------------------------------------------------------


def _check_color(doc: _Doc, cls: type[URDFError], owner: str, material: ET.Element) -> None:
    color = material.find("color")
    if color is None:
        return
    req = "color rgba must be 4 finite numbers in [0, 1]"
    rgba = _floats(doc, cls, owner, color, "rgba", req, count=4)
    if not all(0.0 <= c <= 1.0 for c in rgba):
        doc.fail(cls, owner, color, f"{req}; got rgba={color.get('rgba')!r}")


def _check_shape(doc: _Doc, link: str, part: ET.Element) -> None:
    owner = f"link {link!r} <{part.tag}>"
    cls = URDFGeometryError
    _check_origin(doc, cls, owner, part)
    geometry = part.find("geometry")
    if geometry is None:
        doc.fail(cls, f"link {link!r}", part, f"a <{part.tag}> must contain a <geometry> element")
    shapes = list(geometry)
    if len(shapes) != 1 or shapes[0].tag not in _GEOMETRY_TYPES:
        found = ", ".join(f"<{s.tag}>" for s in shapes) or "nothing"
        doc.fail(
            cls,
            owner,
            geometry,
            f"<geometry> must contain exactly one of {', '.join(_GEOMETRY_TYPES)}; found {found}",
        )
    shape = shapes[0]
    sizes: dict[str, int] = {
        "box": {"size": 3},
        "cylinder": {"radius": 1, "length": 1},
        "sphere": {"radius": 1},
    }.get(shape.tag, {})
    for key, count in sizes.items():
        what = "a finite number" if count == 1 else f"{count} finite numbers"
        req = f"{shape.tag} {key} must be {what} >= 0 m"
        values = _floats(doc, cls, owner, shape, key, req, count=count)
        if not all(x >= 0.0 for x in values):
            doc.fail(cls, owner, shape, f"{req}; got {key}={shape.get(key)!r}")
    if shape.tag == "mesh":
        if not shape.get("filename"):
            doc.fail(cls, owner, shape, "a <mesh> needs a non-empty 'filename' attribute")
        _floats(
            doc,
            cls,
            owner,
            shape,
            "scale",
            "mesh scale must be 3 finite numbers",
            count=3,
            default=(1.0, 1.0, 1.0),
        )
    material = part.find("material") if part.tag == "visual" else None
    if material is not None:
        _check_color(doc, cls, owner, material)


# --------------------------------------------------------------------------------------------
# NaN/inf anywhere
# --------------------------------------------------------------------------------------------


def _sweep_nonfinite(doc: _Doc) -> None:
    """Reject NaN/inf in every numeric attribute of the file, whatever element holds it."""
    parent_of = {child: par for par in doc.root.iter() for child in par}
    for elem in doc.root.iter():
        for key, raw in elem.attrib.items():
            if key not in _NUMERIC_ATTRS:
                continue
            tokens = raw.split()
            if not tokens or not all(_is_number(t) for t in tokens):
                continue  # not numeric (e.g. a xacro expression): the parsers will complain
            if all(math.isfinite(float(t)) for t in tokens):
                continue
            chain = [elem]
            while chain[-1] in parent_of and parent_of[chain[-1]] is not doc.root:
                chain.append(parent_of[chain[-1]])
            tags = {e.tag for e in chain}
            top = chain[-1]
            owner = f"{top.tag} {top.get('name', top.get('reference', '?'))!r}"
            if "inertial" in tags:
                cls: type[URDFError] = URDFInertialError
            elif top.tag == "joint":
                cls = URDFJointError
            elif tags & {"visual", "collision"}:
                cls = URDFGeometryError
            else:
                cls = URDFNumericError
            doc.fail(cls, owner, elem, f"{key} must be finite numbers; got {key}={raw!r}")


# --------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------


def validate_urdf(
    path: str | os.PathLike,
    *,
    tip_frame: str | None = None,
    n_actuated: int | None = None,
    base_link: str | None = None,
    locked_joints: Collection[str] = (),
    physical_inertia: bool = True,
) -> None:
    """Check a URDF file for the errors that yourdfpy and Pinocchio let through.

    The checks, in order (the first failure raises):

    1. the file exists and is well-formed XML with a ``<robot name=...>`` root;
    2. link and joint names are present and unique, joint types are valid, every joint's parent
       and child link exist;
    3. the links and joints form a tree: no cycle, each link the child of at most one joint,
       exactly one root link;
    4. every ``<inertial>``: mass finite and > 0 kg; the six inertia entries present and finite
       (kg m^2); the tensor positive semi-definite (eigenvalues
       ``>= -INERTIA_EIGENVALUE_TOL * max(1, trace)``); the principal moments satisfy the triangle
       inequality ``I_a + I_b >= I_c - INERTIA_TRIANGLE_TOL * trace`` (a thin rod, zero about its
       axis, is legal); origin xyz (m) and rpy (rad) finite;
    5. every joint: a non-fixed joint's ``<axis>`` is a finite unit vector
       (``|norm - 1| <= AXIS_NORM_TOL``; absent means ``1 0 0``); revolute and prismatic joints
       have a ``<limit>``; limit values finite, ``lower <= upper`` (rad or m), ``effort >= 0``
       (N m or N), ``velocity >= 0`` (rad/s or m/s); dynamics damping and friction finite and
       >= 0; safety controller, calibration and mimic values finite; a mimic names another
       non-fixed joint; origin finite;
    6. every ``<visual>``/``<collision>``: exactly one box, cylinder, sphere or mesh; sizes
       finite and >= 0 m; mesh filename present and scale finite; colours in [0, 1];
    7. no NaN or infinity in any numeric attribute anywhere in the file;
    8. ``base_link`` (if given) is a link; ``tip_frame`` (if given) is a link below the root, or
       below ``base_link`` when given;
    9. ``n_actuated`` (if given) equals the number of non-fixed, non-mimic joints on the chain
       from the root (or ``base_link``) to ``tip_frame``; without ``tip_frame``, in the whole tree
       (or the subtree of ``base_link``);
    10. yourdfpy can load the file (``build_scene_graph=False, load_meshes=False``).

    Args:
        path: the URDF file.
        tip_frame: name of the link at the finger tip, if the caller needs one.
        n_actuated: required number of actuated (non-fixed, non-mimic) joints on the chain.
        base_link: name of the link the chain starts from (default: the URDF's root link).
        locked_joints: joints the caller will lock. With ``tip_frame``, the full inertial
            checks (4.) apply to the links that move with the actuated chain: the subtree below
            its first actuated, unlocked joint. Other links (a hand's palm and locked fingers,
            whose placeholder inertias often break the triangle inequality) only need a finite
            mass >= 0 kg and finite entries: they do not enter the chain's dynamics.
        physical_inertia: False skips the positive-semi-definite and triangle-inequality checks
            (for a caller that repairs the tensors, see softslip.robot.loader).

    Raises:
        URDFSyntaxError: missing/unreadable file, malformed XML (with line and column), wrong root
            element, or yourdfpy failing to parse the file.
        URDFStructureError: bad names, missing parent/child link, cycle, several parents or roots.
        URDFInertialError: invalid mass, inertia tensor or inertial origin.
        URDFJointError: invalid joint type, axis, limit, dynamics, mimic or origin.
        URDFGeometryError: invalid visual or collision geometry, origin or colour.
        URDFNumericError: NaN/inf in a numeric attribute not covered by the above.
        URDFFrameError: ``tip_frame``/``base_link`` missing or unreachable, or wrong joint count.
        ParameterError: ``tip_frame``, ``base_link`` or ``n_actuated`` has a wrong type or value.

    Every message names the file, the link or joint (and the element's line), the bad value and
    what would be valid.
    """
    for arg, value in (("tip_frame", tip_frame), ("base_link", base_link)):
        if value is not None and not (isinstance(value, str) and value):
            raise ParameterError(f"{arg} must be a non-empty link name or None; got {value!r}")
    if n_actuated is not None and (
        isinstance(n_actuated, bool) or not isinstance(n_actuated, int) or n_actuated < 0
    ):
        raise ParameterError(f"n_actuated must be an int >= 0 or None; got {n_actuated!r}")

    file = Path(os.fspath(path))
    if not file.is_file():
        what = "is not a file" if file.exists() else "does not exist"
        raise URDFSyntaxError(f"{file}: the URDF file {what}; give the path of a .urdf file")
    root, lines = _parse_xml(file)
    doc = _Doc(path=str(file), root=root, lines=lines)

    _collect(doc)
    root_link = _check_tree(doc)
    dynamic = _moving_links(doc, root_link, tip_frame, base_link, set(locked_joints))
    for name, link in doc.links.items():
        for inertial in link.findall("inertial")[:1]:
            strict = dynamic is None or name in dynamic
            _check_inertial(doc, name, inertial, strict=strict, tensor_checks=physical_inertia)
        if len(link.findall("inertial")) > 1:
            doc.fail(
                URDFInertialError,
                f"link {name!r}",
                link.findall("inertial")[1],
                "a link may have at most one <inertial>",
            )
    for joint in doc.joints.values():
        _check_joint(doc, joint)
    for name, link in doc.links.items():
        for part in (*link.findall("visual"), *link.findall("collision")):
            _check_shape(doc, name, part)
    for material in root.findall("material"):
        _check_color(doc, URDFGeometryError, f"material {material.get('name')!r}", material)
    _sweep_nonfinite(doc)
    _check_chain(doc, root_link, tip_frame=tip_frame, n_actuated=n_actuated, base_link=base_link)
    _check_yourdfpy(file)


def _check_chain(
    doc: _Doc,
    root_link: str,
    *,
    tip_frame: str | None,
    n_actuated: int | None,
    base_link: str | None,
) -> None:
    parent_joint = {j.child: j for j in doc.joints.values()}
    names = list(doc.links)
    if base_link is not None and base_link not in doc.links:
        doc.fail(
            URDFFrameError,
            f"base_link {base_link!r}",
            None,
            f"no link named {base_link!r}; base_link must be the name of a link "
            f"({_close_names(base_link, names)})",
        )
    start = base_link if base_link is not None else root_link
    if tip_frame is not None:
        if tip_frame not in doc.links:
            doc.fail(
                URDFFrameError,
                f"tip_frame {tip_frame!r}",
                None,
                f"no link named {tip_frame!r}; tip_frame must be the name of a link "
                f"({_close_names(tip_frame, names)})",
            )
        chain: list[_Joint] = []  # from the tip up
        link = tip_frame
        while link != start:
            if link not in parent_joint:
                path_up = " <- ".join([tip_frame, *(j.parent for j in chain)])
                doc.fail(
                    URDFFrameError,
                    f"tip_frame {tip_frame!r}",
                    None,
                    f"the tip is not below base_link {start!r}; tip_frame must be a "
                    f"descendant of base_link (the tip's ancestors: {path_up})",
                )
            chain.append(parent_joint[link])
            link = parent_joint[link].parent
        chain.reverse()
        where = f"the chain {start!r} -> {tip_frame!r}"
    else:
        chain = []
        todo = [start]
        while todo:
            link = todo.pop()
            for j in doc.joints.values():
                if j.parent == link:
                    chain.append(j)
                    todo.append(j.child)
        where = f"the tree below {start!r}"
    if n_actuated is not None:
        actuated = [j.name for j in chain if j.actuated]
        if len(actuated) != n_actuated:
            owner = f"tip_frame {tip_frame!r}" if tip_frame is not None else "robot"
            doc.fail(
                URDFFrameError,
                owner,
                None,
                f"n_actuated={n_actuated} actuated joints required, but {where} has "
                f"{len(actuated)} actuated (non-fixed, non-mimic) joints: "
                f"{', '.join(repr(a) for a in actuated) or 'none'}",
            )


def _moving_links(
    doc: _Doc, root_link: str, tip_frame: str | None, base_link: str | None, locked: set[str]
) -> set[str] | None:
    """Links below the first actuated, unlocked joint of the chain to the tip (None: all)."""
    if tip_frame is None or tip_frame not in doc.links:
        return None
    parent_joint = {j.child: j for j in doc.joints.values()}
    chain = []
    link = tip_frame
    start = base_link if base_link in doc.links else root_link
    while link != start and link in parent_joint:
        chain.append(parent_joint[link])
        link = parent_joint[link].parent
    first = next((j for j in reversed(chain) if j.actuated and j.name not in locked), None)
    if first is None:
        return None
    children: dict[str, list[str]] = {}
    for j in doc.joints.values():
        children.setdefault(j.parent, []).append(j.child)
    out, todo = set(), [first.child]
    while todo:
        link = todo.pop()
        out.add(link)
        todo.extend(children.get(link, ()))
    return out


def _yourdfpy_stamp(file: Path) -> Path | None:
    """Where a pass of :func:`_check_yourdfpy` on this exact file content is remembered.

    yourdfpy imports trimesh (about 1 s), which would dominate the start of every run. Its
    verdict depends only on the file's bytes and on yourdfpy's version, so a pass is recorded
    as an empty file named by both under ``$SOFTSLIP_CACHE_DIR`` (default
    ``$XDG_CACHE_HOME/softslip`` or ``~/.cache/softslip``); ``SOFTSLIP_CACHE_DIR=off`` disables
    it. Failures are never recorded, so a bad file always gets yourdfpy's own message.
    """
    import hashlib

    from .._cache import cache_dir

    root = cache_dir()
    if root is None:
        return None
    try:
        from ..provenance import installed_version

        version = installed_version("yourdfpy")
        digest = hashlib.sha256(file.read_bytes() + version.encode()).hexdigest()
    except (OSError, ImportError):  # ImportError: importlib.metadata.PackageNotFoundError
        return None
    return root / "yourdfpy-ok" / digest


def _check_yourdfpy(file: Path) -> None:
    """Let yourdfpy parse the file (no scene graph, no meshes) and convert its errors."""
    # the stamp only saves yourdfpy's import: once it is loaded, parsing is cheap, so ask it
    stamp = None if "yourdfpy" in sys.modules else _yourdfpy_stamp(file)
    if stamp is not None and stamp.is_file():
        return
    import yourdfpy  # imported lazily: it pulls in trimesh

    try:
        yourdfpy.URDF.load(str(file), build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises KeyError, TypeError, ValueError, ...
        raise URDFSyntaxError(
            f"{file}: yourdfpy cannot parse the URDF: {type(exc).__name__}: {exc}"
        ) from exc
    if stamp is not None:
        try:
            stamp.parent.mkdir(parents=True, exist_ok=True)
            stamp.touch()
        except OSError:  # a read-only cache: just check again next time
            pass
