"""Parameter files: loading, variants, and one-line rejections of bad files."""
import math
import re

import numpy as np
import pytest
from dualsteer.runtime.files.params import ParameterError, load_parameters


def write(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def variant(tmp_path, root, body):
    base = (root / "params" / "vega85.toml").resolve()
    return write(tmp_path, f'extends = "{base}"\n{body}\n')


def rejected(path, model, *fragments):
    with pytest.raises(ParameterError) as info:
        load_parameters(path, model)
    msg = str(info.value)
    assert "\n" not in msg
    assert str(path) in msg or path.name in msg
    for f in fragments:
        assert f in msg, msg
    return msg


def test_default_vehicle_loads_with_every_model_parameter(vega85, tractor):
    assert len(vega85.vector()) == len(tractor.parameter_names)
    assert np.all(np.isfinite(vega85.vector()))
    total = sum(vega85.values[n] for n in tractor.parameter_names if n.endswith(".mass"))
    assert total == pytest.approx(2310.0)     # the thesis' 2.3 t (Table 3)


def test_right_side_is_negative_y(vega85):
    assert vega85.get("points.kingpin_FR")[1] < 0 < vega85.get("points.kingpin_FL")[1]
    assert vega85.get("bodies.VFR.cm")[1] < 0 < vega85.get("bodies.VFL.cm")[1]


def test_variant_overrides_only_its_keys(tmp_path, root, tractor, vega85):
    path = variant(tmp_path, root, "[bodies.V2]\nmass = 800.0")
    p = load_parameters(path, tractor)
    assert p.get("bodies.V2.mass") == 800.0
    changed = [n for n in tractor.parameter_names if p.values[n] != vega85.values[n]]
    assert changed == ["bodies.V2.mass"]
    assert p.source["bodies.V2.mass"] == str(path.resolve())


def test_replace_revalidates(vega85):
    p = vega85.replace({"points.articulation": [-0.7, 0.0, 0.573]})
    assert p.get("points.articulation")[0] == -0.7
    with pytest.raises(ParameterError, match="bodies.V1.mass"):
        vega85.replace({"bodies.V1.mass": -1.0})


@pytest.mark.parametrize("body, fragments", [
    ("[bodies.V2]\nmasss = 3.0", ("bodies.V2.masss", "unknown")),
    ("gravity = nan", ("gravity", "finite")),
    ("gravity = inf", ("gravity", "finite")),
    ("[bodies.V2]\nmass = 0.0", ("bodies.V2.mass", "> 0")),
    ("[bodies.V2]\nmass = -650.0", ("bodies.V2.mass", "> 0")),
    ("[bodies.V2]\ninertia = [1.0, 1.0, 3.0]", ("bodies.V2.inertia", "triangle")),
    ("[bodies.V2]\ninertia = [1.0, 0.0, 1.0]", ("bodies.V2.inertia", "> 0")),
    ("[bodies.V2]\ninertia = [1.0, 1.0]", ("bodies.V2.inertia", "list of 3")),
    ("[points]\nP1_rod = [-0.305, -0.105, 0.573]", ("points.P1_rod", "coincides", "P1")),
    ("[points]\ntiebar_FR = [-0.141945, 0.329, 0.573]", ("points.tiebar_FR", "coincides")),
    ("[points]\nP3_rod = [0.085, -0.390, 0.60]", ("points.P3_rod", "z must equal")),
    ("[cylinders.P1]\nrod_diameter = 0.06", ("cylinders.P1.rod_diameter", "smaller than")),
    ("[cylinders.P1]\nclosed_length = 0.40", ("cylinders.P1.closed_length", "design pin distance")),
    ("[tyre]\nradius = true", ("tyre.radius", "finite number")),
])
def test_bad_values_are_rejected_in_one_line(tmp_path, root, tractor, body, fragments):
    rejected(variant(tmp_path, root, body), tractor, *fragments)


def test_missing_key_is_named(tmp_path, root, tractor):
    text = (root / "params" / "vega85.toml").read_text()
    text = re.sub(r"^gravity = .*$", "", text, flags=re.M)
    rejected(write(tmp_path, text), tractor, "'gravity'", "missing")


def test_not_toml_and_missing_base(tmp_path, tractor):
    rejected(write(tmp_path, "gravity = = 3"), tractor, "not valid TOML")
    rejected(write(tmp_path, 'extends = "nowhere.toml"'), tractor, "extends", "not found")


def test_circular_extends(tmp_path, tractor):
    write(tmp_path, 'extends = "b.toml"', "a.toml")
    write(tmp_path, 'extends = "a.toml"', "b.toml")
    rejected(tmp_path / "a.toml", tractor, "circular")


def test_keys_of_other_models_of_the_family_are_allowed(vega85):
    # the seed-tyre and oscillation models' keys sit in the same file
    assert vega85.values["tyre.lateral_damping"] == 1e3
    assert math.isclose(vega85.values["articulation.oscillation_limit"], 0.1745)


def test_toy_keys_are_not_tractor_keys(tmp_path, root, tractor):
    rejected(variant(tmp_path, root, "[points]\npivot = [0.0, 0.0, 1.0]"), tractor, "points.pivot", "unknown")


# -- cross-key checks blame the key that was set last (issue 9, case 2) -------------------

def test_variant_bore_is_blamed_not_the_base_rod_diameter(tmp_path, root, tractor):
    """`extends = "vega85.toml"` with `bore = 0.02`: the variant's bore is wrong,
    not the base file's rod diameter (0.025 m)."""
    path = variant(tmp_path, root, "[cylinders.P1]\nbore = 0.02")
    msg = rejected(path, tractor, "key 'cylinders.P1.bore'", "larger than cylinders.P1.rod_diameter",
                   "0.025", "vega85.toml")
    assert msg.startswith(str(path.resolve()) + ":")


def test_same_file_blames_the_rod_diameter(tmp_path, root, tractor):
    path = variant(tmp_path, root, "[cylinders.P1]\nbore = 0.02\nrod_diameter = 0.03")
    msg = rejected(path, tractor, "key 'cylinders.P1.rod_diameter'", "smaller than cylinders.P1.bore")
    assert msg.startswith(str(path.resolve()) + ":")


def test_the_last_variant_in_a_chain_is_blamed(tmp_path, root, tractor):
    mid = variant(tmp_path, root, "[cylinders.P1]\nrod_diameter = 0.03")
    top = write(tmp_path, f'extends = "{mid.name}"\n[cylinders.P1]\nbore = 0.028\n', "top.toml")
    msg = rejected(top, tractor, "key 'cylinders.P1.bore'", "cylinders.P1.rod_diameter (0.03 m, set in "
                   f"{mid.resolve()}")
    assert msg.startswith(str(top.resolve()) + ":")


def test_moved_point_is_blamed_and_names_the_other(tmp_path, root, tractor, vega85):
    check = next(c for c in tractor.manifest["checks"] if c["kind"] == "distinct")
    a, b = check["points"]
    at_b = [float(v) for v in vega85.get(b)]
    name = a.split(".")[1]
    msg = rejected(variant(tmp_path, root, f"[points]\n{name} = {at_b}"), tractor,
                   f"key '{a}'", f"coincides with {b}", "vega85.toml")
    assert msg.index(f"'{a}'") < msg.index(b)


def test_changed_stroke_is_blamed_for_the_pin_distance(tmp_path, root, tractor):
    rejected(variant(tmp_path, root, "[cylinders.P1]\nstroke = 0.01"), tractor,
                   "key 'cylinders.P1.stroke'", "design pin distance", "cylinders.P1.closed_length (")


def test_replace_blames_the_changed_key(vega85):
    with pytest.raises(ParameterError) as info:
        vega85.replace({"cylinders.P1.bore": 0.02})
    msg = str(info.value)
    assert "(changed by replace): key 'cylinders.P1.bore'" in msg and "cylinders.P1.rod_diameter" in msg


# -- the schema (runtime/files/param_schema.py) ----------------------------------------------

def test_the_schema_declares_the_family_keys_and_requires_the_models(tractor, toy):
    import msgspec
    from dualsteer.runtime.files.param_schema import parameter_schema
    from dualsteer.runtime.model import family_keys

    for model in (tractor, toy):
        schema = parameter_schema(model)
        assert parameter_schema(model) is schema                 # built once per manifest
        fields = msgspec.structs.fields(schema)
        assert [f.encode_name for f in fields] == list(family_keys(model.family))
        required = {f.encode_name for f in fields if f.required}
        assert required == set(model.parameter_keys)


def test_a_file_key_is_relative_to_the_file_of_the_chain_that_sets_it(tmp_path, root):
    """A key naming another file (params.FILE_KEYS, here ``[tyre] tir``) set in a
    file of the extends chain: read relative to that file, its values come with the
    file as their source, a later file's key wins over them, replace() keeps them;
    a bad value is named with the file that sets it."""
    from pathlib import Path
    sub = (tmp_path / "sub").resolve()
    sub.mkdir()
    (sub / "car.tir").write_bytes((Path(__file__).parent / "data" / "mf61_example.tir").read_bytes())
    mid = variant(sub, root, '[tyre]\nmodel = "mf61"\ntir = "car.tir"')
    top = write(tmp_path, f'extends = "sub/{mid.name}"\n[mf61]\nPCY1 = 1.25\n', "top.toml")
    p = load_parameters(top)
    assert p.model.name == "tractor_mf61"
    assert p.get("mf61.PKY1") == -15.324 and p.source["mf61.PKY1"] == str(sub / "car.tir")
    assert p.get("mf61.PCY1") == 1.25 and p.source["mf61.PCY1"] == str(top.resolve())
    assert p.replace({"bodies.V2.mass": 700.0}).get("mf61.PKY1") == -15.324
    msg = rejected(variant(sub, root, '[tyre]\nmodel = "mf61"\ntir = 3'), "tractor_mf61", "key 'tyre.tir'",
                   "must be the name of an MF 6.1 property file (.tir), got 3")
    assert msg.startswith(str(sub / "p.toml"))


def test_a_missing_key_is_named_before_a_bad_value(tmp_path, root, tractor):
    text = (root / "params" / "vega85.toml").read_text()
    text = re.sub(r"^gravity = .*$", "", text, flags=re.M)
    text = re.sub(r"^mass = .*$", "mass = -1.0", text, count=1, flags=re.M)
    rejected(write(tmp_path, text), tractor, "'gravity'", "missing")
