"""load_run: the run-folder contract and its error messages."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from synthetic_run import D_TIP, R_TIP

from softslip.errors import SoftslipError
from softslip_viz import ReplayError, load_run
from softslip_viz.run import REQUIRED_ARRAYS


def _rewrite_npz(run: Path, drop: tuple[str, ...] = (), **replace: np.ndarray) -> None:
    with np.load(run / "result.npz") as npz:
        arrays = {k: npz[k] for k in npz.files if k not in drop}
    arrays.update(replace)
    np.savez(run / "result.npz", **arrays)


def _edit_summary(run: Path, edit) -> None:
    summary = json.loads((run / "summary.json").read_text())
    edit(summary)
    (run / "summary.json").write_text(json.dumps(summary))


def test_replay_error_is_a_softslip_error():
    assert issubclass(ReplayError, SoftslipError)


def test_loads_the_synthetic_run(synthetic_run_dir):
    run = load_run(synthetic_run_dir)
    assert run.n == 501 and run.nq == 3
    assert run.duration == pytest.approx(0.5)
    assert run.scene.R == R_TIP
    assert run.contact_radius[0] == pytest.approx(np.sqrt(R_TIP**2 - D_TIP**2))
    assert [r.mu for r in run.scene.regions] == [0.3]
    assert set(np.unique(run.state_c)) == {0, 1, 2}
    assert "F_g" in run.extra and "tau" in run.extra


def test_missing_folder(tmp_path):
    missing = tmp_path / "nope"
    with pytest.raises(ReplayError, match="run folder .*nope.* does not exist"):
        load_run(missing)


def test_folder_is_a_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ReplayError, match="is not a folder"):
        load_run(f)


@pytest.mark.parametrize("name", ["result.npz", "summary.json"])
def test_missing_file(scratch_run, name):
    (scratch_run / name).unlink()
    with pytest.raises(ReplayError) as err:
        load_run(scratch_run)
    assert str(scratch_run / name) in str(err.value) and "missing file" in str(err.value)


def test_corrupt_npz(scratch_run):
    (scratch_run / "result.npz").write_bytes(b"PK\x03\x04 this is not a zip archive")
    with pytest.raises(ReplayError, match=r"result\.npz: corrupt npz"):
        load_run(scratch_run)


def test_truncated_npz(scratch_run):
    data = (scratch_run / "result.npz").read_bytes()
    (scratch_run / "result.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(ReplayError, match=r"result\.npz: corrupt npz"):
        load_run(scratch_run)


def test_corrupt_json(scratch_run):
    (scratch_run / "summary.json").write_text('{"scenario": "x", ')
    with pytest.raises(ReplayError, match=r"summary\.json: corrupt JSON"):
        load_run(scratch_run)


def test_json_not_an_object(scratch_run):
    (scratch_run / "summary.json").write_text("[1, 2]")
    with pytest.raises(ReplayError, match="expected a JSON object"):
        load_run(scratch_run)


def test_missing_arrays_are_all_named(scratch_run):
    _rewrite_npz(scratch_run, drop=("q", "F_c"))
    with pytest.raises(ReplayError) as err:
        load_run(scratch_run)
    msg = str(err.value)
    assert "result.npz" in msg and "missing array(s) q, F_c" in msg


@pytest.mark.parametrize("name", REQUIRED_ARRAYS)
def test_each_required_array(scratch_run, name):
    _rewrite_npz(scratch_run, drop=(name,))
    with pytest.raises(ReplayError, match=f"missing array\\(s\\) {name}$"):
        load_run(scratch_run)


def test_optional_arrays_may_be_missing(scratch_run):
    _rewrite_npz(scratch_run, drop=("F_g", "tau", "v", "v_o", "delta_s", "N_des", "state_g"))
    assert load_run(scratch_run).extra == {}


def test_wrong_shape(scratch_run):
    with np.load(scratch_run / "result.npz") as npz:
        q = npz["q"]
    _rewrite_npz(scratch_run, q=q[:, :3])
    with pytest.raises(ReplayError, match=r"array 'q' has shape \(501, 3\), expected \(501, 4\)"):
        load_run(scratch_run)


def test_non_finite(scratch_run):
    with np.load(scratch_run / "result.npz") as npz:
        q_o = npz["q_o"].copy()
    q_o[7, 1] = np.nan
    _rewrite_npz(scratch_run, q_o=q_o)
    with pytest.raises(ReplayError, match="'q_o' has non-finite values .first at sample 7"):
        load_run(scratch_run)


def test_time_not_increasing(scratch_run):
    with np.load(scratch_run / "result.npz") as npz:
        t = npz["t"].copy()
    t[10] = t[9]
    _rewrite_npz(scratch_run, t=t)
    with pytest.raises(ReplayError, match="not strictly increasing"):
        load_run(scratch_run)


def test_bad_state_value(scratch_run):
    with np.load(scratch_run / "result.npz") as npz:
        s = npz["state_c"].copy()
    s[3] = 5
    _rewrite_npz(scratch_run, state_c=s)
    with pytest.raises(ReplayError, match="'state_c' must hold only 0, 1 or 2"):
        load_run(scratch_run)


@pytest.mark.parametrize(
    "path",
    ["scene", "scene.finger", "scene.finger.urdf", "scene.tip.R", "scene.object.W"],
)
def test_missing_summary_key(scratch_run, path):
    *parents, last = path.split(".")

    def edit(summary):
        node = summary
        for key in parents:
            node = node[key]
        del node[last]

    _edit_summary(scratch_run, edit)
    with pytest.raises(ReplayError) as err:
        load_run(scratch_run)
    assert "summary.json" in str(err.value) and repr(path) in str(err.value)


def test_missing_urdf_file(scratch_run):
    _edit_summary(scratch_run, lambda s: s["scene"]["finger"].update(urdf="/no/such/finger.urdf"))
    with pytest.raises(ReplayError, match="finger URDF /no/such/finger.urdf .* does not exist"):
        load_run(scratch_run)


def test_negative_dimension(scratch_run):
    _edit_summary(scratch_run, lambda s: s["scene"]["object"].update(a=-1))
    with pytest.raises(ReplayError, match="'scene.object.a' must be a finite positive number"):
        load_run(scratch_run)


def test_joint_count_must_match_q(scratch_run):
    _edit_summary(
        scratch_run, lambda s: s["scene"]["finger"].update(joint_names=["joint1", "joint2"])
    )
    with pytest.raises(ReplayError, match=r"'q' has shape \(501, 4\), expected \(501, 3\)"):
        load_run(scratch_run)


def test_urdf_not_xml(scratch_run, tmp_path):
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    _edit_summary(scratch_run, lambda s: s["scene"]["finger"].update(urdf=str(bad)))
    with pytest.raises(ReplayError, match="broken.urdf: the finger URDF is not valid XML"):
        load_run(scratch_run)


def test_npy_instead_of_npz(scratch_run):
    with open(scratch_run / "result.npz", "wb") as f:
        np.save(f, np.zeros(3))
    with pytest.raises(ReplayError, match=r"result\.npz: corrupt npz file \(not an npz archive"):
        load_run(scratch_run)
