"""The ahead-of-time kernels (softslip._aot) against numba's JIT, and their checked calls.

Two compilations of one source: the AOT extension (numba.pycc, built once per installation)
and numba's JIT (``SOFTSLIP_AOT=off``). Same source, same compiler, no fast-math: a whole run
must be the same floats in both. A process that can build the native pass must run the AOT
kernels (else the start-up target silently goes), never import numba for a paper run, and
refuse, not misread, arguments of other types.
"""

from __future__ import annotations

import inspect
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from softslip import _aot
from softslip.robot import native

SRC = Path(_aot.__file__).parent
needs_aot = pytest.mark.skipif(
    native.load() is None, reason=f"no native pass, so no AOT kernels: {native.status()}"
)

# the runs compared bit for bit: halved trials, a stick-to-slip event and a slip stop
# (paper-s1); Eq. 28's band edges (paper-s2-mu0.3); another finger and a line path (finger-edu)
_RUNS = (("paper-s1", 2.0), ("paper-s2-mu0.3", 2.0), ("finger-edu", 1.0))
_RUN_CODE = """
import pickle, sys
from softslip.runner import build_checked
from softslip.scenario import load_scenario
from softslip.simulator import Simulator
from softslip import _aot
out = {"mode": _aot.mode()}
for name, t_end in RUNS:
    setup = build_checked(load_scenario(name).with_overrides({"sim.t_end": t_end}))
    res = Simulator(setup.system, setup.controller).run(setup.x0, setup.dt, setup.t_end)
    out[name] = (res.status, {k: v.copy() for k, v in res.arrays.items()})
sys.stdout.buffer.write(pickle.dumps(out))
"""


def _runs_in_subprocess(env: dict) -> dict:
    import pickle

    code = f"RUNS = {_RUNS!r}\n" + _RUN_CODE
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, env={**os.environ, **env},
        timeout=900, check=False,
    )
    assert res.returncode == 0, res.stderr.decode()[-3000:]
    return pickle.loads(res.stdout)


@needs_aot
def test_this_installation_runs_the_ahead_of_time_kernels():
    """Where the native pass builds, the kernels must come from the AOT extension: a silent
    fall-back to the JIT would keep every number and lose the start-up time."""
    assert _aot.mode() == "aot", _aot.status()
    assert _aot.status().startswith("aot (") and _aot.extension_path().is_file()


@needs_aot
def test_aot_runs_are_the_jit_runs_bit_for_bit():
    """Every record array of three runs (events, halved trials, band edges, two fingers) is
    the same floats under the AOT kernels and under numba's JIT, and the statuses match."""
    aot = _runs_in_subprocess({})
    jit = _runs_in_subprocess({"SOFTSLIP_AOT": "off"})
    assert aot["mode"] == "aot" and jit["mode"] == "jit"
    for name, _ in _RUNS:
        (s_a, a), (s_j, j) = aot[name], jit[name]
        assert s_a == s_j, name
        assert a.keys() == j.keys()
        for key in a:
            assert a[key].dtype == j[key].dtype and a[key].shape == j[key].shape, (name, key)
            assert np.array_equal(a[key], j[key], equal_nan=True), (name, key)


@needs_aot
def test_a_paper_run_never_imports_numba():
    """The start-up guard: ``softslip run`` of a paper scenario (build, compiled step loop,
    Python event steps, metrics, files) in a fresh process loads no numba module at all."""
    code = (
        "import sys\n"
        "from softslip.cli import main\n"
        "code = main(['run', 'paper-s1', '--t-end', '0.4', '--quiet', '--out', sys.argv[1]])\n"
        "assert code == 0, code\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'llvmlite', 'scipy'))\n"
        "print(repr(bad))\n"
    )
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        res = subprocess.run(
            [sys.executable, "-c", code, os.path.join(tmp, "run")], capture_output=True,
            text=True, timeout=300, check=False,
        )
        assert res.returncode == 0, res.stderr[-3000:]
        assert res.stdout.strip().splitlines()[-1] == "[]"
        # and the summary still names the compiler of its kernels and the versions block's scipy
        deps = json.loads(Path(tmp, "run", "summary.json").read_text())["provenance"]["dependencies"]
        assert {"numba", "llvmlite", "scipy", "numpy", "pin"} <= set(deps)


@needs_aot
def test_checked_calls_refuse_other_types_and_never_misread_them():
    """A pycc function converts arguments blindly (an int array read as floats, a list
    crashes the process). The checked call must raise TypeError naming the kernel instead, for
    a wrong dtype, a wrong dimension, a non-contiguous view, a list and a missing array; and
    must give the JIT's value for the right types."""
    from softslip import _kernels

    assert _aot.mode() == "aot"
    y, k, out = np.arange(3.0), np.ones(3), np.empty(3)
    _kernels.rk4_point(y, k, 0.5, out)
    assert np.array_equal(out, y + 0.5 * k)
    bad = [
        (np.arange(3), k, 0.5, out),  # int64 array
        (y.astype(np.float32), k, 0.5, out),  # float32 array
        (y.reshape(3, 1), k, 0.5, out),  # 2-d
        (y, k, 0.5, np.empty(6)[::2]),  # a strided view where C order is compiled
        ([0.0, 1.0, 2.0], k, 0.5, out),  # a list
        (y, None, 0.5, out),
        (y, k, "0.5", out),
        (y, k, 0.5, np.frombuffer(bytes(24))),  # a read-only out
        (y, k, 0.5, np.empty(3, dtype=">f8")),  # swapped byte order
        (np.ma.masked_array(y), k, 0.5, out),  # an ndarray subclass
        (y, k, 0.5),  # too few
    ]
    for args in bad[:-1]:
        with pytest.raises(TypeError, match=r"softslip\._kernels\.rk4_point was compiled"):
            _kernels.rk4_point(*args)
    with pytest.raises(TypeError):  # the call's own arity
        _kernels.rk4_point(*bad[-1])
    # a tuple argument (the compiled run's records) is checked item by item
    assert _aot._CHECK(b"(ad1Cwaq1Cw)f", (y, np.zeros(2, dtype=np.int64)), 1.0)
    assert not _aot._CHECK(b"(ad1Cwaq1Cw)f", (y, np.zeros(2)), 1.0)
    assert not _aot._CHECK(b"(ad1Cwaq1Cw)f", (y,), 1.0)
    assert not _aot._CHECK(b"(ad1Cwaq1Cw)f", [y, np.zeros(2, dtype=np.int64)], 1.0)
    assert np.array_equal(out, y + 0.5 * k)  # untouched by every refused call


def _signatures() -> dict:
    return json.loads(_aot.SIGNATURES.read_text())


def test_the_signature_file_fits_the_kernels():
    """Every variant of _aot_signatures.json names a kernel that exists, with its number of
    parameters, under a unique export name, in types the checked call knows; so an edited
    kernel signature fails here, not at a user's first run."""
    import importlib

    table = _signatures()
    exports = [v["export"] for vs in table.values() for v in vs]
    assert len(exports) == len(set(exports))
    for key, variants in table.items():
        modname, name = key.split(":")
        assert modname in _aot.MODULES, key
        src = (SRC / (modname.rsplit(".", 1)[1] + ".py")).read_text()
        m = re.search(rf"^@njit\(cache=True\)\ndef {name}\(([^)]*)\)", src, re.M)
        assert m, f"{key}: no @njit(cache=True) kernel of that name"
        n_params = len([p for p in m.group(1).replace("\n", " ").split(",") if p.strip()])
        for v in variants:
            assert len(v["args"]) == n_params, (key, v["export"])
            for t in (*v["args"], v["ret"]):
                _aot._spec(t)  # a type the checked call can test
    # and every kernel that softslip's Python code calls by name has a variant
    called = set()
    for f in SRC.rglob("*.py"):
        if f.name in ("_kernels.py", "_native_kernels.py", "_law_kernels.py"):
            continue
        text = f.read_text()
        called |= {("softslip._kernels", n) for n in re.findall(r"_kernels(?:\(\))?\.([a-z]\w*)\(", text)}
        called |= {("softslip._native_kernels", n) for n in re.findall(r"\bnk\.([a-z]\w*)\(", text)}
        for names in re.findall(r"from \.+_kernels import \(?([\w, \n]+)\)?", text):
            called |= {("softslip._kernels", n.strip()) for n in names.split(",") if n.strip()}
    kernels = importlib.import_module("softslip._kernels")
    for modname, name in sorted(called):
        obj = getattr(importlib.import_module(modname), name, None)
        if obj is None or not hasattr(obj, "py_func"):
            continue  # a constant or a Python helper
        assert f"{modname}:{name}" in table, f"{modname}.{name} has no AOT variant"
    assert kernels is not None


def test_switched_off_aot_names_the_switch():
    code = "from softslip import _aot; print(_aot.status())"
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True,
        env={**os.environ, "SOFTSLIP_AOT": "off"}, timeout=120, check=True,
    )
    assert res.stdout.strip() == "jit (SOFTSLIP_AOT=off)"


def test_the_build_key_follows_every_input(monkeypatch, tmp_path):
    """A change of a kernel source (or the signature file) gives another extension file."""
    key = _aot.build_key()
    fake = tmp_path / "_kernels.py"
    fake.write_text((SRC / "_kernels.py").read_text() + "\n# edited\n")
    monkeypatch.setattr(_aot, "SOURCES", (fake, *_aot.SOURCES[1:]))
    assert _aot.build_key() != key
    monkeypatch.setattr(_aot, "SOURCES", _aot.SOURCES)


def test_variants_are_tried_most_specific_first():
    """A C-ordered array takes a C variant where one exists (the JIT's own code), an 'A'
    variant only otherwise."""
    variants = [
        {"export": "a", "args": ["Array(float64, 1, 'A')"], "ret": "none"},
        {"export": "c", "args": ["Array(float64, 1, 'C')"], "ret": "none"},
    ]
    assert [v["export"] for v in _aot._specific_first(variants)] == ["c", "a"]


def test_kernel_parameters_have_no_defaults():
    """pycc exports fixed arities: a kernel with a default parameter would be called with
    fewer arguments than its variant."""
    from softslip import _kernels

    for name, obj in vars(_kernels).items():
        fn = getattr(obj, "py_func", None)
        if fn is not None and fn.__module__ == "softslip._kernels":
            params = inspect.signature(fn).parameters.values()
            assert all(p.default is inspect.Parameter.empty for p in params), name


@needs_aot
def test_an_unwritable_cache_falls_back_to_the_jit_and_says_why(tmp_path):
    """A cache folder where the build cannot be written (a file where its ``aot`` folder
    goes; the native pass's library is there): the process runs the JIT kernels (the same
    numbers), names the reason, and leaves the file alone."""
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "native").symlink_to(Path(native.library_file()).parent)
    (cache / "aot").write_text("not a folder")
    code = "from softslip import _aot; print(_aot.status())"
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True,
        env={**os.environ, "SOFTSLIP_CACHE_DIR": str(cache)},
    )
    status = res.stdout.strip()
    assert status.startswith("jit (the build could not be written"), status
    assert (cache / "aot").read_text() == "not a folder"
