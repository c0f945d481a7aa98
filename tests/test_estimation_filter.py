"""The filter's pieces against independent numbers: the transition matrix of
the linearised DAE against central differences of the solver's own restarts,
the re-projection against the solver layer's consistency, the chi-square
gate against its closed form, the update against a scalar Kalman filter."""
import math

import numpy as np
import pytest
from dualsteer.estimation.filter import ExtendedKalmanFilter
from dualsteer.estimation.gating import band, threshold
from dualsteer.estimation.linearise import linearise
from dualsteer.estimation.measurements import SensorModel
from dualsteer.runtime.files import load_scenario
from dualsteer.runtime.model import Model
from dualsteer.runtime.solvers import prepare, solver
from estimation_data import scenario_point


@pytest.mark.parametrize("name", ["toy_lift", "headland_turn"])
def test_the_transition_matrix_matches_differences_of_the_solver_restarts(name):
    """Phi = expm(A h) of the consistency system's Jacobians against central differences of
    restarts through the solver layer (each differential state moved by 100 atol, the rest
    made consistent by the solver layer): the same to 2 % of the largest entry, scaled by atol."""
    problem, t, y, yp = scenario_point(name)
    model = problem.model
    diff = np.flatnonzero(~model.algebraic)
    h = 0.01
    lin = linearise(problem.backend, model, t, y, yp, problem.p, problem.inputs(t))
    scale = np.asarray(model.atol, dtype=float)[diff]
    Phi, _ = lin.transition(h, scale)
    run = solver("numba")

    def step(y0):
        return run.solve(problem.starting_from(t, y0, times=np.array([t, t + h]))).y[-1][diff]

    fd = np.empty_like(Phi)
    for j, i in enumerate(diff):
        up, down = y.copy(), y.copy()
        up[i] += 100 * scale[j]
        down[i] -= 100 * scale[j]
        fd[:, j] = (step(up) - step(down)) / (200 * scale[j]) * scale[j] / scale
    assert np.max(np.abs(Phi - fd)) < 0.02 * np.max(np.abs(fd))


def test_the_tangent_keeps_the_constraints():
    """dz/dx and dx'/dx: a change of the differential states with the algebraic states
    and derivatives the tangent gives leaves the residual unchanged to second order, a
    thousandth of what the differential change alone does (headland turn)."""
    problem, t, y, yp = scenario_point("headland_turn")
    model = problem.model
    u = problem.inputs(t)
    lin = linearise(problem.backend, model, t, y, yp, problem.p, u)
    diff = np.flatnonzero(~model.algebraic)
    dx = 1e-4 * np.asarray(model.atol, dtype=float)[diff] * np.linspace(-1, 1, len(diff)) * 100
    r0 = problem.backend.residual(t, y, yp, problem.p, u)
    r_lin = problem.backend.residual(t, y + lin.tangent @ dx, yp + lin.tangent_rate @ dx, problem.p, u)
    moved = y.copy()
    moved[diff] += dx                       # the differential states alone
    r_moved = problem.backend.residual(t, moved, yp, problem.p, u)
    assert np.linalg.norm(r_lin - r0) < 1e-3 * np.linalg.norm(r_moved - r0)


def test_the_chi_square_gate_is_the_closed_form():
    """For two degrees of freedom the chi-square quantile is -2 ln(1 - p)."""
    assert threshold(0.99, 2) == pytest.approx(-2 * math.log(0.01), rel=1e-12)
    assert threshold(1.0, 3) == math.inf
    lo, hi = band(2)
    assert lo == pytest.approx(-2 * math.log(1 - 0.025)) and hi == pytest.approx(-2 * math.log(0.025))


def test_an_update_of_the_toy_arm_is_the_scalar_kalman_update_and_stays_consistent():
    """One angle sample: the posterior variance of theta is that of a scalar Kalman
    filter, p R / (p + R) (P diagonal, theta measured directly), and the corrected state is
    consistent again (the residual at round-off of the solver's tolerances)."""
    scenario = load_scenario("toy_lift")
    model = Model.load(scenario.model)
    problem = prepare(model, scenario.params, scenario)
    diff = np.flatnonzero(~model.algebraic)
    p0 = np.array([(1e-3 if model.state_names[i] == "theta" else 1e-9) ** 2 for i in diff])
    ekf = ExtendedKalmanFilter(problem, np.diag(p0), np.zeros(len(model.input_names)), np.zeros(len(diff)), 1.0,
                               integration=0.0)
    theta = model.state_index["theta"]
    sensor = SensorModel("angle", ("theta",), 2e-3, 0.0, 0.0, np.array([0.0]), np.array([[0.0]]),
                         [("state", theta)], [None])
    z = np.array([ekf.y[theta] + 3e-3])
    ekf.update([(sensor, z)])
    j = list(diff).index(theta)
    R = 4e-6
    assert ekf.covariance()[j, j] == pytest.approx(1e-6 * R / (1e-6 + R), rel=1e-6)
    assert ekf.y[theta] - problem.y0[theta] == pytest.approx(3e-3 * 1e-6 / (1e-6 + R), rel=1e-4)
    r = problem.backend.residual(ekf.t, ekf.y, ekf.yp, problem.p, problem.inputs(ekf.t))
    r0 = problem.backend.residual(problem.t0, problem.y0, problem.yp0, problem.p, problem.inputs(problem.t0))
    assert np.max(np.abs(r)) <= max(10 * np.max(np.abs(r0)), 1e-6)


def test_the_warning_is_the_first_time_the_lower_bound_falls_below_the_threshold():
    from dualsteer.estimation.tipover import WheelLoads
    t = np.array([0.0, 0.1, 0.2, 0.3])
    loads = np.array([[1.0, 0.9], [0.8, 0.5], [0.7, 0.35], [0.6, 0.1]])
    sd = np.array([[0.01, 0.01], [0.01, 0.01], [0.01, 0.05], [0.01, 0.01]])
    w = WheelLoads(t, ["A", "B"], loads, sd, 0.3)
    assert list(w.margin) == [0.9, 0.5, 0.35, 0.1]
    assert w.lower[2] == pytest.approx(0.25)          # 0.35 - 2 x 0.05
    assert w.warning_time == 0.2                       # before the margin itself (0.1 at 0.3 s)
    assert w.smallest() == {"value": 0.1, "sd": 0.01, "time": 0.3, "wheel": "B"}
    assert WheelLoads(t, ["A", "B"], loads, sd, 0.05).warning_time is None
