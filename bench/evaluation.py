"""One residual and one iteration-matrix evaluation of the full tractor: numba,
CasADi's virtual machine, CasADi compiled C, against sympy.lambdify (numpy,
cse=True) of the same expressions."""
from __future__ import annotations

import numpy as np

from .common import ROOT, flat_residual, median_time


def random_state(model, params, seed=0):
    rng = np.random.default_rng(seed)
    y = rng.normal(0, 0.1, model.n) * model.scales
    y[model.state_index["V1_z"]] = -1e-4          # tyres in contact
    yp = rng.normal(0, 0.1, model.n) * model.scales
    return 0.3, y, yp, params.vector(), np.array([100.0, 100.0, 0.0, 0.0, 0.5, 0.5])


def numba_times(model, state) -> dict:
    import numba

    mod = model.numba()
    t, y, yp, p, u = state
    ro = [a.copy() for a in (y, yp, p, u)]
    for a in ro:
        a.flags.writeable = False
    out, J = np.empty(model.n), np.empty((model.n, model.n))
    res, jac = mod.residual, mod.iteration_matrix

    @numba.njit
    def loop_residual(n, t, y, yp, p, u, out):
        for _ in range(n):
            res(t, y, yp, p, u, out)

    loop_residual(1, t, *ro, out)
    n = 20000
    return {"residual_python_call": median_time(lambda: res(t, *ro, out), 7, 2000),
            "residual_in_loop": median_time(lambda: loop_residual(n, t, *ro, out), 5) / n,
            "iteration_matrix": median_time(lambda: jac(t, *ro, 0.5, J), 7, 200)}


def casadi_times(model, state, library: str | None) -> dict:
    import casadi as ca
    from dualsteer.runtime.solvers import CasadiBackend
    be = CasadiBackend(model)
    t, y, yp, p, u = state
    f, fj = be.functions["residual"], be.functions["iteration_matrix"]
    out = {"vm_residual": median_time(lambda: f(t, y, yp, p, u), 7, 200),
           "vm_iteration_matrix": median_time(lambda: fj(t, y, yp, p, u, 0.5), 7, 50)}
    if library:
        fc = ca.external(f.name(), library)
        jc = ca.external(fj.name(), library)
        ref = np.asarray(f(t, y, yp, p, u)).ravel()
        got = np.asarray(fc(t, y, yp, p, u)).ravel()
        out["c_agrees"] = float(np.max(np.abs(got - ref)) / np.max(np.abs(ref)))
        out["c_residual"] = median_time(lambda: fc(t, y, yp, p, u), 7, 500)
        out["c_iteration_matrix"] = median_time(lambda: jc(t, y, yp, p, u, 0.5), 7, 100)
    return out


def lambdify_times(model, state) -> dict:
    """sympy.lambdify of the derived residual (definitions substituted, numpy,
    cse=True): the baseline a SymPy user writes first."""
    import time

    import sympy as sm
    from dualsteer.derive import smooth
    from dualsteer.derive.formulation import formulate
    from dualsteer.derive.models import MODELS
    tic = time.perf_counter()
    dae = formulate(MODELS[model.name].build())
    flat = flat_residual(dae)
    args = [dae.t] + dae.y + dae.yp + dae.p + dae.inputs
    f = sm.lambdify(args, flat, [smooth.python_functions(), "numpy"], cse=True)
    t_make = time.perf_counter() - tic
    t, y, yp, p, u = state
    vals = [t, *y, *yp, *p, *u]
    r = np.array(f(*vals), dtype=float)
    ref = np.empty(model.n)
    model.numba().residual(t, y, yp, p, u, ref)
    n = model.n

    def fd_iteration_matrix(c=0.5, h=1e-7):
        """dF/dy + c dF/dy' by forward differences of the lambdified residual
        (the Jacobian a lambdify user gets): 1 + 2n residual calls."""
        f0 = np.array(f(*vals), dtype=float)
        J = np.empty((n, n))
        for j in range(n):
            v = list(vals)
            v[1 + j] += h
            dy = (np.array(f(*v), dtype=float) - f0) / h
            v = list(vals)
            v[1 + n + j] += h
            dyp = (np.array(f(*v), dtype=float) - f0) / h
            J[:, j] = dy + c * dyp
        return J

    return {"residual": median_time(lambda: f(*vals), 5, 20), "build": t_make,
            "iteration_matrix_fd": median_time(fd_iteration_matrix, 3, 1),
            "agrees": float(np.max(np.abs(r - ref)) / np.max(np.abs(ref)))}


def run(library: str | None) -> dict:
    from dualsteer.runtime.files import load_parameters
    from dualsteer.runtime.model import Model
    model = Model.load("tractor")
    params = load_parameters(ROOT / "params" / "vega85.toml", model)
    state = random_state(model, params)
    return {"numba": numba_times(model, state), "casadi": casadi_times(model, state, library),
            "lambdify": lambdify_times(model, state)}
