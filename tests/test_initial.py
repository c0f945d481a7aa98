"""Newton of the initial conditions (runtime/solvers/initial.py): it stops at the
residual's round-off floor even where a nearly singular direction keeps its
steps from shrinking, and still fails where the residual is not small; the
derivatives of the settled, consistent state with respect to parameters agree
with central differences of the whole solve."""
import numpy as np
import pytest
from dualsteer.runtime.solvers import initial as ic


def _system(floor):
    """r = (z0 - 1, floor): the second row hardly depends on z1 (slope 1e-20 as the
    Jacobian says, nothing in the arithmetic), so each Newton step in z1 is huge
    and no step lowers the residual below ``floor``."""
    def fun(z):
        return np.array([z[0] - 1.0, floor])

    def jac(z):
        return np.array([[1.0, 0.0], [0.0, 1e-20]])
    return fun, jac


def test_newton_stops_at_the_round_off_floor():
    fun, jac = _system(1e-12)
    z, iterations = ic._newton(fun, jac, np.array([3.0, 0.0]))
    assert z[0] == pytest.approx(1.0, abs=1e-12)
    assert iterations <= 2 + ic.STALLED_ITERATIONS


def test_newton_fails_where_the_residual_stays_large():
    fun, jac = _system(1e-3)
    with pytest.raises(ic.InitialConditionError, match="did not converge"):
        ic._newton(fun, jac, np.array([3.0, 0.0]))


def test_derivatives_of_the_settled_state_agree_with_central_differences(tractor, tractor_numba, vega85):
    """Implicit-function theorem on settling and consistency against Richardson
    differences of consistent() (0.5 % and 0.25 % steps): a mass, a mass-centre
    coordinate, the tyre stiffness (settling) and the tyre radius (it also sets
    the wheel spin the scenario fixes)."""
    import dataclasses

    from dualsteer.runtime.files.scenario import load_scenario

    sc = load_scenario("headland_turn")
    u0 = np.zeros(len(tractor.input_names))
    p0 = vega85.vector()
    names = tractor.parameter_names
    keys = ["bodies.V2.mass", "bodies.V1.cm.x", "tyre.vertical_stiffness", "tyre.radius"]

    def solve(params):
        guess = ic.initial_guess(tractor, params, sc.initial)
        return ic.consistent(tractor, tractor_numba, params.vector(), u0, 0.0, guess, settle=True), guess

    def shifted(i, h):
        return dataclasses.replace(vega85, values={**vega85.values, names[i]: vega85.values[names[i]] + h})

    state, _ = solve(vega85)
    idx = [names.index(k) for k in keys]
    d_guess = np.zeros((tractor.n, len(keys)))
    for j, i in enumerate(idx):
        h = 1e-6 * abs(p0[i])
        d_guess[:, j] = (solve(shifted(i, h))[1] - solve(shifted(i, -h))[1]) / (2 * h)

    def d_residual(y, yp):      # the residual's own parameter derivative (central, smooth in p)
        cols = []
        for i in idx:
            h = 1e-6 * abs(p0[i])
            up, down = p0.copy(), p0.copy()
            up[i] += h
            down[i] -= h
            cols.append((tractor_numba.residual(0.0, y, yp, up, u0) - tractor_numba.residual(0.0, y, yp, down, u0))
                        / (2 * h))
        return np.column_stack(cols)

    dy, dyp = ic.derivatives(tractor, tractor_numba, state, p0, u0, 0.0, d_guess, d_residual, settle=True)
    for j, i in enumerate(idx):
        est = {}
        for rel in (5e-3, 2.5e-3):
            h = rel * abs(p0[i])
            up, down = solve(shifted(i, h))[0], solve(shifted(i, -h))[0]
            est[rel] = ((up.y - down.y) / (2 * h), (up.yp - down.yp) / (2 * h))
        for k, analytic in ((0, dy[:, j]), (1, dyp[:, j])):
            fd = (4 * est[2.5e-3][k] - est[5e-3][k]) / 3
            # y to the differences' accuracy; y' (rates of the pressures, up to 1e7 Pa/s) to 1e-3
            limit = (1e-7, 1e-3)[k]
            assert np.max(np.abs(analytic - fd)) <= limit * np.max(np.abs(fd)), (keys[j], k)
