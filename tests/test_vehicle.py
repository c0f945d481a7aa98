"""The vehicle description (derive/vehicle.py -> the manifest's vehicle section ->
runtime/vehicle.py): what it says of the bundled models, and that no table in
runtime/, studies/ or calibration/ names a model, a family, a wheel or a body of
a vehicle any more (they read ``model.vehicle``)."""
import ast
import re
from pathlib import Path

import pytest
from dualsteer.runtime.model import Model

ROOT = Path(__file__).resolve().parent.parent


def test_the_tractor_is_described_as_its_builder_builds_it():
    v = Model.load("tractor").vehicle
    assert [(w.name, w.body, w.carrier, w.side, w.axle) for w in v.wheels] == [
        ("FL", "VFL", "VAL", 1, "front"), ("FR", "VFR", "VAR", -1, "front"),
        ("BL", "VBL", "V2", 1, "rear"), ("BR", "VBR", "V2", -1, "rear")]
    assert all(w.driven and w.torque == f"T_{w.name}" and w.spin_rate == f"spin_{w.name}_dot" for w in v.wheels)
    assert v.wheel("FL").deflections == ("tyre_FL_ux", "tyre_FL_uy")
    assert v.wheel("FL").tyre == {"radius": "tyre.radius", "vertical_stiffness": "tyre.vertical_stiffness",
                                  "contact_width": "tyre.contact_width"}
    assert (v.base.body, v.base.x, v.base.wz) == ("V1", "V1_x", "V1_wz")
    assert (v.articulation.angle, v.articulation.valve, v.articulation.cylinders) == ("gamma", "valve_central",
                                                                                     ("P1", "P2"))
    assert set(v.articulation.speeds) == {"gamma_dot", "P1_swing_dot", "P1_stroke_dot", "P2_swing_dot",
                                          "P2_stroke_dot"}
    assert v.steering.angles == ("delta_FL", "delta_FR") and "tiebar_dot" in v.steering.speeds
    assert v.drawing.frames["V2"] == ("articulation", "P1_rod", "P2_rod")
    assert v.drawing.hubs == {"VAL": ("kingpin_FL", "tiebar_FL", "P4_rod"),
                              "VAR": ("kingpin_FR", "tiebar_FR", "P3_rod")}
    assert v.drawing.links == {"BD": ("tiebar_FL", "tiebar_FR")} and v.drawing.follow == "V1"
    assert v.channels == ("gamma", "delta_FL", "V1.yaw", "V1.x", "V1.y", "p_P1_A")
    assert (v.parameters, v.sensors) == ("vega85.toml", "tractor_sensors.toml")


def test_every_coordinate_the_description_names_is_a_state_of_the_model():
    for name in Model.available():
        m = Model.load(name)
        v = m.vehicle
        named = [s for w in v.wheels for s in (w.spin, w.spin_rate, *w.deflections)]
        for sub in (v.articulation, v.steering):
            if sub:
                named += [*sub.coordinates, *sub.speeds]
        if v.base:
            named += [getattr(v.base, k) for k in ("x", "y", "z", "yaw", "pitch", "roll", "vx", "wz")]
        assert [s for s in named if s not in m.state_index] == [], name
        assert all(w.torque in m.input_names for w in v.wheels), name
        assert all(c in m.output_names or c in m.state_index for c in v.channels), name


def test_a_valve_the_circuit_lacks_is_not_the_vehicles():
    """The realistic circuit steers through the steering wheel: no valve input of its own."""
    v = Model.load("tractor_orbitrol").vehicle
    assert v.articulation.valve is None and v.steering.valve is None
    assert Model.load("tractor").vehicle.steering.valve == "valve_front"


def test_the_oscillation_joint_moves_with_the_articulation():
    speeds = Model.load("tractor_oscillation").vehicle.articulation.speeds
    assert {"oscillation_dot", "P1_yaw_dot", "P1_pitch_dot"} <= set(speeds)


def test_the_toy_has_no_wheels_and_no_base():
    v = Model.load("toy").vehicle
    assert v.wheels == () and v.base is None and v.steering is None
    assert v.articulation.angle == "theta" and v.drawing.frames == {"V2": ("pivot", "P1_rod")}
    assert v.drawing.follow == "V2" and v.channels == ("theta", "p_P1_A")


def test_wheels_lift_together_by_side_and_by_axle():
    from dualsteer.runtime.tipping import _pairs
    assert _pairs(Model.load("tractor")) == [("FL", "BL"), ("FR", "BR"), ("FL", "FR"), ("BL", "BR")]


# ---------------------------------------------------------------- nothing names a vehicle

def _vehicle_names() -> set[str]:
    """Every model, family, wheel and vehicle body name of the bundled models."""
    names = set()
    for name in Model.available():
        m = Model.load(name)
        v = m.vehicle
        names |= {name, m.family, *(w.name for w in v.wheels), *(w.body for w in v.wheels),
                  *v.drawing.frames, *v.drawing.hubs, *v.drawing.links}
    return names


def _docstrings(tree) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                out.add(id(first.value))
    return out


def _named(folder: str, names: set[str]) -> list[str]:
    """String constants of ``folder``'s code that are names (no spaces: not a
    message or a docstring) containing one of ``names`` as a word."""
    found = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        tree = ast.parse(path.read_text())
        skip = _docstrings(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in skip:
                text = node.value
                if re.search(r"\s", text):
                    continue
                words = set(re.split(r"[^A-Za-z0-9]+", text)) | {text}
                if words & names:
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {text!r}")
    return found


def test_the_names_are_what_the_check_below_looks_for():
    names = _vehicle_names()
    assert {"tractor", "toy", "tractor_terrain", "FL", "BR", "V1", "V2", "VFL", "VAL", "BD"} <= names
    assert _named("derive", names)            # the check finds them where they belong


@pytest.mark.parametrize("folder", ["runtime", "studies", "calibration", "export"])
def test_no_table_outside_derive_names_a_vehicle(folder):
    assert _named(folder, _vehicle_names()) == []
