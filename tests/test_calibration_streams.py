"""Logged streams with clocks of their own (calibration/streams.py): the toy's
angle potentiometer logged 40 ms late; fitted as if synchronised, the angle
channel is not explained; with the stream declared, its time offset is
estimated (the truth inside its interval) and the arm's mass brackets its
truth, by single and by multiple shooting."""
import dataclasses

import numpy as np
import pytest
from dualsteer.calibration.config import ConfigError, load_calibration
from dualsteer.calibration.fit import LackOfFit, calibrate
from dualsteer.calibration.streams import label, rate

TRUE_MASS = 100.0      # [kg]
LATE = 0.04            # [s] the angle stream's time stamps are late by this


def test_the_rate_of_a_smooth_signal_is_second_order_accurate():
    errors = []
    for n in (101, 201):
        t = np.linspace(0.0, 2.0, n)
        errors.append(np.max(np.abs(rate(t, np.sin(3 * t)) - 3 * np.cos(3 * t))))
    assert errors[0] < 4e-3 and 3.5 < errors[0] / errors[1] < 4.5


def _late_angle(folder):
    """The angle samples replaced by the run's angle LATE s earlier (plus the same noise):
    a sample stamped t was measured at t - LATE (the first ones, before 0, dropped)."""
    run = np.genfromtxt(folder / "run" / "trajectory.csv", delimiter=",", names=True)
    path = folder / "data" / "measured.csv"
    lines = path.read_text().splitlines()
    col = lines[0].split(",").index("theta")
    for i, line in enumerate(lines[1:], 1):
        cells = line.split(",")
        if not cells[col]:
            continue
        t = float(cells[0])
        noise = float(cells[col]) - np.interp(t, run["t"], run["theta"])
        cells[col] = repr(float(np.interp(t - LATE, run["t"], run["theta"]) + noise)) if t >= LATE else ""
        lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    text = (folder / "calib.toml").read_text()
    (folder / "streams.toml").write_text(text + '\n[streams.analogue]\nchannels = ["theta"]\n')
    return folder


@pytest.fixture(scope="module")
def late(tmp_path_factory, toy_calibration):
    import shutil
    folder = tmp_path_factory.mktemp("late") / "toy"
    shutil.copytree(toy_calibration, folder)
    return _late_angle(folder)


def test_a_late_stream_fitted_as_synchronised_is_not_explained(late):
    with pytest.raises(LackOfFit) as e:
        calibrate(late / "calib.toml", progress=False)
    assert "channel theta" in str(e.value)


@pytest.mark.parametrize("shooting", ["single", "multiple"])
def test_a_declared_stream_gets_its_time_offset_estimated(late, shooting):
    cal = dataclasses.replace(load_calibration(late / "streams.toml"), shooting=shooting, segment=0.5)
    fit = calibrate(cal, progress=False)
    lo, hi = fit.intervals()[0]
    assert lo <= TRUE_MASS <= hi
    tau, sd = fit.offsets[("lift", label("analogue"))]
    assert abs(tau - LATE) < 2.5 * sd and sd < 0.01
    assert all(f.explained for f in fit.channel_fits)
    report = (fit.write(late / f"fit-{shooting}") / "report.md").read_text()
    assert label("analogue") in report


def test_a_bad_stream_is_a_one_line_error(toy_calibration, copy_of):
    folder = copy_of(toy_calibration)
    for table, words in (('[streams.gnss]\nchannels = ["V1.x"]\n', "streams.gnss.channels"),
                         ('[streams.gnss]\nchannels = []\n', "streams.gnss.channels"),
                         ('[streams.a]\nchannels = ["theta"]\n[streams.b]\nchannels = ["theta"]\n',
                          "streams.b.channels"),
                         ('[streams.a]\nchannel = ["theta"]\n', "streams.a.channel")):
        path = folder / "bad.toml"
        path.write_text((folder / "calib.toml").read_text() + "\n" + table)
        with pytest.raises(ConfigError) as e:
            load_calibration(path)
        assert words in str(e.value) and "\n" not in str(e.value), str(e.value)
