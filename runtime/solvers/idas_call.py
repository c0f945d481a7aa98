"""One integration by CasADi's IDAS of the semi-explicit form
(:mod:`dualsteer.runtime.solvers.semi_explicit`; compiled C where a C compiler
exists, :mod:`dualsteer.runtime.solvers.casadi_c`) over a grid, with optional
forward sensitivities: the grid and the input coefficients per grid interval
(:func:`input_grid`), the options (:class:`IdasOptions`) and the call
(:func:`integrate`), which raises RuntimeError when IDAS fails.
"""
from __future__ import annotations

import dataclasses
import time
from collections import OrderedDict
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from ..interrupt import raise_if_pending
from .semi_explicit import N_COEF, SemiExplicit


def input_grid(profiles: list, times, breakpoints=()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integration grid (output times and breakpoints, sorted, from times[0]),
    the coefficient matrix ``U`` (N_COEF * n_inputs x grid intervals) and the
    index of each output time in the grid (grid[0] = times[0])."""
    times = np.asarray(times, dtype=float)
    t0, t1 = times[0], times[-1]
    stops = [b for p in profiles for b in p.breakpoints()] + list(breakpoints)
    pts = np.concatenate([times, [b for b in stops if t0 < b < t1]])
    grid = np.unique(np.round(pts, 12))
    mids = 0.5 * (grid[:-1] + grid[1:])
    U = np.zeros((N_COEF * len(profiles), len(mids)))
    for k, prof in enumerate(profiles):
        U[N_COEF * k:N_COEF * (k + 1)] = prof.coefficients(mids)
    where = np.searchsorted(grid, np.round(times, 12))
    return grid, U, where


@dataclass
class IdasOptions:
    rtol: float
    atol: float
    max_step: float
    max_steps: int
    linear_solver: str = "csparse"
    second_order_correction: bool = False

    def casadi(self) -> dict:
        # second_order_correction=False: the sensitivity corrector uses the
        # block-diagonal Jacobian of the augmented system (as IDAS's own
        # simultaneous corrector does), 4 to 5 x cheaper per step than CasADi's
        # exact block-triangular one (second derivatives, jtimesF forward);
        # :func:`integrate` falls back to the exact one when the corrector fails.
        return {"abstol": self.atol, "reltol": self.rtol, "max_num_steps": self.max_steps,
                "calc_ic": True, "max_step_size": self.max_step, "suppress_algebraic": True,
                "linear_solver": self.linear_solver, "second_order_correction": self.second_order_correction}


@dataclass
class IdasSolution:
    grid: np.ndarray           # integration grid (grid[0] = t0)
    U: np.ndarray              # input coefficients per grid interval
    X: np.ndarray              # nx x len(grid) - 1 (at grid[1:])
    Z: np.ndarray
    stats: dict
    dX: np.ndarray | None = None      # nx x ndir x (len(grid) - 1)
    dZ: np.ndarray | None = None
    compiled: bool = False
    wall: float = 0.0


_AUGMENTED: OrderedDict = OrderedDict()    # the newest augmented integrators, by oracle, grid and options
AUGMENTED_KEPT = 8


def _augmented_integrator(oracle, t0: float, tout: list[float], options: dict, k: int):
    """CasADi's integrator of the DAE and k forward directions (option nfwd),
    kept for the next call with the same oracle, grid and options (building
    it takes 20 ms for the tractor; a fit integrates the same tests again and
    again)."""
    import casadi as ca

    key = (id(oracle), oracle.name(), float(t0), tuple(tout), repr(sorted(options.items())), k)
    hit = _AUGMENTED.get(key)
    if hit is not None and hit[0] is oracle:
        _AUGMENTED.move_to_end(key)
        return hit[1]
    integ = ca.integrator(f"fsens{k}_idas", "idas", oracle, float(t0), tout, {**options, "nfwd": k})
    _AUGMENTED[key] = (oracle, integ)
    while len(_AUGMENTED) > AUGMENTED_KEPT:
        _AUGMENTED.popitem(last=False)
    return integ


@contextmanager
def _unguarded():
    """Around an IDAS call: a failure that is a Ctrl-C raises ``Interrupted``."""
    try:
        yield
    except RuntimeError:
        raise_if_pending()
        raise


def integrate(form: SemiExplicit, p, x0, z0, grid, U, opts: IdasOptions, compiled=None,
              directions=None, dx0=None, dz0=None, per_step: bool = True, guard=_unguarded) -> IdasSolution:
    """IDAS over ``grid`` from (x0, z0).  With ``directions`` (n_params x k
    seeds of p) and ``dx0`` (nx x k, the initial states' derivatives along the
    same directions) also the forward sensitivities (IDAS's augmented system,
    all in error control), their equations linearised once per step
    (``per_step``, see :mod:`dualsteer.runtime.solvers.casadi_fwd`) or at every Newton
    iterate.  Raises RuntimeError when IDAS fails.  ``wall``: the integration's
    wall time (after the compiled library is loaded).  ``guard()``: a context
    manager around the integrator's evaluation alone (not the conversions of
    its results), e.g. the wall-clock limit's."""
    if len(grid) < 2:           # casadi.integrator(..., tout=[]) crashes the process (exit 139)
        raise ValueError("idas_call.integrate: the grid needs at least one time after its start")
    x0 = np.asarray(x0, dtype=float).reshape(-1, 1)
    z0 = np.asarray(z0, dtype=float).reshape(-1, 1)
    p = np.asarray(p, dtype=float).reshape(-1, 1)
    if directions is None:
        sol = _plain(form, p, x0, z0, grid, U, opts, compiled, guard)
    else:
        sol = _augmented(form, p, x0, z0, grid, U, opts, compiled, np.asarray(directions, dtype=float), dx0, dz0,
                         per_step, guard)
    return sol


def _plain(form, p, x0, z0, grid, U, opts, compiled, guard) -> IdasSolution:
    import casadi as ca

    from .casadi_c import dae_function

    oracle, is_compiled = dae_function(form.model, form.functions, compiled, "plain")
    tic = time.perf_counter()
    integ = ca.integrator("idas", "idas", oracle, float(grid[0]), [float(g) for g in grid[1:]], opts.casadi())
    with guard():
        out = integ(x0=x0, z0=z0, p=p, u=U)
    return IdasSolution(np.asarray(grid), U, np.asarray(out["xf"]), np.asarray(out["zf"]), _stats(integ.stats()),
                        compiled=is_compiled, wall=time.perf_counter() - tic)


def _augmented(form, p, x0, z0, grid, U, opts, compiled, D, dx0, dz0, per_step, guard) -> IdasSolution:
    """The nominal run and k forward directions (the columns of D) in one augmented integration."""
    import casadi as ca

    from . import casadi_fwd
    from .casadi_c import dae_function, sensitivity_library_path

    selected = np.flatnonzero(np.any(D != 0, axis=1))
    oracle, is_compiled = dae_function(form.model, form.functions, compiled, "sensitivity", selected)
    if is_compiled:
        casadi_fwd.set_per_step(sensitivity_library_path(form.model, selected, form.functions), per_step)
    tic = time.perf_counter()
    tout = [float(g) for g in grid[1:]]
    k = D.shape[1]
    dx0 = np.zeros((len(x0), k)) if dx0 is None else np.asarray(dx0, dtype=float)
    dz0 = np.zeros((len(z0), k)) if dz0 is None else np.asarray(dz0, dtype=float)
    nt = U.shape[1]
    Ua = np.zeros((U.shape[0], nt * (1 + k)))
    Ua[:, ::1 + k] = U
    args = dict(x0=np.hstack([x0, dx0]), z0=np.hstack([z0, dz0]), p=np.hstack([p, D]), u=Ua)
    # the augmented integrator itself (option nfwd: what Integrator::forward(k) builds, without
    # the wrapper that splits every input by grid point, 20 ms for 300 points and 10 directions);
    # inputs: [nominal, direction 1, ..., direction k] side by side, u interleaved per interval
    aug = _augmented_integrator(oracle, float(grid[0]), tout, opts.casadi(), k)
    exact_used = False
    try:
        with guard():
            out = aug(**args)
    except RuntimeError:
        if opts.second_order_correction:
            raise
        exact = dataclasses.replace(opts, second_order_correction=True)
        oracle, is_compiled = dae_function(form.model, form.functions, compiled, "exact")
        aug = ca.integrator(f"fsens{k}_idas", "idas", oracle, float(grid[0]), tout, {**exact.casadi(), "nfwd": k})
        with guard():
            out = aug(**args)
        exact_used = True
    xf = np.asarray(out["xf"]).reshape(len(x0), nt, 1 + k)
    zf = np.asarray(out["zf"]).reshape(len(z0), nt, 1 + k)
    sol = IdasSolution(np.asarray(grid), U, xf[:, :, 0], zf[:, :, 0], _stats(aug.stats()),
                       dX=np.transpose(xf[:, :, 1:], (0, 2, 1)), dZ=np.transpose(zf[:, :, 1:], (0, 2, 1)),
                       compiled=is_compiled)
    sol.stats["exact_corrector"] = exact_used
    sol.wall = time.perf_counter() - tic
    return sol


def _stats(st: dict) -> dict:
    fwd = sum(int(v) for key, v in st.items() if key.startswith("n_call_fwd"))
    return {"steps": int(st.get("nsteps", 0)), "residual_evaluations": int(st.get("n_call_daeF", 0)),
            "jacobian_evaluations": int(st.get("n_call_jacF", 0)), "sensitivity_evaluations": fwd,
            "error_test_failures": int(st.get("netfails", 0))}
