"""Real logger habits (calibration/loss.py): Huber's loss is least squares
within its threshold and linear beyond; with a few samples thrown far off (a
GNSS multipath jump, a dropped bit) least squares misses the truth or refuses
the fit, Huber's loss brackets the truth and names the outliers."""
import numpy as np
import pytest
from dualsteer.calibration.config import ConfigError, load_calibration
from dualsteer.calibration.fit import LackOfFit, calibrate
from dualsteer.calibration.loss import robust, winsorised

TRUE_MASS = 100.0      # [kg] the toy's arm (its data are made with params/toy.toml)


def _huber(r, k):
    a = np.abs(r)
    return np.where(a <= k, 0.5 * r * r, k * a - 0.5 * k * k)


def test_the_transformed_residuals_give_hubers_loss_and_its_derivative():
    r = np.linspace(-12.0, 12.0, 97)
    J = np.linspace(0.5, 2.0, 97)[:, None]               # d r / d p of one parameter
    rt, Jt = robust(r, J, 3.0)
    assert 0.5 * rt ** 2 == pytest.approx(_huber(r, 3.0))
    assert rt[np.abs(r) <= 3.0] == pytest.approx(r[np.abs(r) <= 3.0])
    # the gradient of 0.5 sum r~^2 is the gradient of Huber's loss (psi(r) dr/dp), by finite differences
    h = 1e-6
    dloss = (_huber(r + h * J[:, 0], 3.0) - _huber(r - h * J[:, 0], 3.0)) / (2 * h)
    assert (rt * Jt[:, 0]) == pytest.approx(dloss, rel=1e-5, abs=1e-8)
    assert robust(r, J, None)[0] is r
    assert winsorised(r, 3.0).max() == 3.0 and winsorised(r, None) is r


def _with_outliers(folder):
    """The toy's angle channel with 3 of its 101 samples thrown 0.05 to 0.2 rad off (50 to 200 noise sd);
    calibration files squares.toml and huber.toml, one for each loss."""
    path = folder / "data" / "measured.csv"
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    col = header.index("theta")
    rows = [i for i, line in enumerate(lines[1:], 1) if line.split(",")[col]]
    for i, jump in zip(rows[20::30], (0.05, -0.12, 0.2)):
        cells = lines[i].split(",")
        cells[col] = repr(float(cells[col]) + jump)
        lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    for loss in ("squares", "huber"):
        (folder / f"{loss}.toml").write_text((folder / "calib.toml").read_text() + f'\n[fit]\nloss = "{loss}"\n')
    return folder


def test_outliers_break_least_squares_and_hubers_loss_brackets_the_truth(toy_calibration, copy_of):
    folder = _with_outliers(copy_of(toy_calibration))
    with pytest.raises(LackOfFit) as e:
        calibrate(folder / "squares.toml", progress=False)
    assert "channel theta" in str(e.value)
    fit = calibrate(folder / "huber.toml", progress=False)
    lo, hi = fit.intervals()[0]
    assert lo <= TRUE_MASS <= hi
    theta = next(f for f in fit.channel_fits if f.channel == "theta")
    # the three thrown off, and any sample of the noise itself beyond 3 sd (about one in 370)
    assert 3 <= theta.beyond <= 5 and theta.explained
    assert any("Huber's loss" in n and f"theta in lift: {theta.beyond} of 101" in n for n in fit.run_notes)
    report = (fit.write(folder / "fit") / "report.md").read_text()
    assert "Huber's loss (threshold 3 noise sd)" in report and f"theta in lift {theta.beyond}" in report


def test_a_bad_loss_option_is_a_one_line_error(toy_calibration, copy_of):
    folder = copy_of(toy_calibration)
    for fit, words in (('loss = "cauchy"', "fit.loss"), ("huber_threshold = 0.0", "fit.huber_threshold"),
                       ('huber_threshold = "3"', "fit.huber_threshold")):
        path = folder / "bad.toml"
        path.write_text((folder / "calib.toml").read_text() + f"\n[fit]\n{fit}\n")
        with pytest.raises(ConfigError) as e:
            load_calibration(path)
        assert words in str(e.value) and "\n" not in str(e.value)
