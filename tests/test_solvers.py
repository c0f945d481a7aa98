"""The solver layer (runtime/solvers): prepare + solve on both backends, a run
re-started at a breakpoint or with new inputs equals the one-piece run, a
sampled controller, events located between output times, typed failures,
sensitivities to the initial state against finite differences, and Ctrl-C."""
import os
import signal
import threading

import numpy as np
import pytest
from dualsteer.runtime.files import Profile, SolverOptions
from dualsteer.runtime.interrupt import Interrupted, stop_on_signals
from dualsteer.runtime.solvers import (
    Event,
    FailureKind,
    Sensitivities,
    SolverOptionError,
    TimeEvent,
    prepare,
    solver,
)

import dualsteer as ds

BACKENDS = ("numba", "casadi")


@pytest.fixture(scope="module")
def toy_lift():
    scenario = ds.load_scenario("toy_lift")
    model = ds.Model.load("toy")
    return model, ds.load_parameters(scenario.params, model), scenario


TIGHT = SolverOptions(rtol=1e-10, atol=1e-4, max_step=0.01)   # a thousand times toy_lift's tolerances


def _own_error(solution, problem) -> np.ndarray:
    """Per state, the largest error of ``solution`` (of ``problem``) against the
    same problem solved at tolerances a thousand times tighter."""
    from dataclasses import replace
    ref = solver("numba").solve(replace(problem, options=TIGHT), solution.t)
    return np.abs(solution.y - ref.y).max(axis=0), ref.y


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_run_split_at_a_breakpoint_equals_the_one_piece_run(toy_lift, backend):
    """toy_lift stopped at its breakpoint t = 1.5 s (the valve starts to close)
    and re-started from there (algebraic states and y' made consistent again,
    IDA/IDAS from order 1) agrees with the one-piece run to solver tolerance:
    each state within a few times (4) the one-piece run's own error against a
    tight reference, and as close to that reference (measured: up to 2.7 times
    on IDA, whose first steps after a re-start differ)."""
    model, params, scenario = toy_lift
    problem = prepare(model, params, scenario, backend=backend)
    whole = solver(backend).solve(problem)
    first = solver(backend).solve(problem, problem.times[problem.times <= 1.5])
    assert first.complete and first.t[-1] == 1.5 and 1.5 in problem.breakpoints
    second = solver(backend).solve(problem.restarted(first))
    assert second.t[0] == 1.5 and second.complete
    t = np.concatenate([first.t, second.t[1:]])
    y = np.vstack([first.y, second.y[1:]])
    np.testing.assert_array_equal(t, whole.t)
    own, ref = _own_error(whole, problem)                   # the one-piece run's global error, per state
    assert np.all(np.abs(y - whole.y).max(axis=0) <= 4 * own + 1e-12)
    assert np.all(np.abs(y - ref).max(axis=0) <= 4 * own + 1e-12)
    assert np.abs(y - whole.y).max() > 0                    # a restart is not the same integration


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_restart_with_a_new_input_equals_a_run_with_a_step_there(toy_lift, backend):
    """Valve at 0.5 until 0.7 s, then re-started with the valve at -0.3: the run
    with the step profile 0.5 -> -0.3 at 0.7 s (one piece, the solver stopping
    at the step) to solver tolerance."""
    model, params, scenario = toy_lift
    times = np.round(np.linspace(0.0, 1.4, 71), 12)
    problem = prepare(model, params, {"valve_boom": 0.5}, backend=backend, times=times,
                      options=scenario.solver)
    before = solver(backend).solve(problem, times[times <= 0.7])
    after = solver(backend).solve(problem.restarted(before, at=0.7, inputs={"valve_boom": -0.3}))
    step = prepare(model, params, {"valve_boom": Profile.step(0.7, 0.5, -0.3)}, backend=backend, times=times,
                   options=scenario.solver)
    one = solver(backend).solve(step)
    y = np.vstack([before.y, after.y[1:]])
    own, _ = _own_error(one, step)
    assert np.all(np.abs(y - one.y).max(axis=0) <= 3 * own + 1e-12)
    i = model.state_index["theta"]
    assert np.sign(np.diff(one.y[:36, i]).mean()) != np.sign(np.diff(one.y[40:, i]).mean())   # it moved back


def _controller_loop(model, params, scenario, backend, period, gain, target, duration):
    """A sampled P-controller of the arm's angle: at every sample instant (a
    terminal time event) read theta and re-start with valve = gain (theta -
    target) (an open valve lowers theta)."""
    i = model.state_index["theta"]
    times = np.round(np.arange(0.0, duration + 1e-9, period / 4), 12)
    samples = times[::4][1:-1]                          # the instants after the start, before the end

    def command(theta):
        return float(np.clip(gain * (theta - target), -1.0, 1.0))

    problem = prepare(model, params, {"valve_boom": 0.0}, backend=backend, times=times, options=scenario.solver)
    commands = [command(problem.y0[i])]
    problem = problem.starting_from(0.0, problem.y0, inputs={"valve_boom": commands[0]})
    pieces = []
    while True:
        sol = solver(backend).solve(problem, events=[TimeEvent("sample", samples)])
        pieces.append(sol)
        if sol.complete:
            break
        assert sol.failure.kind is FailureKind.EVENT and sol.event.name == "sample"
        commands.append(command(sol.y[-1, i]))
        problem = problem.restarted(sol, inputs={"valve_boom": commands[-1]})
    t = np.concatenate([pieces[0].t] + [p.t[1:] for p in pieces[1:]])
    y = np.vstack([pieces[0].y] + [p.y[1:] for p in pieces[1:]])
    return t, y, samples, commands


def test_a_sampled_controller_runs_alike_on_both_backends_and_as_one_piece(toy_lift):
    """The loop on IDA and on IDAS, and the one-piece run with the commands it
    applied as a piecewise-constant input (pieces at the sample instants),
    agree to solver tolerance; the controller brings the arm to its target."""
    model, params, scenario = toy_lift
    i = model.state_index["theta"]
    target = prepare(model, params, {}, times=[0.0, 1.0]).y0[i] + 0.05
    runs = {b: _controller_loop(model, params, scenario, b, 0.05, 40.0, target, 2.0) for b in BACKENDS}
    t, y, samples, commands = runs["numba"]
    assert len(commands) == len(samples) + 1 == 40
    np.testing.assert_array_equal(t, runs["casadi"][0])
    assert np.allclose(commands, runs["casadi"][3], atol=1e-3)
    held = Profile("table", tuple(samples), tuple((u, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0) for u in commands))
    one = solver("numba").solve(prepare(model, params, {"valve_boom": held}, times=t, options=scenario.solver))
    assert np.max(np.abs(one.y[:, i] - y[:, i])) < 1e-5
    assert np.max(np.abs(runs["casadi"][1][:, i] - y[:, i])) < 1e-5
    assert abs(y[-1, i] - target) < 0.1 * 0.05


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_state_event_is_located_between_output_times(toy_lift, backend):
    """theta rising through a threshold: the run stops at the crossing located to
    1e-3 of an output interval (against the crossing interpolated from a run at
    1 kHz output), the state there on the threshold; a non-terminal event is
    recorded and the run goes on."""
    model, params, scenario = toy_lift
    i = model.state_index["theta"]
    problem = prepare(model, params, scenario, backend=backend)
    level = problem.y0[i] + 0.05
    rises = Event("theta up", lambda t, y, yp, out: y[i] - level, direction=1)
    sol = solver(backend).solve(problem, events=[rises])
    fine = solver(backend).solve(problem, np.linspace(0.0, 4.0, 4001))
    k = int(np.flatnonzero(fine.y[:, i] >= level)[0])
    crossing = np.interp(level, fine.y[k - 1:k + 1, i], fine.t[k - 1:k + 1])
    assert sol.failure.kind is FailureKind.EVENT and sol.failure.event == "theta up"
    assert abs(sol.t[-1] - crossing) < 2e-5 and sol.t[-2] < sol.t[-1] <= sol.t[-2] + 0.02
    assert abs(sol.y[-1, i] - level) < 1e-5
    noted = solver(backend).solve(problem, events=[Event("theta up", rises.function, 1, terminal=False)])
    assert noted.complete and len(noted.t) == len(problem.times)
    assert [h.name for h in noted.events][:1] == ["theta up"] and abs(noted.events[0].time - sol.t[-1]) < 1e-9


@pytest.mark.parametrize("backend", BACKENDS)
def test_failures_are_typed(toy_lift, backend):
    """The budget's failures carry their kind (and the cause and states as before)."""
    model, params, scenario = toy_lift
    for options, kind in ((SolverOptions(rtol=1e-7, atol=0.01, max_step=0.01, min_step_ratio=0.5),
                           FailureKind.BUDGET_STEPS),
                          (SolverOptions(rtol=1e-7, atol=0.01, max_step=0.01, max_wall_time=1e-3),
                           FailureKind.BUDGET_WALL_CLOCK)):
        sol = solver(backend).solve(prepare(model, params, scenario, backend=backend, options=options))
        assert not sol.complete and sol.failure.kind is kind and sol.failure.states
        assert sol.failure.as_dict()["kind"] == kind.value and "solver-effort budget" in sol.failure.cause


def test_the_summary_keeps_its_solver_keys(toy_lift):
    """summary.json's solver block on IDA: the keys it had before the solver layer."""
    run = ds.simulate("toy_lift")
    assert list(run.stats)[:10] == ["solver", "steps", "residual_evaluations", "jacobian_evaluations",
                                    "wall_time", "rtol", "atol", "max_step", "min_step_ratio", "max_wall_time"]
    assert run.summary()["failure"] is None and run.stats["solver"] == "SUNDIALS IDA (scikit-sundae)"


def test_sensitivities_on_numba_and_a_step_callback_on_idas_are_one_line_errors(toy_lift):
    model, params, scenario = toy_lift
    problem = prepare(model, params, scenario)
    with pytest.raises(SolverOptionError) as err:
        solver("numba").solve(problem, sensitivities=Sensitivities(parameters=np.eye(len(problem.p))[:, :1]))
    assert "\n" not in str(err.value) and "IDAS only" in str(err.value)
    with pytest.raises(SolverOptionError):
        solver("casadi").solve(problem, step_callback=lambda step: None)


def test_sensitivities_to_the_initial_state_agree_with_finite_differences():
    """d y(t) / d y0 of two differential states (theta and the cap-side
    pressure; the algebraic states following by consistency) against central
    differences of runs from the perturbed state, at tight tolerances; a
    parameter direction in the same run is unchanged by them."""
    scenario = ds.load_scenario({
        "name": "toy_swing", "model": "toy", "params": str(ds.data_path("toy")), "duration": 1.0,
        "output_rate": 50.0, "inputs": {"valve_boom": {"kind": "sine", "amplitude": 0.4, "frequency": 1.0,
                                                       "offset": 0.1}},
        "solver": {"rtol": 1e-10, "atol": 1e-9, "max_step": 0.01}})
    model = ds.Model.load("toy")
    problem = prepare(model, ds.load_parameters(scenario.params, model), scenario)
    seeds = [model.state_index["theta"], model.state_index["p_boom_A"]]
    S = np.zeros((model.n, 2))
    S[seeds, [0, 1]] = 1.0
    D = np.zeros((len(problem.p), 1))
    D[model.parameter_names.index("bodies.V2.mass"), 0] = 1.0
    idas = solver("casadi")
    both = idas.solve(problem, sensitivities=Sensitivities(parameters=D, initial_state=S))
    alone = idas.solve(problem, sensitivities=Sensitivities(parameters=D))
    assert both.sensitivities.d_states.shape == (len(problem.times), model.n, 3)
    np.testing.assert_allclose(both.sensitivities.d_states[:, :, 0], alone.sensitivities.d_states[:, :, 0],
                               rtol=1e-6, atol=1e-9 * np.abs(alone.sensitivities.d_states).max())
    def central(i, h):
        runs = []
        for sign in (1, -1):
            y = problem.y0.copy()
            y[i] += sign * h
            runs.append(idas.solve(problem.starting_from(0.0, y)))    # the algebraic states made consistent
        return (runs[0].y - runs[1].y) / (2 * h), (runs[0].outputs() - runs[1].outputs()) / (2 * h)

    # Richardson on central differences (steps 2e-4 rad, 2e4 Pa and half of them: the h^2 term cancels);
    # 1e-4 of the largest: the accuracy asked of the parameter sensitivities (tests/test_sensitivities.py)
    for c, (i, h) in enumerate(zip(seeds, (2e-4, 2e4))):
        (ys, outs), (ys2, outs2) = central(i, h), central(i, h / 2)
        fd_y, fd_out = (4 * ys2 - ys) / 3, (4 * outs2 - outs) / 3
        for j in (model.state_index["theta"], model.state_index["p_boom_A"], model.state_index["theta_dot"]):
            got = both.sensitivities.d_states[:, j, 1 + c]
            assert np.max(np.abs(got - fd_y[:, j])) <= 1e-4 * np.max(np.abs(fd_y[:, j])), (i, j)
        k = model.output_names.index("p_P1_B")
        got = both.sensitivities.d_outputs[:, k, 1 + c]
        assert np.max(np.abs(got - fd_out[:, k])) <= 1e-4 * np.max(np.abs(fd_out[:, k])), (i, "p_P1_B")


@pytest.mark.parametrize("backend", BACKENDS)
def test_ctrl_c_during_a_solve_is_an_interruption_not_a_failure(toy_lift, backend):
    """SIGINT while IDA or IDAS integrates (CasADi turns the handler's exception
    into a failed call) raises Interrupted out of the solve."""
    model, params, scenario = toy_lift
    problem = prepare(model, params, scenario, backend=backend)
    long = np.linspace(0.0, 400.0, 20001)
    problem = problem.starting_from(0.0, problem.y0, yp=problem.yp0, times=long)
    solver(backend).solve(problem, long[:3])                       # loaded and compiled before the timer
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    with stop_on_signals(), pytest.raises(Interrupted):
        timer.start()
        solver(backend).solve(problem)
    timer.cancel()
