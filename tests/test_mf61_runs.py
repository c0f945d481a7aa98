"""MF 6.1 tyres from .tir files drive every tractor scenario on both backends
(the bundled Vega 85 file; the public-format example file and combined slip
on the headland turn), and the tip-over study takes an MF 6.1 parameter set."""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import dualsteer as ds

EXAMPLE = Path(__file__).parent / "data" / "mf61_example.tir"
CHANNELS = ("V1.x", "V1.y", "V1.yaw", "FL.Fz", "FL.Fy", "BR.Fx")


def short(name, model, seconds=3.0):
    return dataclasses.replace(ds.load_scenario(name), model=model, duration=seconds)


MF61_MODEL = {"tractor": "tractor_mf61", "tractor_orbitrol": "tractor_mf61_orbitrol",
              "tractor_terrain": "tractor_mf61_terrain"}
SCENARIOS = ["figure8", "headland_turn", "circle", "step_steer", "headland_turn_orbitrol", "side_slope_turn", "bump"]


@pytest.mark.slow
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_bundled_tir_runs_every_scenario_on_both_backends_alike(scenario, tmp_path):
    """The scenario's own parameter file with [tyre] tir = params/vega85.tir."""
    base = ds.load_scenario(scenario)
    model = MF61_MODEL[base.model]
    variant = tmp_path / "mf61.toml"
    tir = Path(ds.data_path("vega85")).parent / "vega85.tir"
    variant.write_text(f'extends = "{base.params}"\n[tyre]\nmodel = "mf61"\ntir = "{tir}"\n')
    params = ds.load_parameters(variant, model)
    runs = [ds.simulate(short(scenario, model), params, backend=b) for b in ("numba", "casadi")]
    assert all(r.complete for r in runs)
    for name in CHANNELS:
        a, b = (r.channel(name) for r in runs)
        n = min(len(a), len(b))
        # within 1 % of the channel's range, or 0.2 % of its size (the wheel loads of the orbitrol
        # scenarios ring by 1 kN about 8.7 kN; the backends differ there by up to 12 N)
        scale = max(0.01 * np.ptp(a[:n]), 0.002 * np.max(np.abs(a[:n])), 1e-5)
        assert np.max(np.abs(a[:n] - b[:n])) < scale, name


@pytest.mark.slow
def test_the_example_tir_and_combined_slip_run(tmp_path):
    (tmp_path / "car.tir").write_bytes(EXAMPLE.read_bytes())
    (tmp_path / "car.toml").write_text('extends = "vega85.toml"\n[tyre]\nmodel = "mf61"\ntir = "car.tir"\n')
    for model in ("tractor_mf61", "tractor_mf61_combined"):
        run = ds.simulate(short("headland_turn", model), ds.load_parameters(tmp_path / "car.toml", model))
        assert run.complete and np.all(np.isfinite(run.channel("FL.Fy")))
    combined = ds.simulate(short("figure8", "tractor_combined"), ds.load_parameters("vega85", "tractor_combined"))
    assert combined.complete


@pytest.mark.slow
def test_tipover_takes_an_mf61_parameter_set():
    """On tractor_mf61_terrain, with the bundled .tir: the uphill wheels unload near
    the rigid-body closed form (the tyres' radial stiffness as bundled, 3e5 N/m)."""
    result = ds.tipover("vega85_mf61", [0.0])
    point, = result.points
    assert result.params.model.name == "tractor_mf61_terrain" and result.complete
    assert point.first_wheel == "BL" and abs(np.degrees(point.tip) - 47.06) < 0.5, point
    assert point.slides is not None and 30 < np.degrees(point.slides) < np.degrees(point.tip)
