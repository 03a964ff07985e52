"""The finger's visual model: URDF visual elements, posed by Pinocchio forward kinematics.

The finger is loaded with ``pinocchio.buildModelsFromUrdf(urdf, package_dirs,
geometry_types=VISUAL)``; the ``locked_joints`` of the summary are removed with
``pinocchio.buildReducedModel``; the remaining joints named in ``joint_names`` take ``q[:, :nq]``
in that order, and the model's base is placed at ``base_xyz`` / ``base_rpy`` in the world.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ReplayError
from .run import FingerSpec

#: Opacity of the visual elements attached to the tip frame, so that the contact disc under the
#: (rigidly drawn, interpenetrating) soft tip stays visible.
TIP_OPACITY = 0.45

MESH_FORMATS = {".stl": "stl", ".dae": "dae", ".obj": "obj"}


@dataclass(frozen=True)
class VisualPart:
    """One drawable piece of a URDF visual element.

    ``kind`` is ``"box"`` (``size`` = 3 lengths), ``"sphere"`` (``size[0]`` = radius),
    ``"ellipsoid"`` (``size`` = radii), ``"cylinder"`` / ``"cone"`` (``size`` = radius, length), or
    ``"mesh"`` (``mesh_path``, ``mesh_format``). ``offset`` is its pose in the geometry frame
    (4 x 4), with any mesh scale folded in. ``rgba`` is the colour of the URDF material.
    """

    kind: str
    size: tuple[float, ...]
    offset: np.ndarray
    rgba: tuple[float, float, float, float]
    mesh_path: Path | None = None
    mesh_format: str | None = None


@dataclass(frozen=True)
class VisualGeometry:
    """A visual element of the finger: a node name, its parts, and whether it moves."""

    name: str
    parts: tuple[VisualPart, ...]
    static: bool
    on_tip: bool


def _rpy_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


@contextlib.contextmanager
def _native_stderr_captured() -> Iterator[Callable[[], str]]:
    """Capture what C++ code (urdfdom) writes to file descriptor 2 within the block.

    Yields a function that returns the captured text (valid after the block, also on error).
    """
    text = {"value": ""}
    try:
        saved = os.dup(2)
    except OSError:  # no stderr at all
        yield lambda: text["value"]
        return
    with tempfile.TemporaryFile() as tmp:
        sys.stderr.flush()
        os.dup2(tmp.fileno(), 2)
        try:
            yield lambda: text["value"]
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            text["value"] = tmp.read().decode("utf-8", "replace").strip()


def _node_name(name: str) -> str:
    cleaned = "".join(c if c.isalnum() or c in "_-." else "_" for c in name)
    return cleaned or "geometry"


class FingerVisual:
    """Pinocchio model + visual geometry of the finger, with world placements per configuration."""

    def __init__(self, spec: FingerSpec) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            import pinocchio as pin
        self._pin = pin
        urdf = str(spec.urdf)
        try:
            with _native_stderr_captured() as captured:
                model, vmodel = pin.buildModelsFromUrdf(
                    urdf,
                    [str(p) for p in spec.package_dirs],
                    geometry_types=pin.GeometryType.VISUAL,
                )
        except (RuntimeError, ValueError, OSError, TypeError) as exc:
            detail = " ".join(f"{captured()} {exc}".split())
            raise ReplayError(f"{urdf}: cannot load the finger URDF ({detail})") from exc
        if spec.locked_joints:
            ids = []
            ref = pin.neutral(model)
            for name, value in spec.locked_joints.items():
                jid = model.getJointId(name)
                if jid >= model.njoints:
                    raise ReplayError(f"{urdf}: locked joint {name!r} is not in the URDF")
                self._set_joint(ref, model, jid, value, urdf)
                ids.append(jid)
            try:
                model, vmodel = pin.buildReducedModel(model, vmodel, ids, ref)
            except (RuntimeError, ValueError) as exc:
                raise ReplayError(
                    f"{urdf}: cannot lock joints {sorted(spec.locked_joints)}"
                ) from exc
        self.model = model
        self.visual_model = vmodel
        self.data = model.createData()
        self.visual_data = pin.GeometryData(vmodel)
        self.joint_ids: list[int] = []
        for name in spec.joint_names:
            jid = model.getJointId(name)
            if jid >= model.njoints:
                raise ReplayError(f"{urdf}: joint {name!r} of 'joint_names' is not in the URDF")
            if model.joints[jid].nv != 1:
                raise ReplayError(f"{urdf}: joint {name!r} is not a one-degree-of-freedom joint")
            self.joint_ids.append(jid)
        if not model.existFrame(spec.tip_frame):
            raise ReplayError(f"{urdf}: tip frame {spec.tip_frame!r} is not in the URDF")
        self.tip_frame_id = model.getFrameId(spec.tip_frame)
        self.base = np.eye(4)
        self.base[:3, :3] = _rpy_matrix(spec.base_rpy)
        self.base[:3, 3] = spec.base_xyz
        self.urdf = spec.urdf
        self.geometries = self._collect_geometries()

    @staticmethod
    def _set_joint(q: np.ndarray, model, jid: int, value: float, urdf: str) -> None:
        joint = model.joints[jid]
        if joint.nq == 1:
            q[joint.idx_q] = value
        elif joint.nq == 2 and joint.nv == 1:  # continuous joint stored as (cos, sin)
            q[joint.idx_q] = math.cos(value)
            q[joint.idx_q + 1] = math.sin(value)
        else:
            raise ReplayError(f"{urdf}: joint {model.names[jid]!r} is not a 1-DoF joint")

    def configuration(self, joint_values: np.ndarray) -> np.ndarray:
        """The Pinocchio configuration for joint values in ``joint_names`` order."""
        q = self._pin.neutral(self.model)
        for jid, value in zip(self.joint_ids, joint_values, strict=True):
            self._set_joint(q, self.model, jid, float(value), str(self.urdf))
        return q

    def placements(self, joint_values: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
        """World placements (4 x 4) of every visual geometry and of the tip frame."""
        pin = self._pin
        q = self.configuration(joint_values)
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.visual_model, self.visual_data)
        pin.updateFramePlacement(self.model, self.data, self.tip_frame_id)
        poses = [self.base @ m.homogeneous for m in self.visual_data.oMg]
        tip = self.base @ self.data.oMf[self.tip_frame_id].homogeneous
        return poses, tip

    def _collect_geometries(self) -> list[VisualGeometry]:
        out: list[VisualGeometry] = []
        used: set[str] = set()
        tip_parent = self.model.frames[self.tip_frame_id].parentJoint
        for gobj in self.visual_model.geometryObjects:
            name = _node_name(gobj.name)
            while name in used:
                name += "_"
            used.add(name)
            on_tip = gobj.parentFrame == self.tip_frame_id or (
                gobj.parentJoint == tip_parent
                and np.allclose(
                    gobj.placement.translation,
                    self.model.frames[self.tip_frame_id].placement.translation,
                )
            )
            rgba = tuple(float(c) for c in np.asarray(gobj.meshColor).ravel()[:4])
            if len(rgba) != 4 or not all(math.isfinite(c) for c in rgba):
                rgba = (0.7, 0.7, 0.7, 1.0)
            parts = self._parts(gobj, rgba)
            if parts:
                out.append(VisualGeometry(name, parts, gobj.parentJoint == 0, on_tip))
        return out

    def _parts(self, gobj, rgba) -> tuple[VisualPart, ...]:
        import coal

        geom = gobj.geometry
        scale = np.asarray(gobj.meshScale, dtype=float).ravel()
        mesh_path = Path(gobj.meshPath) if gobj.meshPath else None
        eye = np.eye(4)
        if mesh_path is not None and mesh_path.suffix.lower() in MESH_FORMATS:
            if not mesh_path.is_file():
                raise ReplayError(f"{self.urdf}: mesh {mesh_path} of {gobj.name!r} not found")
            offset = np.diag([*scale, 1.0])
            fmt = MESH_FORMATS[mesh_path.suffix.lower()]
            return (VisualPart("mesh", (), offset, rgba, mesh_path, fmt),)
        if isinstance(geom, coal.Box):
            size = tuple(float(2 * h * s) for h, s in zip(geom.halfSide, scale))
            return (VisualPart("box", size, eye, rgba),)
        if isinstance(geom, coal.Sphere):
            return (VisualPart("sphere", (float(geom.radius),), eye, rgba),)
        if isinstance(geom, coal.Ellipsoid):
            return (VisualPart("ellipsoid", tuple(float(r) for r in geom.radii), eye, rgba),)
        if isinstance(geom, coal.Cylinder | coal.Cone | coal.Capsule):
            r, length = float(geom.radius), float(2 * geom.halfLength)
            kind = "cone" if isinstance(geom, coal.Cone) else "cylinder"
            parts = [VisualPart(kind, (r, length), eye, rgba)]
            if isinstance(geom, coal.Capsule):
                for z in (-length / 2, length / 2):
                    cap = np.eye(4)
                    cap[2, 3] = z
                    parts.append(VisualPart("sphere", (r,), cap, rgba))
            return tuple(parts)
        warnings.warn(
            f"{self.urdf}: visual geometry {gobj.name!r} ({type(geom).__name__}) is not drawn",
            stacklevel=3,
        )
        return ()
