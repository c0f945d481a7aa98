"""Joint estimation of slowly varying parameters as random walks (issue 25,
estimation/parameters.py), against independent numbers and known truths:

* the parameters' columns of the augmented transition matrix and of the output
  Jacobian against central differences of the solver layer's own restarts with
  the parameter vector changed;
* synthetic data (`dualsteer measure`) of the toy arm whose mass the filter
  starts 20 kg off: the estimate converges to the truth, which lies within 2 sd
  of it after convergence; a parameter the data do not inform (the arm's
  inertia about x: the arm turns about y only) keeps its prior sd and value;
* coverage over repeated noise draws: the final estimate within 2 sd of the truth;
* a truth whose mass steps by 20 kg during the run (the solver layer's restart
  with a changed parameter vector), tracked by a random walk;
* the tractor's cornering stiffness (Pacejka a3) on headland_turn, started 16 % off;
* bad [parameters] tables: one line naming the key, before the filter runs.
"""
import dataclasses
import json
import re

import numpy as np
import pytest
from dualsteer.estimation.config import load_estimate
from dualsteer.estimation.linearise import averaged, linearise
from dualsteer.estimation.parameters import EstimatedParameter, ParameterStates
from dualsteer.estimation.run import estimate
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import load_run, load_scenario
from dualsteer.runtime.model import Model
from dualsteer.runtime.solvers import solver
from estimation_data import (
    TOY_SCENARIO,
    TOY_SENSORS,
    dualsteer,
    estimation_file,
    make_stepped_truth,
    make_truth,
    scenario_point,
    scenario_variant,
    tractor_sensors,
)
from scipy.stats import chi2

DRAWS = 40               # repeated noise draws of the coverage test
TOY_PARAMETERS = ('[parameters]\n"bodies.V2.mass" = { sd = 20.0, value = 80.0, bounds = [20.0, 400.0] }   # [kg]\n'
                  '"bodies.V2.inertia[0]" = { sd = 0.5 }                                   # [kg m^2]\n')


def _states(problem, key, sd):
    model = problem.model
    index = model.parameter_names.index(key)
    unit = next(e["unit"] for e in model.parameter_keys[key])
    return ParameterStates([EstimatedParameter(key, unit, (index,), float(problem.p[index]), sd, 0.0)]), index


@pytest.mark.parametrize("name, key, sd", [("toy_lift", "bodies.V2.mass", 10.0),
                                           ("headland_turn", "pacejka.Fy.a3", 100.0)])
def test_the_parameter_columns_match_differences_of_the_solver_restarts(name, key, sd):
    """Gamma_p = int expm(A s) ds dx'/dp over 10 ms (the augmented transition's parameter
    column, from the mean of the two ends' Jacobians as in the filter) and d outputs/dp against
    central differences of restarts through the solver layer with the parameter moved by a
    hundredth of its sd (the algebraic states made consistent for it by the solver layer, the
    differential ones held): Gamma_p to 8 % of its largest entry, d outputs/dp to 2 %, in
    scaled units (x / atol per parameter sd).  Measured: toy 2.5 % (its dx'/dp changes by 41 %
    along the interval; 15 % from the start's Jacobians alone, 0.2 % over 0.1 ms), tractor
    5.6 % (the central pressures; 0.6 % over 1 ms)."""
    problem, t, y, _ = scenario_point(name)
    start = problem.starting_from(t, y)             # a consistent point (a solution's y' is interpolated)
    y, yp = start.y0, start.yp0
    model = problem.model
    diff = np.flatnonzero(~model.algebraic)
    scale = np.asarray(model.atol, dtype=float)[diff]
    h = 0.01
    states, index = _states(problem, key, sd)
    u = problem.inputs(t)
    lin = linearise(problem.backend, model, t, y, yp, problem.p, u)
    plin = states.linearise(problem.backend, model, t, y, yp, problem.p, u, lin.lu)
    end = solver("numba").solve(problem.starting_from(t, y, yp, times=np.array([t, t + h])))
    u1 = problem.inputs(t + h)
    lin1 = linearise(problem.backend, model, t + h, end.y[-1], end.yp[-1], problem.p, u1)
    plin1 = states.linearise(problem.backend, model, t + h, end.y[-1], end.yp[-1], problem.p, u1, lin1.lu)
    Phi_a, _ = states.transition(averaged(lin, lin1), plin, plin1, h, scale)      # as the filter's prediction
    out = problem.backend.outputs(t, y, yp, problem.p, u)
    columns = states.output_columns(problem.backend, t, y, yp, problem.p, u, out, plin)[:, 0]
    run = solver("numba")
    delta = 0.01 * sd

    def moved(sign):
        p = problem.p.copy()
        p[index] += sign * delta
        start = dataclasses.replace(problem, p=p).starting_from(t, y, times=np.array([t, t + h]))
        sol = run.solve(start)
        return sol.y[-1][diff], problem.backend.outputs(t, start.y0, start.yp0, p, u)

    (x_up, out_up), (x_down, out_down) = moved(1), moved(-1)
    fd = (x_up - x_down) / (2 * delta) * sd / scale
    assert np.max(np.abs(fd)) > 0
    assert np.max(np.abs(Phi_a[:len(diff), -1] - fd)) < 0.08 * np.max(np.abs(fd))
    fd_out = (out_up - out_down) / (2 * delta) * sd
    assert np.max(np.abs(columns - fd_out)) < 0.02 * np.max(np.abs(fd_out))


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    """The toy arm (4 s; angle and pressures at 50 Hz, the valve logged), the filter's mass
    starting at 80 kg (truth 100 kg, prior sd 20 kg), and its roll inertia estimated too."""
    folder = make_truth(tmp_path_factory.mktemp("toy-parameters"), TOY_SCENARIO.format(duration=4.0), TOY_SENSORS,
                        estimation_file(tractor=False, extra=TOY_PARAMETERS))
    out = folder / "out"
    r = dualsteer("estimate", "estimate.toml", "--truth", "run", "--out", "out", cwd=folder)
    assert r.returncode == 0, r.stderr[-2000:]
    (folder / "stdout.txt").write_text(r.stdout)
    return folder, out


def _csv(path):
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.loadtxt(lines[1:], delimiter=",", ndmin=2)


def test_an_informed_parameter_converges_to_the_truth_within_its_sd(toy):
    """The mass from 80 kg to the truth's 100 kg: within 0.5 kg (0.5 %) at the end with an sd
    below 1 kg (from 20), and the truth within 2 sd on at least 95 % of the samples after
    0.5 s (measured: 100 %, and within 1 sd on 99 %)."""
    _, out = toy
    header, data = _csv(out / "estimated.csv")
    t, mass, sd = data[:, 0], data[:, header.index("bodies.V2.mass")], data[:, header.index("sd(bodies.V2.mass)")]
    assert mass[0] < 95 and abs(mass[-1] - 100.0) < 0.5 and sd[-1] < 1.0
    after = t >= 0.5
    assert np.mean(np.abs(mass[after] - 100.0) <= 2 * sd[after]) >= 0.95


def test_a_parameter_the_data_do_not_inform_keeps_its_prior_sd(toy):
    """The arm's inertia about x does not enter the arm's motion about y: its estimate stays
    at its start and its sd at its prior (to 1e-9), and summary.json says it is not informed
    (while the mass is)."""
    _, out = toy
    header, data = _csv(out / "estimated.csv")
    inertia, sd = data[:, header.index("bodies.V2.inertia[0]")], data[:, header.index("sd(bodies.V2.inertia[0])")]
    assert np.all(inertia == 2.0) and np.allclose(sd, 0.5, rtol=1e-9, atol=0)
    summary = json.loads((out / "summary.json").read_text())["parameters"]
    assert summary["bodies.V2.inertia[0]"]["informed"] is False
    assert summary["bodies.V2.inertia[0]"]["sd_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert summary["bodies.V2.mass"]["informed"] is True and summary["bodies.V2.mass"]["sd_ratio"] < 0.05


def test_the_output_folder_holds_the_parameters_with_their_sd_units_and_plot(toy):
    _, out = toy
    summary = json.loads((out / "summary.json").read_text())
    mass = summary["parameters"]["bodies.V2.mass"]
    assert mass["start"] == 80.0 and mass["prior_sd"] == 20.0 and mass["unit"] == "kg"
    assert mass["truth"] == 100.0 and mass["within_2sd"] is True and mass["bounds"] == [20.0, 400.0]
    assert summary["parameters_clipped"] == 0
    said = (out.parent / "stdout.txt").read_text()
    printed = re.search(r"bodies\.V2\.mass = (\S+) \+- (\S+) \[kg\] \(informed:", said)
    assert printed, said                     # the line says the value, its sd, its unit and that it is informed
    value, sd = float(printed.group(1)), float(printed.group(2))
    assert value == pytest.approx(mass["final"], rel=1e-5) and abs(value - 100.0) <= 2 * sd
    assert "bodies.V2.inertia[0] = 2 +- 0.5" in said
    units = json.loads((out / "units.json").read_text())
    assert units["bodies.V2.mass"] == units["sd(bodies.V2.mass)"] == "kg"
    assert (out / "parameters.png").stat().st_size > 0


@pytest.mark.slow
def test_the_final_estimate_covers_the_truth_over_repeated_noise_draws(toy):
    """Forty measurements of the same truth (sensor noise seeds 10..49, the prior's draw with
    them), 2 s each, the mass started 20 kg off: the final errors over their sd, z, have a mean
    square inside its 99 % chi-square band (40 dof: 0.52 to 1.67; the sd neither too small nor
    too large) and the truth lies within 2 sd on at least 80 % of the draws.  Measured: mean
    z^2 1.12, mean z 0.27, 35 of 40 within 2 sd."""
    from dualsteer.calibration.sensors import load_sensors, measure
    folder, _ = toy
    model = Model.load("toy")
    run = load_run(folder / "run")
    scenario = load_scenario(folder / "scenario.toml")
    covered, errors = 0, []
    for seed in range(10, 10 + DRAWS):
        (folder / f"sensors_{seed}.toml").write_text(TOY_SENSORS.replace("seed = 3", f"seed = {seed}"))
        measure(run, load_sensors(folder / f"sensors_{seed}.toml", model), inputs=scenario).write_csv(
            folder / f"measured_{seed}.csv")
        text = estimation_file(f"measured_{seed}.csv", tractor=False, extra=TOY_PARAMETERS).replace(
            "draw = 1", f"draw = {seed}")
        (folder / f"estimate_{seed}.toml").write_text(text.replace("[initial]", "end = 2.0\n[initial]"))
        est = estimate(folder / f"estimate_{seed}.toml")
        assert est.complete, est.failure
        value, sd = est.parameter_values[-1, 0], est.parameter_sd[-1, 0]
        covered += abs(value - 100.0) <= 2 * sd
        errors.append((value - 100.0) / sd)
    z2 = float(np.mean(np.square(errors)))
    lo, hi = chi2.ppf([0.005, 0.995], DRAWS) / DRAWS
    assert lo <= z2 <= hi, errors
    assert covered >= 0.8 * DRAWS, errors


@pytest.fixture(scope="module")
def stepped(tmp_path_factory):
    """The toy arm (6 s) whose mass steps from 100 to 120 kg at 2 s (a load picked up), the
    filter's mass a random walk of 10 kg/sqrt(s) from 100 kg (prior sd 5 kg)."""
    extra = '[parameters]\n"bodies.V2.mass" = { sd = 5.0, random_walk = 10.0 }\n'
    folder = make_stepped_truth(tmp_path_factory.mktemp("toy-stepped"), TOY_SCENARIO.format(duration=6.0),
                                TOY_SENSORS, estimation_file(tractor=False, extra=extra), "bodies.V2.mass", 120.0, 2.0)
    return estimate(folder / "estimate.toml")


def test_a_parameter_that_changes_during_the_run_is_tracked_by_its_random_walk(stepped):
    """Before the step the estimate is near 100 kg, within 0.5 s after it near 120 kg; the truth
    within 2 sd on at least 90 % of the samples from 0.5 s to the step and from 0.5 s after it to
    the end (measured: 100 % and 100 %, RMS error 1.3 and 1.5 kg, mean sd 2.3 kg)."""
    est = stepped
    assert est.complete, est.failure
    value, sd, t = est.parameter_values[:, 0], est.parameter_sd[:, 0], est.t
    truth = np.where(t < 2.0, 100.0, 120.0)
    before, after = (t >= 0.5) & (t < 2.0), t >= 2.5
    for part in (before, after):
        assert np.mean(np.abs(value[part] - truth[part]) <= 2 * sd[part]) >= 0.90
        assert np.sqrt(np.mean((value[part] - truth[part]) ** 2)) < 3.0
    assert abs(value[np.searchsorted(t, 1.9)] - 100.0) < 6 and abs(value[np.searchsorted(t, 2.5)] - 120.0) < 6
    assert np.array_equal(est.channel("bodies.V2.mass"), value) and np.array_equal(est.sd("bodies.V2.mass"), sd)


@pytest.mark.slow
def test_the_cornering_stiffness_converges_to_the_truth_on_headland_turn(tmp_path):
    """headland_turn (4 s, the bundled logger): Pacejka's a3 (the lateral force's cornering
    stiffness factor) started at 900 with a prior sd of 200 (truth 1078): within 2 sd of the
    truth from 1.5 s on (after the turn begins, measured: the sd 3.2 at 1.6 s, 2.0 at 4 s,
    the final error 0.9)."""
    extra = '[parameters]\n"pacejka.Fy.a3" = { sd = 200.0, value = 900.0 }\n'
    folder = make_truth(tmp_path, scenario_variant("headland_turn", 4.0), tractor_sensors(),
                        estimation_file(pressures_sd=1000.0, extra=extra))
    est = estimate(folder / "estimate.toml")
    assert est.complete, est.failure
    value, sd, t = est.parameter_values[:, 0], est.parameter_sd[:, 0], est.t
    after = t >= 1.5
    assert np.all(np.abs(value[after] - 1078.0) <= 2 * sd[after])
    assert sd[-1] < 5.0 and abs(value[-1] - 1078.0) < 5.0


def test_an_estimate_is_held_within_its_bounds_and_the_holds_counted(toy):
    """The mass started at 80 kg within bounds [70, 90] kg while the truth is 100 kg: the estimate
    never leaves them, ends at the upper bound, and the updates held there are counted."""
    folder, _ = toy
    base = (folder / "estimate.toml").read_text().split("[parameters]")[0]
    bounded = folder / "bounded_parameters.toml"
    bounded.write_text(base.replace("[initial]", "end = 1.0\n[initial]")
                       + '[parameters]\n"bodies.V2.mass" = { sd = 20.0, value = 80.0, bounds = [70.0, 90.0] }\n')
    est = estimate(bounded)
    assert est.complete, est.failure
    mass = est.channel("bodies.V2.mass")
    assert np.all((mass >= 70.0) & (mass <= 90.0)) and mass[-1] == 90.0
    assert est.parameters_clipped > 0 and est.summary()["parameters_clipped"] == est.parameters_clipped


def test_tied_keys_are_one_parameter_named_as_written(toy):
    """``a+b``: one parameter setting both entries of the parameter vector, named by the key."""
    folder, _ = toy
    base = (folder / "estimate.toml").read_text().split("[parameters]")[0]
    tied = folder / "tied_parameters.toml"
    tied.write_text(base + '[parameters]\n"bodies.P1A.mass+bodies.P1B.mass" = { sd = 1.0, random_walk = 0.1 }\n')
    config = load_estimate(tied)
    (e,) = config.parameters
    names = Model.load("toy").parameter_names
    assert e.name == "bodies.P1A.mass+bodies.P1B.mass" and e.value == 5.0 and e.unit == "kg"
    assert sorted(names[i] for i in e.entries) == ["bodies.P1A.mass", "bodies.P1B.mass"]


@pytest.mark.parametrize("entry, key", [
    ('"bodies.V2.mas" = { sd = 1.0 }', "parameters.bodies.V2.mas"),
    ('"bodies.V2.mass" = { sd = 0.0 }', "parameters.bodies.V2.mass.sd"),
    ('"bodies.V2.mass" = { random_walk = 1.0 }', "parameters.bodies.V2.mass.sd"),
    ('"bodies.V2.mass" = { sd = 1.0, random_walk = -1.0 }', "parameters.bodies.V2.mass.random_walk"),
    ('"bodies.V2.mass" = { sd = 1.0, bounds = [5.0, 1.0] }', "parameters.bodies.V2.mass.bounds"),
    ('"bodies.V2.mass" = { sd = 1.0, bounds = [5.0, 20.0] }', "parameters.bodies.V2.mass.bounds"),
    ('"bodies.V2.mass" = { sd = 1.0, value = 300.0, bounds = [5.0, 200.0] }', "parameters.bodies.V2.mass.value"),
    ('"bodies.V2.mass" = { sd = 1.0, value = -3.0 }', "parameters.bodies.V2.mass.value"),
    ('"bodies.V2.inertia" = { sd = 1.0 }', "parameters.bodies.V2.inertia"),
    ('"bodies.V2.mass" = { sd = 1.0, walk = 3 }', "parameters.bodies.V2.mass.walk"),
    ('"bodies.V2.mass" = 3.0', "parameters.bodies.V2.mass"),
])
def test_a_bad_parameters_table_is_one_line_naming_the_key(toy, entry, key):
    folder, _ = toy
    base = (folder / "estimate.toml").read_text().split("[parameters]")[0]
    bad = folder / "bad_parameters.toml"
    bad.write_text(base + "[parameters]\n" + entry + "\n")
    with pytest.raises(InputError) as caught:
        load_estimate(bad)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{bad}: key '{key}'"), message
