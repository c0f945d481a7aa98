"""Property-based fuzzing of every loader of user files (issue 9): random
mutations of valid parameter files, variants, scenarios, input CSVs and run
folders end in a valid load or a one-line InputError naming the file and the
key, line or column; never another exception, never a hang.  `make test` runs
DUALSTEER_FUZZ_EXAMPLES (40) examples per loader, `make fuzz` 2000 (see
tests/fuzzing.py to fuzz a new loader)."""
import math
import tomllib

import numpy as np
import pytest
from dualsteer.runtime.files.params import load_parameters
from dualsteer.runtime.files.profiles import PackedInputs
from dualsteer.runtime.files.run import load_run
from dualsteer.runtime.files.scenario import load_scenario
from fuzzing import fuzz_loader


@pytest.fixture(scope="module")
def param_files(root):
    return {name: (root / "params" / name).read_bytes() for name in ("vega85.toml", "toy.toml")}


def valid_parameters(p, folder):
    v = p.vector()
    assert v.dtype == float and np.all(np.isfinite(v)) and len(v) == len(p.model.parameter_names)
    for key in p.model.parameter_keys:
        assert np.all(np.isfinite(p.get(key)))
    assert isinstance(p.description, str)


def test_fuzz_parameter_file(param_files):
    """The whole vega85 file mutated (its model found from its keys)."""
    fuzz_loader(lambda folder: load_parameters(folder / "vega85.toml"), param_files, "vega85.toml",
                check=valid_parameters, name="params-vega85")


def test_fuzz_toy_parameter_file(param_files, toy):
    fuzz_loader(lambda folder: load_parameters(folder / "toy.toml", toy), param_files, "toy.toml",
                check=valid_parameters, name="params-toy")


VARIANT = b'''extends = "vega85.toml"
description = "a heavier rear frame, a smaller bore"
[bodies.V2]
mass = 800.0          # [kg]
[cylinders.P1]
bore = 0.05           # [m]
[points]
articulation = [-0.7, 0.0, 0.573]
'''


def test_fuzz_parameter_variant(param_files, tractor):
    files = {**param_files, "variant.toml": VARIANT}
    fuzz_loader(lambda folder: load_parameters(folder / "variant.toml", tractor), files, "variant.toml",
                check=valid_parameters, name="params-variant")


SCENARIO = b'''name = "fuzz"
description = "every kind of input profile"
model = "tractor"
params = "vega85.toml"
duration = 2.0
output_rate = 20.0

[initial]
position = [1.0, -2.0]
heading = 0.1
speed = 0.5
settle = true
pressure = 2e5
[initial.states]
gamma = 0.05

[inputs]
T_FL = 100.0
T_FR = { kind = "step", time = 0.5, before = 0.0, after = 50.0 }
T_BL = { kind = "ramp", start = 0.2, end = 1.0, from = 0.0, to = 20.0 }
T_BR = { kind = "constant", value = 0.0 }
valve_central = { kind = "sine", amplitude = 1.0, omega = 0.5, phase = 0.1, offset = 0.0, start = 0.1 }
valve_front = { kind = "csv", file = "valve.csv", column = "valve", time_column = "time" }

[solver]
rtol = 1e-6
atol = 1e-8
max_step = 0.02
max_steps = 100000
min_step_ratio = 5e-4
max_wall_time = 600.0
'''
VALVE_CSV = b"time,valve,other\n0.0,0.0,1\n0.5,0.2,2\n1.0,1.0,3\n1.5,-1.0,4\n2.0,0.0,5\n"


def valid_scenario(s, folder):
    assert math.isfinite(s.duration) and s.duration > 0 and math.isfinite(s.output_rate)
    times = s.output_times()
    assert len(times) >= 2 and np.all(np.diff(times) > 0)
    for b in s.breakpoints():
        assert 0 < b < s.duration
    packed = PackedInputs.pack([s.inputs[n] for n in sorted(s.inputs)])
    out = np.zeros(len(s.inputs))
    for t in (0.0, 0.3 * s.duration, s.duration):
        assert np.all(np.isfinite(packed.evaluate(t, out)))
    assert isinstance(s.name, str) and "/" not in s.name
    for key in ("rtol", "atol", "max_step", "min_step_ratio", "max_wall_time"):
        assert 0 < getattr(s.solver, key) < math.inf
    assert 0 < s.solver.max_steps < 2**31


def test_fuzz_scenario():
    files = {"scenario.toml": SCENARIO, "valve.csv": VALVE_CSV}
    fuzz_loader(lambda folder: load_scenario(folder / "scenario.toml"), files, "scenario.toml",
                check=valid_scenario, name="scenario")


def test_fuzz_input_profile_csv():
    files = {"scenario.toml": SCENARIO, "valve.csv": VALVE_CSV}
    fuzz_loader(lambda folder: load_scenario(folder / "scenario.toml"), files, "valve.csv",
                check=valid_scenario, name="profile-csv")


@pytest.fixture(scope="module")
def run_files(root, tmp_path_factory):
    from dualsteer.runtime.files.scenario import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    path = root / "scenarios" / "toy_lift.toml"
    table = tomllib.loads(path.read_text())
    table["duration"] = 0.2
    out = simulate(scenario_from_table(table, path)).write(tmp_path_factory.mktemp("fuzz") / "run",
                                                          plots=False)
    return {p.name: p.read_bytes() for p in out.iterdir()}


def valid_run(run, folder):
    assert len(run.t) >= 1 and np.all(np.isfinite(run.t)) and np.all(np.diff(run.t) > 0)
    for name in run.channels:
        assert len(run.channel(name)) == len(run.t)
        assert isinstance(run.unit(name), str)
    for key in run.parameters:
        run.param(key)
    assert isinstance(run.summary, dict) and isinstance(run.model_name, str)
    run.complete        # noqa: B018 (the property must not raise)


def test_fuzz_run_folder(run_files):
    assert set(run_files) == {"trajectory.csv", "summary.json", "parameters.json", "units.json"}
    locator = r"keys? '|line \d+|column|summary.json|parameters.json|units.json|trajectory.csv"
    import re
    fuzz_loader(load_run, run_files, sorted(run_files), check=valid_run, locator=re.compile(locator),
                name="run-folder")


HEADLAND_STUDY = b'''spacing = 2.5
skip = 1
speed = 1.0
modes = ["both", "front"]
patterns = ["U", "three_point"]
tolerance = 0.05
[implement]
length = 1.0
width = 1.2
[targets]
heading = 2.0
'''


def test_fuzz_headland_study_file():
    """dualsteer headland's study file (driving/headland_spec.py)."""
    from dualsteer.driving.headland_spec import load_headland
    fuzz_loader(lambda folder: load_headland(folder / "h.toml"), {"h.toml": HEADLAND_STUDY}, "h.toml",
                name="headland")
