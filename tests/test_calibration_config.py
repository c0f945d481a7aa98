"""The calibration file's loader (calibration/config.py) on the issue's toy
arm: every bad key, file or window is one line naming the file and the key,
found before any simulation; samples outside a test are reported, never
dropped; bounds the fit could reach are checked against the parameter set."""
import numpy as np
import pytest
from dualsteer.calibration.config import ConfigError, load_calibration
from dualsteer.runtime.errors import InputError


def _edited(folder, old, new, name="calib.toml"):
    text = (folder / "calib.toml").read_text()
    assert old in text, old
    path = folder / name
    path.write_text(text.replace(old, new))
    return path


def _rejects(path, *words):
    with pytest.raises(InputError) as info:
        load_calibration(path)
    msg = str(info.value)
    assert "\n" not in msg and "np.float64" not in msg, msg
    for w in words:
        assert w in msg, (w, msg)
    return msg


def test_the_toy_calibration_loads(toy_calibration):
    cal = load_calibration(toy_calibration / "calib.toml")
    assert [c.name for c in cal.channels] == ["theta", "p_boom_A"] and cal.tests[0].windows == [(0.0, 2.0)]
    assert {p.name for p in cal.files()} >= {"calib.toml", "lift.toml", "measured.csv", "toy.toml"}


@pytest.mark.parametrize("old, new, words", [
    ('params = "toy"', 'params = 5', ["key 'params'", "got 5"]),
    ('params = "toy"', 'params = "toy"\nfit = 3', ["key 'fit'", "must be a table", "got 3"]),
    ('measured = "data/measured.csv"', 'measured = 7', ["key 'tests[0].measured'"]),
    ('measured = "data/measured.csv"', 'measured = "data/measured.csv"\ninputs = "valve_boom"',
     ["key 'tests[0].inputs'"]),
    ('measured = "data/measured.csv"', 'measured = "data/measured.csv"\nwindows = [[5.0, 6.0]]',
     ["key 'tests[0].windows'", "[5, 6]", "0 to 2 s"]),
    ('measured = "data/measured.csv"', 'measured = "data/measured.csv"\nwindows = [[1.0, 0.5]]',
     ["key 'tests[0].windows'", "end must be after start"]),
    ('measured = "data/measured.csv"', 'measured = "data/measured.csv"\nwindows = [[0.001, 0.002]]',
     ["key 'tests[0].windows'", "no sample of the fitted channels"]),
    ('max = 300.0', 'max = 300.0\nprior = 400.0\nprior_sd = 10.0', ["key 'free.bodies.V2.mass.prior'",
                                                                  "within the bounds [50, 300]"]),
    ('max = 300.0', 'max = 300.0\n[free."cylinders.P1.leakage"]\nmin = -1e-12\nmax = 1e-10',
     ["key 'free.cylinders.P1.leakage.min'", "must be >= 0"]),
    ('noise = 0.001', 'noise = 0.001\noffset = "yes"', ["key 'channels.theta.offset'", "true or false"]),
    ('[channels.theta]', '[fit]\nmax_iterations = 1e9\n[channels.theta]', ["key 'fit.max_iterations'"]),
    ('[channels.theta]', '[fit]\naccept_lack_of_fit = 1\n[channels.theta]', ["key 'fit.accept_lack_of_fit'"]),
])
def test_a_bad_key_is_one_line_naming_it(toy_calibration, copy_of, old, new, words):
    folder = copy_of(toy_calibration)
    _rejects(_edited(folder, old, new), "calib.toml", *words)


@pytest.mark.parametrize("key, value", [("tests", 1), ("channels", "theta"), ("free", ["bodies.V2.mass"]),
                                        ("description", 3)])
def test_a_table_with_values_of_the_wrong_type_is_one_line(toy_calibration, key, value):
    import tomllib
    table = tomllib.loads((toy_calibration / "calib.toml").read_text())
    table[key] = value
    with pytest.raises(ConfigError) as info:
        load_calibration(table, base=toy_calibration)
    assert f"<calibration>: key '{key}'" in str(info.value) and "\n" not in str(info.value)


def test_a_file_that_is_no_text_or_a_folder_is_one_line(toy_calibration, copy_of):
    folder = copy_of(toy_calibration)
    latin = folder / "latin.toml"
    latin.write_bytes((folder / "calib.toml").read_bytes() + b"# caf\xe9\n")
    _rejects(latin, "latin.toml", "not UTF-8")
    _rejects(folder, "is a folder")
    (folder / "data" / "measured.csv").rename(folder / "data" / "moved.csv")
    (folder / "data" / "measured.csv").mkdir()
    _rejects(folder / "calib.toml", "measured.csv", "is a folder")
    with pytest.raises(ConfigError, match="a calibration file .TOML. or a table"):
        load_calibration(42)


def _with_times(folder, f):
    """measured.csv with its times mapped by f."""
    path = folder / "data" / "measured.csv"
    lines = path.read_text().splitlines()
    out = [lines[0]] + [",".join([repr(f(float(line.split(",")[0])))] + line.split(",")[1:]) for line in lines[1:]]
    path.write_text("\n".join(out) + "\n")


@pytest.mark.parametrize("f, words", [
    (lambda t: 1000 * t, ["column 't'", "runs to 2000", "milliseconds"]),
    (lambda t: t - 1.0, ["column 'theta'", "before t = 0", "first at -1 s", "shift the times"]),
    (lambda t: t + 3.0, ["column 'theta'", "after the end of test 'lift'", "at 2 s", "last at 5 s"]),
])
def test_samples_outside_the_test_are_reported_not_dropped(toy_calibration, copy_of, f, words):
    """The issue: t starting at -1 s dropped half the samples without a word (the fit
    then returned 139.6 kg for a true 100); t in ms, or beyond the duration, crashed."""
    folder = copy_of(toy_calibration)
    _with_times(folder, f)
    _rejects(folder / "calib.toml", "measured.csv", *words)


def test_bundled_names_in_the_calibration_file(toy_calibration, copy_of):
    folder = copy_of(toy_calibration)
    cal = load_calibration(_edited(folder, 'scenario = "lift.toml"', 'scenario = "toy_lift"', "bundled.toml"))
    assert cal.tests[0].scenario.name == "toy_lift" and cal.params.path.name == "toy.toml"
    assert np.isclose(cal.tests[0].scenario.duration, 4.0)
