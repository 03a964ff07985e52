"""The step kernels' machine code: compiled ahead of time once per installation, or by numba.

The kernels of :mod:`softslip._kernels` and :mod:`softslip._native_kernels` are numba functions.
Numba compiles them on first use and caches the machine code, but a process still pays numba's
import and set-up (about 1 s) before its first step. This module removes that cost: the
kernels' ``@njit`` decorator is :func:`njit` here, which in **AOT mode** returns, instead of a
numba dispatcher, the same function compiled ahead of time by ``numba.pycc`` into one CPython
extension (``_softslip_aot``). A process in AOT mode never imports numba for these two modules.

Decisions:

* **What is compiled, with which types.** ``_aot_signatures.json`` (beside this file) lists each
  kernel's argument and return types, one entry per variant that softslip's own code and tests
  call (collected from numba's dispatchers over the whole test suite; docs/performance.md says
  how to collect them again). The build compiles exactly those, with numba's usual semantics
  (no fast-math), for the host CPU: the machine code is that of numba's JIT, and the results
  are bit for bit the JIT's (tests/test_aot.py compares a whole run of each mode).
* **Checked calls.** A pycc function converts its arguments without checking them (an int array
  read as floats, a list crashes). Each AOT kernel is therefore called through a small generated
  Python function that first asks ``_aot_check.c`` (a C extension built beside the kernels)
  whether the arguments have exactly a variant's types: dtype, dimension, layout, byte order,
  alignment and writeability of every array, the kind of every scalar, about 20 ns per
  argument. Where none fits it raises :class:`TypeError` naming the kernel and both type
  lists: never a wrong number, never a crash.
* **When and where it is built.** On the first import of the kernels in a process that finds no
  build: ``python -m softslip._aot_build`` runs once (about a minute or two of one core), writes
  ``<softslip cache>/aot/_softslip_aot-<key>.so`` atomically under a lock (concurrent processes
  build once), and this process loads it. The key hashes the kernels' sources, the signature
  list, this module and the builder, the versions of Python, numpy, numba and llvmlite, the
  native pass's source, and the CPU's feature flags. Any change builds afresh.
* **Without it (JIT mode):** ``SOFTSLIP_AOT=off``, ``SOFTSLIP_CACHE_DIR=off``, no C compiler,
  no native Pinocchio pass (the native kernels call it), or a failed build: numba compiles the
  kernels at run time as before, with the same numbers, and :func:`status` says why.
  :mod:`softslip._law_kernels` (the patch and LuGre laws) is always JIT.
* **The native pass's symbol.** ``_native_kernels`` calls ``ss_plant_terms`` of the native
  library. The extension is loaded with lazy binding, so it loads without that library; the
  symbol is bound at the first native call, after :func:`softslip.robot.native.load` has loaded
  the library globally (a native kernel needs its plant handle first).
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

EXT_NAME = "_softslip_aot"
CHECK_NAME = "_softslip_aot_check"
HERE = Path(__file__).parent
SIGNATURES = HERE / "_aot_signatures.json"
MODULES = ("softslip._kernels", "softslip._native_kernels")
SOURCES = (
    HERE / "_kernels.py",
    HERE / "_native_kernels.py",
    HERE / "_aot.py",
    HERE / "_aot_build.py",
    HERE / "_aot_check.c",
    SIGNATURES,
    HERE / "robot" / "pin_terms.cpp",
)

_EXT: Any = None  # the loaded extension in AOT mode
_CHECK: Any = None  # _aot_check.c's check(spec, *args), loaded beside it
_MODE: str | None = None  # "aot" or "jit"
_STATUS = ""


def _off(value: str | None) -> bool:
    return (value or "").lower() in ("off", "0", "no")


def _version_file(package: str) -> bytes:
    """The bytes of a package's version module, found without importing the package."""
    spec = importlib.util.find_spec(package)
    if spec is None or spec.origin is None:
        return b"-"
    for name in ("_version.py", "__init__.py"):
        f = Path(spec.origin).with_name(name)
        if f.is_file():
            return f.read_bytes()
    return b"-"


def _cpu_flags() -> bytes:
    """The CPU's feature flags (the build targets the host CPU)."""
    try:
        with open("/proc/cpuinfo", "rb") as f:
            for line in f:
                if line.startswith(b"flags"):
                    return line
    except OSError:
        pass
    import platform

    return platform.processor().encode() or platform.machine().encode()


def build_key() -> str:
    """The cache key of the extension for this installation (see the module docstring)."""
    h = hashlib.sha256()
    for f in SOURCES:
        h.update(f.read_bytes() if f.is_file() else b"-")
    h.update(sys.version.encode())
    h.update(np.__version__.encode())
    h.update(_version_file("numba"))
    h.update(_version_file("llvmlite"))
    h.update(_cpu_flags())
    return h.hexdigest()[:20]


def extension_path() -> Path | None:
    """Where the extension is (or would be) cached, or None without a cache folder."""
    from ._cache import cache_dir

    root = cache_dir()
    if root is None:
        return None
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    return root / "aot" / f"{EXT_NAME}-{build_key()}{suffix}"


def _build(path: Path) -> str | None:
    """Build the extension at ``path`` in a subprocess (once: a lock serialises builders).
    Returns None, or why the build failed."""
    from ._cache import build_once

    def compile_extension() -> None:
        res = subprocess.run(
            [sys.executable, "-m", "softslip._aot_build", str(path)],
            capture_output=True,
            text=True,
            env=dict(os.environ, SOFTSLIP_AOT="off"),
        )
        if res.returncode != 0 or not path.is_file():
            tail = (res.stderr or res.stdout).strip().splitlines()[-1:] or ["no output"]
            raise RuntimeError(f"the build failed: {tail[0]}")

    try:
        build_once(path, "the step kernels ahead of time (once per installation, a minute or "
                   "two)", compile_extension)
    except RuntimeError as exc:
        return str(exc)
    return None


def checker_path(path: Path) -> Path:
    """The argument check's extension beside the kernels' extension ``path``."""
    return path.with_name(path.name.replace(EXT_NAME, CHECK_NAME, 1))


def _load(path: Path, name: str = EXT_NAME) -> Any:
    """Import the extension ``name`` at ``path`` with lazy binding (the kernels'
    ss_plant_terms binds on first use)."""
    flags = sys.getdlopenflags()
    sys.setdlopenflags(os.RTLD_LAZY | os.RTLD_LOCAL)
    try:
        loader = importlib.machinery.ExtensionFileLoader(name, str(path))
        spec = importlib.util.spec_from_file_location(name, str(path), loader=loader)
        assert spec is not None
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    finally:
        sys.setdlopenflags(flags)
    return module


def _choose() -> None:
    """Decide the mode once per process (AOT where the extension exists or can be built)."""
    global _EXT, _CHECK, _MODE, _STATUS
    if _MODE is not None:
        return
    _MODE = "jit"
    if _off(os.environ.get("SOFTSLIP_AOT")):
        _STATUS = "jit (SOFTSLIP_AOT=off)"
        return
    path = extension_path()
    if path is None:
        _STATUS = "jit (SOFTSLIP_CACHE_DIR=off: nowhere to keep the build)"
        return
    if not path.is_file():
        from .robot import native

        if native.load() is None:  # the build compiles the native kernels too
            _STATUS = f"jit (the native Pinocchio pass is {native.status()})"
            return
        try:
            why = _build(path)
        except OSError as exc:  # a read-only or full cache folder
            why = f"the build could not be written to {path.parent}: {exc}"
        if why is not None:
            _STATUS = f"jit ({why})"
            return
    try:
        _CHECK = _load(checker_path(path), CHECK_NAME).check
        _EXT = _load(path)
    except ImportError as exc:
        _STATUS = f"jit (loading {path.name} failed: {exc})"
        return
    _MODE, _STATUS = "aot", f"aot ({path})"


def mode() -> str:
    """``"aot"`` or ``"jit"`` for this process."""
    _choose()
    assert _MODE is not None
    return _MODE


def status() -> str:
    """The mode and why (``softslip bench`` prints it)."""
    _choose()
    return _STATUS


def load_signatures() -> dict[str, list[dict[str, Any]]]:
    """``"module:function"`` -> its variants, each ``{"args": [type, ...], "ret": type}`` with
    numba type expressions (``Array(float64, 1, 'C')``, ``float64``, ``UniTuple(...)``)."""
    return json.loads(SIGNATURES.read_text())


# -- the checked calls ------------------------------------------------------------------------

# the signature file's numba type names as _aot_check.c's spec codes: scalars, array dtypes
_SCALAR_CODES = {
    "float64": "f", "float32": "f", "int64": "i", "int32": "i", "intp": "i", "int8": "i",
    "uint8": "i", "boolean": "b", "bool_": "b", "bool": "b", "none": "n",
}
_DTYPE_CODES = {
    "float64": "d", "int64": "q", "intp": "q", "int32": "i", "int8": "b", "uint8": "B",
    "boolean": "?", "bool_": "?", "bool": "?",
}


class _Name(str):
    """A type name of the signature file (float64, int64, ...)."""


def _array(dtype: _Name, ndim: int, layout: str, readonly: bool = False) -> str:
    return f"a{_DTYPE_CODES[dtype]}{ndim}{layout}{'r' if readonly else 'w'}"


def _code_of(item: Any) -> str:
    return _SCALAR_CODES[item] if isinstance(item, _Name) else item


def _tuple(items: Any) -> str:
    return "(" + "".join(_code_of(x) for x in items) + ")"


def _unituple(item: Any, count: int) -> str:
    return "(" + _code_of(item) * count + ")"


_NAMESPACE: dict[str, Any] = {
    "__builtins__": {},
    "Array": _array,
    "Tuple": _tuple,
    "UniTuple": _unituple,
    **{name: _Name(name) for name in _SCALAR_CODES},
}


def _spec(expr: str) -> str:
    """_aot_check.c's spec code of one type expression of the signature file, evaluated
    without numba (``Array(float64, 1, 'C')`` -> ``"ad1Cw"``); KeyError or NameError for a
    type the check does not know."""
    return _code_of(eval(expr, _NAMESPACE))  # noqa: S307 - our own file, the names above only


def _mismatch(name: str, args: tuple[Any, ...], variants: list[dict[str, Any]]) -> None:
    def describe(a: Any) -> str:
        if isinstance(a, np.ndarray):
            lay = "C" if a.flags.c_contiguous else "F" if a.flags.f_contiguous else "A"
            ro = "" if a.flags.writeable else ", read-only"
            return f"array({a.dtype}, {a.ndim}d, {lay}{ro})"
        if isinstance(a, tuple):
            return "(" + ", ".join(describe(x) for x in a) + ")"
        return type(a).__name__

    got = ", ".join(describe(a) for a in args)
    want = "; ".join("(" + ", ".join(v["args"]) + ")" for v in variants)
    raise TypeError(
        f"{name} was compiled ahead of time for ({want}), not for ({got}); "
        "SOFTSLIP_AOT=off compiles the kernels with numba at run time for any types"
    )


def _specific_first(variants: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The variants in the order the checked call tries them: fewest 'A' (any-layout) arrays
    first, so a C-ordered array takes the C variant, the JIT's own code, where there is one."""
    return sorted(variants, key=lambda v: sum(t.count("'A'") for t in v["args"]))


def _checked(fn: Callable[..., Any], variants: list[dict[str, Any]]) -> Callable[..., Any]:
    """The checked call of ``fn``'s AOT variants: the first variant whose types the arguments
    have exactly (_aot_check.c's ``check``, about 20 ns per argument), else TypeError."""
    variants = _specific_first(variants)
    co = fn.__code__
    params = list(co.co_varnames[: co.co_argcount])
    qual = f"{fn.__module__}.{fn.__name__}"
    env: dict[str, Any] = {"_check": _CHECK, "_mismatch": _mismatch, "_variants": variants}
    arglist = ", ".join(params)
    lines = [f"def {fn.__name__}({arglist}):"]
    for i, v in enumerate(variants):
        if len(v["args"]) != len(params):
            raise RuntimeError(
                f"{SIGNATURES.name}: {qual} has {len(params)} parameters, its variant {i} "
                f"{len(v['args'])} types: collect the signatures again (docs/performance.md)"
            )
        env[f"_impl{i}"] = getattr(_EXT, v["export"])
        env[f"_spec{i}"] = "".join(_spec(t) for t in v["args"]).encode()
        lines.append(f"    if _check(_spec{i}{', ' if params else ''}{arglist}):")
        lines.append(f"        return _impl{i}({arglist})")
    lines.append(f"    _mismatch({qual!r}, ({arglist}{',' if len(params) == 1 else ''}), _variants)")
    exec("\n".join(lines), env)  # noqa: S102 - generated from the signature file
    call = env[fn.__name__]
    call.__doc__, call.__module__, call.__qualname__ = fn.__doc__, fn.__module__, fn.__qualname__
    call.py_func = fn
    call.__wrapped__ = fn
    # as a numba dispatcher's: the argument types of the machine code loaded in this process
    call.signatures = [tuple(v["args"]) for v in variants]
    return call


def _lazy(fn: Callable[..., Any], variants: list[dict[str, Any]]) -> Callable[..., Any]:
    """A stand-in that generates the checked call on its first call (a process uses about
    half of the kernels, and each call is generated and compiled from source), and then puts it
    in its module's namespace in its own place (unless something else, a test's wrapper, has
    taken that place)."""
    real: Callable[..., Any] | None = None

    def call(*args: Any, **kwargs: Any) -> Any:
        nonlocal real
        if real is None:
            real = _checked(fn, variants)
            module = sys.modules.get(fn.__module__)
            if module is not None and vars(module).get(fn.__name__) is call:
                setattr(module, fn.__name__, real)
        return real(*args, **kwargs)

    call.__doc__, call.__name__, call.__qualname__ = fn.__doc__, fn.__name__, fn.__qualname__
    call.__module__ = fn.__module__
    call.py_func = fn  # type: ignore[attr-defined]
    call.signatures = []  # type: ignore[attr-defined]  # nothing loaded before the first call
    return call


def _not_compiled(fn: Callable[..., Any]) -> Callable[..., Any]:
    qual = f"{fn.__module__}.{fn.__name__}"

    def call(*args: Any, **kwargs: Any) -> Any:
        raise TypeError(
            f"{qual} has no ahead-of-time variant ({SIGNATURES.name} lists none): "
            "SOFTSLIP_AOT=off compiles the kernels with numba at run time"
        )

    call.__doc__, call.__name__, call.__qualname__ = fn.__doc__, fn.__name__, fn.__qualname__
    call.py_func = fn  # type: ignore[attr-defined]
    call.signatures = []  # type: ignore[attr-defined]
    return call


_SIGS: dict[str, list[dict[str, Any]]] | None = None


def njit(*args: Any, **kwargs: Any) -> Any:
    """The kernels' decorator: numba.njit(cache=True) in JIT mode; the checked AOT function in
    AOT mode. Used as ``@njit(cache=True)`` only."""
    if args and callable(args[0]):
        raise TypeError("use @njit(cache=True)")

    def decorate(fn: Callable[..., Any]) -> Any:
        global _SIGS
        if fn.__module__ not in MODULES or mode() == "jit":
            import numba

            dispatcher = numba.njit(*args, **kwargs)(fn)
            if fn.__module__ in MODULES and os.environ.get("SOFTSLIP_AOT_DUMP"):
                _dump_at_exit(fn.__module__, fn.__name__, dispatcher)
            return dispatcher
        if _SIGS is None:
            _SIGS = load_signatures()
        variants = _SIGS.get(f"{fn.__module__}:{fn.__name__}")
        return _lazy(fn, variants) if variants else _not_compiled(fn)

    return decorate


_DUMPED: list[tuple[str, str, Any]] = []


def _dump_at_exit(module: str, name: str, dispatcher: Any) -> None:
    """``SOFTSLIP_AOT_DUMP=FOLDER`` (JIT mode): at exit, pickle the signatures numba compiled
    each kernel for into FOLDER/<pid>.pkl, the input of ``python -m softslip._aot_build
    --collect`` (docs/performance.md, "Ahead-of-time kernels")."""
    if not _DUMPED:
        import atexit

        atexit.register(_dump)
    _DUMPED.append((module, name, dispatcher))


def _dump() -> None:
    import pickle

    table = {(m, n): list(d.nopython_signatures) for m, n, d in _DUMPED if d.signatures}
    if table:
        folder = Path(os.environ["SOFTSLIP_AOT_DUMP"])
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{os.getpid()}.pkl").write_bytes(pickle.dumps(table))


def external(name: str, nargs_int64: int) -> Any:
    """numba's ExternalFunction ``void name(int64 * nargs_int64)`` in JIT mode (the AOT build
    runs in JIT mode); None in AOT mode, where the extension has it compiled in."""
    if mode() == "aot":
        return None
    from numba import types

    return types.ExternalFunction(name, types.void(*([types.int64] * nargs_int64)))
