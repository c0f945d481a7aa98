"""Scenarios by path: the keys [path], [vineyard], [speed], [driver] load
through the declared schema, and bad values, a path tighter than the mode
turns, or inputs the driver sets, get one line naming the file, the key (and
where on the path) and what is allowed, before anything runs; random
mutations of a valid file end in a valid load or such a line."""
import math
import re

import pytest
from dualsteer.driving.geometry import Geometry
from dualsteer.driving.scenario import check_feasible, is_driven, load_driven_scenario
from dualsteer.runtime.errors import InputError
from fuzzing import fuzz_loader

import dualsteer as ds

PATH_SCENARIO = '''name = "by_path"
model = "tractor"
params = "{params}"
duration = 5.0

[path]
start = [0.0, 0.0]
heading = 0.0
segments = [
  {{ kind = "line", length = 5.0 }},
  {{ kind = "clothoid", length = 2.0, curvature_start = 0.0, curvature_end = 0.25 }},
  {{ kind = "arc", radius = {radius}, angle = 1.5 }},
  {{ kind = "line", length = 3.0, reverse = true }},
]

[speed]
set = 1.0

[driver]
rate = 25.0
mode = "{mode}"
'''


def _write(tmp_path, root, radius=4.0, mode="both", extra=""):
    f = tmp_path / "by_path.toml"
    f.write_text(PATH_SCENARIO.format(params=(root / "params" / "vega85.toml").as_posix(), radius=radius,
                                      mode=mode) + extra)
    return f


def test_a_scenario_by_path_loads_its_segments_speed_and_driver(tmp_path, root):
    d = load_driven_scenario(_write(tmp_path, root))
    assert [p.kind for p in d.path.pieces] == ["line", "clothoid", "arc", "line"]
    assert d.path.pieces[-1].direction == -1
    assert d.path.length == pytest.approx(5.0 + 2.0 + 4.0 * 1.5 + 3.0)
    assert d.rate == 25.0 and d.mode == "both" and d.speed.at(3.0) == 1.0
    assert d.placed and is_driven(tmp_path / "by_path.toml") and not is_driven("figure8")


def test_an_arc_tighter_than_the_mode_turns_is_refused_naming_where(tmp_path, root, vega85, tractor):
    d = load_driven_scenario(_write(tmp_path, root, radius=1.2, mode="front"))
    with pytest.raises(InputError) as exc:
        check_feasible(d, Geometry.of(vega85), tractor)
    text = str(exc.value)
    assert "\n" not in text
    assert text.startswith(f"{tmp_path / 'by_path.toml'}: key 'path': the arc at s = 7 m has radius 1.2 m; "
                           "front steering turns the rear axle's centre no tighter than 2.04 m")


def test_the_same_arc_is_fine_with_both_systems_steering(tmp_path, root, vega85, tractor):
    d = load_driven_scenario(_write(tmp_path, root, radius=1.2, mode="both"))
    assert check_feasible(d, Geometry.of(vega85), tractor).length > 0


@pytest.mark.parametrize("extra, words", [
    ("[inputs]\nvalve_front = 0.5\n", "key 'inputs.valve_front': set by the driver"),
    ("[vineyard]\nspacing = 2.5\nlength = 10.0\n", "key 'path': give exactly one of [path] and [vineyard]"),
])
def test_keys_that_clash_with_the_driver_are_refused(tmp_path, root, extra, words):
    with pytest.raises(InputError, match=re.escape(words)):
        load_driven_scenario(_write(tmp_path, root, extra=extra))


@pytest.mark.parametrize("old, new, words", [
    ('rate = 25.0', 'rate = 0.5', "key 'driver.rate': must be >= 1"),
    ('mode = "both"', 'mode = "rear"', "key 'driver.mode': must be one of both, front, articulation"),
    ('set = 1.0', 'set = -1.0', "key 'speed.set': must be > 0"),
    ('radius = 4.0', 'radius = 0.0', "key 'path.segments[2].radius': must be > 0"),
    ('kind = "line", length = 5.0', 'kind = "spiral", length = 5.0', "key 'path.segments[0]"),
])
def test_bad_values_get_one_line_naming_the_key(tmp_path, root, old, new, words):
    f = _write(tmp_path, root)
    f.write_text(f.read_text().replace(old, new))
    with pytest.raises(InputError) as exc:
        load_driven_scenario(f)
    assert "\n" not in str(exc.value) and str(f) in str(exc.value)
    assert words in str(exc.value)


def test_waypoints_from_a_csv_are_rounded_by_arcs(tmp_path, root):
    (tmp_path / "wp.csv").write_text("x,y\n0,0\n10,0\n10,10\n")
    f = tmp_path / "wp.toml"
    f.write_text(f'model = "tractor"\nparams = "{(root / "params" / "vega85.toml").as_posix()}"\nduration = 5.0\n'
                 '[path]\ncsv = "wp.csv"\ncorner_radius = 3.0\n[speed]\nset = 1.0\n')
    d = load_driven_scenario(f)
    assert [p.kind for p in d.path.pieces] == ["line", "arc", "line"]
    assert d.path.pieces[1].k0 == pytest.approx(1 / 3.0)
    assert d.path.length == pytest.approx(7.0 + 3.0 * math.pi / 2 + 7.0)
    (tmp_path / "wp.csv").write_text("x,y\n0,0\n2,0\n2,10\n")
    with pytest.raises(InputError, match=r"wp.csv: line 3: the corner there leaves no room"):
        load_driven_scenario(f)
    (tmp_path / "wp.csv").write_text("x,y\n0,0\nten,0\n")
    with pytest.raises(InputError, match=r"wp.csv: line 3: x and y must be numbers"):
        load_driven_scenario(f)


def test_a_vineyard_turn_that_does_not_fit_the_headland_is_refused(tmp_path, root, vega85, tractor):
    f = tmp_path / "v.toml"
    f.write_text(f'model = "tractor"\nparams = "{(root / "params" / "vega85.toml").as_posix()}"\nduration = 5.0\n'
                 '[vineyard]\nspacing = 2.5\nlength = 10.0\nturn = "omega"\nradius = 3.0\nheadland = 2.0\n'
                 '[speed]\nset = 1.0\n')
    d = load_driven_scenario(f)
    with pytest.raises(InputError, match="key 'vineyard': the omega turn of radius 3 m reaches 7.235 m beyond the "
                                         "rows; the headland is 2 m wide"):
        check_feasible(d, Geometry.of(vega85), tractor)


def test_the_orbitrol_model_steers_both_only(root):
    d = load_driven_scenario(root / "scenarios" / "headland_closed_loop_orbitrol.toml")
    model = ds.Model.load("tractor_orbitrol")
    params = ds.load_parameters(root / "params" / "vega85.toml", model)
    d.mode = "front"
    with pytest.raises(InputError, match="key 'driver.mode': model tractor_orbitrol steers the front wheels by "
                                         "the orbitrol"):
        check_feasible(d, Geometry.of(params), model)


def test_fuzz_scenario_by_path(root):
    files = {"by_path.toml": PATH_SCENARIO.format(params="vega85.toml", radius=4.0, mode="both").encode(),
             "vega85.toml": (root / "params" / "vega85.toml").read_bytes()}
    fuzz_loader(lambda folder: load_driven_scenario(folder / "by_path.toml"), files, "by_path.toml",
                name="scenario-by-path")
