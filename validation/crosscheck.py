"""The equations of motion against an independent rigid-body library:
Pinocchio's CRBA (mass matrix) and RNEA (bias forces) on the same kinematic
tree with its loops cut, at random states."""
from __future__ import annotations

import numpy as np

from .check import Check, check

N_STATES = 20


def mass_matrix_and_bias(model, be, p, y, u_in, t=0.0):
    """Our M and b in speed_order, read off the generated functions: the dynamic
    rows are M [u_ind'; a_dep] - f - G^T lambda, so M's columns are d/dyp of the
    independent speeds and d/dy of the dependent accelerations; b is the dynamic
    rows at yp = 0 (u' = 0) with the a_dep and lambda that y holds."""
    zeros = np.zeros(model.n)
    rows = model.rows("dynamic")
    J0 = be.iteration_matrix(t, y, zeros, p, u_in, 0.0)
    J1 = be.iteration_matrix(t, y, zeros, p, u_in, 1.0)
    M = np.hstack([(J1 - J0)[np.ix_(rows, model.states_in("u"))],
                   J0[np.ix_(rows, model.states_in("a_dep"))]])
    r = be.residual(t, y, zeros, p, u_in)
    return M, r[rows]


def compare(ctx, n_states=N_STATES, seed=0, mutate=None) -> dict:
    import pinocchio as pin

    from . import pinocchio_model as pm
    model, be = ctx.model, ctx.numba
    params = pm.isolated_parameters(ctx.params, model)
    p = params.vector()
    u_in = np.zeros(len(model.input_names))
    pmodel = pm.build_pinocchio(params, mutate=mutate)
    pdata = pmodel.createData()
    perm = pm.speed_permutation(pmodel, model.manifest["speed_order"])
    rng = np.random.default_rng(seed)
    err_M = err_b = worst_force = 0.0
    for _ in range(n_states):
        y, _ = pm.random_state(model, params, rng)
        out = be.outputs(0.0, y, np.zeros(model.n), p, u_in)
        worst_force = max(worst_force, max(abs(out[i]) for i, n in enumerate(model.output_names)
                                           if n.endswith((".Fx", ".Fy", ".Fz", ".Mz")) or n.startswith("stop_")))
        M, b = mass_matrix_and_bias(model, be, p, y, u_in)
        q, v = pm.pinocchio_state(pmodel, model, y, perm)
        Mp = pin.crba(pmodel, pdata, q).copy()
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        bp = pin.rnea(pmodel, pdata, q, v, np.zeros(pmodel.nv)).copy()
        Mp, bp = Mp[np.ix_(perm, perm)], bp[perm]
        err_M = max(err_M, np.linalg.norm(M - Mp, 2) / np.linalg.norm(Mp, 2))
        err_b = max(err_b, np.linalg.norm(b - bp) / np.linalg.norm(bp))
    return {"M": float(err_M), "b": float(err_b), "isolation": float(worst_force), "nv": pmodel.nv,
            "version": pin.__version__}


@check("Cross-check")
def pinocchio_mass_matrix_and_bias(ctx) -> list[Check]:
    r = compare(ctx)
    wrong = compare(ctx, n_states=3, seed=1, mutate=("gamma_axis",))
    ref = (f"Pinocchio {r['version']} crba / rnea(q, v, 0) on the same {r['nv']}-dof tree built from the "
           "parameter set (validation/pinocchio_model.py)")
    ok = r["isolation"] == 0.0
    return [
        Check("Cross-check", f"mass matrix M(q) at {N_STATES} random states, loops cut", ref,
              "< 1e-9 relative (2-norm)", f"{r['M']:.1e}", r["M"] < 1e-9 and ok),
        Check("Cross-check", f"bias forces C(q,u)u + g(q) at {N_STATES} random states", ref,
              "< 1e-9 relative", f"{r['b']:.1e}", r["b"] < 1e-9 and ok),
        Check("Cross-check", "the comparison detects a modelling error",
              "the Pinocchio tree with the articulation axis flipped (+z instead of -z)",
              "> 1e-3 relative", f"M {wrong['M']:.2f}, bias {wrong['b']:.2f}",
              wrong["M"] > 1e-3 and wrong["b"] > 1e-3,
              note="shows that the agreement above is not trivially met"),
    ]
