"""A variant of the paper's finger whose links 2 and 3 are an STL and a DAE mesh (for tests)."""

from __future__ import annotations

import json
import re
import struct
from pathlib import Path

import numpy as np
from synthetic_run import FINGER_URDF

STL_RGBA = (0.6, 0.8, 0.1, 1.0)  # link 2, a binary STL, scaled 1 x 1 x 2 in the URDF
DAE_RGBA = (0.85, 0.35, 0.55, 1.0)  # link 3, a COLLADA file

_CORNERS = np.array([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)], dtype=float)
# two triangles per face, counter-clockwise seen from outside
_FACES = [
    (0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4),
    (2, 6, 3), (3, 6, 7), (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5),
]  # fmt: skip


def box_vertices(half: tuple[float, float, float]) -> np.ndarray:
    return _CORNERS * np.asarray(half)


def write_box_stl(path: Path, half: tuple[float, float, float]) -> None:
    """A binary STL of a box centred at the origin with half sizes ``half``."""
    v = box_vertices(half)
    out = bytearray(b"softslip test box".ljust(80, b" ") + struct.pack("<I", len(_FACES)))
    for a, b, c in _FACES:
        n = np.cross(v[b] - v[a], v[c] - v[a])
        n /= np.linalg.norm(n)
        out += struct.pack("<12fH", *n, *v[a], *v[b], *v[c], 0)
    path.write_bytes(bytes(out))


def write_box_dae(path: Path, half: tuple[float, float, float]) -> None:
    """A minimal COLLADA 1.4.1 box (no material of its own)."""
    v = " ".join(f"{x:g}" for x in box_vertices(half).ravel())
    p = " ".join(str(i) for face in _FACES for i in face)
    path.write_text(
        f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g" name="g"><mesh>
    <source id="g-pos"><float_array id="g-pos-array" count="24">{v}</float_array>
      <technique_common><accessor source="#g-pos-array" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#g-vtx" offset="0"/>
      <p>{p}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
""",
        encoding="utf-8",
    )


def use_mesh_finger(run_dir: Path) -> Path:
    """Rewrite ``run_dir``'s summary to a finger whose links 2 and 3 are meshes; return the URDF."""
    models = run_dir / "models"
    (models / "meshes").mkdir(parents=True, exist_ok=True)
    write_box_stl(models / "meshes" / "link2.stl", (0.008, 0.008, 0.05))  # x2 in z by the URDF
    write_box_dae(models / "link3.dae", (0.008, 0.008, 0.1))
    urdf = FINGER_URDF.read_text()
    stl = " ".join(f"{c:g}" for c in STL_RGBA)
    dae = " ".join(f"{c:g}" for c in DAE_RGBA)
    urdf = urdf.replace(
        '<material name="base_grey">',
        f'<material name="stl_col"><color rgba="{stl}"/></material>'
        f'<material name="dae_col"><color rgba="{dae}"/></material><material name="base_grey">',
    )
    urdf = re.sub(
        r'(<link name="link2">.*?<visual><origin xyz="0 0 0.1"/>)<geometry>.*?</geometry>'
        r'<material name="finger_blue"/>',
        r'\1<geometry><mesh filename="package://meshes/link2.stl" scale="1 1 2"/></geometry>'
        r'<material name="stl_col"/>',
        urdf,
        count=1,
        flags=re.S,
    )
    urdf = re.sub(
        r'(<link name="link3">.*?<visual><origin xyz="0 0 0.1"/>)<geometry>.*?</geometry>'
        r'<material name="finger_blue"/>',
        r'\1<geometry><mesh filename="link3.dae"/></geometry><material name="dae_col"/>',
        urdf,
        count=1,
        flags=re.S,
    )
    assert "link2.stl" in urdf and "link3.dae" in urdf
    path = models / "mesh_finger.urdf"
    path.write_text(urdf)
    summary_path = run_dir / "summary.json"
    summary = json.loads(summary_path.read_text())
    summary["scene"]["finger"]["urdf"] = str(path)
    summary["scene"]["finger"]["package_dirs"] = [str(models)]
    summary_path.write_text(json.dumps(summary))
    return path
