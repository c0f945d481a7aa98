"""Lack of fit reported, not hidden (calibration/residuals.py): per channel and
test the normalised residuals' chi-square, autocorrelation and Ljung-Box test;
quiet on data the model made, loud (words, widened intervals) on data from a
richer model (the toy's cylinder with a leak across its piston, fitted with
the default, leak-free model)."""
import json

import numpy as np
import pytest
from dualsteer.calibration.fit import LACK_OF_FIT_LEVEL, LackOfFit, calibrate
from dualsteer.calibration.parameters import directions, with_values
from dualsteer.calibration.residuals import _statistics
from dualsteer.calibration.sensors import load_sensors, measure, write_measurement
from dualsteer.runtime.simulation import simulate

import dualsteer as ds


def test_white_residuals_are_explained_and_structured_ones_are_not():
    rng = np.random.default_rng(4)
    chi, lag1, dw, p, explained = _statistics(rng.normal(size=400), LACK_OF_FIT_LEVEL)
    assert explained and abs(chi - 1) < 0.2 and abs(lag1) < 0.15 and abs(dw - 2) < 0.3 and p > 1e-3
    drift = rng.normal(size=400) + 1.5 * np.sin(np.linspace(0, 6, 400))      # a slow model error
    chi, lag1, dw, p, explained = _statistics(drift, LACK_OF_FIT_LEVEL)
    assert not explained and lag1 > 0.4 and dw < 1.2 and p < 1e-6


@pytest.fixture(scope="module")
def leaky(tmp_path_factory, toy_calibration):
    """The toy calibration's files with data from an arm whose cylinder leaks (1e-12 m^3/(s Pa))."""
    folder = tmp_path_factory.mktemp("leaky")
    (folder / "lift.toml").write_text((toy_calibration / "lift.toml").read_text())
    toy = ds.load_parameters("toy")
    run = simulate(folder / "lift.toml", params=with_values(toy, directions(toy, ["cylinders.P1.leakage"]), [1e-12]),
                   backend="casadi")
    sensors = load_sensors(None, run.model)
    write_measurement(measure(run, sensors), sensors, folder / "data", source="leaky toy")
    (folder / "calib.toml").write_text((toy_calibration / "calib.toml").read_text())
    return folder


def test_the_lack_of_fit_warning_stays_quiet_on_matched_data(toy_calibration):
    fit = calibrate(toy_calibration / "calib.toml", progress=False)
    assert fit.channel_fits and all(f.explained for f in fit.channel_fits)
    assert not fit.problems and not any("widened" in n for n in fit.run_notes)


def test_data_from_a_richer_model_are_named_channel_by_channel(leaky):
    with pytest.raises(LackOfFit) as e:
        calibrate(leaky / "calib.toml", progress=False)
    assert "does not explain channel theta in test lift" in str(e.value)
    path = leaky / "kept.toml"
    path.write_text((leaky / "calib.toml").read_text() + "\n[fit]\naccept_lack_of_fit = true\n")
    fit = calibrate(path, progress=False)
    theta = next(f for f in fit.channel_fits if f.channel == "theta")
    assert not theta.explained and theta.noise_factor > 1.5
    assert any("intervals widened" in n and "theta in lift" in n for n in fit.run_notes)
    out = fit.write(leaky / "fit")
    report = (out / "report.md").read_text()
    assert "## Lack of fit per channel and test" in report and "does not explain channel theta in test lift" in report
    channels = json.loads((out / "fit.json").read_text())["channels"]
    assert {c["channel"]: c["explained"] for c in channels} == {"theta": False, "p_boom_A": True}
