"""Measured files in: CSV and MDF4 (with a mapping) read back what the synthetic
logger wrote; irregular sampling and empty cells; bad files give one line
naming the file, the line (or MDF channel) and the column."""
import numpy as np
import pytest
from dualsteer.calibration.data import DataError, Measurement, Series, load_measurement, write_mdf
from dualsteer.calibration.sensors import SensorError, load_sensors, measure, write_measurement
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.model import Model

import dualsteer as ds


@pytest.fixture(scope="module")
def toy():
    return Model.load("toy")


@pytest.fixture(scope="module")
def toy_run():
    return ds.simulate("toy_lift", backend="casadi")


def test_synthetic_measurements_have_the_sensors_rates_noise_and_bias(toy_run, tmp_path):
    sensors = load_sensors(None, toy_run.model)
    m = measure(toy_run, sensors)
    angle = m["theta"]
    assert np.allclose(np.diff(angle.t), 1 / 50)
    clean = np.interp(angle.t, toy_run.t, toy_run.channel("theta"))
    assert 0.5e-3 < np.std(angle.values - clean) < 2e-3          # noise 1e-3 rad
    biased = measure(toy_run, load_sensors(_write(tmp_path / "s.toml", """
        seed = 4
        [sensors.angle]
        channels = ["theta"]
        noise = 0.0
        bias = 0.01
        rate = 20.0
    """), toy_run.model))
    np.testing.assert_allclose(biased["theta"].values - np.interp(biased["theta"].t, toy_run.t,
                                                                  toy_run.channel("theta")), 0.01, atol=1e-12)


def test_csv_and_mdf_round_trip(toy_run, tmp_path, toy):
    sensors = load_sensors(None, toy_run.model)
    m = measure(toy_run, sensors)
    out = write_measurement(m, sensors, tmp_path / "meas")
    from_csv = load_measurement(out / "measured.csv", toy)
    from_mdf = load_measurement(out / "measured.mf4", toy, out / "mapping.toml")
    for name in m.names():
        for back in (from_csv, from_mdf):
            np.testing.assert_allclose(back[name].t, m[name].t, atol=1e-6)
            np.testing.assert_allclose(back[name].values, m[name].values, rtol=1e-9)


def test_irregular_sampling_and_empty_cells(tmp_path, toy):
    path = _write(tmp_path / "m.csv", "t,theta,p_boom_A\n0.0,0.1,\n0.013,,2e6\n0.05,0.12,2.1e6\n")
    m = load_measurement(path, toy)
    np.testing.assert_allclose(m["theta"].t, [0.0, 0.05])
    np.testing.assert_allclose(m["p_boom_A"].t, [0.013, 0.05])


def test_mdf_mapping_converts_units(tmp_path, toy):
    logged = Measurement(None, {"ArmAngle": Series(np.array([0.0, 0.1]), np.array([10.0, 20.0]), "deg"),
                                "PA": Series(np.array([0.0, 0.1]), np.array([100.0, 110.0]), "bar")})
    write_mdf(logged, tmp_path / "log.mf4")
    mapping = _write(tmp_path / "map.toml", """
        [channels.ArmAngle]
        channel = "theta"
        unit = "deg"
        [channels.PA]
        channel = "p_boom_A"
        unit = "bar"
    """)
    m = load_measurement(tmp_path / "log.mf4", toy, mapping)
    np.testing.assert_allclose(m["theta"].values, np.radians([10.0, 20.0]))
    np.testing.assert_allclose(m["p_boom_A"].values, [1.0e7, 1.1e7])


BAD_CSV = {
    "missing_t.csv": ("time,theta\n0,0.1\n", "line 1: column 1 must be 't'"),
    "non_monotone.csv": ("t,theta\n0,0.1\n0.2,0.1\n0.1,0.1\n", "line 4: column 't': times must increase"),
    "unknown_channel.csv": ("t,thetta\n0,0.1\n", "column 'thetta': not a channel"),
    "text.csv": ("t,theta\n0,0.1\n0.1,abc\n", "line 3: column 'theta': not a number: 'abc'"),
    "empty.csv": ("", "empty file"),
    "header_only.csv": ("t,theta\n", "no data rows"),
    "nan.csv": ("t,theta\n0,nan\n", "line 2: column 'theta': must be finite"),
}


@pytest.mark.parametrize("name", sorted(BAD_CSV))
def test_malformed_csv_gives_one_line(tmp_path, toy, name):
    text, expected = BAD_CSV[name]
    path = _write(tmp_path / name, text, dedent=False)
    with pytest.raises(DataError) as err:
        load_measurement(path, toy)
    msg = str(err.value)
    assert expected in msg and name in msg and "\n" not in msg, msg


def test_wrong_mdf_mappings_give_one_line(tmp_path, toy):
    logged = Measurement(None, {"ArmAngle": Series(np.array([0.0, 0.1]), np.array([10.0, 20.0]), "deg")})
    write_mdf(logged, tmp_path / "log.mf4")
    cases = {
        "absent.toml": ('[channels.NoSuchSignal]\nchannel = "theta"\n', "MDF channel 'NoSuchSignal': not in the file"),
        "unit.toml": ('[channels.ArmAngle]\nchannel = "theta"\nunit = "rad"\n',
                      "MDF channel 'ArmAngle': unit 'deg' in the file"),
        "target.toml": ('[channels.ArmAngle]\nchannel = "thetta"\n', "channels.ArmAngle.channel': column 'thetta'"),
        "unknown_unit.toml": ('[channels.ArmAngle]\nchannel = "theta"\nunit = "furlong"\n', "unknown unit"),
    }
    for name, (text, expected) in cases.items():
        with pytest.raises(DataError) as err:
            load_measurement(tmp_path / "log.mf4", toy, _write(tmp_path / name, text, dedent=False))
        assert expected in str(err.value) and "\n" not in str(err.value), (name, str(err.value))
    not_mdf = _write(tmp_path / "fake.mf4", "not an MDF file")
    with pytest.raises(DataError, match="not a readable MDF file"):
        load_measurement(not_mdf, toy, tmp_path / "unit.toml")


def test_bad_sensor_sets(tmp_path, toy):
    with pytest.raises(SensorError, match="'sensors.a.rate': must be > 0"):
        load_sensors(_write(tmp_path / "a.toml", '[sensors.a]\nchannels = ["theta"]\nnoise = 1.0\nrate = 0\n',
                            dedent=False), toy)
    with pytest.raises(SensorError, match="not a channel"):
        load_sensors(_write(tmp_path / "b.toml", '[sensors.a]\nchannels = ["x"]\nnoise = 1.0\nrate = 1\n',
                            dedent=False), toy)


def test_measured_inputs_drive_the_simulation(tmp_path, toy):
    path = _write(tmp_path / "inputs.csv", "t,valve_boom\n0,0\n0.5,0\n0.6,1\n1.5,1\n1.6,0\n4,0\n", dedent=False)
    m = load_measurement(path, toy)
    sc = ds.load_scenario("toy_lift")
    sc.inputs["valve_boom"] = m.input_profile("valve_boom")
    ref = ds.load_scenario("toy_lift")
    ref.inputs["valve_boom"] = ds.load_scenario({**_table_scenario()}).inputs["valve_boom"]
    a, b = ds.simulate(sc, backend="casadi"), ds.simulate(ref, backend="casadi")
    np.testing.assert_allclose(a.channel("theta"), b.channel("theta"), atol=1e-7)


def _table_scenario():
    return {"name": "t", "model": "toy", "duration": 4.0,
            "inputs": {"valve_boom": {"kind": "table", "time": [0, 0.5, 0.6, 1.5, 1.6, 4],
                                      "value": [0, 0, 1, 1, 0, 0]}}}


def _write(path, text, dedent=True):
    import textwrap
    path.write_text(textwrap.dedent(text) if dedent else text)
    return path


# -- issue 20: units and meaning of measured data; limits before allocation ----------------------

def _mapping(tmp_path, text):
    return _write(tmp_path / "mapping.toml", text)


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """An MDF4 file of the toy's logger (theta in rad, p_boom_A in Pa, written by `measure`)."""
    folder = tmp_path_factory.mktemp("logged")
    logged = Measurement(None, {"theta": Series(np.array([0.0, 0.1, 0.2]), np.array([0.1, 0.2, 0.3]), "rad"),
                                "p_boom_A": Series(np.array([0.0, 0.1, 0.2]), np.array([2e6, 2.1e6, 2.2e6]), "Pa"),
                                "raw": Series(np.array([0.0, 0.1, 0.2]), np.array([1.0, 2.0, 3.0]), "V")})
    return write_mdf(logged, folder / "log.mf4")


@pytest.mark.parametrize("text, words", [
    ('[channels.theta]\nchannel = "p_boom_A"\nunit = "rad"\n',           # the issue: an angle on a pressure
     ["key 'channels.theta.unit'", "'rad' is a unit of angle", "'p_boom_A' is a pressure [Pa]", "bar"]),
    ('[channels.theta]\nchannel = "p_boom_A"\n',                          # no unit in the mapping: the file's
     ["MDF channel 'theta' (unit in the file)", "'rad' is a unit of angle", "pressure"]),
    ('[channels.theta]\nchannel = "theta"\n[channels.raw]\nchannel = "theta"\nscale = 1.0\n',
     ["key 'channels.raw.channel'", "also the target of 'channels.theta'", "one logged channel"]),
    ('[channels.theta]\nchannel = "theta"\nscale = 0\n', ["key 'channels.theta.scale'", "must not be 0"]),
    ('[channels.p_boom_A]\nchannel = "p_boom_A"\nscale = 1e303\n',
     ["MDF channel 'p_boom_A'", "not finite"]),
    ('[channels.raw]\nchannel = "theta"\n', ["MDF channel 'raw'", "unknown unit 'V'", "needs unit or scale"]),
])
def test_a_mapping_that_makes_nonsense_is_one_line(logged, tmp_path, toy, text, words):
    with pytest.raises(DataError) as info:
        load_measurement(logged, toy, _mapping(tmp_path, text))
    msg = str(info.value)
    assert "\n" not in msg and all(w in msg for w in words), msg


def test_a_logger_unit_converts_by_scale_and_an_explicit_scale_wins(logged, tmp_path, toy):
    m = load_measurement(logged, toy, _mapping(tmp_path, '[channels.raw]\nchannel = "theta"\nunit = "V"\n'
                                                         'scale = 0.01\n'))
    np.testing.assert_allclose(m["theta"].values, [0.01, 0.02, 0.03])
    assert m["theta"].unit == "rad" and m.files() == [logged, tmp_path / "mapping.toml"]


def test_a_channel_listed_in_two_sensors_is_refused(tmp_path, toy):
    """The issue: the angle got the pressure sensor's noise (101,566 rad)."""
    path = _write(tmp_path / "s.toml", '[sensors.angle]\nchannels = ["theta"]\nnoise = 0.001\nrate = 50\n'
                                       '[sensors.pressure]\nchannels = ["p_boom_A", "theta"]\nnoise = 5e4\nrate = 50\n',
                  dedent=False)
    with pytest.raises(SensorError, match=r"key 'sensors.pressure.channels': 'theta' is measured also by sensor "
                                          r"'angle': one sensor per channel"):
        load_sensors(path, toy)


def test_a_sensor_rate_is_limited_by_the_samples_it_makes_before_allocation(toy_run, tmp_path):
    """The issue: rate = 1e12 asked for a 14.6 TiB allocation."""
    sensors = load_sensors(_write(tmp_path / "s.toml", '[sensors.a]\nchannels = ["theta"]\nnoise = 0.001\n'
                                                       'rate = 1e12\n', dedent=False), toy_run.model)
    with pytest.raises(SensorError, match=r"key .sensors.a.rate.: 1e\+12 Hz over 4 s .* \(allowed: at most "
                                          r"10,000,000 per sensor"):
        measure(toy_run, sensors)
    slow = load_sensors(_write(tmp_path / "t.toml", '[sensors.a]\nchannels = ["theta"]\nnoise = 0.001\n'
                                                    'rate = 1e-300\n', dedent=False), toy_run.model)
    assert len(measure(toy_run, slow)["theta"].t) == 1           # the sample at t = 0


def test_noise_that_overflows_is_refused_instead_of_writing_inf(toy_run, tmp_path):
    sensors = load_sensors(_write(tmp_path / "s.toml", '[sensors.a]\nchannels = ["theta"]\nnoise = 1e308\n'
                                                       'rate = 50\n', dedent=False), toy_run.model)
    with pytest.raises(SensorError, match="key 'sensors.a.noise': noise 1e\\+308 .* beyond the range of numbers"):
        measure(toy_run, sensors)


@pytest.mark.parametrize("loader", ["sensors", "mapping", "csv"])
def test_a_latin1_byte_or_a_folder_is_one_line(tmp_path, toy, logged, loader):
    """The issue: UnicodeDecodeError and IsADirectoryError tracebacks (the loaders opened
    their files themselves instead of the shared text reader)."""
    bad = tmp_path / ("bad.csv" if loader == "csv" else "bad.toml")
    bad.write_bytes(b"t,theta\n0,0.1\n# caf\xe9\n" if loader == "csv" else b"# caf\xe9\nseed = 1\n")
    folder = tmp_path / ("folder.csv" if loader == "csv" else "folder.toml")
    folder.mkdir()
    for path, words in ((bad, ["line 3" if loader == "csv" else "line 1", "not UTF-8"]), (folder, ["is a folder"])):
        with pytest.raises(InputError) as info:
            if loader == "sensors":
                load_sensors(path, toy)
            elif loader == "mapping":
                load_measurement(logged, toy, path)
            else:
                load_measurement(path, toy)
        assert str(path) in str(info.value) and all(w in str(info.value) for w in words), str(info.value)


def test_sensors_and_measurements_take_a_model_name_and_refuse_other_types(tmp_path):
    assert load_sensors(None, "toy").sensors[0].channels == ("theta",)
    for call in (lambda: load_sensors(None, 3), lambda: load_sensors(3, "toy"), lambda: load_measurement(3, "toy"),
                 lambda: measure("run", load_sensors(None, "toy")), lambda: measure(None, None)):
        with pytest.raises(InputError):
            call()
