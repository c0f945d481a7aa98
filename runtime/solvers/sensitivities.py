"""Forward sensitivities through IDAS (CasADi's augmented forward-sensitivity
system, the sensitivities in the error control): of every state and output
channel, to directions in parameter space and to the initial differential
state.

The initial state depends on the parameters too (static settling on the
tyres, consistent initial conditions): its derivatives follow from the
implicit-function theorem on the same two Newton systems
(:func:`dualsteer.runtime.solvers.initial.derivatives`, exact to round-off).
Seeds on the initial state move its differential states; the algebraic
states and y' follow by the same theorem on the consistency system (no
settling: the state is the one given).  IDAS integrates the sensitivities
with the model's compiled C, including the forward derivative that its
sensitivity equations evaluate per direction
(:mod:`dualsteer.runtime.solvers.casadi_fwd`: daeF's Jacobian, once per step at the
step's prediction, or with ``per_step=False`` at every Newton iterate,
times the seeds; one small library per set of parameters, compiled on first
use), on the form of :func:`dualsteer.runtime.solvers.semi_explicit.semi_explicit_dae`
made for it (``sparse_lu``).  Output channels: the forward derivative of the
model's output function along (dx, dz, dp) at every output time, in one
compiled call.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from functools import cache

import numpy as np

from ..interrupt import raise_if_pending
from ..model import Model
from . import casadi_c, casadi_points, idas_call
from . import initial as ic
from .semi_explicit import semi_explicit_dae
from .solution import Failure, FailureKind, Solution, Statistics


@dataclass(frozen=True)
class Sensitivities:
    """What to differentiate.  ``parameters`` (n_params x k): each column a
    direction d p / d s in parameter space (e.g. 1 on the entries of tied
    parameters); ``scale`` (k): each direction's size (IDAS integrates the
    sensitivities to ``scale`` x the direction, so that they have the size of
    the states; default: the largest |p| it moves, 1 for 0); ``initial_state``
    (n x m): seeds of y0 (its differential states; the algebraic states and
    y' follow); ``per_step``: the sensitivity equations linearised once per
    IDAS step (at its prediction) or at every Newton iterate."""

    parameters: np.ndarray | None = None
    initial_state: np.ndarray | None = None
    scale: np.ndarray | None = None
    per_step: bool = True


@dataclass
class SensitivityResult:
    """``d_states[j, i, c]`` = d state i / d column c at time t[j] (the
    parameter directions first, then the initial-state seeds); ``d_outputs``
    likewise for the output channels.  Units: channel unit per unit of the
    direction."""

    d_states: np.ndarray
    d_outputs: np.ndarray


def sensitivity_library_compiled(model: Model, selected) -> bool:
    """Whether the compiled library of sensitivities to the parameters
    ``selected`` (indices into p) exists (it is built on first use, once per set)."""
    functions = semi_explicit_dae(model, sparse_lu=True).functions
    return casadi_c.sensitivity_library_path(model, sorted(int(i) for i in selected), functions).exists()


@cache
def _residual_along_p(name: str, k: int):
    """(t, y, y', p, u, dp) -> dF/dp dp: the residual's forward derivative along
    k parameter directions, the columns of dp (CasADi SX, built once per model,
    k and process; one call for all directions)."""
    import casadi as ca

    model = Model.load(name)
    t, y, yp, p, u = model.casadi().symbols()
    dp = ca.SX.sym("dp", p.numel(), k)
    res = model.casadi().residual_expr(t, y, yp, p, u)
    return ca.Function("residual_along_p", [t, y, yp, p, u, dp], [ca.jtimes(res, p, dp)])


def _guess_derivatives(problem, D, scale) -> np.ndarray:
    """d y_guess / d s (n x k): the states the scenario fixes follow the initial
    guess (e.g. wheel spin = speed / tyre radius), whose derivatives are
    central differences of that closed-form guess (0 when the state was given)."""
    model, params = problem.model, problem.params
    k = D.shape[1]
    d_guess = np.zeros((model.n, k))
    if problem.start is None or params is None:
        return d_guess
    names = model.parameter_names
    base = ic.initial_guess(model, params, problem.start)
    for j in range(k):
        h = 1e-6 * max(scale[j], 1.0)
        entries = np.flatnonzero(D[:, j])
        guesses = []
        for sign in (1.0, -1.0):
            values = dict(params.values)
            for i in entries:
                values[names[i]] = values[names[i]] + sign * h * D[i, j]
            guesses.append(ic.initial_guess(model, dataclasses.replace(params, values=values), problem.start))
            if sign > 0 and np.array_equal(guesses[0], base):
                break           # the guess does not depend on this direction (most do not)
        if len(guesses) == 2:
            d_guess[:, j] = (guesses[0] - guesses[1]) / (2 * h)
    return d_guess


def initial_derivatives(problem, D=None, S=None, scale=None) -> tuple[np.ndarray, np.ndarray]:
    """d y0 / d c and d y0' / d c (n x (k + m)) for the k parameter directions
    (columns of D) and the m seeds of y0 (columns of S)."""
    model, p, t0 = problem.model, problem.p, problem.t0
    u0 = problem.inputs(t0)
    state = problem.initial or ic.InitialState(problem.y0, problem.yp0, 0, 0, {})
    blocks = []
    if D is not None and D.shape[1]:
        along = _residual_along_p(model.name, D.shape[1])

        def d_residual(y, yp):
            return np.asarray(along(t0, y, yp, p, u0, D))

        blocks.append(ic.derivatives(model, problem.backend, state, p, u0, t0, _guess_derivatives(problem, D, scale),
                                     d_residual, settle=problem.settle))
    if S is not None and S.shape[1]:
        seeds = np.where(model.algebraic[:, None], 0.0, np.asarray(S, dtype=float))
        zero = np.zeros((model.n, S.shape[1]))
        blocks.append(ic.derivatives(model, problem.backend, state, p, u0, t0, seeds, lambda y, yp: zero,
                                     settle=False))
    return np.hstack([b[0] for b in blocks]), np.hstack([b[1] for b in blocks])


def _request(problem, request: Sensitivities):
    n_p = len(problem.p)
    D = np.zeros((n_p, 0)) if request.parameters is None else np.asarray(request.parameters, dtype=float)
    D = D.reshape(n_p, -1)
    S = np.zeros((problem.model.n, 0)) if request.initial_state is None else \
        np.asarray(request.initial_state, dtype=float).reshape(problem.model.n, -1)
    if request.scale is not None:
        scale = np.asarray(request.scale, dtype=float)
    else:
        scale = np.array([max((abs(problem.p[i]) for i in np.flatnonzero(D[:, j])), default=0.0) or 1.0
                          for j in range(D.shape[1])])
    return D, S, scale


def solve(problem, times, request: Sensitivities, compiled=None) -> Solution:
    """The run of ``problem`` over ``times`` with the sensitivities of
    ``request`` (CasADi/IDAS); a failure of IDAS is the Solution's failure
    (the points: the start only)."""
    model = problem.model
    form = semi_explicit_dae(model, sparse_lu=True)
    D, S, scale = _request(problem, request)
    k, m = D.shape[1], S.shape[1]
    c = k + m
    tic = time.perf_counter()
    if c:
        try:
            dy0, dyp0 = initial_derivatives(problem, D, S, scale)
        except ic.InitialConditionError as exc:
            return _failed(problem, f"initial conditions: {exc}", FailureKind.INITIAL_CONDITIONS)
    ic_time = problem.initial_time + time.perf_counter() - tic
    x0, z0 = form.pack(problem.y0, problem.yp0)
    grid, U, where = idas_call.input_grid(problem.profiles, times, problem.breakpoints)
    opts = problem.options
    idas_opts = idas_call.IdasOptions(opts.rtol, opts.atol, opts.max_step, opts.max_steps)
    # IDAS integrates the sensitivities to scaled directions (value * d/d value; 1 * d/d value for a
    # value 0), so that all have the size of the states
    sizes = np.concatenate([scale, np.ones(m)])
    Dint = np.hstack([D * scale, np.zeros((len(problem.p), m))]) if c else None
    dx0 = dz0 = None
    if c:
        dx0 = np.column_stack([form.pack(dy0[:, j], dyp0[:, j])[0] * sizes[j] for j in range(c)])
        dz0 = np.column_stack([form.pack(dy0[:, j], dyp0[:, j])[1] * sizes[j] for j in range(c)])
    try:
        sol = idas_call.integrate(form, problem.p, x0, z0, grid, U, idas_opts, compiled, directions=Dint, dx0=dx0,
                                  dz0=dz0, per_step=request.per_step)
    except RuntimeError as exc:
        raise_if_pending()
        lines = [ln for ln in str(exc).strip().splitlines() if ln.strip()]
        return _failed(problem, lines[-1] if lines else str(exc), FailureKind.SOLVER_ERROR)
    return _assemble(problem, form, times, where, sol, (dx0, dz0, Dint, dy0 if c else None), sizes, (k, m),
                     {"ic_time": ic_time, "per_step": request.per_step, "compiled": compiled})


def _failed(problem, cause, kind) -> Solution:
    stats = Statistics("SUNDIALS IDAS (CasADi), forward sensitivities")
    return Solution(problem, np.array([problem.t0]), problem.y0[None, :], problem.yp0[None, :], stats,
                    Failure(problem.t0, cause, kind))


def _assemble(problem, form, times, where, sol, seeds, sizes, km, info) -> Solution:
    """The Solution from IDAS's (x, z) and their sensitivities at the output times."""
    model = problem.model
    dx0, dz0, Dint, dy0 = seeds
    k, m = km
    c = k + m
    # every output time, t0 included: (x, z), and the input coefficients of the interval that starts there
    cols = where[1:] - 1
    npts = len(times)
    x0, z0 = form.pack(problem.y0, problem.yp0)
    X = np.column_stack([x0, sol.X[:, cols]])
    Z = np.column_stack([z0, sol.Z[:, cols]])
    T = np.concatenate([[sol.grid[0]], sol.grid[where[1:]]])
    Uc = np.column_stack([sol.U[:, :1], sol.U[:, cols]])
    if c:      # seeds: column j c + d is time j, direction d
        dX = np.concatenate([dx0[:, :, None], sol.dX[:, :, cols]], axis=2).transpose(0, 2, 1).reshape(form.nx, -1)
        dZ = np.concatenate([dz0[:, :, None], sol.dZ[:, :, cols]], axis=2).transpose(0, 2, 1).reshape(form.nz, -1)
    else:
        dX = dZ = Dint = None
    tic = time.perf_counter()
    outs, douts, Y, YP = _at_points(form, c, Dint, problem.p, info["compiled"], T, X, Z, Uc, dX, dZ)
    outputs_time = time.perf_counter() - tic
    y = np.column_stack([problem.y0, Y[:, 1:]]).T
    yp = np.column_stack([problem.yp0, YP[:, 1:]]).T
    nout = len(model.output_names)
    d_states = np.zeros((npts, model.n, c))
    d_outputs = np.zeros((npts, nout, c))
    if c:
        d_states[0] = dy0
        # every output time and direction in one call: columns (time j, direction d) -> j c + d
        block = form.unpack(sol.dX[:, :, cols].transpose(0, 2, 1).reshape(form.nx, -1),
                            sol.dZ[:, :, cols].transpose(0, 2, 1).reshape(form.nz, -1))
        d_states[1:] = block.reshape(model.n, len(cols), c).transpose(1, 0, 2) / sizes
        d_outputs[:] = np.transpose(douts.reshape(nout, npts, c), (1, 0, 2)) / sizes
    engine = "compiled C" if sol.compiled else "virtual machine"
    extra = {"exact_corrector": sol.stats["exact_corrector"]} if "exact_corrector" in sol.stats else {}
    extra.update({"linearised": "per step" if (info["per_step"] and sol.compiled) else "per point",
                  "directions": c, "initial_conditions_time": info["ic_time"], "outputs_time": outputs_time})
    opts = problem.options
    stats = Statistics(f"SUNDIALS IDAS (CasADi, {engine}), forward sensitivities", sol.stats["steps"],
                       sol.stats["residual_evaluations"], sol.stats["jacobian_evaluations"], sol.wall,
                       opts.rtol, opts.atol, opts.max_step, error_test_failures=sol.stats["error_test_failures"],
                       sensitivity_evaluations=sol.stats["sensitivity_evaluations"], engine=engine, extra=extra)
    return Solution(problem, np.asarray(times, dtype=float), y, yp, stats,
                    sensitivities=SensitivityResult(d_states, d_outputs), known_outputs=outs.T)


def _at_points(form, k, D, p, compiled, T, X, Z, U, dX, dZ):
    """Output channels, y and y' at the columns of (T, X, Z, U) and, with seeds
    dX, dZ (column j k + d: point j, direction d) and D, the output
    sensitivities: compiled (the library of this set of parameters, which IDAS
    has just used) or on CasADi's virtual machine."""
    n = X.shape[1]
    nout, ny = form.functions["outputs"].size1_out(0), form.functions["states"].size1_out(0)
    selected = np.flatnonzero(np.any(D != 0, axis=1)) if k else ()
    lib = casadi_c.sensitivity_functions(form.model, form.functions, selected, compiled) if k else None
    if lib is not None:
        return casadi_points.points(lib["path"], nout, ny, T, X, Z, p, U, dX, dZ, D, k=k)
    f = form.functions
    P = np.tile(np.reshape(p, (-1, 1)), (1, n))
    args = (T.reshape(1, -1), X, Z, P, U)
    outs = np.asarray(f["outputs"].map(n, "serial")(*args))
    Y, YP = (np.asarray(v) for v in f["states"].map(n, "serial")(*args))
    douts = None
    if k:
        def rep(a):
            return np.repeat(a, k, axis=1)

        douts = np.asarray(f["fwd1_outputs"].map(n * k, "serial")(
            *(rep(a) for a in args), rep(outs), np.zeros((1, n * k)), dX, dZ, np.tile(D, (1, n)),
            np.zeros((U.shape[0], n * k))))
    return outs, douts, Y, YP
