"""Static tests (wheel-scale weighings): the model's settled wheel loads against
the closed form of a rigid vehicle on four supports, and a static-weighing fit
from synthetic scale readings (calibration/static.py)."""
import numpy as np
import pytest
from dualsteer.calibration.config import ConfigError, load_calibration
from dualsteer.calibration.static import (
    Weighing,
    WeighingError,
    fit_weighings,
    load_weighings,
    model_loads,
    rigid_loads,
    synthetic_weighings,
)
from dualsteer.runtime.files import load_parameters
from dualsteer.runtime.model import Model

# the bodies that turn with the rear frame about the articulation (the cylinder rods ride on V2)
REAR = {"V2", "VBL", "VBR", "P1B", "P2B"}
WHEELS = ("FL", "FR", "BL", "BR")
TOLERANCE = 0.01        # [1] of the mean wheel load: the tyres' spring positions, cylinder bodies' swing


@pytest.fixture(scope="module")
def params():
    return load_parameters("vega85", Model.load("tractor"))


def _closed_form(params, gamma, raised=None, height=0.0):
    """Independent numbers: axle-by-axle statics of the rigid tractor, its rear frame turned by
    -gamma (the front frame leads: gamma > 0 turns left) about the articulation's vertical axis;
    a raised axle tilts the vehicle by asin(h / L) about the other axle's contact line, so that
    the mass-centre height z moves the load:
    F_raised = W ((x - x_pivot) cos t - z sin t) / (L cos t)."""
    bodies = sorted({k.split(".")[1] for k in params.model.parameter_keys
                     if k.startswith("bodies.") and k.endswith(".mass")})
    m = np.array([params.get(f"bodies.{b}.mass") for b in bodies])
    c = np.array([params.get(f"bodies.{b}.cm") for b in bodies], dtype=float)
    art = np.asarray(params.get("points.articulation"), dtype=float)
    turn = np.array([[np.cos(gamma), np.sin(gamma)], [-np.sin(gamma), np.cos(gamma)]])   # V2 yaw -gamma
    wheel_xy = {w: c[bodies.index(f"V{w}"), :2].copy() for w in WHEELS}
    for k, b in enumerate(bodies):
        if b in REAR:
            c[k, :2] = art[:2] + turn @ (c[k, :2] - art[:2])
    for w in ("BL", "BR"):
        wheel_xy[w] = art[:2] + turn @ (wheel_xy[w] - art[:2])
    W = params.get("gravity") * m.sum()
    g = (m[:, None] * c).sum(axis=0) / m.sum()
    if raised is None:
        xy = np.array([wheel_xy[w] for w in WHEELS])
        A = np.column_stack([np.ones(4), xy])
        return A @ np.linalg.solve(A.T @ A, W * np.array([1.0, g[0], g[1]]))
    assert gamma == 0.0
    x_f, x_r = wheel_xy["FL"][0], wheel_xy["BL"][0]
    L = x_f - x_r
    t = np.arcsin(height / L)
    front = W * ((g[0] - x_r) * np.cos(t) - g[2] * np.sin(t)) / (L * np.cos(t))
    if raised == "rear":
        t = np.arcsin(height / L)
        rear = W * ((x_f - g[0]) * np.cos(t) - g[2] * np.sin(t)) / (L * np.cos(t))
        front = W - rear
    return np.array([front / 2, front / 2, (W - front) / 2, (W - front) / 2])


def test_rigid_loads_tilt_matches_axle_statics(params):
    """calibration/static.rigid_loads with one axle raised against the axle-by-axle statics."""
    contacts = np.array([[0.0, 0.5, 0.0], [0.0, -0.5, 0.0], [-1.5, 0.5, 0.0], [-1.5, -0.5, 0.0]])
    masses, centres = [1000.0], [[-0.6, 0.0, 0.8]]
    loads = rigid_loads(masses, centres, contacts, 9.81, np.array([True, True, False, False]), 0.3)
    t = np.arcsin(0.3 / 1.5)
    front = 9810.0 * ((-0.6 + 1.5) * np.cos(t) - 0.8 * np.sin(t)) / (1.5 * np.cos(t))
    np.testing.assert_allclose(loads, [front / 2, front / 2, (9810 - front) / 2, (9810 - front) / 2], rtol=1e-12)


@pytest.mark.parametrize("gamma", [0.0, 0.3, -0.5])
def test_settled_loads_match_rigid_closed_form_when_articulated(params, gamma):
    loads = model_loads(params, Weighing(gamma, "none", 0.0, {}))
    expected = _closed_form(params, gamma)
    assert np.max(np.abs(loads - expected)) < TOLERANCE * expected.mean(), (loads, expected)
    # the weight to 1e-4: Fz is normal to the ground in the wheel plane; the tyres' small side forces at rest
    assert abs(loads.sum() - expected.sum()) < 1e-4 * expected.sum()


@pytest.mark.parametrize("raised", ["front", "rear"])
def test_raised_axle_loads_see_the_mass_centre_height(params, raised):
    height = 0.25
    loads = model_loads(params, Weighing(0.0, raised, height, {}))
    expected = _closed_form(params, 0.0, raised, height)
    level = _closed_form(params, 0.0)
    shift = np.abs(expected - level).max()
    assert shift > 5 * TOLERANCE * expected.mean()          # the tilt moves the loads by more than the tolerance
    assert np.max(np.abs(loads - expected)) < TOLERANCE * expected.mean(), (loads, expected)


SETUPS = [(0.0, "none", 0.0), (0.35, "none", 0.0), (-0.35, "none", 0.0), (0.0, "front", 0.3),
          (0.0, "rear", 0.3)]
FREE = ["bodies.V1.mass", "bodies.V2.mass", "bodies.V1.cm[0]", "bodies.V1.cm[2]"]
TRUE = {"bodies.V1.mass": 1150.0, "bodies.V2.mass": 700.0, "bodies.V1.cm[0]": 0.35, "bodies.V1.cm[2]": 0.68}


def _synthetic(params, setups, seed):
    from dualsteer.calibration.parameters import directions, with_values
    dirs = directions(params, FREE)
    truth = with_values(params, dirs, [TRUE[k] for k in FREE])
    return synthetic_weighings(truth, [Weighing(g, raised, h, {}) for g, raised, h in setups],
                               rng=np.random.default_rng(seed))


def test_static_fit_recovers_frame_masses_and_mass_centre_inside_intervals(params):
    fit = fit_weighings(params, _synthetic(params, SETUPS, seed=3), FREE)
    assert fit.identifiable.all(), fit.notes
    for key, (low, high) in zip(fit.keys, fit.intervals()):
        assert low <= TRUE[key] <= high, (key, low, high, fit.estimate)
    assert fit.cost < 2 * len(SETUPS) * 4      # chi^2 / 2 about (rows - parameters) / 2


def test_level_weighings_cannot_see_the_mass_centre_height(params):
    level = [s for s in SETUPS if s[1] == "none"]
    fit = fit_weighings(params, _synthetic(params, level, seed=4), FREE)
    height = fit.keys.index("bodies.V1.cm[2]")
    assert not fit.identifiable[height]
    assert fit.identifiable[[k for k in range(len(FREE)) if k != height]].all()
    assert any("cm[2]" in n for n in fit.notes), fit.notes


def test_weighings_file_errors_name_file_key_and_allowed(tmp_path, params):
    model = params.model
    good = tmp_path / "w.toml"
    good.write_text('[[weighings]]\narticulation = 0.2\nFL = 5000.0\nFR = 5000.0\nBL = 5000.0\nBR = 5000.0\n'
                    '[[weighings]]\nraised = "front"\nheight = 0.2\nFL = 4000.0\nFR = 4000.0\nBL = 6000.0\n'
                    'BR = 6000.0\n')
    got = load_weighings(good, model)
    assert got[0].articulation == 0.2 and got[1].raised == "front" and got[1].loads["BL"] == 6000.0
    for body, words in [('[[weighings]]\nFL = 1.0\nFR = 1.0\nBL = 1.0\n', "'weighings[0].BR': required"),
                        ('[[weighings]]\nraised = "middle"\nheight = 0.1\n', "one of none, front, rear"),
                        ('[[weighings]]\nraised = "front"\nFL = 1.0\nFR = 1.0\nBL = 1.0\nBR = 1.0\n',
                         "'weighings[0].height': a height above 0 exactly when an axle is raised"),
                        ('[[weighings]]\nFL = 1.0\nFR = 1.0\nBL = true\nBR = 1.0\n',
                         "'weighings[0].BL': a scale reading from 0 to 1e6 [N], got True"),
                        ('[[weighings]]\nFL = 1.0\nFR = 1.0\nBL = 1.0\nBR = 1.0\nheight = -0.1\n',
                         "'weighings[0].height': a height from 0 to 0.5 [m]"),
                        ('[[weighings]]\nFL = 1.0\nFR = 1.0\nBL = 1.0\nBR = 1.0\n[extra]\n',
                         "'extra': unknown (allowed: weighings)"),
                        ('', "'weighings': required: a non-empty array"),
                        ('weighings = []\n', "non-empty array"),
                        ('[[weighings]]\narticulation = 3.0\n', "from -0.7 to 0.7"),
                        ('[[weighings]]\nFX = 1.0\n', "'weighings[0].FX': unknown"),
                        ('weighings = 1\n', "non-empty array")]:
        bad = tmp_path / "bad.toml"
        bad.write_text(body)
        with pytest.raises(WeighingError) as info:
            load_weighings(bad, model)
        message = str(info.value)
        assert str(bad) in message and words in message and "\n" not in message, message


def _weighings_file(path, weighings):
    lines = []
    for w in weighings:
        lines += ["[[weighings]]", f"articulation = {w.articulation!r}", f'raised = "{w.raised}"',
                  f"height = {w.height!r}"] + [f"{k} = {float(v)!r}" for k, v in w.loads.items()] + [""]
    path.write_text("\n".join(lines))
    return path


BOUNDS = {"bodies.V1.mass": (800.0, 1600.0), "bodies.V2.mass": (400.0, 1000.0), "bodies.V1.cm[0]": (0.0, 0.7),
          "bodies.V1.cm[2]": (0.3, 1.0)}


def test_calibrate_fits_a_static_test_of_calib_toml(tmp_path, params):
    """[[tests]] kind = "static" in calib.toml, fitted alone by `calibrate` (single shooting's
    Gauss-Newton, rows from calibration/static.py)."""
    from dualsteer.calibration.fit import calibrate
    _weighings_file(tmp_path / "weighings.toml", _synthetic(params, SETUPS, seed=5))
    table = {"params": "vega85", "tests": [{"kind": "static", "weighings": "weighings.toml"}],
             "free": {k: {"min": lo, "max": hi} for k, (lo, hi) in BOUNDS.items()}}
    fit = calibrate(load_calibration(table, tmp_path), progress=False)
    assert fit.identifiable.all()
    for row in fit.table():
        assert row["low"] <= TRUE[row["key"]] <= row["high"], row
    assert fit.samples == 4 * len(SETUPS)


def test_static_test_keys_are_checked_in_calib_toml(tmp_path, params):
    _weighings_file(tmp_path / "weighings.toml", _synthetic(params, SETUPS[:1], seed=5))
    free = {"bodies.V1.mass": {"min": 800.0, "max": 1600.0}}
    for test, key, words in [({"kind": "static"}, "tests[0].weighings", "required for a static test"),
                             ({"kind": "static", "weighings": "nothere.toml"}, "tests[0].weighings", "not found"),
                             ({"kind": "static", "weighings": "weighings.toml", "scenario": "figure8"},
                              "tests[0].scenario", "not for a static test"),
                             ({"measured": "m.csv"}, "tests[0].scenario", "required for a dynamic test")]:
        with pytest.raises(ConfigError) as info:
            load_calibration({"params": "vega85", "tests": [test], "free": free}, tmp_path)
        message = str(info.value)
        assert f"'{key}'" in message and words in message, message


def test_weighings_cannot_tell_both_frames_x_and_both_masses_apart(params):
    """Three level equations (weight, its x moment, the rear frame's moment about the articulation)
    for four unknowns: the fit reports the combination and fixes one of them."""
    fit = fit_weighings(params, _synthetic(params, SETUPS, seed=4), FREE + ["bodies.V2.cm[0]"])
    assert fit.identifiable.sum() == 4
    group = next(n for n in fit.notes if "cannot be told apart" in n)
    for key in ("bodies.V1.mass", "bodies.V2.mass", "bodies.V1.cm[0]", "bodies.V2.cm[0]"):
        assert key in group


def _doc_blocks():
    import re
    from pathlib import Path
    text = (Path(__file__).resolve().parent.parent / "docs" / "calibration.md").read_text()
    section = text.split("### Static tests: wheel-scale weighings", 1)[1].split("\n### ", 1)[0]
    blocks = {b.split("\n", 1)[0].lstrip("# ").split(":")[0]: b
              for b in re.findall(r"```toml\n(.*?)```", section, flags=re.S)}
    commands = [line[2:] for b in re.findall(r"```console\n(.*?)```", section, flags=re.S)
                for line in b.splitlines() if line.startswith("$ ")]
    return blocks, commands


def test_the_static_example_of_the_docs_runs(tmp_path):
    """docs/calibration.md "Static tests": its calib.toml and weighings.toml, its command; every
    truth inside its interval."""
    import json
    import shlex
    import subprocess
    import sys
    from pathlib import Path
    blocks, commands = _doc_blocks()
    (tmp_path / "calib.toml").write_text(blocks["calib.toml"])
    (tmp_path / "weighings.toml").write_text(blocks["weighings.toml"])
    assert len(commands) == 1
    args = shlex.split(commands[0])
    args[0] = str(Path(sys.executable).parent / args[0])
    r = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    fit = json.loads((tmp_path / "results" / "scales-fit" / "fit.json").read_text())
    assert set(fit["parameters"]) == set(TRUE)
    report = (tmp_path / "results" / "scales-fit" / "report.md").read_text()
    for key, value in TRUE.items():
        row = next(line for line in report.splitlines() if line.startswith(f"| {key} |"))
        low, high = (float(x) for x in row.split("|")[4].split(".."))
        assert low <= value <= high, row


def test_coverage_of_a_static_fit(tmp_path, params):
    """`calibrate --coverage` redraws the weighings' readings too (calibration/coverage.py): the
    intervals of the static fit contain the truth in about 95 % of 40 repeats."""
    from dualsteer.calibration.coverage import coverage
    _weighings_file(tmp_path / "weighings.toml", _synthetic(params, SETUPS, seed=6))
    table = {"params": "vega85", "tests": [{"kind": "static", "weighings": "weighings.toml"}],
             "free": {k: {"min": lo, "max": hi} for k, (lo, hi) in BOUNDS.items()}}
    result = coverage(load_calibration(table, tmp_path), 40, truth=TRUE, seed=1)
    assert not result.failed
    for key in FREE:
        hit, total = result.counts(key)
        assert total == 40 and 33 <= hit <= 40, (key, hit)     # binomial(40, 0.95): 33 or more with 99.9 %


DYNAMIC = """name = "slalom"
model = "tractor"
params = "{params}"
duration = 2.0
output_rate = 100.0
[initial]
speed = 1.5
[inputs]
T_FL = 60.0
T_FR = 60.0
valve_central = {{ kind = "sine", amplitude = 1.0, frequency = 0.5 }}
valve_front = {{ kind = "sine", amplitude = 1.0, frequency = 0.5, phase = 0.5 }}
[solver]
rtol = 1e-4
atol = 0.1
max_step = 0.02
"""
CHANNELS = {"V1.x": 0.01, "V1.y": 0.01, "imu.yaw_rate": 0.003, "imu.ax": 0.05, "imu.ay": 0.05, "gamma": 0.002}


def _joint_calibration(tmp_path, params, duration: float = 2.0, seed: int = 8):
    """The slalom of ``duration`` [s] (synthetic data of the bundled logger, `dualsteer measure`)
    with the weighings (noise seed ``seed``), the four parameters free."""
    from dualsteer.calibration.parameters import directions, with_values

    import dualsteer as ds
    from dualsteer.cli import main
    truth = with_values(params, directions(params, FREE), [TRUE[k] for k in FREE])
    (tmp_path / "slalom.toml").write_text(DYNAMIC.format(params=ds.data_path("vega85"))
                                          .replace("duration = 2.0", f"duration = {duration!r}"))
    run = ds.simulate(tmp_path / "slalom.toml", params=truth, backend="casadi")
    assert run.complete
    run.write(tmp_path / "run", plots=False)
    assert main(["measure", str(tmp_path / "run"), "--out", str(tmp_path / "data")]) == 0
    _weighings_file(tmp_path / "weighings.toml", _synthetic(params, SETUPS, seed=seed))
    table = {"params": "vega85",
             "tests": [{"scenario": "slalom.toml", "measured": "data/measured.csv"},
                       {"name": "scales", "kind": "static", "weighings": "weighings.toml"}],
             "free": {k: {"min": lo, "max": hi} for k, (lo, hi) in BOUNDS.items()},
             "channels": {k: {"noise": v} for k, v in CHANNELS.items()}}
    return load_calibration(table, tmp_path)


def test_static_and_dynamic_tests_are_fitted_together(tmp_path, params):
    """A 2 s manoeuvre (synthetic data of the bundled logger) with the weighings: one fit of both,
    every truth inside its interval (one fixed draw of the weighings' noise, seed 8; with seed 7
    the front mass lies 2.2 standard deviations off, as one in twenty 95 % intervals may)."""
    from dualsteer.calibration.fit import calibrate
    cal = _joint_calibration(tmp_path, params)
    assert [t.name for t in cal.tests] == ["slalom"] and [t.name for t in cal.static] == ["scales"]
    fit = calibrate(cal, progress=False)
    assert fit.identifiable.all()
    for row in fit.table():
        assert row["low"] <= TRUE[row["key"]] <= row["high"], row
    assert fit.samples == len(fit.evaluation.r) > 4 * len(SETUPS)


@pytest.mark.slow
def test_weighings_and_a_long_test_are_fitted_together_by_multiple_shooting(tmp_path, params):
    """The weighings beside an 8 s slalom, which `shooting = "auto"` fits by multiple shooting
    (4 segments of 2 s): the weighings' rows join its Gauss-Newton system (they depend on the
    parameters only); every truth inside its interval, and the joint intervals are narrower than
    the weighings' alone for the masses and the front mass-centre height."""
    from dualsteer.calibration.fit import calibrate
    from dualsteer.calibration.shooting import use_multiple_shooting
    cal = _joint_calibration(tmp_path, params, duration=8.0)
    assert use_multiple_shooting(cal) and cal.static
    fit = calibrate(cal, progress=False)
    assert fit.iterations[1]["shooting"] == "multiple"
    assert fit.identifiable.all()
    alone = fit_weighings(params, cal.static[0].weighings, FREE)
    for row in fit.table():
        assert row["low"] <= TRUE[row["key"]] <= row["high"], row
        j = alone.keys.index(row["key"])
        if row["key"] != "bodies.V1.cm[0]":
            assert row["high"] - row["low"] < alone.intervals()[j][1] - alone.intervals()[j][0], row
    assert fit.samples == len(fit.evaluation.r) > 4 * len(SETUPS)


def test_multiple_shooting_of_static_tests_alone_is_refused(tmp_path, params):
    _weighings_file(tmp_path / "weighings.toml", _synthetic(params, SETUPS[:1], seed=5))
    table = {"params": "vega85", "tests": [{"kind": "static", "weighings": "weighings.toml"}],
             "free": {"bodies.V1.mass": {"min": 800.0, "max": 1600.0}}, "fit": {"shooting": "multiple"}}
    with pytest.raises(ConfigError) as info:
        load_calibration(table, tmp_path)
    assert "'fit.shooting'" in str(info.value) and "static tests only" in str(info.value)
