"""The CasADi/IDAS form of a model: one semi-explicit DAE per model (not per
scenario) with the scenario's input profiles as piecewise coefficients.

The DAE ``dae(t, x, z, p, u) -> (ode, alg)`` (see :func:`semi_explicit_dae`)
takes the model inputs through ``u``: for every model input five coefficients
``(a, b, A, w, phi)`` of ``a + b t + A sin(w t + phi)`` (each profile is
exactly such a function between its breakpoints, :meth:`Profile.coefficients
<dualsteer.runtime.files.piecewise.Profile.coefficients>`), one column per
interval of the integration grid (:func:`dualsteer.runtime.solvers.idas_call.input_grid`;
CasADi's piecewise-constant controls, IDAS restarts at a change).  The DAE
therefore never changes with the scenario, and its compiled C
(:mod:`dualsteer.runtime.solvers.casadi_c`) is built once per model.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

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

    def states_at(self, sol, p, points) -> tuple[np.ndarray, np.ndarray]:
        """y and y' (n x len(points)) at grid indices ``points`` (>= 1) of an
        :class:`~dualsteer.runtime.solvers.idas_call.IdasSolution`."""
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


@cache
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
    for i in xi:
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


@cache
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


def with_profiles(model: Model, profiles: list):
    """The CasADi DAE dict of ``model`` for IDAS with the input ``profiles``
    substituted for the inputs (one DAE per scenario, unlike
    :func:`semi_explicit_dae`: what a user of CasADi's integrators would write
    first; the baseline of bench/simulation.py), and the maps (y, y') -> (x, z)
    and (x, z) -> y."""
    import casadi as ca

    form = semi_explicit_dae(model)
    f = form.functions["dae_sx"]
    t, x, z, p, uc = (f.sx_in(i) for i in range(5))
    ode, alg = f(t, x, z, p, uc)[:2]
    # every coefficient block (a, b, A, w, phi) -> (profile(t), 0, 0, 0, 0)
    subs = [ca.vertcat(prof.casadi(t), *([0] * (N_COEF - 1))) for prof in profiles]
    ode, alg = ca.substitute([ode, alg], [uc], [ca.vertcat(*subs) if subs else ca.SX(0, 1)])
    dae = {"t": t, "x": x, "z": z, "p": p, "ode": ode, "alg": alg}

    def unpack(X, Z):
        return form.unpack(X, Z)[:, 0]

    return dae, form.pack, unpack
