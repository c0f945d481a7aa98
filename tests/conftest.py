"""Shared fixtures: models, parameter sets and backends (loaded once per session)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


def _model(name):
    from dualsteer.runtime.model import Model
    return Model.load(name)


@pytest.fixture(scope="session")
def toy():
    return _model("toy")


@pytest.fixture(scope="session")
def tractor():
    return _model("tractor")


@pytest.fixture(scope="session")
def toy_params(toy):
    from dualsteer.runtime.files.params import load_parameters
    return load_parameters(ROOT / "params" / "toy.toml", toy)


@pytest.fixture(scope="session")
def vega85(tractor):
    from dualsteer.runtime.files.params import load_parameters
    return load_parameters(ROOT / "params" / "vega85.toml", tractor)


@pytest.fixture(scope="session")
def toy_numba(toy):
    from dualsteer.runtime.solvers.backends import NumbaBackend
    return NumbaBackend(toy)


@pytest.fixture(scope="session")
def tractor_numba(tractor):
    from dualsteer.runtime.solvers.backends import NumbaBackend
    return NumbaBackend(tractor)


@pytest.fixture(scope="session")
def tractor_casadi(tractor):
    from dualsteer.runtime.solvers.backends import CasadiBackend
    return CasadiBackend(tractor)


@pytest.fixture(scope="session")
def figure8_runs(root):
    """figure8 on both backends (the slow integration fixture)."""
    from dualsteer.runtime.simulation import simulate
    return {b: simulate(root / "scenarios" / "figure8.toml", backend=b) for b in ("numba", "casadi")}


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


@pytest.fixture(scope="session")
def tractor_dae():
    """The tractor's DAE formulated in-process by derive (about 20 s)."""
    from dualsteer.derive.formulation import formulate
    from dualsteer.derive.models import MODELS
    return formulate(MODELS["tractor"].build())


@pytest.fixture(scope="session")
def short_tractor_result(root):
    """The first 4 s of figure8 (steering, driving; about 1 s warm)."""
    import tomllib

    from dualsteer.runtime.files.scenario import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    path = root / "scenarios" / "figure8.toml"
    table = tomllib.loads(path.read_text())
    table["duration"] = 4.0
    return simulate(scenario_from_table(table, path))


@pytest.fixture(scope="session")
def short_tractor_run(short_tractor_result, tmp_path_factory):
    """The same run written to a folder and read back (what `dualsteer plot` sees)."""
    from dualsteer.runtime.files.run import load_run
    out = short_tractor_result.write(tmp_path_factory.mktemp("runs") / "figure8-4s")
    return load_run(out)


TOY_TEST = """name = "lift"
model = "toy"
params = "toy"
duration = 2.0        # [s]
output_rate = 50.0    # [Hz]
[inputs]
valve_boom = { kind = "sine", amplitude = 0.6, frequency = 0.5, offset = 0.1 }
"""
TOY_CALIBRATION = """params = "toy"
[[tests]]
scenario = "lift.toml"
measured = "data/measured.csv"
[free."bodies.V2.mass"]
min = 50.0
max = 300.0
[channels.theta]
noise = 0.001
[channels.p_boom_A]
noise = 5e4
"""


@pytest.fixture(scope="session")
def toy_calibration(tmp_path_factory):
    """The issue's toy arm: lift.toml (2 s), its run (run/), synthetic data of the
    bundled toy logger (data/: measured.csv, measured.mf4, mapping.toml) and a
    calib.toml freeing bodies.V2.mass in [50, 300] with channels theta and
    p_boom_A.  Tests copy what they change (:func:`copy_of`)."""
    from dualsteer.calibration.sensors import load_sensors, measure, write_measurement
    from dualsteer.runtime.simulation import simulate
    folder = tmp_path_factory.mktemp("toy-calibration")
    (folder / "lift.toml").write_text(TOY_TEST)
    run = simulate(folder / "lift.toml", backend="casadi")
    run.write(folder / "run", plots=False)
    sensors = load_sensors(None, run.model)
    write_measurement(measure(run, sensors), sensors, folder / "data", source=str(folder / "run"))
    (folder / "calib.toml").write_text(TOY_CALIBRATION)
    return folder


@pytest.fixture
def copy_of(tmp_path):
    """copy_of(folder) -> a copy of it under tmp_path (to change files of a shared fixture)."""
    import shutil

    def copy(folder):
        target = tmp_path / Path(folder).name
        shutil.copytree(folder, target)
        return target
    return copy
