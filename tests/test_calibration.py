"""The issue's done-when case, end to end through the commands: a "real"
tractor with seven parameters off the parameter file, two manoeuvres,
synthetic data from `dualsteer measure` (the bundled logger: RTK GNSS, IMU,
angle potentiometers, pressure transducers), and `dualsteer calibrate` from
the default parameter set recovers every true value inside its 95 % interval
and flags the parameter the channels cannot see.  Plus the fit's refusals."""
import json
import textwrap
import tomllib

import numpy as np
import pytest
from dualsteer.calibration.parameters import directions, with_values
from helpers import coloured_share

import dualsteer as ds
from dualsteer.cli import main

TRUTH = {"bodies.V2.mass": 750.0, "bodies.V1.cm[0]": 0.35, "cylinders.P1.friction": 250.0,
         "cylinders.P3.viscous": 450.0, "pacejka.Fy.a3": 950.0, "circuit.central.relief_pressure": 1.5e7,
         "tyre.relaxation_length_y": 0.5}
TIES = {"cylinders.P1.friction": ["cylinders.P2.friction"], "cylinders.P3.viscous": ["cylinders.P4.viscous"]}
UNSEEN = "bodies.BD.inertia[0]"          # the tie bar's roll inertia: the tie bar does not roll here
BOUNDS = {"bodies.V2.mass": (300, 1500), "bodies.V1.cm[0]": (0.1, 0.6), "cylinders.P1.friction": (10, 2000),
          "cylinders.P3.viscous": (10, 5000), "pacejka.Fy.a3": (300, 3000),
          "circuit.central.relief_pressure": (5e6, 3e7), "tyre.relaxation_length_y": (0.05, 2.0),
          UNSEEN: (0.01, 2.0)}       # [kg m^2] up to the sum of the other two moments (1 + 1)
NOISE = {"V1.x": 0.01, "V1.y": 0.01, "imu.yaw_rate": 0.003, "imu.ax": 0.05, "imu.ay": 0.05, "gamma": 0.002,
         "delta_FL": 0.002, "delta_FR": 0.002, "p_central_A": 6e4, "p_central_B": 6e4, "p_front_A": 6e4,
         "p_front_B": 6e4}

MANOEUVRES = {
    "slalom": """
        [initial]
        speed = 1.5
        [inputs]
        T_FL = 60.0
        T_FR = 60.0
        valve_central = { kind = "sine", amplitude = 1.0, frequency = 0.3 }
        valve_front = { kind = "sine", amplitude = 1.0, frequency = 0.3, phase = 0.5 }
    """,
    "lockturn": """
        [initial]
        speed = 1.0
        [inputs]
        T_FL = 80.0
        T_FR = 80.0
        valve_central = { kind = "table", time = [0.0, 0.3, 0.5, 2.2, 2.4, 4.0], value = [0.0, 0.0, 1.0, 1.0, -1.0, -1.0] }
        valve_front = { kind = "table", time = [0.0, 0.6, 0.8, 2.6, 2.8, 4.0], value = [0.0, 0.0, -1.0, -1.0, 1.0, 1.0] }
    """,  # noqa: E501 (a scenario's TOML, one input a line)
}


def _scenario(folder, name, body):
    path = folder / f"{name}.toml"
    path.write_text(f'name = "{name}"\nmodel = "tractor"\nparams = "{ds.data_path("vega85")}"\n'
                    f"duration = 4.0\noutput_rate = 100.0\n" + textwrap.dedent(body)
                    + "[solver]\nrtol = 1e-4\natol = 0.1\nmax_step = 0.02\n")
    return path


def _calib(folder, tests):
    lines = [f'params = "{ds.data_path("vega85")}"', ""]
    for name in tests:
        lines += ["[[tests]]", f'name = "{name}"', f'scenario = "{name}.toml"']
        lines += [f'measured = "data/{name}/measured.mf4"', f'mapping = "data/{name}/mapping.toml"', ""] \
            if name == "lockturn" else [f'measured = "data/{name}/measured.csv"', ""]
    for key, (lo, hi) in BOUNDS.items():
        lines += [f'[free."{key}"]', f"min = {lo!r}", f"max = {hi!r}"]
        if key in TIES:
            lines.append("tie = [" + ", ".join(f'"{k}"' for k in TIES[key]) + "]")
        lines.append("")
    for ch, noise in NOISE.items():
        lines += [f'[channels."{ch}"]', f"noise = {noise!r}", ""]
    path = folder / "calib.toml"
    path.write_text("\n".join(lines))
    return path


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    folder = tmp_path_factory.mktemp("calibration")
    base = ds.load_parameters("vega85")
    real = with_values(base, directions(base, [[k] + TIES.get(k, []) for k in TRUTH]), list(TRUTH.values()))
    for name, body in MANOEUVRES.items():
        run = ds.simulate(_scenario(folder, name, body), params=real, backend="casadi")
        assert run.complete
        run.write(folder / "runs" / name, plots=False)
        assert main(["measure", str(folder / "runs" / name), "--out", str(folder / "data" / name)]) == 0
    return folder


@pytest.mark.slow
def test_the_fit_recovers_seven_parameters_and_flags_the_unseen_one(measured, capsys):
    calib = _calib(measured, list(MANOEUVRES))
    out = measured / "fit"
    assert main(["calibrate", str(calib), "--out", str(out), "--quiet"]) == 0
    summary = capsys.readouterr().out
    fit = json.loads((out / "fit.json").read_text())
    assert UNSEEN in fit["unidentifiable"] and UNSEEN in summary
    assert set(fit["parameters"]) == set(TRUTH)
    assert fit["ties"] == TIES
    keys = fit["covariance"]["keys"]
    sd = np.sqrt(np.diag(np.array(fit["covariance"]["matrix"])))
    fitted = tomllib.loads((out / "fitted.toml").read_text())
    assert fitted["extends"].endswith("vega85.toml")
    report = (out / "report.md").read_text()
    for key, true in TRUTH.items():
        estimate = fit["parameters"][key]
        # the 95 % interval written in fitted.toml's comment and report.md (log scale for positive values)
        row = next(line for line in report.splitlines() if line.startswith(f"| {key}"))
        low, high = (float(v) for v in row.split("|")[4].split(".."))
        assert low <= true <= high, (key, low, true, high)
        # the estimate's error is normal with the covariance's sd (linearised, the noise as stated): each of
        # the seven |z| < 3 with 99.73 %, all seven with 98 %, for one draw of the noise (fixed: test data)
        assert abs(estimate - true) < 3 * sd[keys.index(key)], (key, (estimate - true) / sd[keys.index(key)])
    assert "not identifiable" in report and UNSEEN in report
    # how the fit ran (a switch to per-point sensitivities, a noise floor) is told with its iterations
    for line in report.splitlines():
        if "linearised at every Newton" in line or "noise floor" in line:
            assert report.index(line) > report.index("## Iterations"), line
    for figure in ("fit_1_slalom.png", "fit_2_lockturn.png", "correlation.png"):
        assert coloured_share(out / figure) > 0.002, figure      # shows coloured data, not only axes and text
    print(f"fit: {fit['iterations']} iterations; {summary.strip()}")


def test_a_fit_that_cannot_converge_writes_nothing(measured, capsys):
    calib = _calib(measured, ["slalom"])
    text = calib.read_text().replace("[fit]", "")
    calib.write_text(text + "\n[fit]\nmax_iterations = 1\n")
    out = measured / "no-fit"
    assert main(["calibrate", str(calib), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("dualsteer: error: calibration did not converge") and "nothing written" in err[-1]
    assert not out.exists()


def test_calibrate_refuses_a_folder_of_other_files_before_fitting(measured, capsys, monkeypatch):
    import dualsteer.calibration.fit as F
    monkeypatch.setattr(F, "calibrate", lambda *a, **k: pytest.fail("fitted before checking --out"))
    user = measured / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("my notes\n")
    assert main(["calibrate", str(_calib(measured, ["slalom"])), "--out", str(user), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a dualsteer run folder" in err[0] and "--force" in err[0]
    assert sorted(p.name for p in user.iterdir()) == ["notes.txt"]


def test_bad_calibration_files_are_one_line_errors(measured, capsys):
    good = _calib(measured, ["slalom"]).read_text()
    cases = {
        "unknown key": (good.replace('[free."bodies.V2.mass"]', '[free."bodies.V2.mas"]'), "bodies.V2.mas"),
        "bounds": (good.replace("min = 300", "min = 800"), "outside"),
        "channel": (good.replace('[channels."gamma"]', '[channels."gama"]'), "gama"),
        "noise": (good.replace("noise = 0.002", "noise = -1", 1), "must be > 0"),
    }
    for name, (text, expected) in cases.items():
        path = measured / "bad.toml"
        path.write_text(text)
        assert main(["calibrate", str(path), "--quiet"]) == 2, name
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("dualsteer: error:") and expected in err[0], (name, err)


def test_a_sensor_offset_is_estimated_with_the_parameters(tmp_path):
    """Toy arm: the angle potentiometer reads 0.02 rad high; with offset = true the
    fit finds the offset and the arm's mass, both inside their intervals."""
    from dualsteer.calibration.sensors import load_sensors, measure

    scenario = tmp_path / "swing.toml"
    scenario.write_text(f'name = "swing"\nmodel = "toy"\nparams = "{ds.data_path("toy")}"\nduration = 2.0\n'
                        'output_rate = 50.0\n[inputs]\nvalve_boom = { kind = "sine", amplitude = 0.6, '
                        'frequency = 0.5, offset = 0.1 }\n')
    toy = ds.load_parameters("toy")
    real = with_values(toy, directions(toy, ["bodies.V2.mass"]), [110.0])
    run = ds.simulate(scenario, params=real, backend="casadi")
    sensors = tmp_path / "sensors.toml"
    sensors.write_text('seed = 5\n[sensors.angle]\nchannels = ["theta"]\nnoise = 0.001\nbias = 0.02\nrate = 50.0\n'
                       '[sensors.pressure]\nchannels = ["p_boom_A"]\nnoise = 5e4\nrate = 50.0\n')
    measure(run, load_sensors(sensors, run.model)).write_csv(tmp_path / "m.csv")
    calib = {"params": str(ds.data_path("toy")),
             "tests": [{"name": "swing", "scenario": str(scenario), "measured": str(tmp_path / "m.csv")}],
             "free": {"bodies.V2.mass": {"min": 50.0, "max": 300.0}},
             "channels": {"theta": {"noise": 0.001, "offset": True}, "p_boom_A": {"noise": 5e4}}}
    fit = ds.calibrate(ds.load_calibration(calib, base=tmp_path), progress=False)
    lo, hi = fit.intervals()[0]
    assert lo <= 110.0 <= hi
    value, sd = fit.offsets[("swing", "theta")]
    assert abs(value - 0.02) < 3 * sd and sd < 0.001


# -- issue 20: a converged fit that the noise cannot explain is no success ----------------------

def test_the_lack_of_fit_threshold_is_the_chi_square_quantile():
    """Against the Wilson-Hilferty quantile of chi-square (independent of scipy):
    k (1 - 2/(9k) + z sqrt(2/(9k)))^3 with z = 4.7534 for a tail of 1e-6."""
    from dualsteer.calibration.fit import LACK_OF_FIT_LEVEL, lack_of_fit
    assert LACK_OF_FIT_LEVEL == 1e-6
    for k in (50, 200, 5000):
        q = k * (1 - 2 / (9 * k) + 4.7534 * (2 / (9 * k)) ** 0.5) ** 3
        assert lack_of_fit(0.5 * q * 0.99, k + 1, 1) is None
        assert "far above" in lack_of_fit(0.5 * q * 1.01, k + 1, 1)
    assert lack_of_fit(1e9, 3, 3) is None            # no degrees of freedom: nothing to test


def _misfit_calibration(folder, accept):
    """The toy's MDF data read through a mapping that scales the pressure by 1.05:
    the fit converges, to a cost ten times what the noise explains."""
    (folder / "map.toml").write_text('[channels.theta]\nchannel = "theta"\n[channels.p_boom_A]\n'
                                     'channel = "p_boom_A"\nunit = "Pa"\nscale = 1.05\n')
    text = (folder / "calib.toml").read_text().replace('measured = "data/measured.csv"',
                                                      'measured = "data/measured.mf4"\nmapping = "map.toml"')
    path = folder / "misfit.toml"
    path.write_text(text + ("\n[fit]\naccept_lack_of_fit = true\n" if accept else ""))
    return path


def test_a_fit_far_above_the_noise_fails_with_one_line_and_writes_nothing(toy_calibration, copy_of, capsys):
    folder = copy_of(toy_calibration)
    out = folder / "fit"
    assert main(["calibrate", str(_misfit_calibration(folder, False)), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "converged but does not explain the data" in err[0] and "accept_lack_of_fit" in err[0]
    assert "chi-square" in err[0] and err[0].endswith("nothing written") and not out.exists()


def test_a_lack_of_fit_can_be_accepted_and_is_reported(toy_calibration, copy_of, capsys):
    folder = copy_of(toy_calibration)
    out = folder / "fit"
    assert main(["calibrate", str(_misfit_calibration(folder, True)), "--out", str(out), "--quiet"]) == 0
    report = (out / "report.md").read_text()
    assert "kept although the final cost" in report and "accept_lack_of_fit = true" in report


def test_the_toy_fit_explains_its_synthetic_data(toy_calibration, copy_of):
    fit = ds.calibrate(toy_calibration / "calib.toml", progress=False)
    lo, hi = fit.intervals()[0]
    assert lo <= 100.0 <= hi and fit.cost < fit.samples          # about samples / 2 expected
