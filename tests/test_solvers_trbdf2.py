"""The fixed-step TR-BDF2 solver (``solver("trbdf2", step=...)``) against
independent numbers: its second-order convergence to a tight IDA solution of the
toy arm (the error falls fourfold when the step halves), IDA taking the interval
where its Newton iteration fails, short restarts of the tractor (a filter's
predictions) against IDA at the scenario's tolerances (both measured against a
tight IDA solution), the matrix kept across solves giving the same result, and
its options checked."""
from dataclasses import replace

import numpy as np
import pytest
from dualsteer.runtime.files import Profile
from dualsteer.runtime.solvers import SolverOptionError, prepare, solver

import dualsteer as ds


def _problem(name):
    scenario = ds.load_scenario(name)
    model = ds.Model.load(scenario.model)
    return prepare(model, ds.load_parameters(scenario.params, model), scenario)


def _tight(problem, factor=1e-4, atol_factor=None):
    atol_factor = factor if atol_factor is None else atol_factor
    return replace(problem, options=replace(problem.options, rtol=problem.options.rtol * factor,
                                            atol=problem.options.atol * atol_factor))


def _tolerance(problem, y):
    return problem.options.rtol * np.abs(y) + np.asarray(problem.model.atol) * problem.options.atol


@pytest.fixture(scope="module")
def toy_lift():
    return _problem("toy_lift")


def test_the_error_falls_with_the_square_of_the_step_on_the_toy_arm(toy_lift):
    """From the arm lifting with the valve open (the state at 0.7 s by tight IDA) to 1.4 s:
    the error of the differential states at 1.4 s against IDA at 1e-4 of the tolerances, for
    steps of 4, 2 and 1 ms, falls by 4 (between 3 and 5) with each halving: second order
    (measured: 402, 88, 21 tolerances; the toy's rtol is 1e-7)."""
    start = solver("numba").solve(_tight(toy_lift), times=np.array([0.0, 0.7]))
    problem = toy_lift.starting_from(0.7, start.y[-1], start.yp[-1])
    times = np.array([0.7, 1.4])
    truth = solver("numba").solve(_tight(problem), times=times).y[-1]
    diff = ~problem.model.algebraic
    errors = []
    for step in (4e-3, 2e-3, 1e-3):
        sol = solver("trbdf2", step=step).solve(problem, times=times)
        assert sol.complete, sol.failure
        assert sol.statistics.steps == round(0.7 / step)              # fixed: no step halved here
        errors.append(np.max(np.abs(sol.y[-1] - truth)[diff] / _tolerance(problem, truth)[diff]))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 3.0) & (ratios < 5.0)), (errors, ratios)


def test_where_newton_fails_at_short_steps_ida_takes_the_interval(toy_lift):
    """The toy's start: the pump pressure ramps into its relief valve at 2e9 Pa/s (16 MPa at
    8 ms), where the simplified Newton iteration fails even at a 64th of the step; IDA takes
    that interval and the run completes, near IDA's own result there."""
    times = np.array([0.0, 0.1])
    sol = solver("trbdf2", step=4e-3).solve(toy_lift, times=times)
    ida = solver("numba").solve(toy_lift, times=times)
    assert sol.complete, sol.failure
    assert sol.statistics.extra["ida_intervals"] == 1
    assert np.all(np.abs(sol.y[-1] - ida.y[-1]) <= 10 * _tolerance(toy_lift, ida.y[-1]))


def test_restarts_of_the_tractor_are_as_exact_as_idas(tmp_path):
    """Twenty 10 ms restarts of headland_turn (a filter's predictions: the torque commands as
    tables over each interval) in steps of 2 ms: the differential states' errors against IDA at
    rtol 1e-10 and a thousandth of the absolute tolerances, in units of the tolerance, have a
    median no larger than IDA's at the scenario's tolerances (measured: TR-BDF2 0.09, IDA 1.0
    over 300 intervals of the filter's bench data) and a largest value within 50."""
    problem = _problem("headland_turn")
    base = solver("numba").solve(problem, times=np.linspace(0.0, 3.0, 301))
    diff = ~problem.model.algebraic
    kept = solver("trbdf2", step=2e-3, keep_matrix=True)
    ida = solver("numba", persistent=True, first_step=1e-4)
    mine, theirs = [], []
    for k in range(100, 300, 10):
        t0, t1 = float(base.t[k]), float(base.t[k + 1])
        torque = Profile.table([t0, t1], [60.0 + k / 100, 60.5 + k / 100])
        segment = problem.starting_from(t0, base.y[k], inputs={"T_FL": torque}, times=np.array([t0, t1]))
        exact = solver("numba").solve(_tight(segment, 1e-5, 1e-3))
        assert exact.complete, exact.failure
        truth = exact.y[-1]
        tol = _tolerance(problem, truth)
        a, b = kept.solve(segment), ida.solve(segment)
        assert a.complete, a.failure
        mine.append(np.max((np.abs(a.y[-1] - truth) / tol)[diff]))
        theirs.append(np.max((np.abs(b.y[-1] - truth) / tol)[diff]))
    assert np.median(mine) <= np.median(theirs), (np.median(mine), np.median(theirs))
    assert np.max(mine) <= 50.0, np.max(mine)


def test_a_kept_matrix_gives_the_fresh_matrix_result_to_the_newton_tolerance(toy_lift):
    """Restarts with the iteration matrix kept across solves and made anew at each: the
    simplified Newton's matrix sets how fast it converges, not to what (within 1e-2 of the
    tolerance, the Newton test's 1e-3 per stage accumulated over the steps)."""
    problem = toy_lift
    sol = solver("numba").solve(problem, times=np.array([0.0, 0.5]))
    t, y, yp = 0.5, sol.y[-1], sol.yp[-1]
    kept, fresh = solver("trbdf2", step=2e-3, keep_matrix=True), solver("trbdf2", step=2e-3)
    for k in range(10):
        valve = Profile.table([t, t + 0.02], [0.3 + 0.05 * k, 0.35 + 0.05 * k])
        segment = problem.starting_from(t, y, yp, inputs={"valve_boom": valve}, times=np.array([t, t + 0.02]))
        a, b = kept.solve(segment), fresh.solve(segment)
        assert a.complete and b.complete
        assert np.all(np.abs(a.y[-1] - b.y[-1]) <= 1e-2 * _tolerance(problem, b.y[-1]))
        t, y, yp = t + 0.02, b.y[-1], b.yp[-1]
    assert fresh.solve(segment).statistics.jacobian_evaluations >= 1


@pytest.mark.parametrize("options, message", [
    ({"step": 0.0}, "step: the fixed step's largest length, a number of seconds > 0, got 0.0"),
    ({"step": "1ms"}, "step: the fixed step's largest length, a number of seconds > 0, got '1ms'"),
    ({"step": float("inf")}, "step: the fixed step's largest length, a number of seconds > 0, got inf"),
])
def test_bad_options_are_one_line_errors(options, message):
    with pytest.raises(SolverOptionError) as info:
        solver("trbdf2", **options)
    assert str(info.value) == message


def test_it_refuses_the_casadi_backend():
    scenario = ds.load_scenario("toy_lift")
    model = ds.Model.load("toy")
    problem = prepare(model, ds.load_parameters(scenario.params, model), scenario, backend="casadi")
    with pytest.raises(SolverOptionError, match="solver trbdf2: the numba backend only, the problem's is casadi"):
        solver("trbdf2", step=1e-3).solve(problem, times=np.array([0.0, 0.1]))
