"""A position logged at a point fixed on a body (calibration/antenna.py): a
"GNSS antenna" 0.6 m out along the toy's arm and 0.3 m above it, its x and z
sampled at that point by `dualsteer measure` (a sensor with ``point``) at 10 Hz
(5 mm); fitted as the antenna's point the arm's mass brackets its truth (single
and multiple shooting) and the channels are explained; fitted as if the mass
centre were logged, they are not."""
import dataclasses
import json

import numpy as np
import pytest
from dualsteer.calibration.config import ConfigError, load_calibration
from dualsteer.calibration.fit import LackOfFit, calibrate
from dualsteer.calibration.sensors import SensorError, load_sensors, measure

TRUE_MASS = 100.0      # [kg]
NOISE = 0.005          # [m]
ARM = (0.6, 0.0, 0.3)  # [m] the antenna from the arm's mass centre, design configuration


def _antenna_point(run) -> list[float]:
    return (np.asarray(run.param("bodies.V2.cm"), dtype=float) + ARM).tolist()


def _sensor_set(point) -> str:
    p = ", ".join(repr(float(x)) for x in point)
    return ('seed = 3\n[sensors.angle]\nchannels = ["theta"]\nnoise = 0.001\nrate = 50.0\n'
            '[sensors.pressure]\nchannels = ["p_boom_A", "p_boom_B"]\nnoise = 5.0e4\nrate = 50.0\n'
            f'[sensors.gnss]\nchannels = ["V2.x", "V2.z"]\nnoise = {NOISE}\nrate = 10.0\npoint = [{p}]   # [m]\n')


@pytest.fixture(scope="module")
def antenna(tmp_path_factory, toy_calibration):
    """The toy calibration with its data measured again by `dualsteer measure` with an antenna
    sensor (V2.x, V2.z at the antenna point) added to the toy logger."""
    import shutil

    from dualsteer.runtime.files import load_run

    from dualsteer.cli import main
    folder = tmp_path_factory.mktemp("antenna") / "toy"
    shutil.copytree(toy_calibration, folder)
    point = _antenna_point(load_run(folder / "run"))
    (folder / "sensors.toml").write_text(_sensor_set(point))
    assert main(["measure", str(folder / "run"), "--sensors", str(folder / "sensors.toml"),
                 "--out", str(folder / "data"), "--force"]) == 0
    written = json.loads((folder / "data" / "sensors.json").read_text())
    assert [s["point"] for s in written["sensors"]] == [None, None, point]
    base = (folder / "calib.toml").read_text()
    channels = "".join(f'[channels."V2.{a}"]\nnoise = {NOISE}\n' for a in "xz")
    (folder / "centre.toml").write_text(base + channels)
    p = ", ".join(repr(float(x)) for x in point)
    at_point = channels.replace(f"noise = {NOISE}\n", f"noise = {NOISE}\npoint = [{p}]\n")
    (folder / "antenna.toml").write_text(base + at_point)
    return folder


def test_measure_samples_the_point_on_its_body(toy_calibration, toy):
    """Without noise, the sensor's samples are the point's world coordinates (runtime/viewing/pose.py:
    body_point) at the sample times, which a 0.6 m x 0.3 m lever arm on the swinging arm moves by
    centimetres from the mass centre's."""
    from dualsteer.runtime.files import load_run
    from dualsteer.runtime.viewing.pose import body_point
    run = load_run(toy_calibration / "run")
    point = _antenna_point(run)
    path = toy_calibration.parent / "antenna-sensors.toml"
    path.write_text(_sensor_set(point).replace(f"noise = {NOISE}", "noise = 0.0"))
    m = measure(run, load_sensors(path, toy))
    where = body_point(run, "V2", point)
    for axis, name in ((0, "V2.x"), (2, "V2.z")):
        s = m.channels[name]
        assert s.unit == "m" and np.allclose(s.t, np.arange(0, 21) / 10.0)
        assert s.values == pytest.approx(np.interp(s.t, run.t, where[:, axis]), abs=1e-12)
        assert np.abs(s.values - np.interp(s.t, run.t, run.channel(name))).max() > 0.05
    pitch = run.channel("V2.pitch")[0]               # the arm swings about y: z of the lever arm at t = 0
    lift = where[0, 2] - run.channel("V2.z")[0]
    assert lift == pytest.approx(ARM[2] * np.cos(pitch) - ARM[0] * np.sin(pitch), abs=1e-9)


@pytest.mark.parametrize("body, words", [
    ('channels = ["theta"]\nnoise = 0.001\nrate = 10.0\npoint = [0.0, 0.0, 1.0]\n', "not 'theta'"),
    ('channels = ["V2.x"]\nnoise = 0.001\nrate = 10.0\npoint = [0.0, 1.0]\n', "[x, y, z] in m [m]"),
    ('channels = ["V2.x"]\nnoise = 0.001\nrate = 10.0\npoint = [0.0, "a", 1.0]\n', "[x, y, z] in m"),
])
def test_a_bad_sensor_point_is_a_one_line_error(tmp_path, toy, body, words):
    path = tmp_path / "sensors.toml"
    path.write_text("[sensors.gnss]\n" + body)
    with pytest.raises(SensorError) as e:
        load_sensors(path, toy)
    line = str(e.value)
    assert str(path) in line and "'sensors.gnss.point'" in line and words in line and "\n" not in line


@pytest.mark.parametrize("shooting", ["single", "multiple"])
def test_an_antenna_point_brackets_the_truth(antenna, shooting):
    cal = dataclasses.replace(load_calibration(antenna / "antenna.toml"), shooting=shooting, segment=0.5)
    assert cal.channels[-1].point is not None
    fit = calibrate(cal, progress=False)
    lo, hi = fit.intervals()[0]
    assert lo <= TRUE_MASS <= hi
    assert all(f.explained for f in fit.channel_fits)


def test_the_antenna_taken_for_the_mass_centre_is_not_explained(antenna):
    with pytest.raises(LackOfFit) as e:
        calibrate(antenna / "centre.toml", progress=False)
    assert "channel V2.x" in str(e.value) or "channel V2.z" in str(e.value)


def test_a_point_on_a_channel_that_is_no_body_position_is_a_one_line_error(antenna):
    path = antenna / "bad.toml"
    path.write_text((antenna / "calib.toml").read_text().replace("noise = 0.001", "noise = 0.001\npoint = [0, 0, 1]"))
    with pytest.raises(ConfigError) as e:
        load_calibration(path)
    assert "channels.theta.point" in str(e.value) and "V2" in str(e.value) and "\n" not in str(e.value)


def test_the_points_sensitivities_are_the_derivatives_of_its_position():
    """at_point's sensitivities against central differences, for channels that depend on two values
    and a fitted mass-centre x (whose change moves the lever arm too)."""
    from types import SimpleNamespace

    from dualsteer.calibration.antenna import at_point
    from dualsteer.calibration.config import ChannelSpec
    t = np.linspace(0.0, 1.0, 7)
    paths = {"V1.x": lambda a, b: a * t + b, "V1.yaw": lambda a, b: 0.3 * a * t ** 2 - b,
             "V1.pitch": lambda a, b: 0.05 * np.sin(a * t), "V1.roll": lambda a, b: 0.02 * b * t}

    def params_at(cm_x):
        return SimpleNamespace(get=lambda key: np.array([cm_x, 0.1, 0.5]))

    ch = ChannelSpec("V1.x", 0.01, point=(1.2, -0.4, 2.0))
    dirs = [SimpleNamespace(keys=["a"]), SimpleNamespace(keys=["b"]), SimpleNamespace(keys=["bodies.V1.cm[0]"])]
    theta = np.array([0.7, 0.2, 0.3])
    h = 1e-6

    def value(th):
        return lambda name: paths[name](th[0], th[1])

    def block(name):
        cols = []
        for i in range(2):
            up, down = theta.copy(), theta.copy()
            up[i] += h
            down[i] -= h
            cols.append((paths[name](*up[:2]) - paths[name](*down[:2])) / (2 * h))
        return np.column_stack(cols + [np.zeros_like(t)])      # the paths do not depend on cm

    _, J = at_point(ch, value(theta), block, params_at(theta[2]), dirs)
    for i in range(3):
        up, down = theta.copy(), theta.copy()
        up[i] += h
        down[i] -= h
        fd = (at_point(ch, value(up), None, params_at(up[2]), dirs)[0]
              - at_point(ch, value(down), None, params_at(down[2]), dirs)[0]) / (2 * h)
        assert J[:, i] == pytest.approx(fd, rel=1e-6, abs=1e-8)
