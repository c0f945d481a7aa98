"""A persistent IDA solver (``solver("numba", persistent=True)``): one IDA object
re-initialised in place at each problem's start gives the fresh solver's result,
a problem of other options gets its own object, and ``first_step`` is checked."""
from dataclasses import replace

import numpy as np
import pytest
from dualsteer.runtime.files import Profile
from dualsteer.runtime.solvers import SolverOptionError, prepare, solver

import dualsteer as ds


@pytest.fixture(scope="module")
def toy_lift():
    scenario = ds.load_scenario("toy_lift")
    model = ds.Model.load("toy")
    return prepare(model, ds.load_parameters(scenario.params, model), scenario)


def _restarts(run, problem, t0=0.5, interval=0.05, n=20):
    """n restarts of ``problem`` from its solution at t0, each with a new valve command
    (a table over the interval), by ``run``; the states at the interval ends."""
    sol = solver("numba").solve(problem, problem.times[problem.times <= t0 + 1e-9])
    t, y, yp = float(sol.t[-1]), sol.y[-1], sol.yp[-1]
    ends = []
    for k in range(n):
        valve = Profile.table([t, t + interval], [0.2 + 0.03 * k, 0.25 + 0.03 * k])
        segment = problem.starting_from(t, y, yp, inputs={"valve_boom": valve}, times=np.array([t, t + interval]))
        out = run.solve(segment)
        assert out.complete, out.failure
        t, y, yp = t + interval, out.y[-1], out.yp[-1]
        ends.append(y)
    return np.array(ends)


def test_a_re_initialised_integrator_gives_the_fresh_restart_result(toy_lift):
    """Twenty restarts with changing inputs: the one IDA object re-initialised in place
    (IDAReInit) and a new IDA object per restart agree to round-off (IDA starts each
    at first order from the same state either way), far inside the solver's tolerance."""
    problem = toy_lift
    kept = solver("numba", persistent=True)
    fresh = _restarts(solver("numba"), problem)
    again = _restarts(kept, problem)
    tol = problem.options.rtol * np.abs(fresh) + np.asarray(problem.model.atol) * problem.options.atol
    assert np.all(np.abs(again - fresh) <= 1e-6 * tol)
    assert kept._integrator is not None            # one object was kept and reused
    first = kept._integrator
    _restarts(kept, problem, n=2)
    assert kept._integrator is first


def test_a_problem_of_other_options_gets_its_own_integrator(toy_lift):
    """Other tolerances: the kept IDA object does not fit, a new one integrates (at the
    new tolerances: a result different from the old ones', as a fresh solve's)."""
    problem = toy_lift
    kept = solver("numba", persistent=True)
    _restarts(kept, problem, n=1)
    first = kept._integrator
    tight = replace(problem, options=replace(problem.options, rtol=problem.options.rtol / 100))
    a = _restarts(kept, tight, n=3)
    assert kept._integrator is not first
    b = _restarts(solver("numba"), tight, n=3)
    assert np.allclose(a, b, rtol=0, atol=1e-12)


def test_a_first_step_is_taken_and_stays_within_tolerance(toy_lift):
    """first_step: IDA's first step after each start; after 20 restarts of 50 ms the states
    lie within 100 local tolerances (rtol |y| + atol) of those with IDA's own first step
    (measured: 36; the two integrations' differences add up over the restarts)."""
    problem = toy_lift
    own = _restarts(solver("numba"), problem)
    given = _restarts(solver("numba", persistent=True, first_step=1e-3), problem)
    tol = problem.options.rtol * np.abs(own) + np.asarray(problem.model.atol) * problem.options.atol
    assert np.max(np.abs(given - own) / tol) < 100
    assert np.any(given != own)                    # the option changes the steps


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), "1e-3"])
def test_a_bad_first_step_is_one_line(bad):
    with pytest.raises(SolverOptionError, match="first_step: a number of seconds >= 0"):
        solver("numba", first_step=bad)
