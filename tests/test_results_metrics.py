"""The summary metrics and the run files, checked against toy arrays with hand-computed answers.

Every expected number below is worked out by hand in the comment beside it (not copied from
softslip's output); the toy arrays are small enough to check on paper. Tolerances are the
rounding of a few float operations (rel 1e-12), unless a comment says otherwise.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softslip import results
from softslip.results import (
    RESULT_KEYS,
    compute_metrics,
    filtered_peaks,
    median_width,
    write_run_files,
)

R = 0.02  # m, the tip radius of the toy run


class _LinePath:
    """The straight path (0, 0) -> (1, 0) m over [0, t_end]: length 1 m."""

    def sample(self, t_end: float, n: int) -> np.ndarray:
        s = np.linspace(0.0, 1.0, n)
        return np.column_stack([s, np.zeros(n)])


def _toy_run() -> dict[str, np.ndarray]:
    """Five samples at dt = 1 ms of a two-joint finger (q holds q1, q2 and d)."""
    t = np.arange(5) * 1e-3
    X_o = np.array([[0.0, 0.0], [0.25, 0.0], [0.5, 0.002], [0.75, 0.0], [1.0, 0.0]])
    err = np.array([0.0, 3.0, 4.0, 0.0, 12.0]) * 1e-3  # tracking error along x [m]
    x_des = X_o + np.column_stack([err, np.zeros(5)])
    q_o = np.column_stack([X_o, np.zeros(5)])
    d = np.array([0.019, 0.015, 0.0185, 0.017, 0.0199])  # R - d = 1, 5, 1.5, 3, 0.1 mm
    q = np.column_stack([np.zeros((5, 2)), d])
    F_c = np.zeros((5, 4))
    F_c[:, 2] = [0.1, -0.3, 0.2, 0.0, 0.05]  # M_c [N m]: the peak |M_c| is the negative one
    F_c[:, 3] = [0.05, 0.5, 0.2, 0.1, 0.3]  # N_c [N]
    tau = np.array([[1.0, -2.0], [-3.0, 0.5], [0.0, 0.0], [2.0, 1.0], [0.5, -0.25]])
    return {
        "t": t,
        "q": q,
        "v": np.zeros((5, 3)),
        "q_o": q_o,
        "v_o": np.zeros((5, 3)),
        "x_des": x_des,
        "F_c": F_c,
        "F_g": np.zeros((5, 4)),
        "tau": tau,
        "delta_s": np.array([0.0, 2e-6, 5e-3, 1e-3, 5e-7]),  # m/s
        "N_des": np.full(5, 0.05),
        "state_c": np.array([0, 2, 2, 0, 0], dtype=np.int8),
        "state_g": np.array([0, 0, 1, 1, 1], dtype=np.int8),
    }


def test_compute_metrics_of_a_toy_run_match_the_hand_computed_values():
    m = compute_metrics(_toy_run(), _LinePath(), t_end=0.004, R=R)
    close = {"rel": 1e-12, "abs": 1e-15}
    # errors 0, 3, 4, 0, 12 mm: max 12, final 12, rms sqrt((9 + 16 + 144) / 5) = sqrt(33.8) mm
    # (the mean, 3.8 mm, or the root of the sum, 13 mm, are the formula slips this catches)
    assert m["max_tracking_error_m"] == pytest.approx(12e-3, **close)
    assert m["final_tracking_error_m"] == pytest.approx(12e-3, **close)
    assert m["rms_tracking_error_m"] == pytest.approx(math.sqrt(33.8) * 1e-3, **close)
    # the path is the x axis from 0 to 1 m: length 1, the farthest sample 2 mm off it
    # (x = 0.5 is one of the 20001 dense path samples, so the nearest-sample distance is exact)
    assert m["path_length_m"] == pytest.approx(1.0, **close)
    assert m["max_path_deviation_m"] == pytest.approx(0.002, **close)
    assert m["max_path_deviation_rel_path_length"] == pytest.approx(0.002, **close)
    # object path: 0.25 + 2 sqrt(0.25^2 + 0.002^2) + 0.25 m
    assert m["object_path_length_m"] == pytest.approx(0.5 + 2 * math.hypot(0.25, 0.002), **close)
    # delta_s = 0, 2e-6, 5e-3, 1e-3, 5e-7: peak 5e-3 at t = 2 ms, last above 1e-6 at t = 3 ms
    assert m["peak_delta_s"] == 5e-3 and m["peak_delta_s_time_s"] == pytest.approx(2e-3)
    assert m["slip_stop_time_s"] == pytest.approx(3e-3, **close)
    assert m["final_delta_s"] == 5e-7
    assert m["final_N_c"] == 0.3 and m["peak_N_c"] == 0.5
    # |tau| column maxima: max(1, 3, 0, 2, 0.5) = 3 and max(2, 0.5, 0, 1, 0.25) = 2
    assert m["peak_abs_tau"] == [3.0, 2.0]
    # compression R - d = 1, 5, 1.5, 3, 0.1 mm: min 0.1 mm, max 5 mm
    assert m["tip_compression_min_m"] == pytest.approx(1e-4, **close)
    assert m["tip_compression_max_m"] == pytest.approx(5e-3, **close)
    assert m["tip_compression_min_m"] < m["tip_compression_max_m"]
    # M_c = 0.1, -0.3, 0.2, 0, 0.05: peak |M_c| = 0.3 (the signed maximum would be 0.2)
    assert m["peak_abs_M_c"] == pytest.approx(0.3, **close)
    # state_c 0 2 2 0 0: two switches; state_g 0 0 1 1 1: one
    assert m["n_state_switches_c"] == 2 and m["n_state_switches_g"] == 1


def test_no_slip_sample_gives_slip_stop_time_zero():
    a = _toy_run()
    a["delta_s"] = np.full(5, 1e-6)  # never strictly above the 1e-6 m/s threshold
    m = compute_metrics(a, _LinePath(), t_end=0.004, R=R)
    assert m["slip_stop_time_s"] == 0.0


@pytest.mark.parametrize(
    "dt, width",
    [
        (1e-3, 5),  # 5 ms / 1 ms = 5, odd
        (5e-3, 1),  # one sample spans the window
        (2e-3, 3),  # round(2.5) = 2 (half to even), made odd: 3
        (1e-4, 51),  # 50 samples, made odd: 51
        (1.0, 1),  # round(0.005) = 0, at least 1
    ],
)
def test_median_width_spans_5_ms_with_an_odd_count(dt, width):
    assert median_width(dt) == width


def test_filtered_peaks_remove_a_one_sample_spike_and_keep_the_sign_free_peak():
    n = 11
    t = np.arange(n) * 1e-3  # dt = 1 ms: a 5-sample median
    F_c = np.zeros((n, 4))
    F_c[:, 3] = 0.1
    F_c[5, 3] = 9.0  # a one-sample spike of N_c: the 5-sample median removes it
    F_c[:, 2] = -0.2
    F_c[5, 2] = 5.0  # M_c: a spike of the other sign; the filtered |M_c| peak is 0.2
    tau = np.column_stack([np.full(n, -1.5), np.linspace(0.0, 1.0, n)])
    tau[3, 0] = 40.0
    f = filtered_peaks({"t": t, "F_c": F_c, "tau": tau})
    assert f["median_window_samples"] == 5
    assert f["peak_N_c_median5ms"] == pytest.approx(0.1, rel=1e-12)
    assert f["peak_abs_M_c_median5ms"] == pytest.approx(0.2, rel=1e-12)
    # column 0: constant -1.5 with one spike -> |median| = 1.5; column 1: a ramp is its own
    # running median except at the ends, where the edge padding repeats the end value 1.0
    assert f["peak_abs_tau_median5ms"] == pytest.approx([1.5, 1.0], rel=1e-12)


# ---------------------------------------------------------------------------- the run files
def _arrays_with_diagnostics() -> dict[str, np.ndarray]:
    a = _toy_run()
    a["energy"] = np.arange(25, dtype=float).reshape(5, 5)
    a["B_g"] = np.linspace(0.0, 0.5, 5)
    return a


def test_write_run_files_writes_the_diagnostics_with_every_non_contract_array(tmp_path):
    a = _arrays_with_diagnostics()
    summary = {"status": "ok"}
    write_run_files(tmp_path, a, summary, "rid-1")
    with np.load(tmp_path / "result.npz") as res:
        assert sorted(res.files) == sorted((*RESULT_KEYS, "run_id"))
    with np.load(tmp_path / "diagnostics.npz") as diag:
        assert sorted(diag.files) == ["B_g", "energy", "run_id"]
        assert str(diag["run_id"]) == "rid-1"
        assert np.array_equal(diag["energy"], a["energy"])
        assert np.array_equal(diag["B_g"], a["B_g"])
    assert summary["run_id"] == "rid-1"


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


def test_a_result_npz_that_fails_while_being_encoded_leaves_the_old_file_intact(tmp_path,
                                                                               monkeypatch):
    """result.npz is written whole or not at all: a failure while encoding it (here the npz
    encoder writes a few bytes, then the disk is full) must leave the previous file untouched
    and no temporary file behind."""
    old = b"previous result.npz"
    (tmp_path / "result.npz").write_bytes(old)

    def full_disk(file, *args, **kwargs):
        if hasattr(file, "write"):
            file.write(b"PK partial")
        else:
            with open(file, "wb") as fh:
                fh.write(b"PK partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez_compressed", full_disk)
    with pytest.raises(results.OutputError, match="result.npz"):
        write_run_files(tmp_path, _arrays_with_diagnostics(), {}, "rid-2")
    assert (tmp_path / "result.npz").read_bytes() == old
    assert _files(tmp_path) == ["result.npz"]


def test_a_result_npz_that_fails_before_its_rename_leaves_the_old_file_intact(tmp_path,
                                                                             monkeypatch):
    """The same for a failure after the bytes are written but before they are durable
    (fsync): the temporary file is removed and the old result.npz is what is left."""
    old = b"previous result.npz"
    (tmp_path / "result.npz").write_bytes(old)

    def failing_fsync(fd):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(results.os, "fsync", failing_fsync)
    with pytest.raises(results.OutputError, match="result.npz"):
        write_run_files(tmp_path, _arrays_with_diagnostics(), {}, "rid-3")
    assert (tmp_path / "result.npz").read_bytes() == old
    assert _files(tmp_path) == ["result.npz"]


def test_software_versions_name_the_running_interpreter_and_libraries():
    """Provenance: the versions are the ones actually imported (survivors of the sampled mutmut
    run: a renamed key, a version left out)."""
    import platform

    import scipy

    v = results.software_versions()
    assert v["python"] == platform.python_version()
    assert v["numpy"] == np.__version__ and v["scipy"] == scipy.__version__
    assert set(v) == {"python", "softslip", "pin", "numpy", "scipy", "example-robot-data",
                      "yourdfpy"}


def test_the_median_window_of_a_two_sample_run_is_set_by_its_step():
    """The window spans 5 ms whatever the run's length: two samples 1 ms apart give 5.

    A window longer than the record leaves it unfiltered (despike returns the samples), so the
    peaks are the raw ones.
    """
    t = np.array([0.0, 1e-3])
    F_c = np.array([[0.0, 0.0, -0.3, 0.2], [0.0, 0.0, 0.1, 0.4]])
    tau = np.array([[1.0], [-2.0]])
    f = filtered_peaks({"t": t, "F_c": F_c, "tau": tau})
    assert f["median_window_samples"] == 5
    assert f["peak_N_c_median5ms"] == 0.4
    assert f["peak_abs_M_c_median5ms"] == 0.3
    assert f["peak_abs_tau_median5ms"] == [2.0]


def test_nearest_distances_are_a_k_d_trees_bit_for_bit_and_the_brute_force_minimum():
    """The path deviation's exact nearest distances (a sorted sweep) against two independent
    computations: scipy's cKDTree (what the metric used before, the same floats) and the
    brute-force minimum over all pairs; over point clouds of 1 to 3000 points at scales from
    1e-3 to 1e3 m, and a dense Eq. 27 path with queries a millimetre off it."""
    from scipy.spatial import cKDTree

    from softslip.control.paths import EllipsePath

    rng = np.random.default_rng(7)
    clouds = []
    for n, scale in ((1, 1.0), (2, 1e-3), (50, 1.0), (3000, 1e3), (700, 1.0)):
        clouds.append((rng.normal(size=(n, 2)) * scale, rng.normal(size=(400, 2)) * scale))
    path = EllipsePath().sample(2.0, 20001)
    clouds.append((path, path[::7] + rng.normal(size=path[::7].shape) * 1e-3))
    clouds.append((np.repeat(rng.normal(size=(5, 2)), 40, axis=0), rng.normal(size=(50, 2))))
    for points, queries in clouds:
        got = results.nearest_distances(points, queries)
        tree, _ = cKDTree(points).query(queries)
        assert np.array_equal(got, tree)
        if len(points) * len(queries) <= 2e6:
            brute = np.sqrt(((queries[:, None, :] - points[None, :, :]) ** 2).sum(-1)).min(1)
            np.testing.assert_allclose(got, brute, rtol=1e-15, atol=0)


def test_nearest_distances_skip_points_that_are_not_finite_and_name_nan_queries_inf():
    """An Eq. 27 path is NaN where it is undefined: such samples are no candidates (a point at
    (3, 4) is 5 m from the origin whatever NaN rows surround it); a NaN query, or no finite
    point, is infinitely far."""
    pts = np.array([[np.nan, 0.0], [3.0, 4.0], [np.nan, np.nan], [6.0, 8.0]])
    q = np.array([[0.0, 0.0], [np.nan, 1.0], [6.0, 8.0]])
    got = results.nearest_distances(pts, q)
    assert got[0] == 5.0 and math.isinf(got[1]) and got[2] == 0.0
    assert math.isinf(results.nearest_distances(np.full((3, 2), np.nan), q[:1])[0])


def test_dense_path_samples_are_the_paths_own_evaluations():
    """Path.sample (now through evaluate_many's compiled table) gives every point exactly as
    the path's own evaluate at that time, for the built-in paths and a user's subclass."""
    from softslip.control.paths import CirclePath, EllipsePath, LinePath, Path

    class Parabola(Path):
        def evaluate(self, t):
            return np.array([t, t * t]), np.array([1.0, 2 * t]), np.array([0.0, 2.0])

    for path in (EllipsePath(), LinePath((0.1, 0.0), (0.2, 0.05), 1.5),
                 CirclePath((0.2, 0.0), 0.03, 0.0, 2.0, 1.2), Parabola()):
        ts = np.linspace(0.0, 2.0, 301)
        want = np.array([path.evaluate(float(t))[0] for t in ts])
        assert np.array_equal(path.sample(2.0, 301), want, equal_nan=True)


def test_despike_is_numpys_running_median_bit_for_bit_nan_included():
    """The odd-window median by partition against numpy.median over the same windows (the
    reference), on random data with ties and NaNs, for widths 1, 3, 5 and 9; an even width
    still takes numpy.median."""
    rng = np.random.default_rng(3)
    x = np.round(rng.normal(size=400), 1)  # ties
    x[[5, 77, 78, 300]] = np.nan
    for width in (1, 3, 5, 9, 4):
        h = width // 2
        windows = np.lib.stride_tricks.sliding_window_view(np.pad(x, h, mode="edge"), width)
        want = np.median(windows, axis=-1)
        assert np.array_equal(results.despike(x, width), want, equal_nan=True), width
