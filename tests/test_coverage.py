"""Coverage of the 95 % intervals (calibration/coverage.py): on the toy arm the
mass's interval contains the truth in 90 % to 99 % of 200 noise realisations.

Why 200: the count is binomial; with a true coverage of 95 % it falls outside
180..198 (90 % .. 99 %) with probability below 1e-3, so the test does not
fail by chance, while intervals 30 % too narrow (a coverage of about 86 %)
fail it with probability above 0.9; the toy's fit takes about 0.3 s (slow: about a minute)."""
import json

import numpy as np
import pytest
from dualsteer.calibration.config import load_calibration
from dualsteer.calibration.coverage import coverage, synthetic

from dualsteer.cli import main

REPEATS = 200


@pytest.mark.slow
def test_the_toy_interval_contains_the_truth_in_90_to_99_percent_of_the_fits(toy_calibration):
    cal = load_calibration(toy_calibration / "calib.toml")
    cov = coverage(cal, REPEATS, truth={"bodies.V2.mass": 100.0}, seed=3)
    hit, total = cov.counts("bodies.V2.mass")
    assert not cov.failed and total == REPEATS
    assert 0.90 <= hit / total <= 0.99, hit
    lo, hi = cov.band("bodies.V2.mass")
    assert lo < hit / total < hi and hi - lo < 0.1


def test_synthetic_data_are_the_truth_plus_noise_of_the_stated_levels(toy_calibration):
    cal = load_calibration(toy_calibration / "calib.toml")
    a = synthetic(cal, [100.0], np.random.default_rng(1))
    b = synthetic(cal, [100.0], np.random.default_rng(2))
    for ch in cal.channels:
        x, y = a.tests[0].measurement.channels[ch.name], b.tests[0].measurement.channels[ch.name]
        assert np.array_equal(x.t, y.t)
        d = (x.values - y.values) / ch.noise                  # difference of two realisations: sd sqrt(2)
        assert abs(np.std(d) / np.sqrt(2) - 1.0) < 0.15 and abs(np.mean(d)) < 0.3


def test_calibrate_with_coverage_writes_it_beside_the_fit(toy_calibration, copy_of, capsys):
    folder = copy_of(toy_calibration)
    out = folder / "fit"
    assert main(["calibrate", str(folder / "calib.toml"), "--out", str(out), "--quiet", "--coverage", "5"]) == 0
    assert "coverage of the 95 % intervals over 5 repeats" in capsys.readouterr().out
    data = json.loads((out / "coverage.json").read_text())
    assert data["repeats"] == 5 and data["parameters"]["bodies.V2.mass"]["with_interval"] == 5
    assert "| bodies.V2.mass |" in (out / "coverage.md").read_text()
    assert (out / "fit.json").exists()
    for bad in ("0", "x", "-3"):
        with pytest.raises(SystemExit) as e:
            main(["calibrate", str(folder / "calib.toml"), "--out", str(out), "--coverage", bad])
        assert e.value.code == 2 and "--coverage" in capsys.readouterr().err.strip().splitlines()[-1]
