"""Small numerical helpers shared by the physics tests (independent of runtime's solvers)."""
import numpy as np


def solve_positions(model, backend, p, y, u=None, t=0.0, tol=1e-13):
    """Newton on the loop-closure rows for the dependent coordinates."""
    u = np.zeros(len(model.input_names)) if u is None else u
    rows = model.rows("position")
    cols = model.states_in("q_dep")
    y = y.copy()
    zeros = np.zeros(model.n)
    for _ in range(50):
        r = backend.residual(t, y, zeros, p, u)[rows]
        J = backend.iteration_matrix(t, y, zeros, p, u, 0.0)[np.ix_(rows, cols)]
        dy = np.linalg.solve(J, -r)
        y[cols] += dy
        if np.max(np.abs(dy)) < tol:
            return y
    raise AssertionError("loop closure did not converge")


def mass_matrix(model, backend, p, y, u=None, t=0.0):
    """M(q) read off the generated iteration matrix: the dynamic rows are
    M [u_ind'; a_dep] - ..., so M's columns are d/dyp of the independent speeds
    and d/dy of the dependent accelerations."""
    u = np.zeros(len(model.input_names)) if u is None else u
    zeros = np.zeros(model.n)
    J0 = backend.iteration_matrix(t, y, zeros, p, u, 0.0)
    J1 = backend.iteration_matrix(t, y, zeros, p, u, 1.0)
    rows = model.rows("dynamic")
    return np.hstack([(J1 - J0)[np.ix_(rows, model.states_in("u"))], J0[np.ix_(rows, model.states_in("a_dep"))]])


def rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def smooth_namespace():
    """Python implementations of derive's smooth functions, for sympy.lambdify
    (lambdify calls them by name; each is its Piecewise template, lambdified)."""
    import sympy as sm
    from derive import smooth
    ns = {}
    for name, cls in smooth.registered_functions().items():
        ns[name] = sm.lambdify((smooth._X, smooth._W), cls.template, "math")
    ns["Step"] = lambda x: 1.0 if x > 0 else 0.0
    ns["FloorMax"] = max
    return ns
