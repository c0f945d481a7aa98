"""The CasADi/IDAS form of a model: one semi-explicit DAE per model (not per
scenario), the scenario's input profiles as piecewise coefficients, and the
integration with optional forward sensitivities.

The DAE ``dae(t, x, z, p, u) -> (ode, alg)`` (see :func:`semi_explicit_dae`)
takes the model inputs through ``u``: for every model input five coefficients
``(a, b, A, w, phi)`` of ``a + b t + A sin(w t + phi)``.  Each profile kind
(constant, step, ramp, sine, table, csv, measured samples) is exactly such a
function between its breakpoints, so the integration grid is the union of the
output times and the breakpoints, and ``u`` holds one column of coefficients
per grid interval (CasADi's piecewise-constant controls; IDAS restarts at a
change).  The DAE therefore never changes with the scenario, and its compiled
C (:mod:`dualsteer.runtime.solvers.casadi_c`) is built once per model.
"""
from __future__ import annotations

import dataclasses
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..interrupt import raise_if_pending
from ..model import Model

N_COEF = 5            # a, b, A, w, phi per model input
RATE_TIME = 0.01      # [s] the unit of time of the accelerations in z of the sensitivities' form


class SymbolicInput:
    """A model input as the coefficient expression ``a + b t + A sin(w t + phi)``."""

    def __init__(self, coef):
        self.coef = coef

    def casadi(self, t):
        import casadi as ca
        a, b, amp, w, phi = (self.coef[k] for k in range(N_COEF))
        return a + b * t + amp * ca.sin(w * t + phi)


def coefficients(profile, mids) -> np.ndarray:
    """The coefficients (a, b, A, w, phi) of ``profile`` on the grid intervals
    around the times ``mids`` (N_COEF x len(mids); an interval never contains a
    breakpoint of the profile)."""
    mids = np.asarray(mids, dtype=float)
    c = profile.coef
    kind = profile.kind
    out = np.zeros((N_COEF, len(mids)))
    if kind == "constant":
        out[0] = c[0]
    elif kind == "step":
        out[0] = np.where(mids < c[0], c[1], c[2])
    elif kind == "ramp":
        slope = (c[3] - c[2]) / (c[1] - c[0])
        inside = (mids > c[0]) & (mids < c[1])
        out[0] = np.where(mids <= c[0], c[2], np.where(mids >= c[1], c[3], c[2] - slope * c[0]))
        out[1] = np.where(inside, slope, 0.0)
    elif kind == "sine":
        on = mids >= c[4]
        out[0] = c[3]
        out[2], out[3], out[4] = (np.where(on, v, 0.0) for v in (c[0], c[1], c[2] - c[1] * c[4]))
    else:
        ts, vs = np.asarray(profile.times, dtype=float), np.asarray(profile.values, dtype=float)
        k = np.clip(np.searchsorted(ts, mids) - 1, 0, max(len(ts) - 2, 0))
        if len(ts) > 1:
            slope = (vs[k + 1] - vs[k]) / (ts[k + 1] - ts[k])
            inside = (mids > ts[0]) & (mids < ts[-1])
            out[0] = np.where(inside, vs[k] - slope * ts[k], np.where(mids <= ts[0], vs[0], vs[-1]))
            out[1] = np.where(inside, slope, 0.0)
        else:
            out[0] = vs[0]
    return out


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
        U[N_COEF * k:N_COEF * (k + 1)] = coefficients(prof, mids)
    where = np.searchsorted(grid, np.round(times, 12))
    return grid, U, where


@dataclass
class SemiExplicit:
    """The model's DAE in IDAS form and the maps between (y, y') and (x, z)."""

    model: Model
    functions: dict                   # name -> SX Function: dae, daeF, jacF, fwd1_daeF, outputs
    xi: np.ndarray                    # state index of each entry of x (differential)
    z_state: np.ndarray               # state index of each entry of z: an algebraic state, or
    z_is_rate: np.ndarray             # (where True) a speed whose derivative the entry is
    scale: np.ndarray                 # per state: one unit of its x (or algebraic z) entry
    z_unit: np.ndarray | None = None  # per z entry: the physical size of one unit (default: the state's
                                      # scale; for a rate, the speed's scale per second)

    def __post_init__(self):
        if self.z_unit is None:
            self.z_unit = self.scale[self.z_state].astype(float)

    @property
    def nx(self) -> int:
        return len(self.xi)

    @property
    def nz(self) -> int:
        return len(self.z_state)

    def pack(self, y, yp):
        s = self.scale
        zs = self.z_state
        return y[self.xi] / s[self.xi], np.where(self.z_is_rate, yp[zs], y[zs]) / self.z_unit

    def states_at(self, sol: "IdasSolution", p, profiles, points) -> tuple[np.ndarray, np.ndarray]:
        """y and y' (n x len(points)) at grid indices ``points`` (>= 1) of a solution."""
        cols = np.asarray(points, dtype=int) - 1
        U = sol.U[:, cols]
        f = self.functions["states"].map(len(cols), "serial")
        t = sol.grid[cols + 1].reshape(1, -1)
        Y, YP = f(t, sol.X[:, cols], sol.Z[:, cols], np.tile(np.reshape(p, (-1, 1)), (1, len(cols))), U)
        return np.asarray(Y), np.asarray(YP)

    def unpack(self, X, Z):
        """States (n x k) from X (nx x k) and Z (nz x k); also for sensitivities."""
        X = np.atleast_2d(np.asarray(X, dtype=float).T).T if np.ndim(X) == 1 else np.asarray(X, dtype=float)
        Z = np.atleast_2d(np.asarray(Z, dtype=float).T).T if np.ndim(Z) == 1 else np.asarray(Z, dtype=float)
        y = np.zeros((self.model.n, X.shape[1]))
        y[self.xi] = X * self.scale[self.xi, None]
        alg = ~self.z_is_rate
        y[self.z_state[alg]] = Z[alg] * self.z_unit[alg, None]
        return y


def semi_explicit_dae(model: Model, sparse_lu: bool = False) -> SemiExplicit:
    """The semi-explicit DAE of ``model`` with inputs as coefficients (cached per model).

    Differential states x: independent coordinates, independent speeds and the
    other states (tyres, hydraulics).  Every variable is scaled by its state's
    absolute tolerance (``Model.atol``), so that IDAS's one scalar ``abstol``
    (the scenario's atol factor) is each state's own tolerance, as for IDA on
    the numba backend.  Their ODEs
    come from the kinematic and state rows, which are linear in y' (solved
    block by block: the blocks are 1x1 except the 3x3 of the Euler angles).
    Algebraic states z: dependent coordinates and speeds, dependent
    accelerations, multipliers, and the accelerations of the independent
    speeds; equations: loop closure, velocity, dynamic and acceleration rows.

    ``sparse_lu``: the form the sensitivities use (they solve the iteration
    matrix for 1 + k right-hand sides per Newton iteration, so every Newton
    iteration saved counts k + 1 times):

    * x, z and the algebraic equations ordered for sparse LU factors of IDAS's
      iteration matrix (:func:`_fill_reducing_order`);
    * the accelerations of the independent speeds in z in units of the speed's
      tolerance per :data:`RATE_TIME` (not per second).  They are not in the
      error test (``suppress_algebraic``), only in the Newton convergence test,
      where a unit of acceleration error makes a speed error of a unit per
      second times the step (about 5 ms): per second, the test asked for
      accelerations two orders of magnitude more converged than the speeds
      they make, at an extra Newton iteration in about every fourth step
      (headland_turn, first 6 s, sensitivities to 10 parameters: 3,263
      residual evaluations, 2,658 in these units, the sensitivities as
      accurate: 99th percentile of their errors 6.3e-3 and 5.2e-3).

    The plain runs keep the natural form, so that their numbers stay what
    they were to the last digit.
    """
    return _semi_explicit_sparse_lu(model.name) if sparse_lu else _semi_explicit(model.name)


@lru_cache(maxsize=None)
def _semi_explicit(name: str) -> SemiExplicit:
    import casadi as ca

    model = Model.load(name)
    module = model.casadi()
    blocks = model.blocks
    scale = model.atol
    n = model.n
    xi = np.flatnonzero(np.isin(blocks, ("q", "u", "x")))
    zi = np.flatnonzero(np.isin(blocks, ("q_dep", "u_dep", "a_dep", "lambda")))
    ui = np.flatnonzero(blocks == "u")
    kin = np.concatenate([model.rows("kinematic"), model.rows("state")])
    ode_vars = np.concatenate([np.flatnonzero(blocks == "q"), np.flatnonzero(blocks == "x")])
    alg_rows = np.concatenate([model.rows(k) for k in ("position", "velocity", "dynamic", "acceleration")])
    n_in = len(model.input_names)

    t = ca.SX.sym("t")
    x = ca.SX.sym("x", len(xi))
    z = ca.SX.sym("z", len(zi) + len(ui))
    pp = ca.SX.sym("p", len(model.parameter_names))
    uc = ca.SX.sym("u", N_COEF * n_in)
    ypv = ca.SX.sym("ypv", len(ode_vars))       # y' of the ODE variables (eliminated below)
    y = [None] * n
    yp = [ca.SX(0)] * n
    for k, i in enumerate(xi):
        y[i] = scale[i] * x[k]
    for k, i in enumerate(zi):
        y[i] = scale[i] * z[k]
    for k, i in enumerate(ui):
        yp[i] = scale[i] * z[len(zi) + k]
    for k, i in enumerate(ode_vars):
        yp[i] = ypv[k]
    u = ca.vertcat(*[SymbolicInput(uc[N_COEF * k:N_COEF * (k + 1)]).casadi(t) for k in range(n_in)]) \
        if n_in else ca.SX(0, 1)
    F = module.residual_expr(t, ca.vertcat(*y), ca.vertcat(*yp), pp, u)
    Fk = F[list(kin)]
    A = ca.jacobian(Fk, ypv)
    b = ca.substitute(Fk, ypv, ca.DM.zeros(len(ode_vars)))
    rates = _solve_blocks(A, -b)
    rate_of = dict(zip(ode_vars, [rates[k] for k in range(len(ode_vars))]))
    ui_list = list(ui)
    ode = []
    for k, i in enumerate(xi):
        ode.append(rate_of[i] / scale[i] if i in rate_of else z[len(zi) + ui_list.index(i)])
    ode = ca.vertcat(*ode)
    alg = ca.substitute(F[list(alg_rows)], ypv, rates)
    yp_all = [ca.SX(0)] * n
    for i in range(n):
        if i in rate_of:
            yp_all[i] = rate_of[i]
        elif i in ui_list:
            yp_all[i] = yp[i]
    y_all = ca.vertcat(*y)
    yp_all = ca.vertcat(*yp_all)
    outs = module.outputs_expr(t, y_all, yp_all, pp, u)

    z_state = np.concatenate([zi, ui])
    z_is_rate = np.concatenate([np.zeros(len(zi), bool), np.ones(len(ui), bool)])
    functions = _functions([t, x, z, pp, uc], ode, alg, outs, y_all, yp_all)
    return SemiExplicit(model, functions, xi, z_state, z_is_rate, scale)


@lru_cache(maxsize=None)
def _semi_explicit_sparse_lu(name: str) -> SemiExplicit:
    import casadi as ca

    form = _semi_explicit(name)
    f = form.functions
    t, x, z, pp, uc = f["daeF"].sx_in()
    ode, alg = f["daeF"].call([t, x, z, pp, uc])
    outs = f["outputs"].call([t, x, z, pp, uc])[0]
    y_all, yp_all = f["states"].call([t, x, z, pp, uc])
    ox, oz, oa = _fill_reducing_order(ode, alg, x, z)
    z_unit = np.where(form.z_is_rate, form.z_unit / RATE_TIME, form.z_unit)
    xs, zs = ca.SX.sym("x", form.nx), ca.SX.sym("z", form.nz)
    z_old = zs[list(np.argsort(oz))] * ca.DM(z_unit / form.z_unit)
    ode, alg, y_all, yp_all, outs = ca.substitute([ode[list(ox)], alg[list(oa)], y_all, yp_all, outs], [x, z],
                                                  [xs[list(np.argsort(ox))], z_old])
    functions = {**_functions([t, xs, zs, pp, uc], ode, alg, outs, y_all, yp_all), "layout": "sparse-lu-rates"}
    return SemiExplicit(form.model, functions, form.xi[ox], form.z_state[oz], form.z_is_rate[oz], form.scale,
                        z_unit[oz])


def _functions(args, ode, alg, outs, y_all, yp_all) -> dict:
    """The CasADi Functions of a semi-explicit DAE (see :class:`SemiExplicit`)."""
    import casadi as ca

    names = ["t", "x", "z", "p", "u"]
    # ad_weight 0: Jacobians by forward sweeps (for jacF 28 % fewer operations and 1.5 x
    # faster compiled than CasADi's choice, reverse sweeps)
    daeF = ca.Function("daeF", args, [ode, alg], names, ["ode", "alg"], {"ad_weight": 0.0})
    jacF = daeF.factory("jacF", names, ["jac:ode:x", "jac:alg:x", "jac:ode:z", "jac:alg:z"])
    fwd1 = daeF.forward(1)
    jtimes = daeF.factory("jtimesF", names + ["fwd:x", "fwd:z"], ["fwd:ode", "fwd:alg"])
    mx = [ca.MX.sym(nm, a.sparsity()) for nm, a in zip(names, args)]
    res = daeF(*mx)
    dae = ca.Function("dae", mx, [res[0], res[1], ca.MX(0, 1), ca.MX(0, 1)], names,
                      ["ode", "alg", "quad", "zero"])
    dae_sx = ca.Function("dae", args, [ode, alg, ca.SX(0, 1), ca.SX(0, 1)], names,
                         ["ode", "alg", "quad", "zero"])
    fwd_in = fwd1.sx_in()
    fwd1_ad = ca.Function("fwd1_daeF_ad", fwd_in, fwd1.call(fwd_in), fwd1.name_in(), fwd1.name_out())
    outputs = ca.Function("outputs", args, [outs], names, ["out"])
    return {"dae": dae, "dae_sx": dae_sx, "daeF": daeF, "jacF": jacF, "fwd1_daeF": fwd1,
            "fwd1_daeF_ad": fwd1_ad, "jtimesF": jtimes, "fwd1_jtimesF": jtimes.forward(1),
            "outputs": outputs, "fwd1_outputs": outputs.forward(1),
            "states": ca.Function("states", args, [y_all, yp_all], names, ["y", "yp"])}


def _fill_reducing_order(ode, alg, x, z) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orders of x, of z and of the algebraic equations for a sparse LU of
    [d ode/dx - cj I, d ode/dz; d alg/dx, d alg/dz] in column order with
    pivots on the diagonal (what CasADi's csparse does: no column ordering,
    threshold 1e-8 in favour of the diagonal): the algebraic equations matched
    to the z they determine (a structurally nonzero diagonal), then greedy
    minimum degree on the symmetric pattern, x before z (IDAS's layout).  The
    tractor's factors: 1,746 nonzeros in the natural order, about 1,400 in this
    one.  The natural order where d alg/dz has no perfect matching."""
    import casadi as ca
    import scipy.sparse as sp
    from scipy.sparse.csgraph import maximum_bipartite_matching

    nx, nz = x.numel(), z.numel()

    def pattern(f, v):
        s = ca.jacobian_sparsity(f, v)
        return sp.csc_matrix((np.ones(s.nnz()), s.row(), s.colind()), shape=s.shape).toarray() != 0

    natural = (np.arange(nx), np.arange(nz), np.arange(nz))
    if nz == 0:
        return natural
    az = pattern(alg, z)
    column_of_row = maximum_bipartite_matching(sp.csr_matrix(az.astype(float)), perm_type="column")
    if np.any(column_of_row < 0):
        return natural
    row_of_column = np.argsort(column_of_row)
    M = np.zeros((nx + nz, nx + nz), bool)
    M[:nx, :nx] = pattern(ode, x) | np.eye(nx, dtype=bool)
    M[:nx, nx:] = pattern(ode, z)
    M[nx:, :nx] = pattern(alg, x)[row_of_column]
    M[nx:, nx:] = az[row_of_column]
    M |= M.T
    neighbours = [set(np.flatnonzero(M[i])) - {i} for i in range(nx + nz)]
    alive, order = set(range(nx + nz)), []
    for group in (set(range(nx)), set(range(nx, nx + nz))):
        while group:
            v = min(group, key=lambda i: (len(neighbours[i] & alive), i))
            around = neighbours[v] & alive
            for w in around:
                neighbours[w] |= around - {w}
            alive.discard(v)
            group.discard(v)
            order.append(v)
    order = np.array(order)
    ox, oz = order[:nx], order[nx:] - nx
    return ox, oz, row_of_column[oz]


def _solve_blocks(A, b):
    """Solve A r = b for a block-diagonal (after permutation) SX matrix A."""
    import casadi as ca

    sp = A.sparsity()
    n = A.shape[0]
    rows_of = [[] for _ in range(n)]
    for r, c in zip(*sp.get_triplet()):
        rows_of[c].append(r)
    parent = list(range(n))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for c in range(n):        # a column couples the rows it touches; rows and columns are matched 1:1
        for r in rows_of[c]:
            parent[find(r)] = find(c)
    groups = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    out = [None] * n
    for members in groups.values():
        idx = sorted(members)
        if len(idx) == 1:
            i = idx[0]
            out[i] = b[i] / A[i, i]
        else:
            sol = ca.solve(A[idx, idx], b[idx])
            for k, i in enumerate(idx):
                out[i] = sol[k]
    return ca.vertcat(*out)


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
    extra: dict = field(default_factory=dict)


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


def integrate(form: SemiExplicit, p, x0, z0, grid, U, opts: IdasOptions, compiled=None,
              directions=None, dx0=None, dz0=None, per_step: bool = True) -> IdasSolution:
    """IDAS over ``grid`` from (x0, z0).  With ``directions`` (n_params x k
    seeds of p) and ``dx0`` (nx x k, the initial states' derivatives along the
    same directions) also the forward sensitivities (IDAS's augmented system,
    all in error control), their equations linearised once per step
    (``per_step``, see :mod:`dualsteer.runtime.solvers.casadi_fwd`) or at every Newton
    iterate.  Raises RuntimeError when IDAS fails."""
    import casadi as ca

    from . import casadi_fwd
    from .casadi_c import dae_function, sensitivity_library_path

    selected = None if directions is None else np.flatnonzero(np.any(np.asarray(directions) != 0, axis=1))
    oracle, is_compiled = dae_function(form.model, form.functions, compiled,
                                       "plain" if directions is None else "sensitivity", selected)
    if directions is not None and is_compiled:
        casadi_fwd.set_per_step(sensitivity_library_path(form.model, selected, form.functions), per_step)
    tic = time.perf_counter()
    tout = [float(g) for g in grid[1:]]
    if not tout:            # casadi.integrator(..., tout=[]) crashes the process (exit 139)
        raise ValueError("idas.integrate: the grid needs at least one time after its start")
    x0 = np.asarray(x0, dtype=float).reshape(-1, 1)
    z0 = np.asarray(z0, dtype=float).reshape(-1, 1)
    p = np.asarray(p, dtype=float).reshape(-1, 1)
    if directions is None:
        integ = ca.integrator("idas", "idas", oracle, float(grid[0]), tout, opts.casadi())
        out = integ(x0=x0, z0=z0, p=p, u=U)
        st = integ.stats()
        sol = IdasSolution(np.asarray(grid), U, np.asarray(out["xf"]), np.asarray(out["zf"]), _stats(st),
                           compiled=is_compiled)
    else:
        D = np.asarray(directions, dtype=float)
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
            out = aug(**args)
        except RuntimeError:
            raise_if_pending()          # a signal, not a failure of the corrector
            if opts.second_order_correction:
                raise
            exact = dataclasses.replace(opts, second_order_correction=True)
            oracle, is_compiled = dae_function(form.model, form.functions, compiled, "exact")
            aug = ca.integrator(f"fsens{k}_idas", "idas", oracle, float(grid[0]), tout,
                                {**exact.casadi(), "nfwd": k})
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
