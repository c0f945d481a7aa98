"""Damped Gauss-Newton for the equilibrium problems of the studies (steady
motions, quasi-static tip-over).

The systems are square or over-determined but consistent (a steady motion
with closed valves has degenerate line-pressure rows, replaced by the
trapped-oil conditions), sometimes under-determined (static friction on a
slope), so every step is the minimum-norm least-squares solution of the
linearised system in scaled variables; a backtracking line search on the
residual norm keeps it from diverging.  A system without a solution stops
at a residual minimum: :class:`NotConverged` says how far from zero it is and
which rows are left.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class NotConverged(RuntimeError):
    def __init__(self, message: str, z: np.ndarray, residual: np.ndarray, iterations: int):
        super().__init__(message)
        self.z = z
        self.residual = residual
        self.iterations = iterations


@dataclass
class Solution:
    z: np.ndarray
    residual: np.ndarray
    iterations: int


def gauss_newton(fun, jac, z0, tol: float = 1e-10, max_iter: int = 80) -> Solution:
    """Solve ``fun(z) = 0`` from ``z0`` (variables scaled so that 1 is a
    large change).  Each row is measured against its largest Jacobian entry
    at the current iterate (the residual a unit change of the variables
    makes); converged when every row so measured is below ``tol``.  Each step
    is the least-squares solution of the linearised system with its rows
    equilibrated the same way."""
    z = np.array(z0, dtype=float)
    r = fun(z)
    if not np.all(np.isfinite(r)):
        raise NotConverged("the residual is not finite at the initial guess", z, r, 0)
    for it in range(1, max_iter + 1):
        J = jac(z)
        if not np.all(np.isfinite(J)):
            raise NotConverged(f"the Jacobian is not finite after {it - 1} iterations", z, r, it)
        norms = np.max(np.abs(J), axis=1)
        w = 1.0 / np.where(norms > 0, norms, 1.0)
        if np.max(np.abs(r * w)) < tol:
            return Solution(z, r * w, it - 1)
        dz = np.linalg.lstsq(J * w[:, None], -r * w, rcond=1e-14)[0]
        norm0 = np.linalg.norm(r * w)
        step = 1.0
        for _ in range(40):
            z_new = z + step * dz
            r_new = fun(z_new)
            if np.all(np.isfinite(r_new)) and (np.linalg.norm(r_new * w) < norm0 * (1 - 1e-4 * step)
                                               or np.max(np.abs(r_new * w)) < tol):
                break
            step *= 0.5
        else:
            raise NotConverged(f"no descent after {it} iterations (residual {np.max(np.abs(r * w)):.2e}: "
                               "a minimum that is not a solution)", z, r * w, it)
        z, r = z_new, r_new
    J = jac(z)
    norms = np.max(np.abs(J), axis=1)
    w = 1.0 / np.where(norms > 0, norms, 1.0)
    if np.max(np.abs(r * w)) < tol:
        return Solution(z, r * w, max_iter)
    raise NotConverged(f"not converged in {max_iter} iterations (residual {np.max(np.abs(r * w)):.2e})",
                       z, r * w, max_iter)
