"""Quasi-static tip-over (studies/tipover.py, ``dualsteer tipover``): the slope at
which the uphill wheels unload against the closed form of a rigid body on four
supports, and the command's bad input."""
import json
import math
import subprocess
import sys

import four_springs
import numpy as np
import pytest

import dualsteer as ds


def rigid_tip_slope(params, gamma):
    """Closed form [deg]: a rigid tractor (articulation locked at ``gamma``, V2
    turned about the articulation pin by -gamma about z of V1) on four point
    supports at its wheels' contact points, on a plane rising to the left of V1.
    With the uphill wheels unloaded it stands on the downhill contact line
    (direction e in the plane); the weight's moment about that line vanishes at
    tan(theta) = d / (h e_x), d the in-plane distance of the mass centre from the
    line and h its height above the plane (design configuration, tyres undeflected)."""
    place = four_springs.placer(params, gamma)
    _, centre = four_springs.mass_centre(params, gamma)
    a, b = place("VFR"), place("VBR")
    e = (b - a)[:2] / np.linalg.norm((b - a)[:2])
    r = centre - a
    d = abs(e[0] * r[1] - e[1] * r[0])
    return math.degrees(math.atan2(d, abs(e[0]) * centre[2]))


@pytest.mark.slow
def test_tip_slope_matches_the_rigid_body_closed_form():
    """Tyres 100 times stiffer (radially and laterally: relaxation lengths / 100)
    make the supports rigid: the computed tip-over slope at gamma 0 and +-30 deg
    lies within 0.1 deg of the closed form (the issue asks for 0.5 deg).  The
    light rear uphill wheel lifts first, well before."""
    stiff = ds.load_parameters("vega85").replace(
        {"tyre.vertical_stiffness": 3e7, "tyre.relaxation_length_x": 0.004,
         "tyre.relaxation_length_y": 0.004, "tyre.contact_width": 1e-5})
    gammas = [0.0, math.radians(30.0), math.radians(-30.0)]
    result = ds.tipover(stiff, gammas)
    for point, gamma in zip(result.points, gammas):
        closed = rigid_tip_slope(stiff, gamma)
        assert point.tip is not None
        assert abs(math.degrees(point.tip) - closed) < 0.1, (math.degrees(gamma), math.degrees(point.tip), closed)
        assert point.first_wheel == "BL" and point.first_lift < point.tip - math.radians(10.0)
    # articulating towards the downhill side (gamma < 0 swings the rear's right wheel out
    # and its left wheel in) narrows the support on the right less than gamma > 0 does
    tips = [p.tip for p in result.points]
    assert tips[1] > tips[0] > tips[2]


STIFF_ALONE = {"tyre.vertical_stiffness": 3e7}     # issue 24: the contact smoothing left at its default


@pytest.mark.slow
def test_stiff_tyres_alone_give_every_cell_and_the_four_spring_slopes():
    """Only the radial stiffness raised to 3e7 N/m (contact smoothing as bundled):
    the first uphill wheel (BL) lifts within 0.1 deg of the four-spring closed form
    at gamma -30, 0 and 30 deg (before issue 24's fix 42.6 deg instead of 27 at
    gamma 0: the onset smoothing was wider than the static deflection), and the
    uphill wheels unload within 0.2 deg of the rigid closed form, at gamma -30 too
    (where the cell was empty)."""
    stiff = ds.load_parameters("vega85").replace(STIFF_ALONE)
    gammas = [math.radians(-30.0), 0.0, math.radians(30.0)]
    result = ds.tipover(stiff, gammas)
    assert result.complete
    for point, gamma in zip(result.points, gammas):
        assert point.first_wheel == "BL" and point.reasons.keys() <= {"slides"}, point
        assert abs(math.degrees(point.first_lift) - four_springs.lift_slope(stiff, gamma, "BL")) < 0.1, point
        assert abs(math.degrees(point.tip) - rigid_tip_slope(stiff, gamma)) < 0.2, point


@pytest.mark.slow
def test_a_value_that_could_not_be_computed_says_why(tmp_path):
    """With the actual grip (1) the tyres cannot hold the tractor up to where the
    uphill wheels unload: the static continuation stops, and the cell says where
    and why (table footnote, summary.json's reason, complete false) instead of
    staying empty; the command exits 1 and keeps the table."""
    stiff = ds.load_parameters("vega85").replace(STIFF_ALONE)
    result = ds.tipover(stiff, [0.0], grip=1.0)
    point, = result.points
    assert point.first_lift is not None and point.tip is None and not result.complete
    assert "continuation stopped" in point.reasons["tip"] and "deg" in point.reasons["tip"]
    assert point.reasons["tip"] in result.text() and "--*" in result.text()
    assert point.row()["tip_reason"] == point.reasons["tip"]
    params = tmp_path / "stiff.toml"
    params.write_text('extends = "vega85.toml"\n[tyre]\nvertical_stiffness = 3.0e7\n')
    out = tmp_path / "tip"
    r = dualsteer("tipover", str(params), "--gamma", "0", "--grip", "1", "--out", str(out))
    assert r.returncode == 1 and "continuation stopped" in r.stdout, (r.stdout, r.stderr)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["points"][0]["tip_reason"]


def dualsteer(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dualsteer", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.slow
def test_tipover_command_writes_the_table(tmp_path):
    """``dualsteer tipover --gamma 0``: the table, CSV, summary.json and plot; with the
    default (compliant) tyres the tip slope lies within 0.5 deg of the rigid closed form."""
    out = tmp_path / "tip"
    r = dualsteer("tipover", "--gamma", "0", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "uphill wheels unloaded" in r.stdout
    for name in ("tipover.csv", "summary.json", "tipover.png"):
        assert (out / name).exists(), name
    point, = json.loads((out / "summary.json").read_text())["points"]
    assert abs(point["tip_deg"] - rigid_tip_slope(ds.load_parameters("vega85"), 0.0)) < 0.5
    # an earlier tip-over folder is replaced as a whole
    assert dualsteer("tipover", "--gamma", "0", "--out", str(out)).returncode == 0


@pytest.mark.parametrize("args, words", [
    (["--gamma", "40"], ["--gamma", "34 deg", "40 deg"]),
    (["--gamma", "ten"], ["--gamma", "START:STOP:STEP", "'ten'"]),
    (["--gamma", "0:30:-5"], ["--gamma", "STEP > 0"]),
    (["--grip", "0.5"], ["grip", ">= 1", "0.5"]),
    (["no_such_params.toml"], ["no_such_params.toml"]),
    (["params/toy.toml"], ["toy.toml", "tractor parameter set"]),
    (["--gamma", "0:1:1e-320"], ["--gamma", "too many values"]),
    (["--gamma=-inf:0:1"], ["--gamma", "finite"]),
    (["--grip", "nan"], ["--grip", ">= 1", "nan"]),
])
def test_tipover_bad_input_gets_one_line(tmp_path, root, args, words):
    out = tmp_path / "tip"
    r = dualsteer("tipover", *args, "--out", str(out), cwd=root)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dualsteer: error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not out.exists()


def test_tipover_refuses_a_folder_of_other_files_before_working(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep")
    r = dualsteer("tipover", "--gamma", "0", "--out", str(out))
    assert r.returncode == 2 and "not empty and not a dualsteer run folder" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and r.stdout == ""
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_no_margin_where_the_wheels_carry_no_static_load():
    """Without gravity (the free-flight checks of validation/) there is no static
    load to normalise by: no margin, rather than NaN in summary.json."""
    from dualsteer.runtime.tipping import margin
    params = ds.load_parameters("vega85")
    model = params.model
    outputs = np.zeros((3, len(model.output_names)))
    assert margin(model, params.replace({"gravity": 0.0}), np.arange(3.0), outputs) is None
    assert margin(model, params, np.arange(3.0), outputs)["smallest_normalised_wheel_load"] == 0.0


def test_bad_arguments_of_ds_tipover_are_input_errors():
    for kwargs in ({"params": 5}, {"gammas": "0"}, {"gammas": [0.7]}, {"gammas": []}, {"gammas": [float("nan")]},
                   {"grip": 0.5}, {"grip": "4"}, {"preload": -1.0}, {"backend": "fortran"}):
        with pytest.raises(ds.InputError) as err:
            ds.tipover(**{"params": "vega85", "gammas": [0.0], **kwargs})
        assert "\n" not in str(err.value), (kwargs, str(err.value))
