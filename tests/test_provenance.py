"""Reproducibility metadata of a run (summary.json ``provenance``, issue 13)."""

from __future__ import annotations

import copy
import json
import subprocess
from importlib import metadata
from pathlib import Path

import pytest

from softslip.provenance import checkout_root, provenance, scenario_hash
from softslip.runner import run_scenario
from softslip.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]


def test_scenario_hash_is_canonical_and_sensitive():
    params = load_scenario("paper-s1").params
    reordered = json.loads(json.dumps(params, sort_keys=True))
    reordered = {k: reordered[k] for k in reversed(list(reordered))}
    assert scenario_hash(reordered) == scenario_hash(params)
    changed = copy.deepcopy(params)
    changed["controller"]["N_ini"] = params["controller"]["N_ini"] * (1 + 1e-15)
    assert scenario_hash(changed) != scenario_hash(params)
    # the same scenario reached by an override and by the file has the same hash
    via_set = load_scenario("paper-s1").with_overrides({"sim.dt": params["sim"]["dt"]})
    assert scenario_hash(via_set.params) == scenario_hash(params)


def test_summary_records_what_ran(tmp_path):
    sc = load_scenario("paper-s1").with_overrides({"sim.t_end": 0.02})
    run = run_scenario(sc, tmp_path / "run")
    p = json.loads((tmp_path / "run" / "summary.json").read_text())["provenance"]
    assert p == json.loads(json.dumps(run.summary["provenance"]))
    assert p["scenario_sha256"] == scenario_hash(sc.params)
    for dist in ("pin", "numpy", "scipy", "softslip"):
        assert p["dependencies"][dist] == metadata.version(dist), dist
    assert p["python"]["version"] and p["platform"]["system"]
    if checkout_root() is not None:
        head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], check=True,
                              capture_output=True, text=True).stdout.strip()
        assert p["git"]["commit"] == head and isinstance(p["git"]["dirty"], bool)
    else:  # pragma: no cover - the suite runs from a checkout
        pytest.fail("the tests run from a checkout (pip install -e)")


def test_provenance_of_different_parameters_differs():
    a = provenance(load_scenario("paper-s1").params)
    b = provenance(load_scenario("paper-s2-mu0.1").params)
    assert a["scenario_sha256"] != b["scenario_sha256"]


def test_the_cached_module_map_equals_a_fresh_scan_and_a_corrupt_entry_is_rebuilt(
    tmp_path, monkeypatch
):
    """Two independent paths to the module -> distribution map: the cache entry written by one
    process-lifetime computation, read back, equals a fresh scan of the installed files; a
    corrupt entry is not trusted."""
    from softslip import provenance

    monkeypatch.setenv("SOFTSLIP_CACHE_DIR", str(tmp_path))
    fresh = provenance._scan_module_distributions()
    assert fresh["numpy"] == ["numpy"] and "pin" in fresh["pinocchio"]
    provenance._module_distributions.cache_clear()
    try:
        assert provenance._module_distributions() == fresh  # computed, then written
        (entry,) = (tmp_path / "module-distributions").glob("*.json")
        provenance._module_distributions.cache_clear()
        assert provenance._module_distributions() == fresh  # read back
        entry.write_text('{"numpy": "not a list"')  # corrupt: recomputed and rewritten
        provenance._module_distributions.cache_clear()
        assert provenance._module_distributions() == fresh
        assert json.loads(entry.read_text()) == fresh
        monkeypatch.setenv("SOFTSLIP_CACHE_DIR", "off")  # no cache: nothing written
        entry.unlink()
        provenance._module_distributions.cache_clear()
        assert provenance._module_distributions() == fresh
        assert not entry.exists()
    finally:
        provenance._module_distributions.cache_clear()


def test_installed_version_is_importlib_metadatas_for_every_installed_distribution():
    """The one-scan version lookup against importlib.metadata (the reference), for all ~130
    distributions of the test environment, under their own and their normalised names."""
    from importlib import metadata

    from softslip.provenance import installed_version

    names = {d.metadata["Name"] for d in metadata.distributions()}
    assert len(names) > 20
    for name in sorted(names):
        assert installed_version(name) == metadata.version(name), name
        alias = name.replace("-", "_").upper()
        assert installed_version(alias) == metadata.version(name), alias
    with pytest.raises(metadata.PackageNotFoundError):
        installed_version("no-such-distribution-softslip")
