"""A fixed-step TR-BDF2 integrator of the generated DAE on the numba backend
(``solver("trbdf2", step=...)``): for many short solves where IDA's own
effort per call (its first-order restart, step-size changes and a new
iteration matrix at each) costs more than the integration (a filter's
prediction from sample to sample).  Not the default of anything: ``simulate``
uses IDA.

Each step of length h is a trapezoidal stage to t + gamma h, then a BDF2 stage
to t + h (Bank et al. 1985; Hosea and Shampine 1996), gamma = 2 - sqrt(2):
L-stable, second order, stiffly accurate, one-step (self-starting from a
consistent (y, y')).  In the DAE form F(t, y, y') = 0 each stage solves

    trapezoidal:  F(t + gamma h, y_g, c (y_g - y_n) - y'_n) = 0
    BDF2:         F(t + h, y_1, c (y_1 - y_g / (gamma (2 - gamma))
                                       + (1 - gamma)^2 / (gamma (2 - gamma)) y_n)) = 0

for the whole state (the algebraic states' y' never enter the residual of
the generated models), both with the same c = (2 + sqrt(2)) / h, so one
iteration matrix F_y + c F_y' (the model's own, LAPACK's LU) serves both
stages and every step of that length: a simplified Newton iteration, the
matrix kept while it converges (IDA's test: the estimated remaining error,
rate / (1 - rate) times the last correction, below :data:`NEWTON_TOL` in the
weighted RMS norm of the solver's tolerances rtol |y| + atol) and made anew
at the current point when it does not.  Where even steps 64 times shorter do
not converge with a fresh matrix (a valve's steep opening), IDA integrates to
the next stop instead (``statistics.extra["ida_intervals"]``).  There is no
error control: the step is fixed (each output interval, between the input profiles' breakpoints, in
equal steps of at most ``step``), and the local error is the user's to bound
(tests/test_solvers_trbdf2.py measures it against IDA).

The steps run in one numba kernel per output interval (the residual and the
input profiles' kernel called from compiled code): no Python per step.
"""
from __future__ import annotations

import math
import time

import numpy as np
from scipy.linalg.lapack import dgetrf

from ..interrupt import raise_if_pending
from .backends import readonly
from .budget import absolute_tolerances, offending
from .ida import Integrator as IdaIntegrator
from .ida import integrate as ida_integrate
from .solution import Failure, FailureKind, Statistics

SOLVER = "TR-BDF2 fixed step (dualsteer, numba)"
GAMMA = 2.0 - math.sqrt(2.0)
C_FACTOR = 2.0 + math.sqrt(2.0)       # c = C_FACTOR / h of both stages
NEWTON_TOL = 0.001                    # the simplified Newton's convergence test (weighted RMS, IDA's is 0.33)
NEWTON_ITERATIONS = 5                 # at most per stage before the matrix is made anew
DIVERGENCE_RATE = 0.9                 # a convergence rate above this: the matrix is made anew
FIRST_RATE = 1.0                      # the rate / (1 - rate) assumed at least for a stage's first correction
ROUNDOFF_NORM = 0.1                   # corrections that stop shrinking below this (weighted RMS) are the
# residual's round-off (a state at rest at tight tolerances): converged; above it, diverging
MIN_STEP_FRACTION = 1.0 / 64          # where a fresh matrix does not converge the step is halved, down to this

_KERNEL: list = []


def _kernel():
    """The numba kernel (compiled on first use, from numba's cache after that)."""
    if not _KERNEL:
        import numba

        from ..files import PackedInputs

        inputs_at = numba.njit(cache=True)(PackedInputs.kernel_function())

        @numba.njit(cache=True)
        def solve_lu(lu, piv, b):
            n = b.shape[0]
            for i in range(n):
                k = piv[i]
                if k != i:
                    b[i], b[k] = b[k], b[i]
            for i in range(n):
                s = b[i]
                for j in range(i):
                    s -= lu[i, j] * b[j]
                b[i] = s
            for i in range(n - 1, -1, -1):
                s = b[i]
                for j in range(i + 1, n):
                    s -= lu[i, j] * b[j]
                b[i] = s / lu[i, i]

        @numba.njit(cache=True)
        def stage(residual, t, y, yp, y_ro, yp_ro, p, u, u_ro, first, count, starts, rows, c, lu, piv, w, r,
                  rate_memory, tol, iterations, divergence, roundoff, first_rate):
            """One stage's simplified Newton (y, y' hold the predictor, y' = c y + b):
            (converged, residual calls); ``rate_memory[0]``: the last rate / (1 - rate)."""
            inputs_at(t, first, count, starts, rows, u)
            n = y.shape[0]
            norm0 = 0.0
            for it in range(iterations):
                residual(t, y_ro, yp_ro, p, u_ro, r)
                solve_lu(lu, piv, r)
                s = 0.0
                for i in range(n):
                    d = -r[i]
                    y[i] += d
                    yp[i] += c * d
                    s += (d * w[i]) ** 2
                norm = math.sqrt(s / n)
                if it == 0:
                    norm0 = norm
                    if norm * max(rate_memory[0], first_rate) <= tol:
                        return True, it + 1
                else:
                    rate = (norm / norm0) ** (1.0 / it) if norm0 > 0.0 else 0.0
                    if rate > divergence:
                        return norm <= roundoff, it + 1     # stalled: at the residual's round-off, or diverging
                    rate_memory[0] = rate / (1.0 - rate)
                    if norm * max(rate_memory[0], first_rate) <= tol:
                        return True, it + 1
            return False, iterations

        @numba.njit(cache=True)
        def advance(residual, t0, h, steps, y, yp, y_ro, yp_ro, p, u, u_ro, first, count, starts, rows, lu, piv,
                    w, rate_memory, tol, iterations, divergence, roundoff, first_rate, gamma, c_factor):
            """``steps`` steps of ``h`` from t0 (y, y' in place); (steps done, residual calls):
            fewer steps done than asked when a stage did not converge (y, y' then at that step's start)."""
            n = y.shape[0]
            c = c_factor / h
            yn, ypn, yg, r = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
            a2 = 1.0 / (gamma * (2.0 - gamma))
            b2 = (1.0 - gamma) ** 2 / (gamma * (2.0 - gamma))
            calls = 0
            for k in range(steps):
                t = t0 + k * h
                for i in range(n):
                    yn[i], ypn[i] = y[i], yp[i]
                    y[i] = yn[i]                                       # predictor: y_n (stiff directions)
                    yp[i] = -ypn[i]
                ok, m = stage(residual, t + gamma * h, y, yp, y_ro, yp_ro, p, u, u_ro, first, count, starts, rows,
                              c, lu, piv, w, r, rate_memory, tol, iterations, divergence, roundoff, first_rate)
                calls += m
                if ok:
                    for i in range(n):
                        yg[i] = y[i]
                        yp[i] = c * (y[i] - a2 * yg[i] + b2 * yn[i])      # predictor: y_g
                    ok, m = stage(residual, t + h, y, yp, y_ro, yp_ro, p, u, u_ro, first, count, starts, rows,
                                  c, lu, piv, w, r, rate_memory, tol, iterations, divergence, roundoff, first_rate)
                    calls += m
                if not ok:
                    for i in range(n):
                        y[i], yp[i] = yn[i], ypn[i]
                    return k, calls
            return steps, calls

        _KERNEL.append(advance)
    return _KERNEL[0]


class FixedStep:
    """The TR-BDF2 integrator of one model: its buffers, and the iteration
    matrix's LU with the step it was made for (kept across solves when
    ``keep_matrix``: a simplified Newton's matrix only sets how fast it
    converges, not to what)."""

    def __init__(self, model, step: float, keep_matrix: bool):
        self.model, self.step, self.keep_matrix = model, float(step), bool(keep_matrix)
        self.module = model.numba()
        n = model.n
        self.y, self.yp = np.empty(n), np.empty(n)
        self.y_ro = self.y.view()        # read-only views of the same memory (the residual's signature)
        self.y_ro.flags.writeable = False
        self.yp_ro = self.yp.view()
        self.yp_ro.flags.writeable = False
        self.u = np.zeros(len(model.input_names))
        self.u_ro = self.u.view()
        self.u_ro.flags.writeable = False
        self.lu = None              # (LU factors C-ordered, pivots, h)
        self.parts = None           # (F_y, F_y') supplied for the next solve's first matrix
        self.rate_memory = np.array([20.0])
        self.counters = {"steps": 0, "residuals": 0, "jacobians": 0, "splits": 0, "ida_intervals": 0}
        self._ida = None            # the IDA object of the intervals where the fixed step's Newton fails

    def supply_matrix(self, dF_dy: np.ndarray, dF_dyp: np.ndarray) -> None:
        """The next solve's first iteration matrix from its parts F_y and F_y' (n x n) at
        or near its start (a caller that has them already: a filter's linearisation)."""
        self.parts = (dF_dy, dF_dyp)

    def _supplied(self, h: float) -> None:
        dF_dy, dF_dyp = self.parts
        self.parts = None
        lu, piv, info = dgetrf(dF_dy + (C_FACTOR / h) * dF_dyp)
        if info != 0:
            raise np.linalg.LinAlgError(f"the supplied iteration matrix is singular (LAPACK dgetrf info {info})")
        self.lu = (np.ascontiguousarray(lu), np.asarray(piv, dtype=np.int64), h)
        self.rate_memory[0] = 20.0

    def _matrix(self, problem, t: float, h: float) -> None:
        u = problem.inputs(t)
        J = self.module.iteration_matrix
        out = np.empty((self.model.n, self.model.n))
        J(float(t), self.y_ro, self.yp_ro, readonly(problem.p), readonly(u), C_FACTOR / h, out)
        lu, piv, info = dgetrf(out)
        if info != 0:
            raise np.linalg.LinAlgError(f"the iteration matrix is singular at t = {t:g} s (LAPACK dgetrf info {info})")
        self.lu = (np.ascontiguousarray(lu), np.asarray(piv, dtype=np.int64), h)
        self.rate_memory[0] = 20.0
        self.counters["jacobians"] += 1

    def interval(self, problem, t0: float, t1: float, w: np.ndarray, p_ro, packed) -> tuple[float, str | None]:
        """Integrate from (t0, self.y, self.yp) to t1 in equal steps of at most
        ``step``; returns (the time reached, None or the cause of a failure)."""
        steps = max(1, math.ceil((t1 - t0) / self.step * (1.0 - 1e-12)))
        h = (t1 - t0) / steps
        advance = _kernel()
        done_total = 0
        fresh = False
        if self.parts is not None:
            self._supplied(h)
            fresh = True
        elif self.lu is None or abs(self.lu[2] - h) > 1e-9 * h:
            self._matrix(problem, t0, h)
            fresh = True
        while done_total < steps:
            lu, piv, _ = self.lu
            t = t0 + done_total * h
            if self.lu[2] != h:                         # after a split: the matrix of the shorter step
                self._matrix(problem, t, h)
                lu, piv, _ = self.lu
                fresh = True
            done, calls = advance(self.module.residual, t, h, steps - done_total, self.y, self.yp, self.y_ro,
                                  self.yp_ro, p_ro, self.u, self.u_ro, packed.first, packed.count, packed.starts,
                                  packed.rows, lu, piv, w, self.rate_memory, NEWTON_TOL, NEWTON_ITERATIONS,
                                  DIVERGENCE_RATE, ROUNDOFF_NORM, FIRST_RATE, GAMMA, C_FACTOR)
            self.counters["residuals"] += calls
            self.counters["steps"] += done
            done_total += done
            if done_total < steps:
                if fresh and done == 0:                 # a fresh matrix did not converge: shorter steps
                    if h / 2 < self.step * MIN_STEP_FRACTION:
                        return t0 + done_total * h, (f"the simplified Newton iteration did not converge with a "
                                                     f"fresh iteration matrix (step {h:.3g} s, "
                                                     f"{self.step / h:.0f} times shorter than the fixed step)")
                    t0, steps, done_total, h = t0 + done_total * h, 2 * (steps - done_total), 0, h / 2
                    self.counters["splits"] += 1
                    continue
                self._matrix(problem, t0 + done_total * h, h)
                fresh = True
            else:
                fresh = False
        return t1, None


    def by_ida(self, problem, t0: float, t1: float) -> str | None:
        """IDA from (t0, self.y, self.yp) to t1 (where the simplified Newton iteration
        failed even in steps 64 times shorter: a valve's steep opening); None, or its cause."""
        segment = problem.starting_from(t0, self.y, self.yp, times=np.array([t0, t1]))
        if self._ida is None or not self._ida.fits(segment):
            self._ida = IdaIntegrator(segment)
        t, y, yp, stats, failure = ida_integrate(segment, segment.times, segment.y0, segment.yp0,
                                                 integrator=self._ida)
        self.counters["ida_intervals"] += 1
        self.counters["residuals"] += stats.residual_evaluations
        self.counters["jacobians"] += stats.jacobian_evaluations
        if failure is not None:
            return f"the simplified Newton iteration did not converge, and IDA from {t0:.6g} s: {failure.cause}"
        self.y[:], self.yp[:] = y[-1], yp[-1]
        self.lu = None
        return None


def integrate(problem, times, y0, yp0, integrator: FixedStep, progress=None):
    """TR-BDF2 from (times[0], y0, y0') over the output ``times`` (stopping at the
    input profiles' breakpoints); returns (t, y, yp, Statistics, Failure or None)."""
    tic = time.perf_counter()
    model, opts = problem.model, problem.options
    atol = absolute_tolerances(model, opts)
    fs = integrator
    if not fs.keep_matrix and fs.parts is None:
        fs.lu = None
    fs.counters.update(steps=0, residuals=0, jacobians=0, splits=0, ida_intervals=0)
    fs.y[:], fs.yp[:] = y0, yp0
    w = 1.0 / (opts.rtol * np.abs(np.asarray(y0, dtype=float)) + atol)
    p_ro, packed = readonly(problem.p), problem.packed
    t_end = float(times[-1])
    stops = sorted({float(b) for b in problem.breakpoints if times[0] < b < t_end} | {float(t) for t in times[1:]})
    ts, ys, yps = [float(times[0])], [np.array(y0, dtype=float)], [np.array(yp0, dtype=float)]
    outputs = {float(t) for t in times[1:]}
    failure = None
    t = float(times[0])
    for stop in stops:
        try:
            reached, cause = fs.interval(problem, t, stop, w, p_ro, packed)
        except np.linalg.LinAlgError as exc:
            reached, cause = t, str(exc)
        raise_if_pending()
        if cause is not None:                       # IDA, with its error control, from there to the stop
            cause = fs.by_ida(problem, reached, stop)
            if cause is not None:
                failure = Failure(float(reached), cause, FailureKind.SOLVER_ERROR,
                                  offending(model, fs.y, fs.yp, atol, fs.step))
                break
        t = stop
        if stop in outputs:
            ts.append(stop)
            ys.append(fs.y.copy())
            yps.append(fs.yp.copy())
            if progress:
                progress(stop)
    stats = Statistics(SOLVER, fs.counters["steps"], fs.counters["residuals"], fs.counters["jacobians"],
                       time.perf_counter() - tic, opts.rtol, opts.atol, fs.step, opts.min_step_ratio,
                       opts.max_wall_time, extra={"fixed_step": fs.step, "halved_steps": fs.counters["splits"],
                              "ida_intervals": fs.counters["ida_intervals"]})
    return np.array(ts), np.array(ys), np.array(yps), stats, failure
