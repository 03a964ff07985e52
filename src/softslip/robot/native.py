"""The native Pinocchio pass: Pinocchio's C++ algorithms called from compiled code.

:meth:`softslip.robot.finger.Finger.compute` needs eight Pinocchio calls per state (forward
kinematics, joint Jacobians, the tip frame's placement, Jacobian, classical acceleration and
velocity, CRBA, RNEA). Through Pinocchio's Python bindings each call costs a few microseconds of
argument conversion, more than the arithmetic of a 3-joint chain. This module compiles
``pin_terms.cpp`` (beside this file) once per installation against the headers of the installed
Pinocchio, and the step kernels call it from numba (:mod:`softslip._native_kernels`), so a
Pinocchio pass costs one compiled call.

Pinocchio stays the one source of rigid-body terms: the C++ file uses Pinocchio's own algorithm
templates, on a model rebuilt from the Python model's numbers. Compiled here rather than in
Pinocchio's wheel, a vectorised sum may add in another order: the terms equal the Python API's
to round-off (bit for bit on the built-in fingers; 1 ulp of M on a perturbed paper finger;
tests/robot/test_native.py checks every output against the Python API).

Build and cache (decisions):

* **When:** on the first pass of a finger in a process (:func:`plant_for`); about a minute of
  one core (g++ -O2), once per installed Pinocchio and compiler. A process that finds the
  library built loads it in milliseconds.
* **Where:** ``<softslip cache>/native/pin_terms-<key>.so`` (softslip._cache: ``$SOFTSLIP_CACHE_DIR``,
  default ``~/.cache/softslip``). The key hashes this source, the compiler's version, the flags
  and Pinocchio's and Eigen's headers' version files, so an upgrade builds afresh. The library is
  written to a temporary name and renamed (atomic); concurrent processes (a study's workers)
  serialise on a lock file, so it is built once.
* **Without it:** no C++ compiler (``$CXX``, else ``c++``/``g++``), no Pinocchio or Eigen headers
  (the ``cmeel-eigen`` dependency provides Eigen's), a failed compile, a finger joint other than
  1-DOF revolute or prismatic, ``SOFTSLIP_NATIVE=off`` or ``SOFTSLIP_CACHE_DIR=off``: the finger
  uses Pinocchio's Python API, which gives the same numbers more slowly. :func:`status` says which
  and why (``softslip bench`` prints it).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
import weakref
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("pin_terms.cpp")
FLAGS = ("-O2", "-std=c++17", "-shared", "-fPIC", "-DNDEBUG", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12")

# joint kinds of pin_terms.cpp's ss_plant_new, by Pinocchio's shortname
JOINT_CODES = {
    "JointModelRX": 0,
    "JointModelRY": 1,
    "JointModelRZ": 2,
    "JointModelRevoluteUnaligned": 3,
    "JointModelPX": 4,
    "JointModelPY": 5,
    "JointModelPZ": 6,
    "JointModelPrismaticUnaligned": 7,
}

_LIB: ctypes.CDLL | None = None
_STATUS: str | None = None  # None: not tried yet


def _prefix() -> Path | None:
    """The install prefix holding Pinocchio's headers (``include/pinocchio``), or None."""
    import pinocchio

    for parent in Path(pinocchio.__file__).resolve().parents:
        if (parent / "include" / "pinocchio" / "algorithm" / "crba.hpp").is_file():
            return parent
    return None


def _compiler() -> str | None:
    cxx = os.environ.get("CXX")
    if cxx:
        return shutil.which(cxx)
    return shutil.which("c++") or shutil.which("g++")


def _build_inputs():
    """(compiler, command without output, cache key) or a reason string."""
    cxx = _compiler()
    if cxx is None:
        return "no C++ compiler found ($CXX, c++ or g++)"
    prefix = _prefix()
    if prefix is None:
        return "Pinocchio's C++ headers were not found next to the pinocchio package"
    inc = prefix / "include"
    eigen = inc / "eigen3"
    if not (eigen / "Eigen" / "Core").is_file():
        return f"Eigen's headers were not found in {eigen} (the cmeel-eigen package provides them)"
    try:
        version = subprocess.run(
            [cxx, "--version"], capture_output=True, text=True, timeout=30, check=True
        ).stdout
    except (OSError, subprocess.SubprocessError) as exc:
        return f"the C++ compiler {cxx} does not run: {exc}"
    h = hashlib.sha256()
    h.update(SOURCE.read_bytes())
    h.update(version.encode())
    h.update(" ".join(FLAGS).encode())
    for f in (inc / "pinocchio" / "config.hpp", eigen / "Eigen" / "src" / "Core" / "util" / "Macros.h"):
        h.update(f.read_bytes() if f.is_file() else b"-")
    cmd = [cxx, *FLAGS, f"-I{inc}", f"-I{eigen}", str(SOURCE)]
    return cxx, cmd, h.hexdigest()[:20]


def library_path() -> Path | None:
    """Where the compiled library is (or would be) cached, or None when it cannot be built."""
    from .._cache import cache_dir

    root = cache_dir()
    inputs = _build_inputs()
    if root is None or isinstance(inputs, str):
        return None
    return _cached(root, inputs[2])


def _cached(root: Path, key: str) -> Path:
    """The library's place in the cache folder ``root`` for the build inputs' ``key``."""
    return root / "native" / f"pin_terms-{key}.so"


def _build(path: Path, cmd: list[str]) -> None:
    """Compile to ``path`` atomically (temporary name, then rename), one process at a time."""
    from .._cache import build_once

    def compile_library() -> None:
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".so.tmp")
        os.close(fd)
        try:
            res = subprocess.run([*cmd, "-o", tmp], capture_output=True, text=True)
            if res.returncode != 0:
                raise RuntimeError(res.stderr.strip().splitlines()[-1:] or ["compile failed"])
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)

    build_once(path, "the native Pinocchio pass (once per installation, about a minute)",
               compile_library)


def load() -> ctypes.CDLL | None:
    """The native library, built on first use; None (see :func:`status`) where unavailable."""
    global _LIB, _STATUS
    if _STATUS is not None:
        return _LIB
    if os.environ.get("SOFTSLIP_NATIVE", "").lower() in ("off", "0", "no"):
        _STATUS = "off (SOFTSLIP_NATIVE=off): Pinocchio's Python API"
        return None
    from .._cache import cache_dir

    root = cache_dir()
    if root is None:
        _STATUS = "off (SOFTSLIP_CACHE_DIR=off: nowhere to keep the build): Pinocchio's Python API"
        return None
    inputs = _build_inputs()  # runs the compiler once (its version is in the key)
    if isinstance(inputs, str):
        _STATUS = f"unavailable ({inputs}): Pinocchio's Python API"
        return None
    path = _cached(root, inputs[2])
    try:
        if not path.is_file():
            _build(path, inputs[1])
        # global: the ahead-of-time kernels bind ss_plant_terms lazily (softslip._aot)
        lib = ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
        lib.ss_plant_new.restype = ctypes.c_void_p
        lib.ss_plant_new.argtypes = [ctypes.c_int64] + [ctypes.c_void_p] * 3 + [
            ctypes.c_void_p,
            ctypes.c_void_p,
            ctypes.c_int64,
            ctypes.c_void_p,
            ctypes.c_void_p,
            ctypes.c_void_p,
        ]
        lib.ss_plant_free.argtypes = [ctypes.c_void_p]
        lib.ss_plant_free.restype = None
    except (OSError, RuntimeError) as exc:
        _STATUS = f"unavailable (build of {path.name} failed: {exc}): Pinocchio's Python API"
        return None
    _LIB, _STATUS = lib, f"native ({path})"
    return _LIB


def library_file() -> str:
    """The path of the loaded library (after :func:`load` returned it)."""
    if _LIB is None:
        raise RuntimeError("the native library is not loaded")
    return str(_LIB._name)


def status() -> str:
    """How the finger's Pinocchio pass runs: ``native (<library>)`` or the reason it does not."""
    load()
    assert _STATUS is not None
    return _STATUS


def _model_arrays(model, frame_id: int):
    """The numbers of a Pinocchio model that ss_plant_new rebuilds it from, or None when a joint
    is not of a kind it knows (JOINT_CODES)."""
    joints = range(1, model.njoints)
    codes = []
    for j in joints:
        code = JOINT_CODES.get(model.joints[j].shortname())
        if code is None or model.joints[j].nq != 1 or model.joints[j].nv != 1:
            return None
        codes.append(code)
    if model.nq != model.nv or model.nv != len(codes):
        return None
    axes = []
    for j, code in zip(joints, codes):
        axes.append(np.asarray(model.joints[j].extract().axis, float) if code in (3, 7) else np.zeros(3))
    place = [
        np.concatenate([model.jointPlacements[j].rotation.ravel(), model.jointPlacements[j].translation])
        for j in joints
    ]
    inert = [
        np.concatenate(
            [[model.inertias[j].mass], model.inertias[j].lever, model.inertias[j].inertia.ravel()]
        )
        for j in joints
    ]
    frame = model.frames[frame_id]
    return dict(
        nj=len(codes),
        types=np.array(codes, dtype=np.int64),
        parents=np.array([model.parents[j] for j in joints], dtype=np.int64),
        place=np.ascontiguousarray(np.concatenate(place), dtype=float),
        axes=np.ascontiguousarray(np.concatenate(axes), dtype=float),
        inert=np.ascontiguousarray(np.concatenate(inert), dtype=float),
        tip_parent=int(frame.parentJoint),
        tip=np.concatenate([frame.placement.rotation.ravel(), frame.placement.translation]),
        gravity=np.array(model.gravity.linear, dtype=float),
        armature=np.ascontiguousarray(np.asarray(model.armature, dtype=float)),
    )


class Plant:
    """A native copy of a finger's Pinocchio model and data (freed with this object).

    Attributes:
        handle: the C++ object's address, passed to the compiled kernels.
        n: joints (model.nv).
    """

    def __init__(self, lib: ctypes.CDLL, arrays: dict) -> None:
        a = arrays
        ptr = lambda x: x.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
        handle = lib.ss_plant_new(
            a["nj"], ptr(a["types"]), ptr(a["parents"]), ptr(a["place"]), ptr(a["axes"]),
            ptr(a["inert"]), a["tip_parent"], ptr(a["tip"]), ptr(a["gravity"]), ptr(a["armature"]),
        )
        if not handle:
            raise MemoryError("the native Pinocchio model could not be created")
        self.handle: int = int(handle)
        self.n: int = a["nj"]
        self._finalizer = weakref.finalize(self, lib.ss_plant_free, ctypes.c_void_p(handle))


def plant_for(model, frame_id: int) -> Plant | None:
    """A native plant of a Pinocchio finger model with its tip frame, or None (Python path)."""
    lib = load()
    if lib is None:
        return None
    arrays = _model_arrays(model, frame_id)
    if arrays is None:
        return None
    return Plant(lib, arrays)


def main(argv: list[str] | None = None) -> int:
    """``python -m softslip.robot.native``: build the library now and print the status."""
    print(status())
    return 0 if _LIB is not None else 1


if __name__ == "__main__":
    raise SystemExit(main())
