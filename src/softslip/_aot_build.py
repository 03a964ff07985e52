"""Build the ahead-of-time kernels (softslip._aot): ``python -m softslip._aot_build OUT``.

Runs in JIT mode (``SOFTSLIP_AOT=off``, set by :func:`softslip._aot._build`): it imports the
kernel modules as numba functions and hands each variant of ``_aot_signatures.json`` to
``numba.pycc``, which compiles them, and every kernel they call, into one extension. The file
is written under a temporary name in OUT's folder and renamed (atomic).

``python -m softslip._aot_build --collect DUMPS OUT.json`` writes the signature file from
dispatcher dumps (docs/performance.md, "Ahead-of-time kernels", says how to make them).
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any


def type_expr(t: Any) -> str:
    """A numba type as the signature file's expression (evaluated by softslip._aot._spec and,
    at build time, by numba in numba.types' namespace)."""
    from numba.core import types

    if isinstance(t, types.Array):
        ro = ", readonly=True" if not t.mutable else ""
        return f"Array({t.dtype}, {t.ndim}, '{t.layout}'{ro})"
    if isinstance(t, types.UniTuple):
        return f"UniTuple({type_expr(t.dtype)}, {t.count})"
    if isinstance(t, types.BaseTuple):
        return "Tuple((" + ", ".join(type_expr(x) for x in t.types) + ",))"
    if isinstance(t, types.Boolean):
        return "boolean"
    if isinstance(t, types.NoneType):
        return "none"
    if isinstance(t, (types.Float, types.Integer)):
        return str(t)
    raise TypeError(f"no ahead-of-time form for the numba type {t!r}")


def collect(dumps: Path, out: Path) -> None:
    """Merge the dispatcher dumps (pickles of {(module, name): [Signature]}) into ``out``."""
    merged: dict[str, set[tuple[tuple[str, ...], str]]] = {}
    for f in sorted(dumps.glob("*.pkl")):
        try:
            with open(f, "rb") as fh:
                data = pickle.load(fh)
        except (OSError, EOFError, pickle.UnpicklingError) as exc:  # a process killed mid-dump
            print(f"skipped {f.name}: {exc}", file=sys.stderr)
            continue
        for (mod, name), sigs in data.items():
            if mod not in ("softslip._kernels", "softslip._native_kernels"):
                continue
            for sig in sigs:
                try:
                    entry = (tuple(type_expr(a) for a in sig.args), type_expr(sig.return_type))
                except TypeError as exc:
                    print(f"skipped {mod}:{name} {sig}: {exc}", file=sys.stderr)
                    continue
                merged.setdefault(f"{mod}:{name}", set()).add(entry)
    table: dict[str, list[dict[str, Any]]] = {}
    for key in sorted(merged):
        short = key.split(":")[0].rsplit(".", 1)[1].strip("_")
        name = key.split(":")[1]
        table[key] = [
            {"export": f"{short}__{name}__{i}", "args": list(args), "ret": ret}
            for i, (args, ret) in enumerate(sorted(merged[key]))
        ]
    out.write_text(json.dumps(table, indent=1) + "\n")


def build(out: Path) -> None:
    """Compile every variant of the signature file into the extension ``out``."""
    if os.environ.get("SOFTSLIP_AOT", "").lower() not in ("off", "0", "no"):
        raise SystemExit("run with SOFTSLIP_AOT=off (the build compiles the JIT kernels)")
    import importlib

    from numba.core import types
    from numba.pycc import CC

    from softslip import _aot

    namespace = dict(vars(types))
    cc = CC(_aot.EXT_NAME)
    cc.target_cpu = "host"  # the JIT's machine code (softslip._aot's key holds the CPU flags)
    cc.verbose = False
    tmp = Path(tempfile.mkdtemp(prefix="softslip-aot-", dir=out.parent))
    try:
        cc.output_dir = str(tmp)
        for key, variants in _aot.load_signatures().items():
            modname, name = key.split(":")
            fn = getattr(importlib.import_module(modname), name).py_func
            for v in variants:
                args = [eval(a, namespace) for a in v["args"]]  # noqa: S307 - our own file
                ret = eval(v["ret"], namespace)  # noqa: S307
                cc.export(v["export"], ret(*args))(fn)
        cc.compile()
        (built,) = tmp.glob(f"{_aot.EXT_NAME}*.so")
        _install(_build_checker(tmp), _aot.checker_path(out))  # first: `out` means complete
        _install(built, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _install(built: Path, out: Path) -> None:
    """Copy ``built`` to ``out`` atomically (a temporary name in out's folder, then rename)."""
    partial = out.with_name(out.name + ".tmp")
    shutil.copyfile(built, partial)
    os.replace(partial, out)


def _build_checker(folder: Path) -> Path:
    """Compile _aot_check.c, the kernels' argument check, into a CPython extension in
    ``folder`` with the C compiler (``$CC``, else cc or gcc), against this Python's and
    numpy's headers."""
    import subprocess
    import sysconfig

    import numpy as np

    from softslip import _aot

    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise SystemExit("no C compiler ($CC, cc or gcc) for the kernels' argument check")
    src = Path(_aot.__file__).with_name("_aot_check.c")
    out = folder / f"{_aot.CHECK_NAME}.so"
    cmd = [*cc.split(), "-O2", "-shared", "-fPIC", f"-I{sysconfig.get_paths()['include']}",
           f"-I{np.get_include()}", str(src), "-o", str(out)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"compiling {src.name} failed: {res.stderr.strip()[-500:]}")
    return out


def main(argv: list[str]) -> None:
    if len(argv) == 3 and argv[0] == "--collect":
        collect(Path(argv[1]), Path(argv[2]))
    elif len(argv) == 1:
        build(Path(argv[0]))
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
