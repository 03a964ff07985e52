"""One scenario schema: docs/scenarios.md and docs/scenario.schema.json are generated from
softslip.scenario.SCHEMA, which also validates (issue 13). Regenerate with
``python -m softslip.schema_docs``."""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path

import jsonschema
import pytest

from softslip import schema_docs
from softslip.errors import ScenarioError
from softslip.scenario import REQUIRED, SCHEMA, builtin_dir, validate

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"


@pytest.mark.parametrize("name", [schema_docs.DOC_FILE, schema_docs.SCHEMA_FILE])
def test_generated_docs_match_the_schema(name):
    want = schema_docs.outputs(DOCS)[DOCS / name]
    have = (DOCS / name).read_text(encoding="utf-8")
    assert have == want, f"docs/{name} drifted from SCHEMA: run python -m softslip.schema_docs"


def test_check_mode_reports_drift(tmp_path, capsys):
    assert schema_docs.main(["--docs", str(tmp_path)]) == 0
    assert schema_docs.main(["--docs", str(tmp_path), "--check"]) == 0
    (tmp_path / schema_docs.DOC_FILE).write_text("# stale\n")
    assert schema_docs.main(["--docs", str(tmp_path), "--check"]) == 1
    assert schema_docs.DOC_FILE in capsys.readouterr().err


def test_every_key_is_documented():
    text = (DOCS / "scenarios.md").read_text(encoding="utf-8")
    for section, spec in SCHEMA.items():
        if section:
            assert f"## `[{section}]`" in text, section
        for key in spec:
            assert f"| `{key}` |" in text, (section, key)
    for key in ("actuated", "inertia", "torque_limits"):  # missing from the hand-written page
        assert f"| `{key}` |" in text


def _builtin_raw():
    return {p.stem: tomllib.loads(p.read_text()) for p in sorted(builtin_dir().glob("*.toml"))}


def test_builtin_scenarios_satisfy_the_json_schema():
    schema = json.loads((DOCS / "scenario.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    raws = _builtin_raw()
    assert len(raws) >= 5
    for name, raw in raws.items():
        errors = [e.message for e in validator.iter_errors(raw)]
        assert not errors, (name, errors)
        validate(raw, name)  # and softslip accepts them


def _bad_values(check):
    """Values a JSON-typed check must refuse (by its JSON Schema fragment)."""
    js = getattr(check, "json_schema", {})
    kind = js.get("type")
    bad = ["text" if kind != "string" else 3.0]
    if "exclusiveMinimum" in js:
        bad.append(js["exclusiveMinimum"])
    if "minimum" in js:
        bad.append(js["minimum"] - 1)
    if "enum" in js:
        bad.append("not-an-option")
    if "minItems" in js and "maxItems" in js:
        bad.append([0.0] * (js["maxItems"] + 1))
    return bad


def test_json_schema_and_validation_refuse_the_same_bad_values():
    """For every key of paper-s1: a bad value is refused by softslip and by the JSON Schema."""
    schema = json.loads((DOCS / "scenario.schema.json").read_text())
    validator = jsonschema.Draft202012Validator(schema)
    raw = _builtin_raw()["paper-s1"]
    n = 0
    for section, spec in SCHEMA.items():
        if section in ("", "plant", "study", "path"):
            continue
        for key, (check, _valid, _default) in spec.items():
            if key in ("urdf", "robot"):  # exactly-one-of rule: checked by softslip only
                continue
            for value in _bad_values(check):
                bad = copy.deepcopy(raw)
                if "." in section:  # a law's sub-table, e.g. [tip.patch], with that law
                    parent, child = section.split(".", 1)
                    bad[parent]["law"] = child
                    bad[parent].setdefault(child, {})[key] = value
                else:
                    bad.setdefault(section, {})[key] = value
                assert list(validator.iter_errors(bad)), (section, key, value)
                with pytest.raises(ScenarioError, match=key):
                    validate(bad, "bad.toml")
                n += 1
    assert n > 40


def test_required_keys_are_required_in_both():
    schema = json.loads((DOCS / "scenario.schema.json").read_text())
    for section, spec in SCHEMA.items():
        req = sorted(k for k, (_c, _v, d) in spec.items() if d is REQUIRED)
        node = schema
        for part in section.split(".") if section else ():  # [tip.patch] nests under [tip]
            node = node["properties"][part]
        have = sorted(k for k in node.get("required", []) if k not in SCHEMA)
        assert have == req, section
