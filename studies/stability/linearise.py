"""The linear DAE about a steady motion, reduced to an ODE.

With y = y0 + dy and y' = y0' + dy' the residual gives, to first order,

    dF/dy dy + dF/dy' dy' = 0,

both read off the generated iteration matrix ``dF/dy + c dF/dy'`` at c = 0
and c = 1.  The cyclic coordinates (:func:`.steady.cyclic`) do not appear in
the residual (checked: their columns must vanish); their rates do (the yaw
rate in the Euler-angle rows), and become algebraic variables, and the
kinematic rows of the world position are dropped.  What is left is a square
linear DAE  E x' = A x  in x = (non-cyclic states, cyclic rates).

The constraints are eliminated exactly: the columns of E that are not zero
(differential variables: independent coordinates and speeds, tyre and
hydraulic states) have full column rank; with E_d = Q1 R (a complete QR
decomposition, Q = [Q1 Q2]) the rows Q2^T give the algebraic equations
0 = Q2^T (A_d x_d + A_a x_a), solved for the algebraic variables (dependent
coordinates, speeds and accelerations, multipliers, cyclic rates)
x_a = K x_d (index 1: Q2^T A_a is non-singular), and the rows Q1^T the ODE

    x_d' = (Q1^T E_d)^-1 Q1^T (A_d + A_a K) x_d = M x_d.

The eigenvalues of M are the finite eigenvalues of the pencil (A, E); an
eigenvector of M, completed by K, is a mode shape in every state.  Rows and
variables are scaled (variables by the states' tolerances, rows by their
largest entry) before the decompositions.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .steady import SteadyState, cyclic, world_position

CYCLIC_TOLERANCE = 1e-9     # a cyclic column larger than this (relative to its row) is not cyclic


class LinearisationError(RuntimeError):
    pass


@dataclass
class LinearModel:
    """x_d' = M x_d, x_a = K x_d in physical units (the states' own units)."""

    steady: SteadyState
    names: list[str]          # all variables: differential first, then algebraic
    differential: int         # how many of them are differential
    M: np.ndarray             # (n_d, n_d)
    K: np.ndarray             # (n_a, n_d)
    E: np.ndarray             # the pencil E x' = A x (physical units), for checks
    A: np.ndarray

    @property
    def differential_names(self) -> list[str]:
        return self.names[:self.differential]

    @cached_property
    def index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.names)}

    def eigen(self) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues [1/s] and mode shapes (columns over :attr:`names`)."""
        lam, V = np.linalg.eig(self.M)
        full = np.vstack([V, self.K @ V])
        return lam, full

    def full_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A perturbation over :attr:`names` as (dy, dyp-of-cyclic-rates) over the
        model's states: dy (zeros for the cyclic coordinates) and the rates of
        the cyclic coordinates (by name)."""
        m = self.steady.model
        dy = np.zeros(m.n, dtype=x.dtype)
        rates = {}
        for name, value in zip(self.names, x):
            if name.endswith("'"):
                rates[name[:-1]] = value
            else:
                dy[m.state_index[name]] = value
        return dy, rates


def linearise(steady: SteadyState) -> LinearModel:
    """The linear model about ``steady`` (see the module's docstring)."""
    m, be = steady.model, steady.backend
    p = steady.p
    J0 = be.iteration_matrix(0.0, steady.y, steady.yp, p, steady.u, 0.0).copy()
    J1 = be.iteration_matrix(0.0, steady.y, steady.yp, p, steady.u, 1.0) - J0
    idx = m.state_index
    world = world_position(m)
    cyclic_states = [idx[c] for c in cyclic(m)]
    world_rows = [int(np.argmax(np.abs(J1[:, idx[c]]))) for c in world]
    rows = np.array([r for r in range(m.n) if r not in world_rows], dtype=int)
    keep = np.array([i for i in range(m.n) if i not in cyclic_states], dtype=int)
    rate_cols = np.array([i for i in cyclic_states if m.state_names[i] not in world], dtype=int)
    if len(cyclic_states):
        size = np.max(np.abs(np.hstack([J0[rows], J1[rows]])), axis=1)
        leak = np.abs(J0[np.ix_(rows, cyclic_states)]) / np.where(size > 0, size, 1.0)[:, None]
        if leak.max() > CYCLIC_TOLERANCE:
            r, c = np.unravel_index(np.argmax(leak), leak.shape)
            raise LinearisationError(
                f"model {m.name}: the residual depends on {m.state_names[cyclic_states[c]]} (row {rows[r]}), so the "
                "steady motion is not a relative equilibrium (uneven ground?): the linearisation needs "
                "flat ground")
    names = [m.state_names[i] for i in keep] + [m.state_names[i] + "'" for i in rate_cols]
    E = np.hstack([J1[np.ix_(rows, keep)], np.zeros((len(rows), len(rate_cols)))])
    A = -np.hstack([J0[np.ix_(rows, keep)], J1[np.ix_(rows, rate_cols)]])
    atol = np.array([s["atol"] for s in m.manifest["states"]], dtype=float)
    rate_atol = np.array([atol[idx[m.state_names[i] + "_dot"]] if m.state_names[i] + "_dot" in idx
                          else 1e-4 for i in rate_cols])
    s = np.concatenate([atol[keep], rate_atol])            # variable scales
    Es, As = E * s, A * s
    w = np.max(np.abs(np.hstack([Es, As])), axis=1)
    w = 1.0 / np.where(w > 0, w, 1.0)
    Es, As = Es * w[:, None], As * w[:, None]
    colnorm = np.max(np.abs(Es), axis=0)
    d = np.flatnonzero(colnorm > 1e-12 * colnorm.max())
    a = np.setdiff1d(np.arange(len(names)), d)
    Ed, Ad, Aa = Es[:, d], As[:, d], As[:, a]
    Q, R = np.linalg.qr(Ed, mode="complete")
    nd = len(d)
    if abs(R[nd - 1, nd - 1]) < 1e-12 * abs(R[0, 0]):
        raise LinearisationError(f"model {m.name}: the derivative columns are rank deficient (index > 1)")
    Q1, Q2 = Q[:, :nd], Q[:, nd:]
    G = Q2.T @ Aa
    if np.linalg.cond(G) > 1e14:
        raise LinearisationError(f"model {m.name}: the algebraic equations do not determine the algebraic "
                                 f"variables (condition {np.linalg.cond(G):.1e}: index > 1)")
    Ks = -np.linalg.solve(G, Q2.T @ Ad)
    Ms = np.linalg.solve(Q1.T @ Ed, Q1.T @ (Ad + Aa @ Ks))
    # back to physical units: x = s * xs
    sd, sa = s[d], s[a]
    M = Ms * sd[None, :] ** -1 * sd[:, None]
    K = Ks * sd[None, :] ** -1 * sa[:, None]
    order = list(d) + list(a)
    return LinearModel(steady, [names[i] for i in order], nd, M, K, E[:, order], A[:, order])
