"""Fuzzing of the estimation file's loader (issue 25): random mutations of a
valid estimate.toml (with a [parameters] table of jointly estimated ones), its
sensor set and its measured CSV end in a valid load or a one-line InputError
naming the file and the key, line or column; never another exception, never a
hang (tests/fuzzing.py)."""
import math

import numpy as np
import pytest
from dualsteer.estimation.config import load_estimate
from fuzzing import fuzz_loader

ESTIMATE = b'''scenario = "lift.toml"
measured = "measured.csv"
sensors = "sensors.toml"
rate = 50.0
gate = 0.999
end = 1.5
[time_offset]
angle = 0.01
[initial]
std_factor = 50.0
std = { theta = 0.002 }
draw = 3
[process]
state_factor = 0.5
states = { theta_dot = 0.01 }
inputs = { valve_boom = 0.01 }
integration = 0.2
[tipover]
threshold = 0.3
[parameters]
"bodies.V2.mass" = { sd = 10.0, random_walk = 1.0, value = 90.0, bounds = [50.0, 200.0] }
"cylinders.P1.friction" = { sd = 20.0 }
'''


@pytest.fixture(scope="module")
def files(toy_calibration):
    t = toy_calibration
    return {"estimate.toml": ESTIMATE, "lift.toml": (t / "lift.toml").read_bytes(),
            "measured.csv": (t / "data" / "measured.csv").read_bytes(),
            "sensors.toml": b'seed = 2\n[sensors.angle]\nchannels = ["theta"]\nnoise = 0.001\nrate = 50.0\n'
                            b'[sensors.pressure]\nchannels = ["p_boom_A", "p_boom_B"]\nnoise = 5e4\nrate = 50.0\n'}


def valid_estimate(config, folder):
    assert config.sensors and 0 < config.rate <= 10_000 and 0 < config.gate <= 1
    assert 0 <= config.start < config.end <= config.scenario.duration * (1 + 1e-12)
    assert all(math.isfinite(v) and v >= 0 for v in config.initial_std.values())
    assert all(math.isfinite(v) and v >= 0 for v in (*config.state_noise.values(), *config.input_noise.values()))
    for e in config.parameters:
        assert e.sd > 0 and math.isfinite(e.sd) and e.random_walk >= 0 and math.isfinite(e.random_walk)
        assert e.lower < e.upper and e.lower <= e.value <= e.upper and e.entries
    for s in config.sensors:
        for c in s.channels:
            if c in config.measurement.channels:
                assert np.all(np.isfinite(config.measurement[c].values))


def test_fuzz_estimation_file(files):
    fuzz_loader(lambda folder: load_estimate(folder / "estimate.toml"), files,
                ["estimate.toml", "sensors.toml", "measured.csv"], check=valid_estimate, name="estimate")


MHE = b'method = "mhe"\n' + ESTIMATE + b'''[mhe]
window = 0.4
shift = 0.1
iterations = 3
first_iterations = 10
substeps = 1
output = "smoothed"
'''


def valid_mhe(config, folder):
    valid_estimate(config, folder)
    m = config.mhe
    assert config.method == "mhe" and 0 < m.shift <= m.window and m.iterations >= 1 and m.substeps >= 1
    assert abs(m.window * config.rate - round(m.window * config.rate)) < 1e-6 * max(1.0, m.window * config.rate)


def test_fuzz_estimation_file_of_moving_horizon_estimation(files):
    fuzz_loader(lambda folder: load_estimate(folder / "estimate.toml"), dict(files, **{"estimate.toml": MHE}),
                ["estimate.toml"], check=valid_mhe, name="estimate-mhe")
