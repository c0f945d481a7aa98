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
