"""SUNDIALS IDA (scikit-sundae) on the numba backend: the integration of a
:class:`~dualsteer.runtime.solvers.problem.Problem` over output times.

IDA is stepped from here, one step at a time: it stops exactly at the input
profiles' breakpoints and at the end; the output times are interpolated by IDA
itself (its own polynomial of the order in use), so the output rate does not
limit the step size.  The solver-effort budget (:mod:`.budget`) is checked
after every step: the mean step over the last STALL_WINDOW steps, more than
``max_steps`` steps before an output time, the wall clock.
"""
from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..interrupt import raise_if_pending
from .backends import readonly
from .budget import (
    STALL_WINDOW,
    absolute_tolerances,
    offending,
    smallest_mean_step,
    too_small_cause,
    wall_clock_cause,
)
from .solution import Failure, FailureKind, Statistics
from .sundae import ida_class

SOLVER = "SUNDIALS IDA (scikit-sundae)"


@dataclass(frozen=True)
class Step:
    """An accepted IDA step, as ``step_callback`` sees it; ``native`` is the
    scikit-sundae solver (for diagnostics that read IDA's internals: bench/ida_probe.py)."""

    t: float
    y: np.ndarray
    yp: np.ndarray
    native: object


class Integrator:
    """One scikit-sundae IDA object for a sequence of problems of one model and
    one set of solver options (a filter's or a closed loop's sample intervals):
    built once, then re-initialised in place at each problem's start
    (``init_step`` on an existing solver is IDAReInit: the same memory, linear
    solver and options; IDA restarts at first order).  :meth:`bind` points its
    residual at another problem's parameters and inputs.  ``first_step`` [s]:
    IDA's first step after each (re-)initialisation (0: IDA's own estimate,
    a thousandth of the distance to the first stop, limited by y')."""

    def __init__(self, problem, first_step: float = 0.0):
        IDA = ida_class()
        model, opts = problem.model, problem.options
        self.model, self.first_step = model, float(first_step)
        self.key = _key(problem, self.first_step)
        module = model.numba()
        u_buf = np.zeros(len(model.input_names))
        u_ro = u_buf.view()
        u_ro.flags.writeable = False
        self.counters = counters = {"residuals": 0, "jacobians": 0}
        self._bound = bound = [None, None]          # (the inputs' evaluate, the read-only parameters)
        res_fn, jac_fn = module.residual, module.iteration_matrix

        def resfn(t, y, yp, res):
            bound[0](t, u_buf)
            res_fn(t, y, yp, bound[1], u_ro, res)
            counters["residuals"] += 1

        def jacfn(t, y, yp, res, cj, JJ):
            bound[0](t, u_buf)
            jac_fn(t, y, yp, bound[1], u_ro, cj, JJ)
            counters["jacobians"] += 1

        self.native = IDA(resfn, jacfn=jacfn, rtol=opts.rtol, atol=absolute_tolerances(model, opts),
                          max_step=opts.max_step, max_num_steps=opts.max_steps,
                          algebraic_idx=np.flatnonzero(model.algebraic), linsolver="dense",
                          first_step=self.first_step)
        self.bind(problem)

    def fits(self, problem) -> bool:
        """Whether ``problem`` can be integrated by this IDA object (the same model and options)."""
        return _key(problem, self.first_step) == self.key

    def bind(self, problem) -> None:
        """The residual from now on with ``problem``'s parameters and inputs; the counters from 0."""
        self._bound[0] = problem.packed.evaluate
        self._bound[1] = readonly(problem.p)
        self.counters["residuals"] = self.counters["jacobians"] = 0


def _key(problem, first_step: float) -> tuple:
    opts = problem.options
    return (id(problem.model), len(problem.p), opts.rtol, opts.atol, opts.max_step, opts.max_steps, first_step)


class _Stepper:
    """IDA stepped toward output times within the budget; the last step's (t, y, y')."""

    def __init__(self, problem, times, y0, yp0, step_callback, budget_times, integrator=None):
        self.model, self.opts = problem.model, problem.options
        if integrator is None:
            integrator = Integrator(problem)
        else:
            integrator.bind(problem)
        self.solver, self.counters = integrator.native, integrator.counters
        self.atol = absolute_tolerances(self.model, self.opts)
        self.deadline = time.perf_counter() + self.opts.max_wall_time
        self.h_min, self.how = smallest_mean_step(self.opts, times if budget_times is None else budget_times)
        self.recent = deque([float(times[0])], maxlen=STALL_WINDOW + 1)     # times of the last steps
        t_end = float(times[-1])
        self.stops = sorted({float(b) for b in problem.breakpoints if times[0] < b < t_end} | {t_end})
        self.next_stop = 0
        self.steps = 0
        self.step_callback = step_callback
        self.solver.init_step(float(times[0]), np.array(y0, dtype=float), np.array(yp0, dtype=float))
        self.t, self.y, self.yp = float(times[0]), y0, yp0

    def _fail(self, kind, t, cause, y, yp, dt) -> Failure:
        return Failure(float(t), cause, kind, offending(self.model, y, yp, self.atol, dt))

    def advance(self, t_out: float) -> Failure | None:
        """Step until the last step reaches ``t_out`` (stopping exactly at the
        breakpoints and the end); a Failure when a step fails or the budget is spent."""
        # locals in the loop: it runs once per IDA step
        solver, stops, recent, opts = self.solver, self.stops, self.recent, self.opts
        callback, h_min, deadline, next_stop = self.step_callback, self.h_min, self.deadline, self.next_stop
        t, y, yp = self.t, self.y, self.yp
        reached = 1e-12 * max(1.0, abs(t_out))
        interval_steps = 0
        failure = None
        while t < t_out - reached:
            while stops[next_stop] <= t + 1e-12 * max(1.0, abs(t)):
                next_stop += 1
            tstop = stops[next_stop]
            r = solver.step(tstop, method="onestep", tstop=tstop)
            if not r.success:
                raise_if_pending()      # a signal inside the residual fails the step: it is no failure
                failure = self._fail(FailureKind.SOLVER_ERROR, t, str(r.message), y, yp, r.t - t if r.t else 0)
                break
            interval_steps += 1
            dt = r.t - t
            if callback is not None:
                callback(Step(float(r.t), r.y, r.yp, solver))
            if interval_steps > opts.max_steps:
                failure = self._fail(FailureKind.TOO_MUCH_WORK, r.t,
                                     f"more than {opts.max_steps} steps before the next output time {t_out:g} s "
                                     f"(too much work; step size {dt:.3g} s)", r.y, r.yp, dt)
                break
            recent.append(float(r.t))
            if len(recent) > STALL_WINDOW and recent[-1] - recent[0] < STALL_WINDOW * h_min:
                failure = self._fail(FailureKind.BUDGET_STEPS, r.t,
                                     too_small_cause(self.how, recent[-1] - recent[0], STALL_WINDOW), r.y, r.yp, dt)
                break
            if time.perf_counter() > deadline:
                failure = self._fail(FailureKind.BUDGET_WALL_CLOCK, r.t, wall_clock_cause(opts), r.y, r.yp, dt)
                break
            t, y, yp = float(r.t), r.y, r.yp
        self.steps += interval_steps
        self.t, self.y, self.yp, self.next_stop = t, y, yp, next_stop
        return failure

    def output(self, t_out: float):
        """(y, y') at ``t_out``, reached by the last step: its end, or IDA's interpolant inside it."""
        if abs(self.t - t_out) <= 1e-12 * max(1.0, abs(t_out)):
            return self.y, self.yp
        r = self.solver.step(t_out, method="normal")
        return r.y, r.yp

    def statistics(self, wall: float) -> Statistics:
        opts = self.opts
        return Statistics(SOLVER, self.steps, self.counters["residuals"], self.counters["jacobians"], wall,
                          opts.rtol, opts.atol, opts.max_step, opts.min_step_ratio, opts.max_wall_time)


def integrate(problem, times, y0, yp0, watch=None, step_callback=None, progress=None, budget_times=None,
              integrator=None):
    """IDA from (times[0], y0, yp0) over the output ``times``;
    ``watch.after(t, y, yp)`` at every output time (the events,
    :class:`~dualsteer.runtime.solvers.events.EventWatch`; True: stop there,
    its time is part of the wall time), ``step_callback(Step)`` after every
    accepted step, ``progress(t)`` at every output time; ``budget_times``: the
    output times the budget's interval comes from (default ``times``; these
    may hold time events' instants too); ``integrator``: an :class:`Integrator`
    to re-initialise at (times[0], y0, y0') instead of a new IDA object (one
    that :meth:`Integrator.fits` the problem).  Returns (t, y, yp, Statistics,
    Failure or None): what was computed, up to a failure."""
    tic = time.perf_counter()
    stepper = _Stepper(problem, times, y0, yp0, step_callback, budget_times, integrator)
    ts, ys, yps = [float(times[0])], [np.array(y0)], [np.array(yp0)]
    failure = None
    for t_out in times[1:]:
        t_out = float(t_out)
        failure = stepper.advance(t_out)
        if failure:
            break
        y, yp = stepper.output(t_out)
        ts.append(t_out)
        ys.append(y)
        yps.append(yp)
        if progress:
            progress(t_out)
        if watch is not None and watch.after(t_out, y, yp):
            break
    return np.array(ts), np.array(ys), np.array(yps), stepper.statistics(time.perf_counter() - tic), failure
