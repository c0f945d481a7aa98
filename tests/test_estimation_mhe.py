"""Moving-horizon estimation (issue 25, estimation/mhe.py) against independent
numbers: the BDF coefficients against polynomials they must differentiate
exactly, the window's transcription against IDA (the defect correction), and
the estimate against the simulated truth of the toy arm (synthetic data made by
`dualsteer measure`), beside the extended Kalman filter on the same data."""
import numpy as np
import pytest
from dualsteer.estimation.config import EstimateError, load_estimate
from dualsteer.estimation.mhe_window import bdf_coefficients
from dualsteer.estimation.run import estimate
from dualsteer.runtime.files import load_run
from estimation_data import TOY_SCENARIO, TOY_SENSORS, estimation_file, make_truth

MHE = '\n[mhe]\nwindow = 0.5\nshift = 0.1\niterations = 3\n'


def test_the_variable_step_bdf2_differentiates_quadratics_exactly():
    """x'_k from (c0 x_k + c1 x_{k-1} + c2 x_{k-2}) / h_k is exact for x = a + b t + c t^2 on an
    uneven grid (BDF2), and for x = a + b t at the first node (implicit Euler)."""
    t = np.array([0.0, 0.01, 0.013, 0.023, 0.03])
    h = np.diff(t)
    c = bdf_coefficients(h, np.concatenate([[0.0], h[:-1]]))
    x = 0.3 - 2.0 * t + 7.0 * t ** 2
    exact = -2.0 + 14.0 * t
    for k in range(2, len(t)):
        d = (c[0, k - 1] * x[k] + c[1, k - 1] * x[k - 1] + c[2, k - 1] * x[k - 2]) / h[k - 1]
        assert d == pytest.approx(exact[k], rel=1e-10)
    line = 0.3 - 2.0 * t
    assert (c[0, 0] * line[1] + c[1, 0] * line[0]) / h[0] == pytest.approx(-2.0, rel=1e-12)


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    folder = make_truth(tmp_path_factory.mktemp("toy-mhe"), TOY_SCENARIO.format(duration=2.0), TOY_SENSORS,
                        estimation_file(tractor=False))
    base = (folder / "estimate.toml").read_text()
    (folder / "mhe.toml").write_text('method = "mhe"\n' + base + MHE)
    (folder / "smooth.toml").write_text('method = "mhe"\n' + base + MHE + 'output = "smoothed"\n')
    return folder, load_run(folder / "run")


@pytest.fixture(scope="module")
def estimates(toy):
    folder, _ = toy
    return {name: estimate(folder / f"{name}.toml") for name in ("estimate", "mhe", "smooth")}


def _after(est, run, channel, start=0.3):
    """RMS error and fraction within 2 sd of ``channel`` after ``start`` [s] (the drawn start's transient)."""
    tt = np.asarray(run.t, dtype=float)
    keep = est.t >= start
    truth = np.interp(est.t[keep], tt, np.asarray(run.channel(channel), dtype=float))
    err = est.channel(channel)[keep] - truth
    return float(np.sqrt(np.mean(err ** 2))), float(np.mean(np.abs(err) <= 2 * est.sd(channel)[keep]))


def test_moving_horizon_estimates_every_step_near_the_truth_by_its_sd(toy, estimates):
    """Every filter step is estimated (201 in 2 s at 100 Hz); after the drawn start's first 0.3 s
    the boom angle within 2 sd on >= 90 % of the steps, its RMS error below 2e-4 rad (the angle
    sensor's noise is 1e-3 rad), the chamber pressure's below 3e3 Pa (the sensor's 5e4 Pa); no good
    sample rejected (measured: 0 of 202)."""
    _, run = toy
    est = estimates["mhe"]
    assert est.complete, est.failure
    assert len(est.t) == 201 and np.all(np.diff(est.t) > 0)
    rms, inside = _after(est, run, "theta")
    assert rms < 2e-4 and inside >= 0.9, (rms, inside)
    rms, _ = _after(est, run, "p_boom_A")
    assert rms < 3e3, rms
    assert sum(est.rejected().values()) <= 1
    info = est.info["mhe"]
    assert info["windows"] == 20 and info["max_constraint_violation"] < 1e-6


def test_the_smoothed_estimate_of_the_rate_and_the_force_is_better_than_the_filters(toy, estimates):
    """Offline (output = "smoothed": each time from the last window holding it) the virtual sensors,
    the boom's rate and the cylinder force, have smaller RMS errors after the first 0.3 s than the
    extended Kalman filter's on the same data and a smaller mean sd than the MHE's own filtered
    estimate (measured: theta_dot 7.1e-6 against the EKF's 8.5e-6 rad/s, F_P1 0.18 against 0.22 N;
    the boom angle itself 7.3e-5 against the EKF's 5.8e-5 rad: not better, one noise realisation)."""
    _, run = toy
    ekf, mhe, smooth = estimates["estimate"], estimates["mhe"], estimates["smooth"]
    assert smooth.complete and len(smooth.t) == len(ekf.t)
    for c in ("theta_dot", "F_P1"):
        assert _after(smooth, run, c)[0] < 0.95 * _after(ekf, run, c)[0], c
        keep = smooth.t >= 0.3
        assert np.mean(smooth.sd(c)[keep]) < np.mean(mhe.sd(c)[keep]), c


BAD = [
    ("window = 0.5", "window = 0.505", "key 'mhe.window'"),
    ("shift = 0.1", "shift = 0.7", "key 'mhe.shift'"),
    ("iterations = 3", "iterations = 0", "key 'mhe.iterations'"),
    ("iterations = 3", "iterations = 3\nbogus = 1", "key 'mhe.bogus'"),
    ('method = "mhe"', 'method = "ukf"', "key 'method'"),
    ('method = "mhe"', 'method = "ekf"', "key 'mhe'"),
    ("iterations = 3", 'iterations = 3\n[parameters]\n"bodies.V2.mass" = { sd = 20.0 }', "key 'parameters'"),
]


@pytest.mark.parametrize("old,new,key", BAD)
def test_a_bad_mhe_table_is_one_line_naming_the_key(toy, tmp_path, old, new, key):
    folder, _ = toy
    text = (folder / "mhe.toml").read_text()
    assert old in text
    bad = folder / f"bad_{abs(hash(new))}.toml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(EstimateError) as info:
        load_estimate(bad)
    message = str(info.value)
    assert "\n" not in message and bad.name in message and key in message, message


def test_moving_horizon_writes_the_filters_outputs(toy, estimates, tmp_path):
    """estimated.csv (every step, every channel and its sd), summary.json (method, the mhe table, the
    truth's statistics) and the figures, as `dualsteer estimate` writes them for the filter."""
    import json
    _, run = toy
    out = estimates["mhe"].write(tmp_path / "out", truth=run)
    rows = (out / "estimated.csv").read_text().splitlines()
    assert len(rows) == 202 and {"theta", "sd(theta)", "F_P1", "sd(F_P1)"} <= set(rows[0].split(","))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["method"] == "mhe"
    assert summary["mhe"]["window"] == 0.5 and summary["mhe"]["windows"] == 20
    assert summary["truth"]["rms_errors"]["theta"]["rms_error"] < 0.002
    assert (out / "estimate.png").stat().st_size > 0 and (out / "nees.png").stat().st_size > 0
