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
