"""The generated DAE linearised in the subspace of its differential states.

At a consistent point (t, y, y') of F(t, y, y', p, u) = 0 the model's
iteration matrix gives F_y (c = 0) and F_y' (c = 1 less c = 0).  The
consistent-initialisation system of the solver layer (unknowns: the
algebraic states z and the derivatives x' of the differential states x) is

    A_c dw = -(F_y[:, x] dx + F_u du),   A_c = [F_y[:, z] | F_y'[:, x]],   dw = (dz, dx'),

so one LU of A_c gives, exactly for the linearised DAE,

* dz/dx: how the algebraic states follow a change of the differential ones
  (the tangent of the constraint manifold: every covariance of a full state or
  output channel is mapped through it),
* A = dx'/dx and B = dx'/du: the underlying ODE's Jacobians,

and the state-transition matrix over a sample interval h is
Phi = expm(A h), with Gamma = int_0^h expm(A s) ds B for an input error held
over the interval (one matrix exponential of [[A, B], [0, 0]] h, Van Loan).
F_u is the residual's central difference in the inputs (one residual call
per input and side; the residual is linear in most inputs).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.linalg.lapack import dgesv

INPUT_STEP = 1e-6        # relative step of the residual's difference in an input (at least this absolute)


@dataclass
class Linearisation:
    """The DAE about one consistent point (see the module docstring).

    ``tangent`` (n x nd): dy/dx; ``tangent_rate`` (n x nd): dy'/dx; ``A`` (nd x nd):
    dx'/dx; ``B`` (nd x nu): dx'/du."""

    tangent: np.ndarray
    tangent_rate: np.ndarray
    A: np.ndarray
    B: np.ndarray
    lu: tuple           # A_c's LU factors and pivots, as lu_factor's (the re-projection's Newton matrix)
    dF_dy: np.ndarray | None = None     # F_y and F_y' (n x n) at the point (the prediction's Newton matrix)
    dF_dyp: np.ndarray | None = None

    def transition(self, h: float, scale=None) -> tuple[np.ndarray, np.ndarray]:
        """(Phi, Gamma) over ``h`` [s]: dx(t+h)/dx(t) and dx(t+h)/du for an input
        change held over the interval; with ``scale`` (nd) in the scaled states
        x / scale (a matrix exponential of far better balanced numbers: pressures
        in Pa beside angles in rad give a norm of 1e10 and 30 squarings)."""
        nd, nu = self.B.shape
        s = np.ones(nd) if scale is None else np.asarray(scale, dtype=float)
        M = np.zeros((nd + nu, nd + nu))
        M[:nd, :nd] = self.A * (s[None, :] / s[:, None]) * h
        M[:nd, nd:] = self.B / s[:, None] * h
        E = scipy.linalg.expm(M)
        return E[:nd, :nd], E[:nd, nd:]


def averaged(a: Linearisation, b: Linearisation) -> Linearisation:
    """The trapezoidal mean of the Jacobians at the two ends of an interval (for its
    transition matrix: second order in h where A changes along the interval)."""
    return Linearisation(a.tangent, a.tangent_rate, 0.5 * (a.A + b.A), 0.5 * (a.B + b.B), a.lu)


def linearise(backend, model, t: float, y, yp, p, u, inputs=None) -> Linearisation:
    """The :class:`Linearisation` of ``model`` (its ``backend``: residual and
    iteration matrix) at the consistent point (t, y, y') with inputs ``u``;
    ``inputs``: the indices of the inputs B is taken for, its columns in that
    order (default: all; the filter needs only those with noise)."""
    alg = np.flatnonzero(model.algebraic)
    diff = np.flatnonzero(~model.algebraic)
    n, na, nd = model.n, len(alg), len(diff)
    J0 = backend.iteration_matrix(t, y, yp, p, u, 0.0)
    J1 = backend.iteration_matrix(t, y, yp, p, u, 1.0)
    E = J1 - J0
    Ac = np.hstack([J0[:, alg], E[:, diff]])
    u = np.asarray(u, dtype=float)
    columns = range(len(u)) if inputs is None else [int(j) for j in inputs]
    Fu = np.empty((n, len(columns)))
    for k, j in enumerate(columns):
        step = max(INPUT_STEP, INPUT_STEP * abs(u[j]))
        up, down = u.copy(), u.copy()
        up[j] += step
        down[j] -= step
        Fu[:, k] = (backend.residual(t, y, yp, p, up) - backend.residual(t, y, yp, p, down)) / (2 * step)
    factors, pivots, dw, info = dgesv(Ac, np.hstack([J0[:, diff], Fu]))      # LU of A_c and the solve, one call
    if info != 0:
        raise np.linalg.LinAlgError(f"the consistency system is singular at t = {t:g} s (LAPACK dgesv info {info})")
    dw = -dw
    lu = (factors, pivots)
    dw_dx, dw_du = dw[:, :nd], dw[:, nd:]
    tangent = np.zeros((n, nd))
    tangent[diff] = np.eye(nd)
    tangent[alg] = dw_dx[:na]
    A = dw_dx[na:]
    rate = np.zeros((n, nd))
    rate[diff] = A
    return Linearisation(tangent, rate, A, dw_du[na:], lu, J0, E)
