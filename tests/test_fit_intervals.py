"""Intervals that mean what they say (calibration/fit.py): a parameter kept
fixed far from its truth carries its uncertainty (its bounds) into the others'
intervals (consider covariance), and a fit with an estimate on a bound is not
reported as a result unless kept."""
import dataclasses

import pytest
from dualsteer.calibration.config import load_calibration
from dualsteer.calibration.fit import LackOfFit, NotTrusted, calibrate

from dualsteer.cli import main

TRUE_MASS = 100.0      # [kg] the toy's arm (its data are made with params/toy.toml)


def _weak_friction(folder, start: float):
    """The toy calibration with the cylinder's Coulomb friction (truth 50 N) free in [1, 2000] and
    starting at ``start``: the data hardly see it (at 5 N its expected 95 % half-width is far
    above max_relative = 50 %; at 200 N it would be 14 %)."""
    (folder / "start.toml").write_text(f'extends = "toy"\ndescription = "toy, friction off"\n'
                                       f"[cylinders.P1]\nfriction = {start!r}\n")
    text = (folder / "calib.toml").read_text().replace('params = "toy"', 'params = "start.toml"')
    (folder / "weak.toml").write_text(text + '[free."cylinders.P1.friction"]\nmin = 1.0\nmax = 2000.0\n')
    return folder / "weak.toml"


def test_a_weak_parameter_fixed_far_from_its_truth_widens_the_others_to_their_truth(toy_calibration, copy_of):
    fit = calibrate(_weak_friction(copy_of(toy_calibration), 5.0), progress=False)
    mass, friction = fit.table()
    assert not friction["identifiable"]                      # fixed at 5 N, a tenth of its truth
    assert mass["low"] <= TRUE_MASS <= mass["high"]
    assert mass["low"] < mass["plain_low"] and mass["plain_high"] < mass["high"]
    # the plain interval (as if the fixed value were exact) is confidently wrong here
    assert not mass["plain_low"] <= TRUE_MASS <= mass["plain_high"]
    assert any("consider covariance" in n and "cylinders.P1.friction" in n for n in fit.run_notes)


def test_the_same_parameter_fixed_at_its_truth_leaves_both_intervals_around_the_truth(toy_calibration, copy_of):
    fit = calibrate(_weak_friction(copy_of(toy_calibration), 50.0), progress=False)
    mass = fit.table()[0]
    assert mass["low"] <= TRUE_MASS <= mass["high"] and mass["plain_low"] <= TRUE_MASS <= mass["plain_high"]


def _on_a_bound(folder, fit_options=""):
    """The arm's mass (truth 100 kg) from 60 kg within [50, 90]."""
    (folder / "light.toml").write_text('extends = "toy"\ndescription = "toy, lighter arm"\n[bodies.V2]\nmass = 60.0\n')
    text = (folder / "calib.toml").read_text().replace("max = 300.0", "max = 90.0").replace(
        'params = "toy"', 'params = "light.toml"')
    (folder / "bound.toml").write_text(text + "\n[fit]\naccept_lack_of_fit = true\n" + fit_options)
    return folder / "bound.toml"


def test_an_estimate_on_a_bound_is_refused_unless_kept(toy_calibration, copy_of, capsys):
    folder = copy_of(toy_calibration)
    with pytest.raises(NotTrusted) as e:
        calibrate(_on_a_bound(folder), progress=False)
    assert "upper bound 90 kg" in str(e.value) and "keep = true" in str(e.value)
    assert not isinstance(e.value, LackOfFit)
    out = folder / "fit"
    assert main(["calibrate", str(_on_a_bound(folder)), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bound active" in err[0] and not out.exists()
    kept = calibrate(dataclasses.replace(load_calibration(_on_a_bound(folder)), keep=True), progress=False)
    assert any("bound active" in p for p in kept.problems)
    assert main(["calibrate", str(_on_a_bound(folder, "keep = true\n")), "--out", str(out), "--quiet"]) == 0
    report = (out / "report.md").read_text()
    assert "## Not to be trusted" in report and "upper bound 90 kg" in report


def test_a_fit_at_loose_tolerances_tightens_itself_until_the_estimate_stays(toy_calibration, copy_of):
    folder = copy_of(toy_calibration)
    with open(folder / "lift.toml", "a") as f:
        f.write("[solver]\nrtol = 0.01\natol = 100.0\n")         # far too loose for these data
    fit = calibrate(folder / "calib.toml", progress=False)
    assert any("tightened and fitted again" in n for n in fit.run_notes)
    assert "no estimate would move" in fit.run_notes[-1]
    assert fit.calibration.tests[0].scenario.solver.rtol < 0.01
    lo, hi = fit.intervals()[0]
    assert lo <= TRUE_MASS <= hi


def test_a_fit_at_its_scenario_tolerances_says_the_integration_error_is_small(toy_calibration):
    fit = calibrate(toy_calibration / "calib.toml", progress=False)
    assert not any("tightened" in n for n in fit.run_notes)
    assert any("no estimate would move" in n for n in fit.run_notes)
