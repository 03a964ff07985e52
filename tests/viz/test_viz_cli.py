"""softslip_viz.main: the body of ``softslip replay`` (exit codes, one-line errors, outputs)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from softslip_viz import frame_times, load_run, main


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("softslip replay: error: ")
    return err[0]


def test_duration_only(run_dir, capsys):
    assert main([str(run_dir), "--duration-only"]) == 0
    assert float(capsys.readouterr().out) == pytest.approx(load_run(run_dir).duration)


def test_html(run_dir, tmp_path, capsys):
    out = tmp_path / "sub" / "replay.html"
    assert main([str(run_dir), "--html", str(out), "--fps", "12"]) == 0
    assert out.is_file() and out.stat().st_size > 100_000
    frames = frame_times(load_run(run_dir), 12.0).size
    assert re.search(
        rf"wrote .*replay\.html \(\d+\.\d\d MB, {frames} frames at 12 frames/s\)",
        capsys.readouterr().out,
    )


def test_html_is_replaced_atomically(run_dir, tmp_path):
    out = tmp_path / "replay.html"
    out.write_text("old")
    assert main([str(run_dir), "--html", str(out)]) == 0
    assert out.read_text(encoding="utf-8").lstrip().startswith("<!DOCTYPE html>")
    assert [p.name for p in tmp_path.iterdir()] == ["replay.html"]


def test_live_with_timeout(run_dir, capsys):
    assert main([str(run_dir), "--timeout", "0.2"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"at http://127\.0\.0\.1:\d+/static/ \(serving for 0.2 s\)", out)


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["{missing}"], "run folder .*missing.* does not exist"),
        (["{run}", "--fps", "0"], "--fps must be a finite positive number"),
        (["{run}", "--fps", "nan"], "--fps must be a finite positive number"),
        (["{run}", "--fps", "abc"], "argument --fps: invalid float value"),
        (["{run}", "--timeout", "-1"], "--timeout must be a non-negative number"),
        (["{run}", "--html", "x.html", "--duration-only"], "not allowed with argument"),
        (["{run}", "--bogus"], "unrecognized arguments: --bogus"),
        ([], "the following arguments are required: DIR"),
    ],
)
def test_bad_input_exits_2_with_one_line(run_dir, tmp_path, capsys, args, pattern):
    argv = [a.format(run=run_dir, missing=tmp_path / "missing") for a in args]
    assert main(argv) == 2
    assert re.search(pattern, _one_error_line(capsys))


def test_corrupt_run_folder(scratch_run, capsys):
    (scratch_run / "result.npz").write_bytes(b"garbage")
    assert main([str(scratch_run), "--duration-only"]) == 2
    assert "result.npz: corrupt npz" in _one_error_line(capsys)


def test_missing_array(scratch_run, capsys, tmp_path):
    with np.load(scratch_run / "result.npz") as npz:
        arrays = {k: npz[k] for k in npz.files if k != "state_c"}
    np.savez(scratch_run / "result.npz", **arrays)
    assert main([str(scratch_run), "--html", str(tmp_path / "x.html")]) == 2
    assert "missing array(s) state_c" in _one_error_line(capsys)
    assert not (tmp_path / "x.html").exists()


def test_help_returns_0(capsys):
    assert main(["--help"]) == 0
    assert "--duration-only" in capsys.readouterr().out
