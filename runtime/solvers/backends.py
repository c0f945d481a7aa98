"""The two backends behind one small interface: residual, iteration matrix and
outputs of a generated model, evaluated by numba or by CasADi."""
from __future__ import annotations

from functools import cache

import numpy as np

from ..model import Model


def readonly(a) -> np.ndarray:
    """A read-only C-contiguous float64 view (the numba signatures take read-only
    arrays, which is also what scikit-sundae passes)."""
    v = np.ascontiguousarray(a, dtype=float).view()
    v.flags.writeable = False
    return v


_ROWS: list = []


def _rows_kernel():
    """``rows(f, t, Y, YP, p, u, out)``: ``f(t, Y[j], YP[j], p, u, out[j])`` for every row j
    in one compiled loop (a model's outputs at many points; a Python loop costs about
    3 us a call more).  Compiled on first use, from numba's cache after that."""
    if not _ROWS:
        import numba

        @numba.njit(cache=True)
        def rows(f, t, Y, YP, p, u, out):
            for j in range(Y.shape[0]):
                f(t, Y[j], YP[j], p, u, out[j])

        _ROWS.append(rows)
    return _ROWS[0]


class NumbaBackend:
    name = "numba"

    def __init__(self, model: Model):
        self.model = model
        self.module = model.numba()
        self.n = model.n

    def residual(self, t, y, yp, p, u, out=None):
        out = np.empty(self.n) if out is None else out
        self.module.residual(float(t), readonly(y), readonly(yp), readonly(p), readonly(u), out)
        return out

    def iteration_matrix(self, t, y, yp, p, u, c, out=None):
        out = np.empty((self.n, self.n)) if out is None else out
        self.module.iteration_matrix(float(t), readonly(y), readonly(yp), readonly(p), readonly(u),
                                     float(c), out)
        return out

    def outputs(self, t, y, yp, p, u, out=None):
        out = np.empty(len(self.model.output_names)) if out is None else out
        self.module.outputs(float(t), readonly(y), readonly(yp), readonly(p), readonly(u), out)
        return out

    def outputs_along(self, t, y, yp, dY, dYP, p, u, base=None) -> np.ndarray:
        """The outputs' changes at (y + dY[:, j], y' + dYP[:, j]) from ``base`` (default:
        the outputs at (y, y')), one column per column of dY (n_outputs x k): a
        forward difference along given directions, without a conversion per point."""
        base = self.outputs(t, y, yp, p, u) if base is None else base
        Y = readonly(np.asarray(y, dtype=float)[None, :] + np.asarray(dY, dtype=float).T)
        YP = readonly(np.asarray(yp, dtype=float)[None, :] + np.asarray(dYP, dtype=float).T)
        p_ro, u_ro, f, t = readonly(p), readonly(u), self.module.outputs, float(t)
        out = np.empty((Y.shape[0], len(base)))
        _rows_kernel()(f, t, Y, YP, p_ro, u_ro, out)
        return (out - base).T

    def outputs_many(self, t, Y, YP, p, U) -> np.ndarray:
        """The outputs at many points (rows of Y, YP, U; len(t) x n_outputs)."""
        out = np.empty((len(t), len(self.model.output_names)))
        for k in range(len(t)):
            self.outputs(t[k], Y[k], YP[k], p, U[k], out[k])
        return out


class CasadiBackend:
    name = "casadi"

    def __init__(self, model: Model):
        self.model = model
        self.functions = _casadi_functions(model.name)
        self.n = model.n

    def residual(self, t, y, yp, p, u, out=None):
        r = np.asarray(self.functions["residual"](t, y, yp, p, u)).ravel()
        if out is not None:
            out[:] = r
            return out
        return r

    def iteration_matrix(self, t, y, yp, p, u, c, out=None):
        J = np.asarray(self.functions["iteration_matrix"](t, y, yp, p, u, c))
        if out is not None:
            out[:, :] = J
            return out
        return J

    def outputs(self, t, y, yp, p, u, out=None):
        r = np.asarray(self.functions["outputs"](t, y, yp, p, u)).ravel()
        if out is not None:
            out[:] = r
            return out
        return r

    def outputs_along(self, t, y, yp, dY, dYP, p, u, base=None) -> np.ndarray:
        """As :meth:`NumbaBackend.outputs_along` (the moved points in one mapped call)."""
        base = self.outputs(t, y, yp, p, u) if base is None else base
        k = np.asarray(dY).shape[1]
        Y = np.asarray(y, dtype=float)[None, :] + np.asarray(dY, dtype=float).T
        YP = np.asarray(yp, dtype=float)[None, :] + np.asarray(dYP, dtype=float).T
        return (self.outputs_many(np.full(k, float(t)), Y, YP, p, np.tile(np.asarray(u, dtype=float), (k, 1)))
                - base).T

    def outputs_many(self, t, Y, YP, p, U) -> np.ndarray:
        """The outputs at many points in one call (CasADi maps the function over
        the columns: half the time of a call per point, the same numbers)."""
        t = np.asarray(t, dtype=float)
        if len(t) == 0:
            return np.empty((0, len(self.model.output_names)))
        out = self.functions["outputs"](t.reshape(1, -1), np.asarray(Y).T, np.asarray(YP).T, p, np.asarray(U).T)
        return np.asarray(out).reshape(-1, len(t)).T


@cache
def _casadi_functions(name: str) -> dict:
    """The SX functions of a model's CasADi module, built once per process."""
    return Model.load(name).casadi().build()


BACKENDS = {"numba": NumbaBackend, "casadi": CasadiBackend}


def backend(model: Model, name: str = "numba"):
    if name not in BACKENDS:
        raise ValueError(f"backend {name!r}: allowed {', '.join(BACKENDS)}")
    return BACKENDS[name](model)
