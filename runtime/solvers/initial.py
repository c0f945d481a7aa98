"""Consistent initial conditions, computed here rather than by IDA's own
initial-condition search (which can fail on this kind of DAE).

1. Independent states from the scenario (pose, speed, articulation and steer
   angles, pressures); wheels rolling at the given speed.
2. Static settling (``settle = true``): with everything at rest, Newton on the
   model's settle unknowns (the tractor's height, pitch and roll on its tyres),
   the dependent coordinates and the loop forces, so that the dynamic equations
   of the settle speeds and of the dependent speeds and the loop closures hold.
3. Consistency: Newton on all algebraic states and the derivatives of the
   differential states so that F(t0, y, y') = 0 to round-off (loop closures to
   better than 1e-10 m).

:func:`derivatives` differentiates the result with respect to parameters by the
implicit-function theorem on the same two systems (forward sensitivities start
from it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Model


class InitialConditionError(RuntimeError):
    pass


@dataclass
class InitialState:
    y: np.ndarray
    yp: np.ndarray
    settle_iterations: int
    consistency_iterations: int
    max_residual: dict
    rest: np.ndarray | None = None      # the settled state at rest (speeds 0) where step 2 holds


STALLED_ITERATIONS = 5
RESTART_FRACTION = 1e-3      # a re-start's consistency Newton stops at this fraction of the tolerances
ROUND_OFF_RESIDUAL = 1e-9    # [residual norm] below this a residual that no step lowers is converged


def _newton(fun, jac, z0, tol=1e-13, max_iter=60, what="system", small=None):
    """Newton with a simple backtracking on the residual norm; converged when
    every step is below ``tol`` (relative to 1 + |z|), or ``small(step, z)``."""
    z = z0.copy()
    r = fun(z)
    best, best_norm, norms = z, np.linalg.norm(r), []
    for it in range(1, max_iter + 1):
        J = jac(z)
        try:
            dz = np.linalg.lstsq(J, -r, rcond=None)[0] if J.shape[0] != J.shape[1] \
                else np.linalg.solve(J, -r)
        except np.linalg.LinAlgError as exc:
            raise InitialConditionError(f"{what}: singular Jacobian ({exc})") from None
        step = 1.0
        norm0 = np.linalg.norm(r)
        for _ in range(30):
            z_new = z + step * dz
            r_new = fun(z_new)
            if np.all(np.isfinite(r_new)) and np.linalg.norm(r_new) <= max(norm0, 1e-300) * (1 - 1e-4 * step) \
                    or np.linalg.norm(r_new) < 1e-14:
                break
            step *= 0.5
        z, r = z_new, r_new
        if small(step * dz, z) if small is not None else np.all(np.abs(step * dz) <= tol * (1.0 + np.abs(z))):
            return z, it
        # At the residual's round-off floor the line search still accepts steps that lower
        # the norm by round-off, and in a nearly singular direction (a state the residual
        # hardly depends on) those steps need not shrink: stop at the best point once the
        # residual, already tiny, has not halved in STALLED_ITERATIONS iterations (Newton
        # away from the floor gains orders of magnitude per iteration).
        norms.append(np.linalg.norm(r))
        if norms[-1] < best_norm:
            best, best_norm = z, norms[-1]
        if (len(norms) > STALLED_ITERATIONS and best_norm <= ROUND_OFF_RESIDUAL
                and best_norm > 0.5 * norms[-1 - STALLED_ITERATIONS]):
            return best, it
    raise InitialConditionError(f"{what}: Newton did not converge in {max_iter} iterations "
                                f"(residual {np.linalg.norm(r):.3e})")


_MASS_KEYS: dict = {}     # id(model) -> (model, the keys of its bodies' masses)


def _mass_keys(model: Model) -> list[str]:
    """The parameter keys of the bodies' masses (kept per model: a fit asks for many guesses)."""
    hit = _MASS_KEYS.get(id(model))
    if hit is None or hit[0] is not model:
        hit = _MASS_KEYS[id(model)] = (model, [n for n in model.parameter_names if n.endswith(".mass")])
    return hit[1]


def initial_guess(model: Model, params, initial) -> np.ndarray:
    """State vector from the scenario's initial block (before settling)."""
    idx = model.state_index
    y = np.zeros(model.n)
    base, wheels = model.vehicle.base, model.vehicle.wheels
    if base is not None:
        y[idx[base.x]], y[idx[base.y]] = initial.position
        y[idx[base.yaw]] = initial.heading
        y[idx[base.vx]] = initial.speed
        for w in wheels:                      # rolling at the speed
            y[idx[w.spin_rate]] = initial.speed / params.get(w.tyre["radius"])
        if wheels:
            # start slightly pressed into the ground so that every tyre carries load
            stiffness = sum(params.get(w.tyre["vertical_stiffness"]) for w in wheels)
            weight = sum(params.values[n] for n in _mass_keys(model)) * params.get("gravity")
            # a tyre radius other than the design wheel-centre height lowers (raises) the body by the difference
            drop = float(np.mean([params.get(f"bodies.{w.body}.cm")[2] - params.get(w.tyre["radius"])
                                  for w in wheels])) if all(f"bodies.{w.body}.cm" in model.parameter_keys
                                                            for w in wheels) else 0.0
            y[idx[base.z]] = -drop - weight / stiffness - max(params.get(w.tyre["contact_width"]) for w in wheels)
        if "terrain.slope" in model.parameter_keys:
            _on_the_plane(y, idx, base, params, initial)
    tank = params.get("circuit.tank_pressure") if "circuit.tank_pressure" in model.parameter_keys else 0.0
    pressure = tank if initial.pressure is None else initial.pressure
    for i in model.states_in("x"):
        if model.manifest["states"][i]["unit"] == "Pa":
            y[i] = pressure
    for name, value in initial.states.items():
        y[idx[name]] = value
    return y


def _on_the_plane(y, idx, base, params, initial) -> None:
    """Start a vehicle on a sloped ground plane (model tractor_terrain) lying on
    it: its base body's z axis along the plane's normal, its reference point at
    the plane's height (the bumps are left to the settling)."""
    slope, rise = params.get("terrain.slope"), params.get("terrain.slope_heading")
    t = np.tan(slope)
    normal = np.array([-t * np.cos(rise), -t * np.sin(rise), 1.0]) / np.sqrt(1.0 + t * t)
    heading = initial.heading
    c, s = np.cos(heading), np.sin(heading)
    n = np.array([c * normal[0] + s * normal[1], -s * normal[0] + c * normal[1], normal[2]])
    # z-y-x angles with R e_z = normal: R_y(pitch) R_x(roll) e_z = (cos r sin p, -sin r, cos r cos p)
    y[idx[base.roll]] = -np.arcsin(n[1])
    y[idx[base.pitch]] = np.arctan2(n[0], n[2])
    x0, y0 = initial.position
    ground = t * (x0 * np.cos(rise) + y0 * np.sin(rise))
    y[idx[base.z]] = ground + y[idx[base.z]] / normal[2]


def _settle_system(model: Model) -> tuple[np.ndarray, np.ndarray]:
    """Unknowns (state indices) and equations (residual rows) of the static settling."""
    idx = model.state_index
    speeds = model.manifest["speed_order"]
    dyn_rows = model.rows("dynamic")
    unknowns = [idx[s] for s in model.manifest["settle"]["unknowns"]]
    rows = [dyn_rows[speeds.index(s)] for s in model.manifest["settle"]["speeds"]]
    u_dep_rows = [dyn_rows[speeds.index(model.state_names[i])] for i in model.states_in("u_dep")]
    cols = np.array(unknowns + list(model.states_in("q_dep")) + list(model.states_in("lambda")), dtype=int)
    eq = np.array(rows + list(model.rows("position")) + u_dep_rows, dtype=int)
    return cols, eq


def _at_rest(model: Model, y) -> np.ndarray:
    y_rest = y.copy()
    y_rest[model.states_in("u", "u_dep", "a_dep")] = 0.0
    return y_rest


def consistent(model: Model, backend, p, u, t0, y, settle=True, tolerance=None) -> InitialState:
    """The consistent state at ``t0`` from ``y`` (see the module's docstring).
    ``tolerance``: None (Newton to round-off), or (rtol, atol per state) of an
    integrator (a re-start from a solution's state): the consistency Newton
    stops when its steps are below a thousandth of them (the derivatives of a
    differential state measured by its own tolerance, as IDA's initial-condition
    search does)."""
    n = model.n
    alg = np.flatnonzero(model.algebraic)
    diff = np.flatnonzero(~model.algebraic)
    y = y.copy()
    settle_it = 0

    rest = None
    if settle and model.manifest["settle"]["unknowns"]:
        cols, eq = _settle_system(model)
        y_rest = _at_rest(model, y)
        zeros = np.zeros(n)

        def fun(z):
            yy = y_rest.copy()
            yy[cols] = z
            return backend.residual(t0, yy, zeros, p, u)[eq]

        def jac(z):
            yy = y_rest.copy()
            yy[cols] = z
            return backend.iteration_matrix(t0, yy, zeros, p, u, 0.0)[np.ix_(eq, cols)]

        try:
            z, settle_it = _newton(fun, jac, y_rest[cols], what="static settling")
        except InitialConditionError as exc:
            if "terrain.slope" in model.parameter_names:
                slope = float(np.degrees(p[model.parameter_names.index("terrain.slope")]))
                raise InitialConditionError(f"{exc}: no static equilibrium on the wheels on this ground "
                                            f"(terrain.slope {slope:.1f} deg; the settling holds height, pitch "
                                            "and roll with the tyres' side forces at zero; `dualsteer tipover` "
                                            "gives the slope at which the tractor tips; initial.settle = false "
                                            "drops it onto the slope instead)") from None
            raise
        y[cols] = z
        rest = y_rest.copy()
        rest[cols] = z

    # consistency: algebraic states and derivatives of the differential states
    yp = np.zeros(n)

    def split(z):
        yy, yyp = y.copy(), yp.copy()
        yy[alg] = z[:len(alg)]
        yyp[diff] = z[len(alg):]
        return yy, yyp

    def fun(z):
        yy, yyp = split(z)
        return backend.residual(t0, yy, yyp, p, u)

    def jac(z):
        yy, yyp = split(z)
        J0 = backend.iteration_matrix(t0, yy, yyp, p, u, 0.0)
        J1 = backend.iteration_matrix(t0, yy, yyp, p, u, 1.0)
        return np.hstack([J0[:, alg], (J1 - J0)[:, diff]])

    small = None
    if tolerance is not None:
        rtol, atol = tolerance
        floor = RESTART_FRACTION * np.concatenate([atol[alg], atol[diff]])

        def small(dz, z):
            return bool(np.all(np.abs(dz) <= floor + RESTART_FRACTION * rtol * np.abs(z)))

    z, cons_it = _newton(fun, jac, np.concatenate([y[alg], yp[diff]]), what="consistent initial conditions",
                         small=small)
    y, yp = split(z)
    res = backend.residual(t0, y, yp, p, u)
    kinds = model.row_kinds
    worst = {k: float(np.max(np.abs(res[kinds == k]))) for k in np.unique(kinds)}
    if worst.get("position", 0.0) > 1e-10:
        raise InitialConditionError(f"loop closure residual {worst['position']:.2e} m after Newton")
    return InitialState(y, yp, settle_it, cons_it, worst, rest)


def _solve(A, B):
    return np.linalg.solve(A, B) if A.shape[0] == A.shape[1] else np.linalg.lstsq(A, B, rcond=None)[0]


def derivatives(model: Model, backend, state: InitialState, p, u, t0, d_guess, d_residual,
                settle=True) -> tuple[np.ndarray, np.ndarray]:
    """d y0 / d s and d y0' / d s (n x k) of :func:`consistent`'s result along k
    parameter directions s, by the implicit-function theorem at the converged
    point: for each of its systems G(w, s) = 0, dw/ds = -(dG/dw)^-1 dG/ds, with
    the exact Jacobians of ``backend``.

    ``d_guess`` (n x k): derivatives of the initial guess (the states the
    scenario fixes, e.g. wheel spin = speed / tyre radius); ``d_residual(y, yp)``
    -> n x k: the residual's partial derivatives along the directions at (y, y')."""
    n = model.n
    alg = np.flatnonzero(model.algebraic)
    diff = np.flatnonzero(~model.algebraic)
    dy = np.array(d_guess, dtype=float, copy=True)
    if settle and model.manifest["settle"]["unknowns"]:
        if state.rest is None:
            raise ValueError("derivatives: the state was not settled (consistent(..., settle=True))")
        cols, eq = _settle_system(model)
        rest = state.rest
        d_rest = _at_rest(model, dy)
        d_rest[cols] = 0.0
        zeros = np.zeros(n)
        J = backend.iteration_matrix(t0, rest, zeros, p, u, 0.0)
        rhs = d_residual(rest, zeros)[eq] + J[eq] @ d_rest
        dy[cols] = -_solve(J[np.ix_(eq, cols)], rhs)
    J0 = backend.iteration_matrix(t0, state.y, state.yp, p, u, 0.0)
    J1 = backend.iteration_matrix(t0, state.y, state.yp, p, u, 1.0)
    A = np.hstack([J0[:, alg], (J1 - J0)[:, diff]])
    rhs = d_residual(state.y, state.yp) + J0[:, diff] @ dy[diff]
    dw = -_solve(A, rhs)
    dyp = np.zeros_like(dy)
    dy[alg] = dw[:len(alg)]
    dyp[diff] = dw[len(alg):]
    return dy, dyp
