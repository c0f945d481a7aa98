"""Lack of fit on the tractor (calibration/residuals.py, fit.py's judgement):
data from a richer "real" tractor, the seed's tyre (model tractor_seed_tyre:
Pacejka Fx and a lateral damper), fitted with the default model, are refused
with the channels named; kept, report.md says in words which channel of which
test the model does not explain and the intervals are widened (per-channel
noise re-estimated, autocorrelation counted) far beyond those of the same fit
on data the default model made, which stay quiet."""
import dataclasses
import json

import pytest
from dualsteer.calibration.config import load_calibration
from dualsteer.calibration.fit import calibrate

from dualsteer.cli import main

WINDOW = {"headland_turn": [[0.0, 4.0]]}      # the first 4 s: single shooting, about 20 iterations


@pytest.fixture(scope="module")
def matched(tmp_path_factory):
    from bench.fit import make_data
    return calibrate(make_data(tmp_path_factory.mktemp("matched"), ["headland_turn"], windows=WINDOW), progress=False)


@pytest.fixture(scope="module")
def seed_tyre_data(tmp_path_factory):
    from bench.fit import make_data
    return make_data(tmp_path_factory.mktemp("seed-tyre"), ["headland_turn"], windows=WINDOW,
                     data_model="tractor_seed_tyre")


@pytest.mark.slow
def test_data_the_model_made_stay_quiet(matched):
    assert matched.channel_fits and all(f.explained for f in matched.channel_fits)
    assert not matched.problems and not any("widened" in n for n in matched.run_notes)


@pytest.mark.slow
def test_data_from_a_richer_tractor_are_refused_with_the_channels_named(seed_tyre_data, capsys):
    out = seed_tyre_data.parent / "fit"
    assert main(["calibrate", str(seed_tyre_data), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not explain the data" in err[0], err
    assert "does not explain channel V1.y in test headland_turn" in err[0] and not out.exists()


@pytest.mark.slow
def test_a_kept_mismatched_fit_says_what_is_not_explained_and_widens_its_intervals(seed_tyre_data, matched):
    cal = dataclasses.replace(load_calibration(seed_tyre_data), accept_lack_of_fit=True, keep=True)
    fit = calibrate(cal, progress=False)
    unexplained = {f.channel for f in fit.channel_fits if not f.explained}
    assert {"V1.x", "V1.y", "imu.yaw_rate"} <= unexplained
    for f in fit.channel_fits:
        if not f.explained:
            assert f.noise_factor >= (max(f.chi2_per_sample, 1.0) * (1 + f.lag1) / (1 - f.lag1)) ** 0.5 * 0.999
    report = (fit.write(seed_tyre_data.parent / "kept") / "report.md").read_text()
    assert "## Not to be trusted" in report
    assert "does not explain channel V1.y in test headland_turn" in report
    channels = json.loads((seed_tyre_data.parent / "kept" / "fit.json").read_text())["channels"]
    assert {c["channel"] for c in channels if not c["explained"]} == unexplained
    # never left tight: every interval the two fits share is far wider than on matched data
    def width(r):
        return (r["high"] - r["low"]) / abs(r["estimate"])
    widths = {r["key"]: width(r) for r in matched.table() if r["identifiable"]}
    for r in fit.table():
        if r["identifiable"] and r["key"] in widths:
            assert width(r) > 3 * widths[r["key"]], r
