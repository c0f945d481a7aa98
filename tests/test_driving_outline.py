"""The swept outline (driving/outline.py): the tyres' and the implement's plan
rectangles, the kinematic tractor's outline on a circle against the closed
form of its wheels' radii, the reach beyond the rows, and a closed-loop run's
outline against its plan."""
import math

import numpy as np
import pytest
from dualsteer.driving.geometry import Geometry
from dualsteer.driving.outline import Implement, Outline, beyond_rows, planned_outline
from dualsteer.driving.path import Path, arc
from dualsteer.driving.vineyard import Vineyard


@pytest.fixture(scope="module")
def geometry(vega85):
    return Geometry.of(vega85)


def _centres(corners):
    return corners.mean(axis=1)


def test_the_kinematic_outline_on_a_circle_puts_each_wheel_on_its_closed_form_radius(geometry):
    """Articulation only, the rear axle's centre on a circle of radius R about C: the
    rear wheels at R -+ track/2, the front axle's line through C too (unsteered
    wheels), so the front axle's centre at sqrt(R^2 + b^2 - a^2) and its wheels track/2 to either side."""
    R = 3.0
    g = geometry
    outline = planned_outline(Path([arc(R, math.pi)], (0.0, 0.0), 0.0), g, "articulation")
    centre = np.array([0.0, R])
    radius = {name: np.linalg.norm(_centres(c) - centre, axis=1) for name, c in outline.parts.items()}
    assert np.allclose(radius["wheel BL"], R - g.track / 2, atol=1e-9)
    assert np.allclose(radius["wheel BR"], R + g.track / 2, atol=1e-9)
    front = math.sqrt(R**2 + g.b**2 - g.a**2)
    assert np.allclose(radius["wheel FL"], front - g.track / 2, atol=1e-6)
    assert np.allclose(radius["wheel FR"], front + g.track / 2, atol=1e-6)
    # each rectangle: the tyre's diameter along, its width across
    c = outline.parts["wheel FR"][0]
    assert np.isclose(np.linalg.norm(c[0] - c[3]), 2 * g.wheel_radius) and np.isclose(np.linalg.norm(c[0] - c[1]), 0.28)


def test_a_mounted_implement_trails_the_rear_axle_by_its_hitch_and_length(geometry):
    outline = planned_outline(Path([arc(1e4, 1e-4)], (0.0, 0.0), 0.0), geometry, "both",
                              Implement(length=1.0, width=1.2, hitch=0.7))
    corners = outline.parts["implement"][0]
    assert np.allclose(sorted(corners[:, 0]), [-1.7, -1.7, -0.7, -0.7], atol=1e-6)
    assert np.allclose(sorted(corners[:, 1]), [-0.6, -0.6, 0.6, 0.6], atol=1e-6)


def test_the_reach_beyond_the_rows_counts_only_the_headlands_the_path_turns_in():
    t = np.array([0.0, 1.0])
    square = np.array([[[1, 1], [1, -1], [-1, -1], [-1, 1]]], dtype=float)
    part = np.concatenate([square + [12.5, 0.0], square + [-3.0, 0.0]])          # at x up to 13.5, then down to -4
    outline = Outline(t, {"wheel": part})
    two = beyond_rows(outline, Vineyard(2.5, 10.0, rows=2))
    assert two["far_end_m"] == pytest.approx(3.5) and two["near_end_m"] is None and two["beyond_rows_m"] == 3.5
    assert two["far_end_at"] == {"t": 0.0, "part": "wheel"}
    three = beyond_rows(outline, Vineyard(2.5, 10.0, rows=3))
    assert three["near_end_m"] == pytest.approx(4.0) and three["beyond_rows_m"] == pytest.approx(4.0)


@pytest.mark.slow
def test_a_closed_loop_turn_sweeps_the_outline_its_plan_foresees(root):
    """The headland turn (U of 1.25 m, mode both): summary.json's swept outline
    reaches beyond the rows as far as the kinematic plan within the path error,
    and further than the rear axle's centre by the outer front tyre at least."""
    import dualsteer as ds
    run = ds.simulate(root / "scenarios" / "headland_closed_loop.toml")
    swept = run.driving["swept_outline"]
    geometry = Geometry.of(ds.load_parameters(root / "params" / "vega85.toml"))
    plan = beyond_rows(planned_outline(run.path, geometry, "both"), run.vineyard)["far_end_m"]
    assert abs(swept["far_end_m"] - plan) < run.driving["max_abs_lateral_error_m"] + 0.05
    assert swept["far_end_m"] > np.max(run.channel("rear_x")) - 10.0 + geometry.track / 2
    assert swept["near_end_m"] is None and swept["headland_m"] == 4.0


@pytest.mark.slow
def test_the_animation_of_a_run_by_path_shows_the_swept_outline_summary_json_reports(root, tmp_path):
    """The scene of a run folder by path carries the tyres' outboard corner traces;
    their furthest point beyond the rows is summary.json's far_end_m (the same
    rectangles, drawn by runtime/viewing, measured by driving/outline.py)."""
    from dualsteer.runtime.viewing.scene import scene

    import dualsteer as ds
    run = ds.simulate(root / "scenarios" / "headland_closed_loop.toml")
    folder = run.write(tmp_path / "run", plots=False)
    loaded = ds.load_run(folder)
    tracks = scene(loaded, fps=None)["tracks"]
    swept = {k: np.reshape(v, (-1, 2)) for k, v in tracks.items() if k.startswith("swept ")}
    assert len(swept) == 8 and all(len(v) == len(run.t) for v in swept.values())
    far = max(float(v[:, 0].max()) for v in swept.values()) - run.vineyard.length
    assert far == pytest.approx(loaded.summary["driving"]["swept_outline"]["far_end_m"], abs=2e-4)


@pytest.mark.slow
def test_a_scenario_s_implement_joins_the_swept_outline_in_the_summary_and_the_animation(root, tmp_path):
    """The bundled three-point turn with [implement] (1 m x 1.2 m, 0.7 m behind): the
    outline reaches further than the tyres' alone, the implement is what reaches
    furthest (it swings out when the tractor heads across the headland), and the
    animation's implement corners reach as far as summary.json says."""
    import tomllib

    from dualsteer.runtime.viewing.scene import scene

    import dualsteer as ds
    table = tomllib.loads((root / "scenarios" / "three_point_turn.toml").read_text())
    table["params"] = str(root / "params" / "vega85.toml")
    bare = ds.simulate(dict(table)).driving["swept_outline"]
    run = ds.simulate({**table, "implement": {"length": 1.0, "width": 1.2}})
    swept = run.driving["swept_outline"]
    assert swept["implement"] == {"length_m": 1.0, "width_m": 1.2, "hitch_m": 0.7}
    assert swept["far_end_at"]["part"] == "implement" and swept["far_end_m"] > bare["far_end_m"] + 0.1
    tracks = scene(ds.load_run(run.write(tmp_path / "run", plots=False)), fps=None)["tracks"]
    corners = [np.reshape(v, (-1, 2)) for k, v in tracks.items() if k.startswith("swept implement")]
    assert len(corners) == 4
    assert max(float(c[:, 0].max()) for c in corners) - 10.0 == pytest.approx(swept["far_end_m"], abs=2e-4)


def test_a_run_that_is_not_by_path_has_no_swept_outline_in_its_animation():
    from dualsteer.runtime.viewing.scene import is_driven_run, swept_tracks

    import dualsteer as ds
    run = ds.simulate("step_steer")
    assert not is_driven_run(run) and swept_tracks(run) == {}
