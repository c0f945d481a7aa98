"""SUNDIALS IDAS through CasADi (compiled C where a C compiler exists): the
integration of a :class:`~dualsteer.runtime.solvers.problem.Problem` over
output times.

One IDAS call over the whole output grid (its fastest: no restarts); the
output points are then handed to the events' watch in order (their output
channels in one call), and the solution is cut where it says stop.  If the
call fails, the run is repeated in chunks of ``chunk`` seconds, to keep what
can be computed and to locate the failure (the watch after each chunk, so an
event before the failure ends the run there).  The checks of the events come
after the integration and are not in its wall time (the re-integrations that
locate an event are).  The solver-effort budget becomes IDAS's step limit per output
interval, and the wall-clock limit interrupts a call in flight
(:class:`~dualsteer.runtime.solvers.budget.WallClock`).
"""
from __future__ import annotations

import math
import time

import numpy as np

from . import idas_call
from .budget import (
    OverBudget,
    WallClock,
    absolute_tolerances,
    offending,
    smallest_mean_step,
    wall_clock_cause,
)
from .semi_explicit import semi_explicit_dae
from .solution import Failure, FailureKind, Statistics


def _budget(opts, times) -> tuple[int, str, float]:
    """IDAS's step limit per output interval from the budget's smallest mean step."""
    h_min, how = smallest_mean_step(opts, times)
    interval = float(times[1] - times[0]) if len(times) > 1 else opts.max_step
    return min(opts.max_steps, max(1, math.ceil(interval / h_min))), how, interval


class _Calls:
    """IDAS calls of one integration: each from a state over output times, the
    effort summed."""

    def __init__(self, problem, options, clock, compiled):
        self.problem, self.options, self.clock, self.compiled = problem, options, clock, compiled
        self.form = semi_explicit_dae(problem.model)
        self.counts = {"steps": 0, "residual_evaluations": 0, "jacobian_evaluations": 0, "error_test_failures": 0}
        self.engine_compiled = None

    def run(self, t0, grid_times, y, yp) -> list:
        """(y, y') at each of ``grid_times`` from (t0, y, yp); raises RuntimeError, OverBudget."""
        pr = self.problem
        self.clock.check()
        grid, U, where = idas_call.input_grid(pr.profiles, np.concatenate([[t0], grid_times]), pr.breakpoints)
        x0, z0 = self.form.pack(np.asarray(y, dtype=float), np.asarray(yp, dtype=float))
        sol = idas_call.integrate(self.form, pr.p, x0, z0, grid, U, self.options, self.compiled,
                                  guard=self.clock.interruptible)
        self.engine_compiled = sol.compiled
        for key in self.counts:
            self.counts[key] += sol.stats[key]
        Y, YP = self.form.states_at(sol, pr.p, where[1:])
        return list(zip(Y.T, YP.T))

    def statistics(self, opts, wall) -> Statistics:
        engine = "compiled C" if self.engine_compiled else "virtual machine"
        return Statistics(f"SUNDIALS IDAS (CasADi, {engine})", self.counts["steps"],
                          self.counts["residual_evaluations"], self.counts["jacobian_evaluations"], wall,
                          opts.rtol, opts.atol, opts.max_step, opts.min_step_ratio, opts.max_wall_time,
                          error_test_failures=self.counts["error_test_failures"], engine=engine)


def _cause(exc: RuntimeError, opts, budget_steps: int, how: str, interval: float) -> tuple[str, FailureKind]:
    lines = [ln for ln in str(exc).strip().splitlines() if ln.strip()]
    cause = lines[-1] if lines else "IDAS failed"
    if "IDA_TOO_MUCH_WORK" in cause and budget_steps < opts.max_steps:
        return (f"solver-effort budget: steps too small, more than {budget_steps} steps in one output "
                f"interval of {interval:g} s (mean below {how}; the model is too stiff or an input is absurd)",
                FailureKind.BUDGET_STEPS)
    return cause, FailureKind.TOO_MUCH_WORK if "IDA_TOO_MUCH_WORK" in cause else FailureKind.SOLVER_ERROR


class _Points:
    """The output points kept so far; ``add`` hands them to the events' watch."""

    def __init__(self, t0, y0, yp0, watch):
        self.t, self.y, self.yp = [float(t0)], [y0], [yp0]
        self.watch = watch

    def add(self, points) -> bool:
        """Append output points; True when the watch stops the run."""
        points = list(points)
        if self.watch is not None:
            self.watch.prefetch([g for g, _, _ in points], [yy for _, yy, _ in points], [yyp for _, _, yyp in points])
        for g, yy, yyp in points:
            self.t.append(float(g))
            self.y.append(yy)
            self.yp.append(yyp)
            if self.watch is not None and self.watch.after(float(g), yy, yyp):
                return True
        return False

    def failure(self, model, opts, cause, kind, dt, time=None) -> Failure:
        """A failure after the last kept point (its fastest-changing states)."""
        return Failure(float(self.t[-1] if time is None else time), cause, kind,
                       offending(model, self.y[-1], self.yp[-1], absolute_tolerances(model, opts), dt))


def integrate(problem, times, y0, yp0, watch=None, progress=None, chunk: float = 1.0, compiled=None,
              budget_times=None):
    """IDAS from (times[0], y0, yp0) over the output ``times``;
    ``watch.after(t, y, yp)`` for every output point in order (the events,
    :class:`~dualsteer.runtime.solvers.events.EventWatch`; True: stop there),
    ``progress(t)`` as the run advances; ``budget_times``: the output times the
    budget's interval comes from (default ``times``).  Returns (t, y, yp,
    Statistics, Failure or None): what was computed, up to a failure."""
    model, opts = problem.model, problem.options
    times = np.asarray(times, dtype=float)
    budget_steps, how, interval = _budget(opts, times if budget_times is None else np.asarray(budget_times))
    clock = WallClock(opts.max_wall_time)
    calls = _Calls(problem, idas_call.IdasOptions(opts.rtol, opts.atol, opts.max_step, budget_steps), clock,
                   compiled)
    tic = time.perf_counter()
    y0, yp0 = np.asarray(y0, dtype=float), np.asarray(yp0, dtype=float)
    points = _Points(times[0], y0, yp0, watch)
    failure = None
    try:
        clock.arm()
        try:
            states = calls.run(times[0], times[1:], y0, yp0)
        except RuntimeError:
            failure = _in_chunks(calls, times, chunk, (y0, yp0), points, progress, (budget_steps, how, interval))
        else:
            points.add((g, yy, yyp) for g, (yy, yyp) in zip(times[1:], states))
            if progress:
                progress(points.t[-1])
    except OverBudget:
        failure = points.failure(model, opts, wall_clock_cause(opts), FailureKind.BUDGET_WALL_CLOCK, interval)
    finally:
        clock.disarm()
    checks = watch.check_seconds if watch is not None else 0.0
    stats = calls.statistics(opts, time.perf_counter() - tic - checks)
    return np.array(points.t), np.array(points.y), np.array(points.yp), stats, failure


def _in_chunks(calls, times, chunk, current, points, progress, budget):
    """The run again from its start in chunks (and at the breakpoints), up to the
    chunk that fails: its Failure, or None when an event stopped the run first."""
    model, opts, breakpoints = calls.problem.model, calls.problem.options, calls.problem.breakpoints
    edges = sorted(set(np.concatenate([np.arange(times[0], times[-1], chunk), [times[-1]],
                                       [b for b in breakpoints if times[0] < b < times[-1]]])))
    for a, b in zip(edges[:-1], edges[1:]):
        grid = [g for g in times if a < g <= b + 1e-12]
        if not grid or grid[-1] < b - 1e-12:
            grid.append(b)
        try:
            states = calls.run(a, np.array(grid), *current)
        except OverBudget:
            return points.failure(model, opts, wall_clock_cause(opts), FailureKind.BUDGET_WALL_CLOCK, b - a)
        except RuntimeError as exc:
            cause, kind = _cause(exc, opts, *budget)
            return points.failure(model, opts, cause, kind, b - a, time=a)
        current = states[-1]
        if points.add((g, yy, yyp) for g, (yy, yyp) in zip(grid, states) if np.min(np.abs(times - g)) < 1e-9):
            return None
        if progress:
            progress(b)
    return None


def segment(problem, t0, y0, yp0, grid, compiled=None):
    """One IDAS call from (t0, y0, yp0) over ``grid`` (grid[0] = t0): (Y, YP,
    Statistics) at grid[1:], Y None when it failed (a re-integration that
    locates an event)."""
    opts = problem.options
    budget_steps, _, _ = _budget(opts, grid)
    calls = _Calls(problem, idas_call.IdasOptions(opts.rtol, opts.atol, opts.max_step, budget_steps),
                   WallClock(opts.max_wall_time), compiled)
    tic = time.perf_counter()
    try:
        states = calls.run(float(grid[0]), np.asarray(grid[1:], dtype=float), y0, yp0)
    except (RuntimeError, OverBudget):
        return None, None, calls.statistics(opts, time.perf_counter() - tic)
    return ([s[0] for s in states], [s[1] for s in states], calls.statistics(opts, time.perf_counter() - tic))
