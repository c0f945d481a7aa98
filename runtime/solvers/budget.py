"""The solver-effort budget both integrators keep to (``SolverOptions``), so
that a hopeless run fails in seconds instead of grinding on with tiny steps:

* ``min_step_ratio``: the mean step must stay above ``min_step_ratio`` x
  min(max_step, output interval) (smaller for tolerances tighter than the
  defaults: :func:`smallest_mean_step`) - over the last :data:`STALL_WINDOW`
  steps on IDA (which is stepped from here), over each output interval on IDAS
  (as its step limit per output interval);
* ``max_wall_time`` [s]: wall-clock time of the integration (IDAS is interrupted
  by a timer signal in the main thread, :class:`WallClock`; in other threads
  the limit is checked between its integrator calls).

Also here: the tolerances, and the states a failure report names
(:func:`offending`)."""
from __future__ import annotations

import math
import signal
import threading
import time
from contextlib import contextmanager

import numpy as np

from ..files import SolverOptions
from ..interrupt import raise_if_pending
from ..model import Model

STALL_WINDOW = 1000      # steps over which the mean step is checked (IDA)
DEFAULT_RTOL, DEFAULT_ATOL = SolverOptions.rtol, SolverOptions.atol


def state_tolerances(model: Model) -> np.ndarray:
    """Each state's absolute tolerance [its unit], from the manifest: what a
    user needs to resolve (docs/model.md, "Tolerances")."""
    return model.atol


def absolute_tolerances(model: Model, opts) -> np.ndarray:
    """The integrator's absolute tolerances: the scenario's ``atol`` (a factor,
    default 1) times each state's own tolerance."""
    return opts.atol * state_tolerances(model)


def smallest_mean_step(opts, times) -> tuple[float, str]:
    """The budget's smallest mean step [s], and how it was reached (for the
    failure report): ``min_step_ratio`` x min(max_step, output interval), times
    min(1, sqrt(rtol / 1e-5), sqrt(atol / 1)) against the default tolerances
    (rtol 1e-5, atol factor 1) - BDF steps shrink at most like the square root
    of the tolerance (order 1), so tightening the tolerances never makes a
    healthy run fail the budget."""
    interval = float(times[1] - times[0]) if len(times) > 1 else opts.max_step
    reference = min(opts.max_step, interval)
    factor = min(1.0, math.sqrt(opts.rtol / DEFAULT_RTOL), math.sqrt(opts.atol / DEFAULT_ATOL))
    h_min = opts.min_step_ratio * reference * factor
    how = f"solver.min_step_ratio {opts.min_step_ratio:g} x {reference:g} s"
    if factor < 1:
        how += f" x {factor:.3g} (tight tolerances)"
    return h_min, f"{how} = {h_min:.3g} s"


def too_small_cause(how, advanced, steps) -> str:
    return (f"solver-effort budget: steps too small, the last {steps} steps advanced {advanced:.3g} s "
            f"(mean {advanced / steps:.3g} s, below {how}; the model is too stiff or an input is absurd)")


def wall_clock_cause(opts) -> str:
    return (f"solver-effort budget: wall-clock limit of {opts.max_wall_time:g} s reached "
            f"(solver.max_wall_time, --max-wall-time)")


def offending(model: Model, y, yp, atol, dt, k=4) -> tuple[dict, ...]:
    """States changing most over the last step, relative to their tolerance."""
    score = np.abs(yp) * max(dt, 1e-12) / atol
    order = np.argsort(score)[::-1][:k]
    return tuple({"state": model.state_names[i], "value": float(y[i]), "rate": float(yp[i])} for i in order)


class OverBudget(Exception):
    """The wall-clock limit was reached during an IDAS call."""


class WallClock:
    """The wall-clock limit of an IDAS run.  CasADi checks for signals while it
    integrates (and fails the call when a signal handler raises), so in the main
    thread a timer signal interrupts a call in flight; elsewhere, or when a timer
    is already in use, the limit is checked between integrator calls only."""

    def __init__(self, seconds: float):
        self.deadline = time.perf_counter() + seconds
        self.fired = False
        self._inside = False
        self._previous = None

    def arm(self) -> None:
        if (threading.current_thread() is not threading.main_thread()
                or not hasattr(signal, "setitimer") or signal.getitimer(signal.ITIMER_REAL)[0] > 0):
            return
        self._previous = signal.signal(signal.SIGALRM, self._handler)
        signal.setitimer(signal.ITIMER_REAL, max(self.deadline - time.perf_counter(), 1e-3))

    def disarm(self) -> None:
        if self._previous is not None:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self._previous)
            self._previous = None

    def _handler(self, signum, frame):
        self.fired = True
        if self._inside:
            raise OverBudget()

    def check(self) -> None:
        if self.fired or time.perf_counter() > self.deadline:
            self.fired = True
            raise OverBudget()

    @contextmanager
    def interruptible(self):
        """Around an IDAS call: a timer signal then fails the call (a Ctrl-C
        during it, whether it failed the call or not, is raised as
        :class:`~dualsteer.runtime.interrupt.Interrupted`)."""
        self.check()
        self._inside = True
        try:
            yield
        except RuntimeError:
            raise_if_pending()
            if self.fired:
                raise OverBudget() from None
            raise
        finally:
            self._inside = False
        # IDAS may take the handler's exception for a recoverable residual failure, retry the
        # step and finish the call: a signal that arrived during a call that succeeded is raised too
        raise_if_pending()
