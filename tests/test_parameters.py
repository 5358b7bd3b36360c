"""Parameter sets: validation naming the field, user sets from files and in code."""
from __future__ import annotations

import json
import math

import pydantic
import pytest

import contactlaws
from contactlaws import ParameterError, RegistryError, load_parameter_file

LJ = dict(p01=5.8646, g01=0.3376, p02=4.404e6, g02=1.875e-2, a_cc=0.1397)
MY = dict(p01=5.8, g01=0.338, p02=4.0e6, g02=0.019)


@pytest.fixture
def fresh_registry():
    """A private process-wide registry, so user sets do not leak into other tests."""
    old = contactlaws.registry()
    yield contactlaws.reset_registry()
    contactlaws.reset_registry(old)


@pytest.mark.parametrize("change, field, why", [
    ({"g01": -0.3}, "g01", "greater than 0"),
    ({"a_cc": 0.0}, "a_cc", "greater than 0"),
    ({"p02": math.inf}, "p02", "finite"),
    ({"g02": math.nan}, "g02", "finite"),
    ({"p01": "five"}, "p01", "valid number"),
    ({"colour": "red"}, "colour", "Extra inputs are not permitted"),
])
def test_validation_errors_name_the_field(change, field, why):
    values = {**LJ, **change}
    with pytest.raises(ParameterError, match=rf"invalid parameters for law 'mgs2024': {field}: .*{why}"):
        contactlaws.get_law("mgs2024", values)


def test_missing_field_is_named():
    values = dict(LJ)
    del values["g02"]
    with pytest.raises(ParameterError, match=r"g02: Field required"):
        contactlaws.get_law("mgs2024", values)


def test_several_errors_reported_at_once():
    with pytest.raises(ParameterError) as exc:
        contactlaws.get_law("mgs2024", {**LJ, "g01": -1.0, "p01": math.inf})
    assert "g01" in str(exc.value) and "p01" in str(exc.value)


def test_mapping_and_model_instances():
    law = contactlaws.get_law("mgs2024", MY)
    assert law.parameter_set is None and law.parameters.a_cc == 0.1397          # default a_cc
    again = contactlaws.get_law("mgs2024", law.parameters)
    assert again.parameters == law.parameters
    with pytest.raises(pydantic.ValidationError):
        law.parameters.g01 = 1.0                                               # frozen
    prov = law.provenance()
    assert prov["parameter_set"] == "custom"
    assert json.loads(prov["parameters"])["g01"] == 0.338
    assert json.loads(prov["parameter_units"]) == {"p01": "nN/nm^2", "g01": "nm", "p02": "nN/nm^2",
                                                    "g02": "nm", "a_cc": "nm"}


def _write(tmp_path, suffix, data):
    p = tmp_path / f"my-fit{suffix}"
    if suffix == ".json":
        p.write_text(json.dumps(data))
    else:
        lines = [f'{k} = "{v}"' for k, v in data.items() if k != "values"] + ["[values]"]
        lines += [f"{k} = {v!r}" for k, v in data["values"].items()]
        p.write_text("\n".join(lines) + "\n")
    return p


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_user_set_from_file(tmp_path, suffix, fresh_registry):
    path = _write(tmp_path, suffix, {"law": "mgs2024", "name": "my-fit", "source": "my DFT scan", "values": MY})
    law = contactlaws.get_law("mgs2024", str(path))
    assert law.parameter_set == "my-fit"
    assert law.parameters.p02 == 4.0e6
    ref = contactlaws.get_law("mgs2024", MY)
    assert float(law.energy([0.34, 0.1, 0.0])) == float(ref.energy([0.34, 0.1, 0.0]))
    # the same file registered as a named set and used at once
    spec = load_parameter_file(path)
    assert spec.source == "my DFT scan" and spec.plugin.startswith("file:")
    fresh_registry.add_parameter_set(spec, strict=True)
    assert "my-fit" in contactlaws.available_parameter_sets("mgs2024")
    assert contactlaws.get_law("mgs2024", "my-fit").parameters == law.parameters
    assert contactlaws.describe()["parameter_sets"]["mgs2024:my-fit"]["plugin"] == f"file:{path}"


def test_file_errors(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        load_parameter_file(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("law = \n")
    with pytest.raises(ParameterError, match="cannot parse"):
        load_parameter_file(bad)
    nolaw = _write(tmp_path, ".json", {"name": "x", "values": MY})
    with pytest.raises(ParameterError, match=r"lacks key\(s\) \['law'\]"):
        load_parameter_file(nolaw)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"law": "lj104", "name": "x", "values": {"sigma": 0.34}}))
    with pytest.raises(ParameterError, match="is for law 'lj104', not 'mgs2024'"):
        contactlaws.get_law("mgs2024", str(other))
    neg = tmp_path / "neg.json"
    neg.write_text(json.dumps({"law": "mgs2024", "name": "neg", "values": {**MY, "g02": -1}}))
    with pytest.raises(ParameterError, match="g02"):
        contactlaws.get_law("mgs2024", str(neg))


def test_register_in_code_and_use_at_once(fresh_registry):
    contactlaws.register_parameter_set("mgs2024", "my-fit", MY, source="notebook fit, 2026",
                                       description="test")
    law = contactlaws.get_law("mgs2024", "my-fit", variants=("curvature",))
    assert law.parameter_set == "my-fit" and law.parameters.g01 == 0.338
    assert contactlaws.describe()["parameter_sets"]["mgs2024:my-fit"]["plugin"] == "user"
    with pytest.raises(ParameterError, match=r"parameter set 'bad' of law 'mgs2024': g01: .*greater than 0"):
        contactlaws.register_parameter_set("mgs2024", "bad", {**MY, "g01": -1}, source="x")
    with pytest.raises(RegistryError, match="already registered by plugin 'user'"):
        contactlaws.register_parameter_set("mgs2024", "my-fit", MY, source="again")
    with pytest.raises(RegistryError, match="already registered by plugin 'paper'"):
        contactlaws.register_parameter_set("mgs2024", "LJ", MY, source="shadowing")
    with pytest.raises(RegistryError, match="unknown law 'nolaw'"):
        contactlaws.register_parameter_set("nolaw", "x", MY, source="x")
    assert "bad" not in contactlaws.available_parameter_sets("mgs2024")


def test_fresh_registry_fixture_isolates(fresh_registry):
    assert "my-fit" not in contactlaws.available_parameter_sets("mgs2024")


def test_bad_parameter_set_from_a_plugin_is_a_problem_not_a_crash():
    spec = contactlaws.ParameterSetSpec(law="mgs2024", name="broken", values={**MY, "p01": -5}, source="x")
    reg = contactlaws.Registry()
    reg.add_parameter_set(spec, plugin="someplugin")
    (p,) = reg.problems
    assert p.plugin == "someplugin" and "p01" in p.error
    assert ("mgs2024", "broken") not in reg.parameter_sets


def test_a_file_that_borrows_a_registered_set_name_is_not_recorded_as_that_set(tmp_path):
    lj = contactlaws.get_law("mgs2024", "LJ").parameters.model_dump()
    same = _write(tmp_path, ".json", {"law": "mgs2024", "name": "LJ", "source": "copy", "values": lj})
    assert contactlaws.get_law("mgs2024", str(same)).parameter_set == "LJ"          # identical values: it is LJ
    other = _write(tmp_path, ".toml", {"law": "mgs2024", "name": "LJ", "source": "mine", "values": MY})
    law = contactlaws.get_law("mgs2024", str(other))
    assert law.parameter_set.startswith("LJ (file ") and "not the registered set" in law.parameter_set
    assert law.provenance()["parameter_set"] != "LJ"
