"""The driver closing the loop through the solver layer: the headland turn
into the next row (2.5 m) ends on its centre line at the set speed on both
backends and both circuits (issue 23's targets: 0.1 m, 2 deg, 0.1 m/s); the
stepping and the restart ways of sampling give the same run."""
import math

import numpy as np
import pytest
from dualsteer.driving.driver import Driver, SpeedProfile
from dualsteer.driving.geometry import Geometry
from dualsteer.driving.loop import drive
from dualsteer.driving.path import Path, line
from dualsteer.driving.run import simulate_driven
from dualsteer.runtime.solvers import prepare

import dualsteer as ds

ROW = 2.5          # [m] the next row's centre line


def _on_the_next_row(run):
    i = run.model.state_index
    y = run.y[-1]
    final = run.driving["final"]
    assert run.complete
    assert abs(final["lateral_error_m"]) < 0.1
    assert abs(final["heading_error_rad"]) < math.radians(2)
    assert abs(final["speed_error_m_s"]) < 0.1
    # the front frame too: on the row's line, heading back (-x)
    assert abs(y[i["V1_y"]] - ROW) < 0.1
    assert abs(math.remainder(y[i["V1_yaw"]] - math.pi, 2 * math.pi)) < math.radians(2)
    assert abs(y[i["V1_vx"]] - 1.0) < 0.1
    assert run.driving["max_abs_lateral_error_m"] < 0.4


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["numba", "casadi"])
def test_the_closed_loop_headland_turn_ends_on_the_next_row_on_the_simple_circuit(root, backend):
    run = simulate_driven(root / "scenarios" / "headland_closed_loop.toml", backend=backend)
    _on_the_next_row(run)
    assert run.driving["method"] == ("stepping" if backend == "numba" else "restart")


@pytest.mark.slow
def test_the_two_backends_drive_the_same_turn(root):
    a = simulate_driven(root / "scenarios" / "headland_closed_loop.toml", backend="numba")
    b = simulate_driven(root / "scenarios" / "headland_closed_loop.toml", backend="casadi")
    np.testing.assert_allclose(a.channel("rear_y"), b.channel("rear_y"), atol=5e-3)
    np.testing.assert_allclose(a.channel("path_lateral_error"), b.channel("path_lateral_error"), atol=5e-3)


@pytest.mark.slow
def test_the_closed_loop_headland_turn_ends_on_the_next_row_on_the_orbitrol_circuit(root):
    run = simulate_driven(root / "scenarios" / "headland_closed_loop_orbitrol.toml", backend="numba")
    _on_the_next_row(run)


@pytest.mark.slow
def test_the_orbitrol_turn_on_casadi(root):
    run = simulate_driven(root / "scenarios" / "headland_closed_loop_orbitrol.toml", backend="casadi")
    _on_the_next_row(run)


def _straight(tractor, vega85, method, backend="numba"):
    """2 s on a straight 0.3 m to the left of the tractor, from rest to 1 m/s."""
    path = Path([line(30.0)], start=(-1.495, 0.3))
    geometry = Geometry.of(vega85)
    scenario = ds.load_scenario({"model": "tractor", "duration": 2.0, "initial": {"speed": 0.5}})
    problem = prepare(tractor, vega85, scenario, backend=backend)
    driver = Driver(path, geometry, SpeedProfile.constant(1.0), -0.65, tractor.state_index,
                    tuple(tractor.input_names), rate=20.0)
    return drive(problem, driver, 2.0, method=method)


def test_stepping_and_restarting_sample_the_same_driver(tractor, vega85):
    """The same discrete-time driver either way: the inputs the driver wrote into
    the stepped profiles are the tables of the restarted run, and the states agree
    to the integration's tolerance."""
    a = _straight(tractor, vega85, "stepping")
    b = _straight(tractor, vega85, "restart")
    assert a.method == "stepping" and b.method == "restart" and b.restarts == 40
    assert a.solution.complete and b.solution.complete
    np.testing.assert_allclose(a.solution.t, b.solution.t)
    i = tractor.state_index
    for name, tol in (("V1_y", 2e-4), ("V1_yaw", 2e-4), ("V1_vx", 2e-4), ("gamma", 2e-4)):
        np.testing.assert_allclose(a.solution.y[:, i[name]], b.solution.y[:, i[name]], atol=tol, err_msg=name)
    ua = np.array([a.problem.inputs(t) for t in a.solution.t])
    ub = np.array([b.problem.inputs(t) for t in b.solution.t])
    np.testing.assert_allclose(ua, ub, atol=1e-3 * max(1.0, np.max(np.abs(ua))))


def test_the_driver_steers_toward_a_path_to_its_left_and_speeds_up(tractor, vega85):
    loop = _straight(tractor, vega85, "stepping")
    i = tractor.state_index
    y = loop.solution.y
    assert y[-1, i["V1_vx"]] > 0.8                     # from 0.5 toward 1 m/s
    assert np.max(y[:, i["V1_yaw"]]) > 0.01            # turned left, toward the line
    first = loop.samples[0]
    assert first.inputs["valve_central"] > 0 and first.inputs["valve_front"] > 0
    assert first.log["path_lateral_error"] == pytest.approx(-0.3, abs=1e-6)


def test_stepping_is_refused_on_casadi(tractor, vega85):
    with pytest.raises(ValueError, match="stepping: numba only"):
        _straight(tractor, vega85, "stepping", backend="casadi")


@pytest.mark.slow
def test_figure8_as_a_path_holds_the_speed_and_reports_the_path_error(root):
    run = simulate_driven(root / "scenarios" / "figure8_path.toml", backend="numba")
    assert run.complete
    later = run.t > 3.0
    assert np.max(np.abs(run.channel("speed_error")[later])) < 0.1
    assert np.max(np.abs(run.channel("path_lateral_error"))) < 0.3
    assert run.driving["rms_lateral_error_m"] < 0.1
    assert run.channel("path_s")[-1] > 0.95 * run.driving["path_length_m"]


@pytest.mark.slow
def test_a_three_point_turn_reverses_through_its_cusps_into_the_next_row():
    """The bundled three_point_turn: forward quarter arc, 1.5 m straight back, forward
    quarter arc (radius 2 m, rows 2.5 m apart): the driver stops at each change of
    direction, drives the reversing leg and ends on the next row (0.1 m, 2 deg, 0.1 m/s),
    its front frame too, inside its headland."""
    run = simulate_driven("three_point_turn", backend="numba")
    _on_the_next_row(run)
    assert run.driving["swept_outline"]["far_end_m"] < run.vineyard.headland
    v = run.channel("V1_vx")
    assert np.min(v) < -0.3                                  # it reversed
    s = run.channel("path_s")
    assert s[-1] > run.driving["path_length_m"] - 1.0      # through both cusps to the end
    final = run.driving["final"]
    assert abs(final["lateral_error_m"]) < 0.1 and abs(final["heading_error_rad"]) < math.radians(2)
    assert abs(final["speed_error_m_s"]) < 0.1
