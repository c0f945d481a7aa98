"""The sweep's scalar results against closed-form cases."""
import numpy as np
import pytest
from dualsteer.runtime.files.profiles import parse_profile
from dualsteer.studies.sweep import metrics as M


def test_circle_radius_of_points_on_a_circle():
    a = np.linspace(0.3, 2.0, 25)
    assert M.circle_radius(3.0 + 4.5 * np.cos(a), -2.0 + 4.5 * np.sin(a)) == pytest.approx(4.5, rel=1e-12)


def test_turning_radius_uses_the_part_at_lock():
    """Straight, then a 6 m arc while the angle is at lock, then straight again:
    the radius is the arc's."""
    t = np.linspace(0.0, 30.0, 601)
    angle = np.clip((t - 5.0) / 2.0, 0.0, 1.0) * np.clip((25.0 - t) / 2.0, 0.0, 1.0) * 0.6
    s = t.copy()                                       # 1 m/s along the path
    x, y = np.empty_like(t), np.empty_like(t)
    R = 6.0
    for i, si in enumerate(s):
        if si < 7.0:
            x[i], y[i] = si, 0.0
        elif si < 23.0:
            phi = (si - 7.0) / R
            x[i], y[i] = 7.0 + R * np.sin(phi), R * (1 - np.cos(phi))
        else:
            phi = 16.0 / R
            x[i] = 7.0 + R * np.sin(phi) + (si - 23.0) * np.cos(phi)
            y[i] = R * (1 - np.cos(phi)) + (si - 23.0) * np.sin(phi)
    assert M.turning_radius(x, y, angle) == pytest.approx(R, rel=1e-3)
    assert np.isnan(M.turning_radius(t, 0 * t, angle))          # straight line: no turn
    assert np.isnan(M.turning_radius(0 * t, 0 * t, angle))      # standing still


def test_actuation_window_of_a_table_valve():
    """The headland turn's valve: open from 1.0 s (ramp to 1 by 1.2 s), reversed at 5.1 s."""
    prof = parse_profile({"kind": "table", "time": [0, 1, 1.2, 5, 5.2, 7, 7.2, 10],
                          "value": [0, 0, 1, 1, -1, -1, 0, 0]}, "test", None)
    onset, end = M.actuation_window(prof, np.linspace(0, 10, 201), 10.0)
    assert onset == pytest.approx(1.0, abs=1e-8) and end == pytest.approx(5.1, abs=1e-8)
    step = parse_profile({"kind": "step", "time": 0.73, "before": 0.0, "after": -1.0}, "test", None)
    assert M.actuation_window(step, np.linspace(0, 2, 11), 2.0) == pytest.approx((0.73, 2.0), abs=1e-8)
    assert M.actuation_window(parse_profile(0.0, "test", None), [0.0, 1.0], 1.0) is None


def test_time_to_90_percent_of_a_first_order_response():
    """1 - exp(-t/tau) reaches 90 % at tau ln 10."""
    tau, onset = 0.4, 1.0
    t = np.linspace(0, 8, 8001)
    angle = np.where(t > onset, 0.5 * (1 - np.exp(-(t - onset) / tau)), 0.0)
    assert M.time_to_fraction(t, angle, onset, 8.0) == pytest.approx(tau * np.log(10), rel=1e-3)
    assert np.isnan(M.time_to_fraction(t, 0 * t, onset, 8.0))


def test_pump_energy_is_pressure_times_flow_times_time():
    t = np.linspace(0, 3, 31)
    assert M.pump_energy(t, np.full_like(t, 1e7), 2e-4) == pytest.approx(1e7 * 2e-4 * 3)
    assert M.pump_energy(t, 1e7 * t, 1e-4) == pytest.approx(1e-4 * 1e7 * 4.5)      # ramp: p_max T / 2


def test_path_deviation_from_a_polyline():
    ref = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    x = np.array([0.0, 5.0, 9.0, 10.5, 13.0])
    y = np.array([0.3, -0.4, 0.0, 5.0, 12.0])
    expected = max(0.3, 0.4, 0.0, 0.5, np.hypot(3.0, 2.0))      # last point: nearest is the end (10, 10)
    assert M.path_deviation(x, y, ref) == pytest.approx(expected)
    assert M.path_deviation(x, y, ref[:1]) == pytest.approx(np.hypot(13.0, 12.0))


def test_lift_margin_and_statistics():
    assert M.lift_margin([np.array([1000.0, 800, 1200]), np.array([500.0, 100, 600])]) == pytest.approx(0.2)
    t = np.array([0.0, 1.0, 3.0])
    v = np.array([2.0, 4.0, 0.0])
    assert [M.statistic(t, v, w) for w in ("min", "max", "final")] == [0.0, 4.0, 0.0]
    assert M.statistic(t, v, "mean") == pytest.approx((3.0 + 4.0) / 3.0)       # time average
    assert M.statistic_column("FL.Fz", "max") == "max(FL.Fz)"


def test_metrics_say_which_models_they_fit(toy, tractor):
    assert all(M.unavailable(name, tractor) is None for name in M.METRICS)
    assert M.unavailable("peak_pressure", toy) is None and M.unavailable("energy_used", toy) is None
    assert M.unavailable("time_to_90_articulation", toy) is None
    for name in ("turning_radius", "lateral_deviation", "wheel_lift_margin"):
        assert "toy" in M.unavailable(name, toy)


def test_metrics_of_a_toy_run(toy_params):
    """On a real run: the peak pressure is the largest chamber sample, the
    pump energy the trapezoid of p_pump times the pump flow."""
    import dualsteer as ds
    run = ds.simulate("toy_lift")
    out = M.run_results(run, ["peak_pressure", "energy_used", "time_to_90_articulation"],
                        {"theta": ("min", "final")}, {})
    assert out["peak_pressure"] == max(run.channel("p_P1_A").max(), run.channel("p_P1_B").max())
    q = toy_params.get("circuit.boom.pump_flow")
    assert out["energy_used"] == pytest.approx(np.trapezoid(run.channel("p_boom_pump") * q, run.t))
    assert 0.0 < out["time_to_90_articulation"] < 1.1           # the valve is open from 0.5 to 1.6 s
    assert out["final(theta)"] == run.channel("theta")[-1]
