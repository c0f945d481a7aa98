"""Equations of motion: the mass matrix, the accelerations the generated
residual implies (against an independent numeric solve of the full mass matrix
and constraint Jacobian).  Conservation laws: validation/conservation.py."""
import numpy as np
import pytest
import sympy as sm
from dualsteer.runtime.solvers import initial as ic
from helpers import mass_matrix, smooth_namespace


def random_configuration(model, rng, scale=0.3):
    y = np.zeros(model.n)
    for i in model.states_in("q", "u"):
        y[i] = rng.normal(0, scale)
    idx = model.state_index
    for k in ("V1_x", "V1_y"):
        if k in idx:
            y[idx[k]] = rng.normal(0, 5)
    if "V1_z" in idx:      # near the ground, not buried: tyres between lifted and a few kN
        y[idx["V1_z"]] = rng.uniform(-1e-4, 0.0)
        y[idx["V1_pitch"]] = rng.normal(0, 1e-4)
        y[idx["V1_roll"]] = rng.normal(0, 1e-4)
    for i in model.states_in("x"):
        if model.manifest["states"][i]["unit"] == "Pa":
            y[i] = rng.uniform(1e5, 1.5e7)
        else:
            y[i] = rng.normal(0, 1e-3)
    return y


def test_mass_matrix_symmetric_positive_definite(tractor, vega85, tractor_numba, rng):
    p = vega85.vector()
    for _ in range(10):
        y = random_configuration(tractor, rng, scale=0.3)
        M = mass_matrix(tractor, tractor_numba, p, y)
        assert np.allclose(M, M.T, rtol=0, atol=1e-10 * np.abs(M).max())
        eig = np.linalg.eigvalsh(0.5 * (M + M.T))
        assert eig.min() > 1e-6 * eig.max() > 0


@pytest.mark.slow
def test_accelerations_equal_independent_constrained_solve(tractor, vega85, tractor_numba, tractor_dae, rng):
    """At random states on the constraint manifold: the accelerations and loop
    forces that make the generated residual vanish equal the solution of
    [M G^T; G 0] [a; -lambda] = [f; -dG/dt u] with M, f, G lambdified straight
    from SymPy and solved numerically (no symbolic elimination)."""
    dae = tractor_dae
    modules = [smooth_namespace(), "math"]
    base = [dae.t] + dae.y + dae.yp + dae.p + dae.inputs
    defs = []
    for _s, e in dae.definitions:
        defs.append(sm.lambdify(base + [d for d, _ in dae.definitions[:len(defs)]], e, modules, cse=True))
    args = base + [d for d, _ in dae.definitions]
    G = dae.constraint_jacobian
    # flat lists: lambdify's CSE of nested lists is orders of magnitude slower
    n_u, n_c = dae.mass_matrix.shape[0], G.shape[0]
    lam_M = sm.lambdify(args, list(dae.mass_matrix), modules, cse=True)
    lam_G = sm.lambdify(args, list(G), modules, cse=True)
    f_f = sm.lambdify(args, list(dae.forcing), modules, cse=True)
    def f_M(*a):
        return np.reshape(lam_M(*a), (n_u, n_u))
    def f_G(*a):
        return np.reshape(lam_G(*a), (n_c, n_u))
    index = {s.name: i for i, s in enumerate(dae.y)}
    speeds = [index[n] for n in dae.speed_order]
    # the loops involve joint coordinates only, whose rates are their speeds
    coords = [index[s.name] for s in sorted(G.free_symbols & set(dae.y), key=str)
              if f"{s.name}_dot" in index]
    rates = [index[f"{dae.y[i].name}_dot"] for i in coords]

    model, p = tractor, vega85.vector()
    u_in = np.array([150.0, -80.0, 30.0, 0.0, 0.4, -0.6])
    for _ in range(3):
        st = ic.consistent(model, tractor_numba, p, u_in, 0.4, random_configuration(model, rng), settle=False)
        vals = [0.4, *st.y, *st.yp, *p, *u_in]
        for fd in defs:
            vals.append(fd(*vals))
        M = np.array(f_M(*vals), dtype=float)
        f = np.array(f_f(*vals), dtype=float).ravel()
        Gn = np.array(f_G(*vals), dtype=float)
        # dG/dt u by a central difference of G(q) u along q' (u' = 0)
        h = 1e-6
        shifted = []
        for sign in (1, -1):
            v = list(vals)
            for c, r in zip(coords, rates):
                v[1 + c] = vals[1 + c] + sign * h * vals[1 + r]
            shifted.append(np.array(f_G(*v), dtype=float) @ st.y[speeds])
        b = (shifted[0] - shifted[1]) / (2 * h)
        m = Gn.shape[0]
        K = np.block([[M, Gn.T], [Gn, np.zeros((m, m))]])
        sol = np.linalg.solve(K, np.concatenate([f, -b]))
        acc_ref, lam_ref = sol[:len(f)], -sol[len(f):]
        acc_gen = np.concatenate([st.yp[model.states_in("u")], st.y[model.states_in("a_dep")]])
        lam_gen = st.y[model.states_in("lambda")]
        np.testing.assert_allclose(acc_gen, acc_ref, rtol=1e-7, atol=1e-7 * np.abs(acc_ref).max())
        np.testing.assert_allclose(lam_gen, lam_ref, rtol=1e-7, atol=1e-7 * np.abs(lam_ref).max())
