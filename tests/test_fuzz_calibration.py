"""Fuzzing of the calibration's loaders (issue 20): random mutations of a valid
calib.toml, its measured CSV, a sensor set, an MDF4 file and its mapping end
in a valid load or a one-line InputError naming the file and the key, line,
column or MDF channel; never another exception, never a hang.  `make test`
runs DUALSTEER_FUZZ_EXAMPLES (40) examples per loader, `make fuzz` 2000."""
import math
import re

import numpy as np
import pytest
from dualsteer.calibration.config import load_calibration
from dualsteer.calibration.data import load_measurement
from dualsteer.calibration.sensors import MAX_SAMPLES, load_sensors, measure
from fuzzing import LOCATOR, fuzz_loader

MDF_LOCATOR = re.compile(LOCATOR.pattern + r"|MDF channel|not a readable MDF file|an MDF file needs")


@pytest.fixture(scope="module")
def files(toy_calibration):
    t = toy_calibration
    calib = (t / "calib.toml").read_bytes().replace(b'"data/measured.csv"', b'"measured.csv"') + \
        b'[streams.analogue]\nchannels = ["theta"]\n[fit]\nloss = "huber"\nhuber_threshold = 3.0\n'   # fuzzed too
    return {"calib.toml": calib, "lift.toml": (t / "lift.toml").read_bytes(),
            "measured.csv": (t / "data" / "measured.csv").read_bytes(),
            "measured.mf4": (t / "data" / "measured.mf4").read_bytes(),
            "mapping.toml": (t / "data" / "mapping.toml").read_bytes(),
            "sensors.toml": b'seed = 2\n[sensors.angle]\nchannels = ["theta"]\nnoise = 0.001\nbias = 0.0\n'
                            b'rate = 50.0\n[sensors.pressure]\nchannels = ["p_boom_A", "p_boom_B"]\nnoise = 5e4\n'
                            b'rate = 25.0\n[sensors.gnss]\nchannels = ["V2.x", "V2.z"]\nnoise = 0.005\nrate = 10.0\n'
                            b'point = [0.6, 0.0, 0.3]\n'}      # an antenna on the arm (calibration/antenna.py)


def valid_calibration(cal, folder):
    assert cal.tests and cal.free and cal.channels
    for t in cal.tests:
        for a, b in t.windows:
            assert 0 <= a < b <= t.scenario.duration * (1 + 1e-12)
        for c in cal.channels:
            if c.name in t.measurement.channels:
                s = t.measurement.channels[c.name]
                assert np.all(np.isfinite(s.values)) and np.all(np.diff(s.t) > 0)
                assert s.t[0] >= -1e-9 and s.t[-1] <= t.scenario.duration + 1e-9
    for f, d in zip(cal.free, cal.directions):
        assert math.isfinite(f.low) and f.low < f.high and f.low <= d.value <= f.high
        assert f.prior is None or f.low <= f.prior <= f.high
    for c in cal.channels:
        assert 0 < c.noise < math.inf
    assert 1 <= cal.max_iterations <= 1000


def test_fuzz_calibration_file(files):
    fuzz_loader(lambda folder: load_calibration(folder / "calib.toml"), files, ["calib.toml", "measured.csv"],
                check=valid_calibration, name="calibration")


def valid_measurement(m, folder):
    assert m.channels
    for s in m.channels.values():
        assert len(s.t) == len(s.values) > 0 and np.all(np.isfinite(s.values)) and np.all(np.diff(s.t) > 0)


def test_fuzz_measured_csv(files, toy):
    fuzz_loader(lambda folder: load_measurement(folder / "measured.csv", toy), files, "measured.csv",
                check=valid_measurement, name="measured-csv")


def test_fuzz_mdf4_and_its_mapping(files, toy):
    fuzz_loader(lambda folder: load_measurement(folder / "measured.mf4", toy, folder / "mapping.toml"), files,
                ["mapping.toml", "measured.mf4"], check=valid_measurement, locator=MDF_LOCATOR, name="mdf4-mapping")


@pytest.fixture(scope="module")
def short_run(toy_calibration):
    from dualsteer.runtime.files import load_run
    return load_run(toy_calibration / "run")


def test_fuzz_sensor_set(files, toy, short_run):
    """A sensor set loaded and applied to a 2 s run (the sample limit before allocation)."""
    def load(folder):
        sensors = load_sensors(folder / "sensors.toml", toy)
        return sensors, measure(short_run, sensors)

    def valid(result, folder):
        sensors, m = result
        seen = [c for s in sensors.sensors for c in s.channels]
        assert len(seen) == len(set(seen)) == len(m.channels)
        for s in m.channels.values():
            assert len(s.t) <= MAX_SAMPLES and np.all(np.isfinite(s.values))
        for s in sensors.sensors:
            if s.point is not None:
                assert len(s.point) == 3 and all(math.isfinite(x) for x in s.point)
                assert all(c.rpartition(".")[2] in "xyz" and c.rpartition(".")[0] == "V2" for c in s.channels)
    fuzz_loader(load, files, "sensors.toml", check=valid, name="sensors")


STATIC_CALIB = b'''params = "vega85"
[[tests]]
kind = "static"
weighings = "weighings.toml"
noise = 0.005
noise_floor = 20.0
[free."bodies.V1.mass"]
min = 800.0
max = 1600.0
[free."bodies.V1.cm[2]"]
min = 0.3
max = 1.0
'''
WEIGHINGS = b'''[[weighings]]
articulation = 0.35
raised = "none"
height = 0.0
FL = 8000.0
FR = 8400.0
BL = 3300.0
BR = 2300.0
[[weighings]]
raised = "front"
height = 0.3
FL = 7600.0
FR = 7600.0
BL = 3700.0
BR = 3700.0
'''


def valid_static(cal, folder):
    assert cal.static and not cal.tests and cal.free
    for t in cal.static:
        assert t.weighings and 0 < t.noise <= 0.5 and t.noise_floor > 0
        for w in t.weighings:
            assert -0.7 <= w.articulation <= 0.7 and 0 <= w.height <= 0.5 and (w.raised == "none") == (w.height == 0)
            assert all(0 <= v <= 1e6 for v in w.loads.values())


def test_fuzz_static_calibration(files):
    """calib.toml with a static test and its weighings file (calibration/static.py, its schema
    ``weighings_schema``)."""
    fuzz_loader(lambda folder: load_calibration(folder / "calib.toml"),
                {"calib.toml": STATIC_CALIB, "weighings.toml": WEIGHINGS}, ["calib.toml", "weighings.toml"],
                check=valid_static, name="static")
