"""`dualsteer export-fmu` and ds.export_fmu: what the archive holds, what its
modelDescription.xml says (every parameter by its key, units in SI base units,
the parameter set's provenance), bad input in one line with exit 2 and nothing
written, the file replaced atomically.  The toy model (compiles in seconds)."""
from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest
from dualsteer.export.units import base_units

import dualsteer as ds


@pytest.fixture(scope="module")
def toy_fmu(tmp_path_factory):
    return ds.export_fmu("toy", out=tmp_path_factory.mktemp("toy") / "toy.fmu")


def _description(path) -> ET.Element:
    with zipfile.ZipFile(path) as zf:
        return ET.fromstring(zf.read("modelDescription.xml"))


def _run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dualsteer", "export-fmu", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd)


def test_the_archive_holds_binary_sources_and_licence(toy_fmu):
    with zipfile.ZipFile(toy_fmu.path) as zf:
        names = set(zf.namelist())
    assert {"modelDescription.xml", "binaries/linux64/dualsteer_toy.so", "sources/fmu.c", "sources/bdf.c",
            "sources/ds_model.c", "sources/model_data.h", "sources/fmi2Functions.h",
            "documentation/licenses/fmi2-headers.txt"} <= names
    files = [f.get("name") for f in _description(toy_fmu.path).iter("File")]
    assert set(files) == {n.split("/")[1] for n in names if n.startswith("sources/") and n.endswith(".c")}


def test_every_parameter_is_a_tunable_parameter_named_by_its_key(toy_fmu):
    model = ds.Model.load("toy")
    params = ds.load_parameters("toy", model)
    variables = {v.get("name"): v for v in _description(toy_fmu.path).iter("ScalarVariable")}
    for p in model.manifest["parameters"]:
        name = p["key"] if p["index"] is None else f"{p['key']}[{p['index']}]"
        v = variables[name]
        assert (v.get("causality"), v.get("variability")) == ("parameter", "tunable"), name
        value = params.get(p["key"]) if p["index"] is None else params.get(p["key"])[p["index"]]
        assert float(v.find("Real").get("start")) == value, name
    assert variables["valve_boom"].get("causality") == "input"
    assert variables["initial.settle"].find("Boolean").get("start") == "true"


def test_units_are_defined_in_si_base_units(toy_fmu):
    root = _description(toy_fmu.path)
    defined = {u.get("name"): u.find("BaseUnit").attrib for u in root.iter("Unit")}
    used = {r.get("unit") for r in root.iter("Real") if r.get("unit")}
    assert used <= set(defined)
    assert defined["Pa"] == {"kg": "1", "m": "-1", "s": "-2"}
    variables = {v.get("name"): v for v in root.iter("ScalarVariable")}
    assert variables["bodies.V2.mass"].find("Real").get("unit") == "kg"


def test_unit_strings_decompose_into_base_units():
    assert base_units("N m") == {"kg": 1, "m": 2, "s": -2}
    assert base_units("m^3/(s Pa)") == {"kg": -1, "m": 4, "s": 1}
    assert base_units("Pa s/m^3") == {"kg": 1, "m": -4, "s": -1}
    assert base_units("rad/s^2") == {"s": -2, "rad": 1}
    assert base_units("1") == {}
    with pytest.raises(ValueError):
        base_units("paper units")


def test_the_description_names_the_parameter_set(toy_fmu):
    text = _description(toy_fmu.path).get("description")
    params = ds.load_parameters("toy")
    assert str(params.path) in text and params.description in text
    assert ds.Model.load("toy").manifest["source_hash"] in text


def test_the_default_outputs_of_the_tractor():
    from dualsteer.export.channels import default_outputs

    chosen = default_outputs(ds.Model.load("tractor"))
    assert {"V1.x", "V1.y", "V1.yaw", "V2.x", "V2.y", "V2.yaw", "gamma", "delta_FL", "delta_FR",
            "p_central_pump", "p_P1_A", "FL.Fz", "BR.Fz"} <= set(chosen)


def test_the_command_builds_an_fmu_with_chosen_variables(tmp_path):
    out = tmp_path / "arm.fmu"
    r = _run("toy", "--outputs", "theta", "F_P1", "--out", out)
    assert r.returncode == 0, r.stderr
    assert str(out) in r.stdout
    variables = {v.get("name"): v.get("causality") for v in _description(out).iter("ScalarVariable")}
    assert [n for n, c in variables.items() if c == "output"] == ["theta", "F_P1"]
    assert not list(tmp_path.glob("*.tmp")) and not list(tmp_path.glob(".dualsteer-fmu-*"))


@pytest.mark.parametrize("args, words", [
    (["toys"], "unknown model 'toys'"),
    (["toy", "--inputs", "valve_arm"], "--inputs: 'valve_arm' is not an input of model toy (allowed: valve_boom)"),
    (["toy", "--outputs", "gamma"], "--outputs: 'gamma' is not a trajectory channel of model toy"),
    (["toy", "--out", "{tmp}/arm.zip"], "--out: {tmp}/arm.zip must end with .fmu"),
    (["toy", "--out", "{tmp}"], "is a folder"),
    (["toy", "--params", "{tmp}/none.toml"], "none.toml: file not found"),
])
def test_bad_input_gets_one_line_and_exit_2(tmp_path, args, words):
    r = _run(*[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert r.returncode == 2, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("dualsteer: error: "), r.stderr
    assert words.replace("{tmp}", str(tmp_path)) in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not list(tmp_path.glob("*.fmu*"))


def test_a_file_that_is_not_an_fmu_is_replaced_only_with_force(tmp_path):
    out = tmp_path / "notes.fmu"
    out.write_text("my notes")
    r = _run("toy", "--out", out)
    assert r.returncode == 2 and "exists and is not an FMU; --force replaces it" in r.stderr
    assert out.read_text() == "my notes"
    r = _run("toy", "--out", out, "--force")
    assert r.returncode == 0, r.stderr
    assert zipfile.is_zipfile(out)
    r = _run("toy", "--out", out)                  # an FMU is replaced without --force
    assert r.returncode == 0, r.stderr
