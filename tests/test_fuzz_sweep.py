"""Fuzzing of the sweep's loaders (issue 20): random mutations of a valid sweep
file (grid and covariance designs, with a reference path and a fit.json) end
in a valid load, whose design is then made, or a one-line InputError naming
the file and the key; never another exception, never a hang, never a design
of more than MAX_RUNS runs."""
import json

import numpy as np
from dualsteer.studies.sweep.design import build_design
from dualsteer.studies.sweep.fitfile import load_fit
from dualsteer.studies.sweep.spec import MAX_RUNS, load_sweep
from fuzzing import fuzz_loader

GRID = b'''name = "fuzz"
params = "toy"
scenarios = [{ file = "toy_lift", duration = 1.0, output_rate = 20.0 }]
[vary]
method = "grid"
[vary.parameters]
"cylinders.P1.bore" = { values = [0.035, 0.040] }
"circuit.boom.pump_flow" = { min = 0.6e-4, max = 1.4e-4, count = 3, tied = [] }
[set]
"bodies.V2.mass" = 110.0
[solver]
max_steps = 20000
[results]
metrics = ["peak_pressure"]
channels = { theta = ["min", "final"] }
keep = ["theta"]
[execution]
runs_per_task = 2
workers = 1
flush_seconds = 1.0
'''
COVARIANCE = b'''name = "mc"
params = "toy"
scenarios = ["toy_lift"]
[vary]
method = "covariance"
fit = "fit.json"
samples = 8
seed = 3
[results]
metrics = ["peak_pressure"]
'''
FIT = json.dumps({"parameters": {"bodies.V2.mass": 105.0, "cylinders.P1.friction": 40.0},
                  "covariance": {"keys": ["bodies.V2.mass", "cylinders.P1.friction"],
                                 "matrix": [[4.0, 0.1], [0.1, 9.0]]},
                  "ties": {}}, indent=1).encode()


def valid_design(spec, folder):
    design = build_design(spec)
    assert 0 < design.n_runs <= MAX_RUNS and np.all(np.isfinite(design.points))
    for v in spec.vary.parameters:
        if v.low is not None:
            assert v.low < v.high


def test_fuzz_sweep_file():
    fuzz_loader(lambda folder: load_sweep(folder / "sweep.toml"), {"sweep.toml": GRID}, "sweep.toml",
                check=valid_design, name="sweep")


def test_fuzz_covariance_sweep_and_fit_json():
    fuzz_loader(lambda folder: load_sweep(folder / "mc.toml"), {"mc.toml": COVARIANCE, "fit.json": FIT},
                ["mc.toml", "fit.json"], check=valid_design, name="sweep-covariance")


def test_fuzz_fit_json():
    def valid(fit, folder):
        C = fit.covariance
        assert C.shape == (len(fit.keys),) * 2 and np.allclose(C, C.T) and np.all(np.isfinite(C))
    fuzz_loader(lambda folder: load_fit(folder / "fit.json"), {"fit.json": FIT}, "fit.json", check=valid,
                name="fit-json")
