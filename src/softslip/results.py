"""The output contract: result.npz, summary.json and their metrics, written atomically.

``result.npz`` holds exactly the arrays of :data:`RESULT_KEYS` (n samples on the time grid);
diagnostics (load ratios, energy integrals, commanded and achieved tip accelerations) go to
``diagnostics.npz``. Every file is written to a temporary name in the same folder and renamed
(``os.replace``), and the whole folder is written as one unit (:mod:`softslip.runfolder`): a
failed or interrupted run leaves neither a half-written file nor a folder with some of its files.
summary.json's ``run_id`` and the 0-d string array ``run_id`` in both npz files name the run, so
that a folder mixed by hand is detected (:func:`check_run_id`). summary.json is strict JSON: a
non-finite number is written as ``null``.

Reported peaks: the ellipsoidal friction direction is ill-conditioned as a sliding velocity goes
to zero, so the sampled contact wrench jitters over the last milliseconds before a stick
(the sliding twist's direction is resolved by sub-steps, but the grid samples the wrench of a
twist of a few 1e-5 m/s). The peak metrics (``peak_abs_M_c``, ``peak_N_c``, ``peak_abs_tau``)
are the raw maxima of the grid samples, which converge with dt (tests/test_paper_scenarios.py);
the same peaks after a centred running median over 5 ms (:func:`despike`) are reported in
summary.json's ``diagnostics`` (suffix ``_median5ms``), to show how much the jitter contributes.
"""

from __future__ import annotations

import io
import json
import math
import os
import platform
import secrets
import stat
from pathlib import Path
from typing import Any

import numpy as np

from .errors import OutputError
from .runfolder import RunFolder

RESULT_KEYS = (
    "t",
    "q",
    "v",
    "q_o",
    "v_o",
    "x_des",
    "F_c",
    "F_g",
    "tau",
    "delta_s",
    "N_des",
    "state_c",
    "state_g",
)
RUN_ID_KEY = "run_id"  # summary.json key and npz array (0-d string) naming the run
SLIP_THRESHOLD = 1e-6  # m/s, slip_stop_time_s is the last time delta_s exceeds it
MEDIAN_WINDOW_S = 5e-3


def contract_records(N: int, n: int) -> dict[str, np.ndarray]:
    """Preallocated arrays of :data:`RESULT_KEYS` for N grid samples of an n-joint finger.

    ``q`` and ``v`` have n + 1 columns (the joints, then d and d'); ``x_des`` and ``N_des`` start
    as NaN (a run without a controller has none); states are int8 (0 stationary, 1 incipient,
    2 slippage). The simulator and the MuJoCo twin both record into these.
    """
    return {
        "t": np.zeros(N),
        "q": np.zeros((N, n + 1)),
        "v": np.zeros((N, n + 1)),
        "q_o": np.zeros((N, 3)),
        "v_o": np.zeros((N, 3)),
        "x_des": np.full((N, 2), np.nan),
        "F_c": np.zeros((N, 4)),
        "F_g": np.zeros((N, 4)),
        "tau": np.zeros((N, n)),
        "delta_s": np.zeros(N),
        "N_des": np.full(N, np.nan),
        "state_c": np.zeros(N, dtype=np.int8),
        "state_g": np.zeros(N, dtype=np.int8),
    }


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and os.replace.

    The file gets the mode a plain ``open(path, "wb")`` would give it: an existing file keeps its
    mode; a new one is created with 0o666 less the process umask (0o644 under umask 022). The
    temporary file is created with ``os.open(..., 0o666)`` so the kernel applies the umask (no
    ``os.umask`` round trip, which would race with other threads); ``tempfile.mkstemp`` would
    leave it owner-only (0o600).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        keep_mode: int | None = stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        keep_mode = None
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = path.parent / f".{path.name}.{secrets.token_hex(6)}.tmp"
        try:
            fd = os.open(tmp, flags, 0o666)
            break
        except FileExistsError:
            continue
    else:  # pragma: no cover - 100 collisions of 48 random bits
        raise FileExistsError(f"cannot create a temporary file beside {path}")
    try:
        with os.fdopen(fd, "wb") as fh:
            if keep_mode is not None:
                if hasattr(os, "fchmod"):
                    os.fchmod(fh.fileno(), keep_mode)
                else:  # pragma: no cover - Windows before Python 3.13
                    os.chmod(tmp, keep_mode)
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """The bytes of numpy.savez_compressed's file of ``arrays``."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def atomic_savez(path: Path, arrays: dict[str, np.ndarray]) -> None:
    atomic_write_bytes(path, npz_bytes(arrays))


class _Encoding:
    """npz_bytes(arrays) in a second thread (zlib's deflate runs without the GIL, so the two
    npz files of a run compress side by side); :meth:`result` returns the bytes or raises what
    the encoding raised."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        import threading

        self._out: tuple[bytes | None, BaseException | None] = (None, None)
        self._thread = threading.Thread(target=self._run, args=(arrays,), daemon=True)
        self._thread.start()

    def _run(self, arrays: dict[str, np.ndarray]) -> None:
        try:
            self._out = (npz_bytes(arrays), None)
        except BaseException as exc:  # handed to the caller of result()
            self._out = (None, exc)

    def wait(self) -> None:
        """Until the encoding has ended (whether it succeeded or not)."""
        self._thread.join()

    def result(self) -> bytes:
        self.wait()
        data, exc = self._out
        if exc is not None:
            raise exc
        assert data is not None
        return data


def median_width(dt: float) -> int:
    """Odd number of samples that spans MEDIAN_WINDOW_S at step dt [s] (at least 1)."""
    w = max(1, int(round(MEDIAN_WINDOW_S / dt)))
    return w if w % 2 else w + 1


def despike(x: np.ndarray, width: int = 5) -> np.ndarray:
    """Centred running median of odd ``width`` samples (edges repeat the end values)."""
    x = np.asarray(x, dtype=float)
    if x.size < width:
        return x.copy()
    h = width // 2
    padded = np.pad(x, h, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, width)
    if width % 2 == 0:
        return np.median(windows, axis=-1)
    # an odd window's median is its middle order statistic: numpy.median's value exactly
    # (it partitions at h and averages that one element), without its first call's 30 ms
    med = np.partition(windows, h, axis=-1)[:, h]
    med[np.isnan(windows).any(axis=-1)] = np.nan  # numpy.median: NaN in, NaN out
    return med


def path_geometry(path, t_end: float, n: int = 20001) -> tuple[np.ndarray, float]:
    """Dense samples of the desired path and its length [m] on [0, t_end]."""
    pts = path.sample(t_end, n)
    length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    return pts, length


def nearest_distances(points: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """The Euclidean distance [m] from each query (m, 2) to the nearest of ``points`` (n, 2),
    exactly (softslip._kernels.nearest_distances: a sorted sweep, the distances a k-d tree
    gives, without scipy.spatial's 0.3-0.7 s import). Points that are not finite (an
    Eq. 27 path where it is undefined) are no candidates; a query that is not finite, or no
    finite point at all, gives inf."""
    from ._kernels import nearest_distances as kernel

    points = np.asarray(points, dtype=float)
    points = points[np.isfinite(points).all(axis=1)]
    order = np.argsort(points[:, 0], kind="stable")
    px = np.ascontiguousarray(points[order, 0])
    py = np.ascontiguousarray(points[order, 1])
    queries = np.asarray(queries, dtype=float)
    out = np.empty(len(queries))
    kernel(px, py, np.ascontiguousarray(queries[:, 0]), np.ascontiguousarray(queries[:, 1]), out)
    return out


def compute_metrics(arrays: dict[str, np.ndarray], path, t_end: float, R: float) -> dict[str, Any]:
    """The summary metrics of the output contract (SI units)."""
    t = arrays["t"]
    X_o = arrays["q_o"][:, :2]
    err = np.linalg.norm(arrays["x_des"] - X_o, axis=1)
    pts, length = path_geometry(path, t_end)
    dist = nearest_distances(pts, X_o)
    ds = arrays["delta_s"]
    slipping = np.flatnonzero(ds > SLIP_THRESHOLD)
    k_peak = int(np.argmax(ds)) if ds.size else 0
    N_c = arrays["F_c"][:, 3]
    M_c = arrays["F_c"][:, 2]
    d = arrays["q"][:, -1]
    tau = arrays["tau"]
    obj_len = float(np.sum(np.linalg.norm(np.diff(X_o, axis=0), axis=1)))
    return {
        "max_tracking_error_m": float(err.max()),
        "rms_tracking_error_m": float(np.sqrt(np.mean(err**2))),
        "final_tracking_error_m": float(err[-1]),
        "max_path_deviation_m": float(dist.max()),
        "path_length_m": length,
        "object_path_length_m": obj_len,
        "max_path_deviation_rel_path_length": float(dist.max() / length)
        if length > 0
        else math.nan,
        "peak_delta_s": float(ds[k_peak]),
        "peak_delta_s_time_s": float(t[k_peak]),
        "slip_stop_time_s": float(t[slipping[-1]]) if slipping.size else 0.0,
        "final_delta_s": float(ds[-1]),
        "final_N_c": float(N_c[-1]),
        "peak_N_c": float(N_c.max()),
        "peak_abs_tau": [float(x) for x in np.abs(tau).max(axis=0)] if tau.size else [],
        "tip_compression_min_m": float((R - d).min()),
        "tip_compression_max_m": float((R - d).max()),
        "peak_abs_M_c": float(np.abs(M_c).max()),
        "n_state_switches_c": int(np.count_nonzero(np.diff(arrays["state_c"].astype(int)))),
        "n_state_switches_g": int(np.count_nonzero(np.diff(arrays["state_g"].astype(int)))),
    }


def filtered_peaks(arrays: dict[str, np.ndarray]) -> dict[str, Any]:
    """Peaks after the 5 ms running median (diagnostics: how much sampling jitter contributes)."""
    t = arrays["t"]
    w = median_width(float(t[1] - t[0])) if t.size > 1 else 1
    tau = arrays["tau"]
    return {
        "median_window_samples": w,
        "peak_N_c_median5ms": float(despike(arrays["F_c"][:, 3], w).max()),
        "peak_abs_M_c_median5ms": float(np.abs(despike(arrays["F_c"][:, 2], w)).max()),
        "peak_abs_tau_median5ms": [
            float(np.abs(despike(tau[:, j], w)).max()) for j in range(tau.shape[1])
        ],
    }


def software_versions() -> dict[str, str]:
    """Versions of softslip and the libraries that shape its numbers."""
    from .provenance import installed_version

    out = {"python": platform.python_version()}
    for name in ("softslip", "pin", "numpy", "scipy", "example-robot-data", "yourdfpy"):
        try:
            out[name] = installed_version(name)
        except ImportError:  # importlib.metadata.PackageNotFoundError
            out[name] = "not installed"
    return out


class RunEncoding:
    """A run's result.npz and diagnostics.npz, encoded in background threads from the moment
    its arrays are final (zlib's deflate runs without the GIL): the compression overlaps the
    metrics and the summary, and the two files overlap each other. The arrays must not change
    after this is made. :func:`write_run_files` writes the bytes in the files' order."""

    def __init__(self, arrays: dict[str, np.ndarray], run_id: str) -> None:
        rid = np.array(run_id)
        self.run_id = run_id
        self.result = _Encoding({**{k: arrays[k] for k in RESULT_KEYS}, RUN_ID_KEY: rid})
        diag = {k: v for k, v in arrays.items() if k not in RESULT_KEYS}
        self.diagnostics = _Encoding({**diag, RUN_ID_KEY: rid})

    def join(self) -> None:
        self.result.wait()
        self.diagnostics.wait()


def write_run(
    out_dir: Path,
    arrays: dict[str, np.ndarray],
    summary: dict[str, Any],
    *,
    folder: RunFolder | None = None,
    overwrite: bool = False,
    encoding: RunEncoding | None = None,
) -> str:
    """Write result.npz (contract arrays), diagnostics.npz and summary.json as one unit.

    The files go to a temporary sibling folder that is renamed to ``out_dir`` once complete (the
    run-folder protocol, docs/conventions.md); ``folder`` is an open :class:`RunFolder` for
    ``out_dir`` (the caller then commits it), else one is opened and committed here. Returns the
    run id written to summary.json (``run_id``) and to both npz files (array ``run_id``).
    ``encoding``: the npz files' bytes already being encoded (:class:`RunEncoding`, made with
    this folder's run id), else they are encoded here.
    """
    own = folder is None
    if own:
        folder = RunFolder(out_dir, overwrite=overwrite)
    try:
        write_run_files(folder.tmp, arrays, summary, folder.run_id, encoding=encoding)
        if own:
            folder.commit()
    finally:
        if own:
            folder.abort()
    return folder.run_id


def write_run_files(
    target: Path,
    arrays: dict[str, np.ndarray],
    summary: dict[str, Any],
    run_id: str,
    *,
    encoding: RunEncoding | None = None,
) -> None:
    """The three files of a run, each written atomically into ``target`` (no folder protocol).
    ``encoding``: the npz files' bytes already being encoded for ``run_id``, else encoded
    here (both files side by side)."""
    target = Path(target)
    summary[RUN_ID_KEY] = run_id
    if encoding is None or encoding.run_id != run_id:
        encoding = RunEncoding(arrays, run_id)
    try:
        _write(target / "result.npz", lambda p: atomic_write_bytes(p, encoding.result.result()))
        _write(target / "diagnostics.npz",
               lambda p: atomic_write_bytes(p, encoding.diagnostics.result()))
    finally:
        encoding.join()
    _write(target / "summary.json", lambda p: atomic_write_text(p, dumps_json(summary)))


def _write(path: Path, fn) -> None:
    _kill_hook(f"before:{path.name}")
    try:
        fn(path)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from exc


def _kill_hook(point: str) -> None:
    """Test hook: ``SOFTSLIP_TEST_KILL_AT=POINT`` SIGKILLs this process at POINT (kill tests)."""
    if os.environ.get("SOFTSLIP_TEST_KILL_AT") == point:
        import signal

        os.kill(os.getpid(), signal.SIGKILL)


def dumps_json(obj: Any) -> str:
    """Strict JSON (RFC 8259): NaN and infinities are written as ``null``, never bare ``NaN``."""
    return json.dumps(_finite(obj), indent=2, default=_json_default, allow_nan=False)


def _finite(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _finite(obj.tolist())
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return _finite(obj.item())
    return obj


def _json_default(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj)}")


def check_run_id(run_dir: Path, summary: dict[str, Any], npz_id: Any) -> None:
    """Refuse a folder whose result.npz and summary.json come from different runs."""
    sid = summary.get(RUN_ID_KEY) if isinstance(summary, dict) else None
    nid = None if npz_id is None else str(np.asarray(npz_id))
    if sid is None and nid is None:
        return  # written before run ids (softslip < 0.2): nothing to compare
    if sid != nid:
        raise OutputError(
            f"{run_dir}: result.npz (run id {nid}) and summary.json (run id {sid}) come from "
            "different runs; rerun into a fresh folder"
        )
