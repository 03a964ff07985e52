"""softslip bench: its numbers are consistent with each other and with the run they time."""

from __future__ import annotations

import json
import math
import sys

import pytest

from softslip import bench
from softslip.cli import main
from softslip.scenario import load_scenario


@pytest.fixture(scope="module")
def row():
    sc = load_scenario("two-link").with_overrides({"sim.t_end": 0.05})
    return bench.time_scenario(sc, repeat=1)


def test_row_is_consistent(row) -> None:
    assert row["status"] == "ok"
    assert row["n_steps"] == round(row["t_end"] / row["dt"])
    # us/step and the real-time factor are the same wall time seen two ways
    assert math.isclose(row["us_per_step"] * row["n_steps"], 1e6 * row["wall_s"], rel_tol=1e-12)
    assert math.isclose(row["rtf"] * row["wall_s"], row["n_steps"] * row["dt"], rel_tol=1e-12)
    # an RK4 step solves Eq. 26 at least for its three stages after the reused first one
    assert row["solves_per_step"] >= 3.0
    assert row["substeps_per_step"] >= 1.0
    assert row["n_joints"] == 2


def test_mujoco_missing_is_reported(monkeypatch: pytest.MonkeyPatch, row) -> None:
    monkeypatch.setitem(sys.modules, "softslip.mujoco", None)  # import raises ImportError
    assert bench.time_mujoco(load_scenario("two-link")) is None
    res = {"machine": bench.machine_info(), "repeat": 1, "scenarios": [dict(row, name="two-link")]}
    res["mujoco"] = "MuJoCo twin not installed"
    text = bench.format_bench(res)
    assert "MuJoCo twin not installed" in text
    assert "two-link" in text and res["machine"]["date"] in text


def test_cli_bench_writes_json(tmp_path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    monkeypatch.setitem(sys.modules, "softslip.mujoco", None)
    original = bench._scenario

    def short(name, overrides=None):
        return original(name, {**(overrides or {}), "sim.t_end": 0.02})

    monkeypatch.setattr(bench, "_scenario", short)
    out = tmp_path / "bench.json"
    code = main(["bench", "--only", "two-link", "--repeat", "1", "--no-scaling", "--json", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    (r,) = data["scenarios"]
    assert r["name"] == "two-link" and r["n_steps"] == 20
    assert data["mujoco"] == "MuJoCo twin not installed"
    assert "OPENBLAS_CORETYPE" in data["machine"]
    assert "MuJoCo twin not installed" in capsys.readouterr().out


def test_the_friction_law_table_times_every_registered_law_at_each_contact(monkeypatch) -> None:
    """Each law at each contact is one timed run of the same scenario; the ratio is the run's
    us/step over the ellipsoid's at that contact; every law runs to status ok."""
    from softslip.contact import law_names

    short = bench._scenario

    def first_60_ms(name, overrides=None):
        return short(name, {**(overrides or {}), "sim.t_end": 0.06})

    monkeypatch.setattr(bench, "_scenario", first_60_ms)
    rows = bench.time_laws(repeat=1)
    assert [(r["where"], r["law"]) for r in rows] == [
        (w, law) for w in ("tip", "ground") for law in law_names()
    ]
    for r in rows:
        assert r["status"] == "ok" and r["solves_per_step"] >= 1.0
        ell = next(e for e in rows if e["where"] == r["where"] and e["law"] == "ellipsoid")
        assert math.isclose(r["ratio_to_ellipsoid"] * ell["us_per_step"], r["us_per_step"],
                            rel_tol=1e-12)
    text = bench.format_bench({"machine": bench.machine_info(), "repeat": 1, "scenarios": [],
                               "laws": rows})
    assert "[tip] law = patch" in text and "[ground] law = lugre" in text
    # every built-in law's rows are compiled: the ellipsoid's in the stage kernel, the others'
    # in their own kernels (softslip._law_kernels)
    paths = {r["law"]: r["rows"] for r in rows}
    assert paths["ellipsoid"] == "compiled (stage kernel)"
    assert paths["patch"] == paths["lugre"] == "compiled (law kernel)"
    assert bench.law_rows(object()) == "Python"  # a law without a fast path
