"""Every user error is one line and an exit code; outputs are checked before the work.

Exit codes (docs/conventions.md): 0 ok, 1 a run stopped early, 2 bad input (nothing written),
3 a study with failed samples, 130 interrupted.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from softslip import simulator
from softslip.cli import main
from softslip.models import model_path
from softslip.result import load_run as _load_result
from softslip.scenario import builtin_dir


def load_run(path):
    """(arrays, summary) of a run folder, through softslip's one loader."""
    r = _load_result(path)
    return r.arrays, r.summary

RUN = ["run", "paper-s1", "--t-end", "0.05", "--quiet"]


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.startswith("softslip")]
    assert len(lines) == 1, err
    return lines[0]


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if a simulation starts: the error must come before the work."""

    def refuse(*args, **kwargs):
        raise AssertionError("the simulation ran before the output was checked")

    monkeypatch.setattr(simulator.Simulator, "run", refuse)


# -------------------------------------------------------------------- 2. outputs checked first
def _bad_outs(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    return {
        "a file": (a_file, "is a file"),
        "under a file": (a_file / "run", "is under a file"),
        "/proc": (Path("/proc/softslip-run"), "cannot"),
        "a 300-character name": (tmp_path / ("n" * 300), "at most 255"),
    }


@pytest.mark.parametrize("case", ["a file", "under a file", "/proc", "a 300-character name"])
def test_bad_out_fails_in_one_line_before_the_run(tmp_path, capsys, no_simulation, case):
    out, phrase = _bad_outs(tmp_path)[case]
    assert main([*RUN, "--out", str(out)]) == 2
    line = _one_line(capsys)
    assert phrase in line and str(out)[:40] in line


def test_read_only_out_fails_before_the_run(tmp_path, capsys, no_simulation):
    if os.geteuid() == 0:  # root writes anywhere on a normal mount; /sys is read-only for all
        out = Path("/sys/softslip-run")
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        out = ro / "run"
    assert main([*RUN, "--out", str(out)]) == 2
    assert str(out) in _one_line(capsys)


# -------------------------------------------------------------------- 3. the name is not a path
@pytest.mark.parametrize(
    "value", ['"/tmp/x"', '".."', '"."', '"a/../b"', '"x\\u0000y"', '""', '"-rf"', '"a//b"']
)
def test_name_is_a_plain_identifier(tmp_path, capsys, monkeypatch, no_simulation, value):
    monkeypatch.chdir(tmp_path)
    assert main([*RUN, "--set", f"name={value}"]) == 2
    assert "name =" in _one_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_default_out_is_built_from_the_validated_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([*RUN, "--set", 'name="study-1/m3+10%"']) == 0
    assert (tmp_path / "results" / "study-1" / "m3+10%" / "summary.json").is_file()


# -------------------------------------------------------------------- 4. bounded inputs
def test_records_beyond_the_memory_limit_are_refused_with_the_number(capsys, no_simulation):
    assert main(["run", "two-link", "--t-end", "5e6", "--dt", "0.1", "--quiet"]) == 2
    line = _one_line(capsys)
    assert "need about" in line and "GiB" in line and "--max-memory" in line


def test_max_memory_lowers_the_limit(tmp_path, capsys, no_simulation):
    assert main([*RUN, "--max-memory", "10K", "--out", str(tmp_path / "r")]) == 2
    assert "beyond the limit 10 KiB" in _one_line(capsys)
    assert main([*RUN, "--max-memory", "lots"]) == 2
    assert "--max-memory" in _one_line(capsys)


def _scenario_file(tmp_path: Path, extra: str) -> Path:
    text = (builtin_dir() / "paper-s1.toml").read_text()
    p = tmp_path / "s.toml"
    p.write_text(text + "\n" + extra)
    return p


@pytest.mark.parametrize(
    "extra, phrase",
    [
        ("[deep]\nx = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
        ("[deep]\nx = " + "9" * 5000, "bad TOML"),
    ],
)
def test_deep_nesting_and_huge_integers_are_one_line(tmp_path, capsys, extra, phrase):
    assert main(["run", str(_scenario_file(tmp_path, extra)), "--quiet"]) == 2
    assert phrase in _one_line(capsys)


@pytest.mark.parametrize(
    "setting", ["sim.dt=" + "[" * 5000, "sim.dt=" + "9" * 5000, "tip.k=" + "9" * 400]
)
def test_deep_or_huge_set_values_are_one_line(capsys, setting):
    assert main([*RUN, "--set", setting]) == 2
    assert len(_one_line(capsys)) < 700


def test_a_huge_scenario_file_is_refused_unread(tmp_path, capsys):
    p = tmp_path / "big.toml"
    p.write_text("# " + "x" * (1024 * 1024 + 10))
    assert main(["run", str(p)]) == 2
    assert "at most" in _one_line(capsys)


# -------------------------------------------------------------------- 5. no traceback
@pytest.mark.parametrize(
    "args, phrase",
    [
        (["--set", "path.B=5e-324"], "cannot be built: ZeroDivisionError"),
        (["--set", "plant.link_length_scale=[1e308,1,1]"], "link_length_scale"),
        (["--set", "plant.link_length_scale=[-1,1,1]"], "link_length_scale"),
    ],
)
def test_bad_parameters_that_used_to_raise_are_one_line(capsys, no_simulation, args, phrase):
    assert main([*RUN, *args]) == 2
    assert phrase in _one_line(capsys)


def test_negative_study_seed_is_one_line(capsys, no_simulation):
    assert main(["run", "paper-s3", "--set", "study.seed=-1", "--quiet"]) == 2
    assert "seed" in _one_line(capsys)


def test_an_object_urdf_with_an_external_entity_is_one_line(tmp_path, capsys, no_simulation):
    box = model_path("box.urdf").read_text()
    evil = box.replace(
        "<robot", '<!DOCTYPE robot [<!ENTITY e SYSTEM "file:///etc/hostname">]>\n<robot', 1
    ).replace("</robot>", "&e;</robot>")  # an external *text* entity: ET.parse raised ParseError
    urdf = tmp_path / "evil.urdf"
    urdf.write_text(evil)
    assert main([*RUN, "--set", f'object.urdf="{urdf}"']) == 2
    assert "entity" in _one_line(capsys)


def test_debug_prints_the_traceback(capsys):
    from softslip.errors import ScenarioError

    with pytest.raises(ScenarioError):
        main(["--debug", "run", "no-such-scenario"])


def test_usage_errors_are_one_line(capsys):
    assert main(["run"]) == 2
    assert "softslip run" in _one_line(capsys)


def _python_step_loop(monkeypatch):
    """Run the paper controller through the Python step loop and Python stages (no compiled
    command: SlipController.output in every stage), where Python code runs at every grid step."""
    from softslip.control.controller import SlipController

    monkeypatch.setattr(SlipController, "compiled_command", lambda self, t, plant: None)


def test_an_unexpected_error_inside_the_simulation_is_a_status_and_keeps_the_records(
    tmp_path, capsys, monkeypatch
):
    from softslip.system import System

    _python_step_loop(monkeypatch)
    real = System.solve
    calls = {"n": 0}

    def flaky(self, *args, **kwargs):
        # in the Python step loop System.solve runs at least once per grid step (the Table-1
        # solve of each grid point), so the 21st call falls inside the 50 steps
        calls["n"] += 1
        if calls["n"] > 20:
            raise RuntimeError("pinocchio: something odd")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(System, "solve", flaky)
    out = tmp_path / "run"
    assert main([*RUN, "--out", str(out)]) == 1
    assert "unexpected RuntimeError" in _one_line(capsys)
    arrays, summary = load_run(out)
    assert "unexpected RuntimeError: pinocchio: something odd" in summary["status"]
    n = arrays["t"].size
    assert 2 <= n < 51 and summary["t_reached"] == pytest.approx(arrays["t"][-1])
    assert np.all(np.isfinite(arrays["q"]))  # the kept records are the real ones


# -------------------------------------------------------------------- 6. honest statuses
def test_tip_force_limit_stops_the_run_naming_time_and_value(tmp_path, capsys):
    out = tmp_path / "run"
    assert main([*RUN, "--t-end", "0.3", "--set", "tip.N_max=0.3", "--out", str(out)]) == 1
    arrays, summary = load_run(out)
    status = summary["status"]
    assert "tip.N_max = 0.3 N" in status and "N_c = " in status and "at t = " in status
    value = float(status.split("N_c = ")[1].split(" N")[0])
    t_stop = float(status.split("at t = ")[1].split(" s")[0])
    assert value > 0.3  # the limit was really exceeded ...
    assert np.all(arrays["F_c"][:, 3] <= 0.3)  # ... and never in the kept records
    assert arrays["t"][-1] < t_stop


def test_nan_is_named_a_divergence(tmp_path, capsys, monkeypatch):
    """A NaN inside the simulation (a drive whose torques turn NaN after 20 ms) stops the run as
    a divergence that names the NaN, not as a lift-off or another stop."""
    from softslip.control.controller import SlipController

    _python_step_loop(monkeypatch)
    real = SlipController.output

    def broken(self, t, *args, **kwargs):
        out = real(self, t, *args, **kwargs)
        if t > 0.02:
            out.tau0[:] = float("nan")
        return out

    monkeypatch.setattr(SlipController, "output", broken)
    assert main([*RUN, "--out", str(tmp_path / "r")]) == 1
    line = _one_line(capsys)
    assert "diverged" in line and "nan" in line and "lift-off" not in line
    assert "t = 0.02" in line  # the first grid point after the NaN torques


def _strict(constant):
    raise ValueError(f"not JSON: bare {constant}")


def test_a_zero_length_path_writes_null_not_nan(tmp_path):
    out = tmp_path / "run"
    code = main(["run", "two-link", "--t-end", "0.05", "--quiet", "--set", "path.p1=[0.2, 0.0]",
                 "--out", str(out)])
    assert code in (0, 1)
    summary = json.loads((out / "summary.json").read_text(), parse_constant=_strict)
    assert summary["metrics"]["path_length_m"] == 0.0
    assert summary["metrics"]["max_path_deviation_rel_path_length"] is None


def test_every_study_sample_failed_exits_3(tmp_path, capsys):
    out = tmp_path / "study"
    cmd = ["run", "paper-s3", "--t-end", "0.02", "--set", "study.samples=2",
           "--set", "study.one_at_a_time=false", "--set", "tip.N_max=0.01",
           "--out", str(out), "--quiet"]
    assert main(cmd) == 3
    lines = (out / "samples.csv").read_text().splitlines()
    assert len(lines) == 3  # header + 2 samples
    assert all("tip.N_max" in line for line in lines[1:])
    for label in ("random-00", "random-01"):  # a failed sample keeps its run folder
        assert (out / "runs" / label / "summary.json").is_file()
    counts = json.loads((out / "study.json").read_text())["counts"]
    assert sum(counts.values()) == 2 and counts.get("ok", 0) == 0
    capsys.readouterr()
    # the same command again resumes (docs/studies.md): nothing left to run, still exit 3
    assert main(cmd) == 3
    assert "2 from an earlier run" in capsys.readouterr().out


def test_paper_checks_its_outputs_before_the_work(tmp_path, capsys, no_simulation):
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    assert main(["paper", "--out", str(a_file / "paper"), "--quiet", "--no-replay"]) == 2
    assert "is under a file" in _one_line(capsys)
    assert main(["paper", "--out", str(tmp_path / "p"), "--report", str(tmp_path), "--quiet"]) == 2
    assert "is a folder" in _one_line(capsys)


def test_figures_are_part_of_the_run_folder_unit(tmp_path):
    out = tmp_path / "run"
    assert main([*RUN, "--figures", "--out", str(out)]) == 0
    assert any((out / "figures").glob("*.png"))
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no temporary sibling left
