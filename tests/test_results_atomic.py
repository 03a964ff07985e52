"""Result files are written atomically: a failure leaves no half-written file."""

from __future__ import annotations

import numpy as np
import pytest

from softslip import results


def test_failed_write_leaves_no_file(tmp_path, monkeypatch):
    target = tmp_path / "result.npz"

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(results.os, "replace", boom)
    with pytest.raises(OSError):
        results.atomic_savez(target, {"t": np.arange(3.0)})
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []  # the temporary file is gone too


def test_existing_file_survives_a_failed_overwrite(tmp_path, monkeypatch):
    target = tmp_path / "summary.json"
    results.atomic_write_text(target, '{"ok": true}')
    monkeypatch.setattr(results.os, "fsync", lambda fd: (_ for _ in ()).throw(OSError("io")))
    with pytest.raises(OSError):
        results.atomic_write_text(target, '{"ok": false}')
    assert target.read_text() == '{"ok": true}'


def test_despike_removes_single_sample_spikes_only():
    x = np.ones(50)
    x[20] = 100.0
    y = results.despike(x, 5)
    assert y.max() == 1.0
    ramp = np.linspace(0, 1, 50)
    assert np.allclose(results.despike(ramp, 5)[2:-2], ramp[2:-2])


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_new_files_get_the_mode_a_plain_open_gives(tmp_path, umask):
    """Atomic writes must not leave results owner-only: a new file gets 0o666 & ~umask."""
    import os
    import stat

    old = os.umask(umask)
    try:
        plain = tmp_path / "plain.bin"
        with open(plain, "wb") as fh:
            fh.write(b"x")
        results.atomic_write_text(tmp_path / "summary.json", "{}")
        results.atomic_savez(tmp_path / "result.npz", {"t": np.arange(3.0)})
    finally:
        os.umask(old)
    want = stat.S_IMODE(plain.stat().st_mode)
    assert want == 0o666 & ~umask
    for name in ("summary.json", "result.npz"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == want, name


def test_overwrite_keeps_the_existing_mode(tmp_path):
    import os
    import stat

    target = tmp_path / "paper.json"
    target.write_text("old")
    os.chmod(target, 0o640)
    results.atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640


def test_an_atomic_write_never_opens_another_writers_temporary_file(tmp_path, monkeypatch):
    """The temporary name is created exclusively (O_EXCL): if a file of that name exists (a
    second writer picked the same random name), it is left alone and a fresh name is drawn."""
    target = tmp_path / "summary.json"
    names = iter(["aaaaaaaaaaaa", "bbbbbbbbbbbb"])
    monkeypatch.setattr(results.secrets, "token_hex", lambda n: next(names))
    other = tmp_path / ".summary.json.aaaaaaaaaaaa.tmp"
    other.write_text("the other writer's half-written data")
    results.atomic_write_text(target, '{"ok": true}')
    assert target.read_text() == '{"ok": true}'
    assert other.read_text() == "the other writer's half-written data"
    assert sorted(p.name for p in tmp_path.iterdir()) == [other.name, "summary.json"]


@pytest.mark.parametrize(
    ("summary", "npz_id", "refused"),
    [
        ({}, None, False),  # written before run ids (softslip < 0.2): nothing to compare
        ({results.RUN_ID_KEY: "r1"}, np.array("r1"), False),
        ({results.RUN_ID_KEY: "r1"}, np.array("r2"), True),
        ({}, np.array("r1"), True),  # one file has an id, the other none: different runs
        ({results.RUN_ID_KEY: "r1"}, None, True),
    ],
)
def test_check_run_id_pairs_the_two_files_of_one_run(tmp_path, summary, npz_id, refused):
    if refused:
        with pytest.raises(results.OutputError, match="come from different runs"):
            results.check_run_id(tmp_path, summary, npz_id)
    else:
        results.check_run_id(tmp_path, summary, npz_id)


def test_write_run_replaces_a_run_folder_only_when_told_and_writes_paths_as_text(tmp_path):
    """A second write_run into a folder that holds a run is refused naming the folder and
    --overwrite; with overwrite=True it replaces the run whole (the new run id in both files).
    A Path in the summary is written as its text. (Survivors of the seed-19 mutmut run: the
    overwrite flag not passed on to the run folder; a Path written as "None".)"""
    import json
    from pathlib import Path

    from softslip.errors import OutputError

    arrays = results.contract_records(3, 2)
    out = tmp_path / "run"
    first = results.write_run(out, arrays, {"scenario": Path("/a/b/c.toml")})
    s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert s["scenario"] == "/a/b/c.toml" and s["run_id"] == first
    with pytest.raises(OutputError, match=r"exists and is not empty; pass --overwrite"):
        results.write_run(out, arrays, {"n": 1})
    second = results.write_run(out, arrays, {"n": 2}, overwrite=True)
    assert second != first
    s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert s == {"n": 2, "run_id": second}
    with np.load(out / "result.npz") as z:
        assert str(z["run_id"]) == second
