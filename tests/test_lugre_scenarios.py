"""LuGre in scenarios: the [tip.lugre] / [ground.lugre] keys, and every built-in scenario runs."""

from __future__ import annotations

import pytest

from softslip.build import build
from softslip.contact import LuGreLaw
from softslip.errors import ScenarioError
from softslip.runner import run_scenario
from softslip.scenario import builtin_names, load_scenario, loads_toml, validate


def _paper_s1_text(extra: str) -> str:
    from softslip.scenario import builtin_dir

    return (builtin_dir() / "paper-s1.toml").read_text() + "\n" + extra


def test_nested_lugre_table_is_validated_and_built():
    raw = loads_toml(
        _paper_s1_text('[tip.lugre]\nsigma0 = 2e4\nmu_s = 0.6\n').replace(
            "# mu_c, tip/object", '\nlaw = "lugre"'
        ),
        "t.toml",
    )
    sc = validate(raw, "t.toml")
    assert sc["tip"]["lugre"]["sigma0"] == 2e4
    law = build(sc).system.tip.law
    assert isinstance(law, LuGreLaw) and law.sigma0 == 2e4
    assert law.mu_s_ratio == pytest.approx(0.6 / 0.5)
    # dotted overrides reach the sub-table
    sc2 = sc.with_overrides({"tip.lugre.sigma1": 10.0, "ground.law": "lugre"})
    assert sc2["tip"]["lugre"]["sigma1"] == 10.0 and sc2["ground"]["lugre"]["sigma0"] == 1e4
    # a study that switches the law back drops the LuGre table
    sc3 = sc2.with_overrides({"tip.law": "ellipsoid"})
    assert "lugre" not in sc3["tip"] and sc3["ground"]["lugre"]["sigma0"] == 1e4


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ("[tip.lugre]\nsigma0 = -1.0\n", r"\[tip.lugre\] sigma0 = -1.0 is invalid"),
        ("[tip.lugre]\nmu_s = 0.3\n", r"\[tip.lugre\] mu_s = 0.3 is invalid: must be >= \[tip\] mu"),
        ("[tip.lugre]\nsigma9 = 1.0\n", r"unknown key 'sigma9' in \[tip.lugre\]"),
    ],
)
def test_bad_lugre_keys_are_named(extra, match):
    text = _paper_s1_text(extra).replace("# mu_c, tip/object", '\nlaw = "lugre"')
    with pytest.raises(ScenarioError, match=match):
        validate(loads_toml(text, "t.toml"), "t.toml")


def test_nested_lugre_table_satisfies_the_json_schema():
    import jsonschema

    from softslip.schema_docs import json_schema

    text = _paper_s1_text("[tip.lugre]\nsigma0 = 2e4\n").replace(
        "# mu_c, tip/object", '\nlaw = "lugre"'
    )
    validator = jsonschema.Draft202012Validator(json_schema())
    validator.validate(loads_toml(text, "t.toml"))
    bad = loads_toml(text.replace("sigma0 = 2e4", "sigma0 = -1.0"), "t.toml")
    assert not validator.is_valid(bad)


def test_lugre_table_without_the_law_is_an_error():
    with pytest.raises(ScenarioError, match=r"\[ground.lugre\] is given but \[ground\] law"):
        validate(loads_toml(_paper_s1_text("[ground.lugre]\nsigma0 = 1e4\n"), "t.toml"), "t.toml")


def test_unknown_law_is_named():
    sc = load_scenario("paper-s1")
    with pytest.raises(ScenarioError, match=r"\[tip\] law = 'coulomb' is invalid"):
        sc.with_overrides({"tip.law": "coulomb"})


@pytest.fixture(scope="module")
def paper_s1_runs():
    sc = load_scenario("paper-s1")
    out = {}
    for where in ("", "tip", "ground", "tip,ground"):
        ov = {f"{w}.law": "lugre" for w in where.split(",") if w}
        out[where] = run_scenario(sc.with_overrides(ov) if ov else sc).summary
    return out


@pytest.mark.parametrize("where", ["tip", "ground", "tip,ground"])
def test_paper_s1_runs_ok_with_lugre(paper_s1_runs, where):
    """Status ok, and with the default (stiff) bristles the outcome is the hybrid one: the
    object's path length within 1 %, the final tip force within 3 %."""
    ref = paper_s1_runs[""]["metrics"]
    s = paper_s1_runs[where]
    assert s["status"] == "ok"
    m = s["metrics"]
    assert m["object_path_length_m"] == pytest.approx(ref["object_path_length_m"], rel=0.01)
    assert m["final_N_c"] == pytest.approx(ref["final_N_c"], rel=0.03)


@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_scenario_runs_with_lugre(name):
    sc = load_scenario(name)
    t_end = min(0.1, sc["sim"]["t_end"])
    sc = sc.with_overrides({"tip.law": "lugre", "ground.law": "lugre", "sim.t_end": t_end})
    out = run_scenario(sc)
    assert out.summary["status"] == "ok", out.summary["status"]
