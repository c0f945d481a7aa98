"""Events: where a solve notes, or stops at, something that happens.

* :class:`Event` - a state event: ``function(t, y, yp, outputs)`` crossing
  zero (a bool: becoming true) in ``direction``; e.g. the tip-over of
  :func:`dualsteer.runtime.simulation.simulate`, a wheel lifting, a user's
  threshold.
* :class:`TimeEvent` - given instants (a controller's samples): the solution
  reaches each exactly.

Both backends treat them alike (:class:`EventWatch`): a state event is
detected at the output times (its function is evaluated there, with the
output channels), and located between the two output times that bracket the
change by bisection on re-integrations of that interval from its first point
(each re-integration :data:`SUBDIVISIONS` sub-intervals; to ``tolerance``
seconds, by default a thousandth of the interval).  So IDA and IDAS stop at
the same time to the tolerance of their integrations.  A change that comes and
goes within one output interval is not seen: raise the output rate.  (IDA's
own root finding would look at every step, but a Python call with the output
channels at every step costs about a third of the figure eight's integration;
CasADi 3.8's IDAS has none: casadi issue 4393.)

A terminal event ends the solution at the located time, with the state there
as its last point, and (before the last output time) a
:class:`~dualsteer.runtime.solvers.solution.Failure` of kind ``event`` whose
cause is the event's message.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .solution import EventHit, Failure, FailureKind

SUBDIVISIONS = 8          # sub-intervals of each re-integration that locates an event
TOLERANCE = 1e-3          # default location tolerance, a fraction of the output interval


@dataclass(frozen=True)
class Event:
    """A state event: ``function(t, y, yp, outputs) -> float`` (or bool: True
    counts as +1, False as -1) crossing zero; ``direction`` +1 rising (from
    below zero to zero or above), -1 falling, 0 either; ``terminal`` ends the
    solve there; ``message(t, outputs) -> str`` the text of the hit (default
    "event NAME at t = ..."); ``tolerance`` [s] of the location."""

    name: str
    function: Callable
    direction: int = 0
    terminal: bool = True
    message: Callable | None = None
    tolerance: float | None = None

    def value(self, t, y, yp, outputs) -> float:
        v = self.function(t, y, yp, outputs)
        if isinstance(v, (bool, np.bool_)):
            return 1.0 if v else -1.0
        return float(v)

    def crossed(self, before: float, after: float) -> bool:
        rising = before < 0.0 <= after
        falling = before > 0.0 >= after
        return rising if self.direction > 0 else falling if self.direction < 0 else rising or falling

    def text(self, t, outputs) -> str:
        return self.message(t, outputs) if self.message is not None else f"event {self.name} at t = {t:.4f} s"


@dataclass(frozen=True)
class TimeEvent:
    """Instants ``times`` [s] the solution reaches exactly (the state there is
    in each hit); ``terminal`` ends the solve at the first one after its start."""

    name: str
    times: tuple[float, ...]
    terminal: bool = True

    def __post_init__(self):
        object.__setattr__(self, "times", tuple(sorted(float(t) for t in self.times)))


class EventWatch:
    """The events of one solve: the grid to integrate over (the output times
    and the time events' instants, up to the first terminal one), the check
    after each of its points (:meth:`after`), and the solution cut at the
    terminal hit (:meth:`solution`).

    ``segment(t0, y0, yp0, grid) -> (Y, YP, statistics)`` (states at
    grid[1:], or None for Y when it failed) is the solver's re-integration used
    to locate a state event."""

    def __init__(self, problem, events, times, segment):
        self.problem = problem
        self.state_events = [e for e in events if isinstance(e, Event)]
        self.time_events = [e for e in events if isinstance(e, TimeEvent)]
        unknown = [e for e in events if not isinstance(e, (Event, TimeEvent))]
        if unknown:
            raise TypeError(f"events: an Event or a TimeEvent, got {unknown[0]!r}")
        self.segment = segment
        times = np.asarray(times, dtype=float)
        t0, t_end = float(times[0]), float(times[-1])
        self.instants: dict[float, list[TimeEvent]] = {}
        for e in self.time_events:
            for t in e.times:
                if t0 < t <= t_end:
                    self.instants.setdefault(t, []).append(e)
        stop = min((t for t, es in self.instants.items() if any(e.terminal for e in es)), default=t_end)
        if self.instants:
            grid = np.union1d(times[times <= stop], [t for t in self.instants if t <= stop])
            self.requested = np.isin(grid, times)
        else:                                              # (times increase: Problem.output_times)
            grid = times
            self.requested = np.ones(len(times), dtype=bool)
        self.grid = grid
        self.times = times                                 # the output times asked for (the budget's interval)
        self.end = t_end
        self.hits: list[EventHit] = []
        self.stop: EventHit | None = None
        self.located = []                                  # statistics of the re-integrations
        self.check_seconds = 0.0                           # [s] in the checks, re-integrations aside
        self._u = np.zeros(len(problem.profiles))
        self._last = None
        self._outputs_of = {}                              # t -> the outputs at that grid point
        self._prefetched = {}
        if self.state_events:
            tic = time.perf_counter()
            self._last = (t0, problem.y0, problem.yp0, self._values(t0, problem.y0, problem.yp0))
            self.check_seconds += time.perf_counter() - tic

    @property
    def active(self) -> bool:
        return bool(self.state_events or self.instants)

    def _outputs(self, t, y, yp):
        pr = self.problem
        return pr.backend.outputs(t, y, yp, pr.p, pr.inputs(t, self._u))

    def _values(self, t, y, yp):
        out = self._prefetched.pop(t, None)
        if out is None:
            out = self._outputs(t, y, yp)
        self._outputs_of[t] = out
        return [e.value(t, y, yp, out) for e in self.state_events]

    def prefetch(self, t, Y, YP) -> None:
        """The outputs at many grid points to come, in one call of the backend
        (IDAS hands over its points after each integration)."""
        if not self.state_events or len(t) == 0:
            return
        tic = time.perf_counter()
        pr = self.problem
        U = np.array([pr.inputs(tk) for tk in t])
        for tk, out in zip(t, pr.backend.outputs_many(np.asarray(t, dtype=float), Y, YP, pr.p, U)):
            self._prefetched[float(tk)] = out
        self.check_seconds += time.perf_counter() - tic

    def after(self, t: float, y, yp) -> bool:
        """Check the events at a grid point (in order, after the start); True: stop here."""
        tic = time.perf_counter()
        located = sum(s.wall_time for s in self.located)
        t = float(t)
        hits = []
        if self.state_events:
            values = self._values(t, y, yp)
            t_a, y_a, yp_a, before = self._last
            for e, g0, g1 in zip(self.state_events, before, values):
                if e.crossed(g0, g1):
                    hits.append(self._locate(e, (t_a, y_a, yp_a, g0), (t, y, yp, g1)))
            self._last = (t, y, yp, values)
        for e in self.instants.get(t, ()):
            hits.append(EventHit(e.name, t, f"time event {e.name} at t = {t:.6g} s", e.terminal,
                                 np.array(y), np.array(yp)))
        hits.sort(key=lambda h: h.time)
        stop = False
        for h in hits:
            self.hits.append(h)
            if h.terminal:
                self.stop = h
                stop = True
                break
        self.check_seconds += time.perf_counter() - tic - (sum(s.wall_time for s in self.located) - located)
        return stop

    def _locate(self, event: Event, a, b) -> EventHit:
        """Bisection on re-integrations from the bracket's first point."""
        tol = event.tolerance or TOLERANCE * (b[0] - a[0])
        while b[0] - a[0] > tol:
            grid = np.linspace(a[0], b[0], SUBDIVISIONS + 1)
            Y, YP, stats = self.segment(a[0], a[1], a[2], grid)
            self.located.append(stats)
            if Y is None:
                break
            prev = a
            for tk, yk, ypk in zip(grid[1:], Y, YP):
                g = event.value(tk, yk, ypk, self._outputs(tk, yk, ypk))
                if event.crossed(prev[3], g):
                    a, b = prev, (float(tk), yk, ypk, g)
                    break
                prev = (float(tk), yk, ypk, g)
            else:            # the re-integration does not change sign: keep the bracket found
                break
        t, y, yp = b[0], np.array(b[1]), np.array(b[2])
        out = self._outputs(t, y, yp)
        self._outputs_of[t] = out
        return EventHit(event.name, t, event.text(t, out), event.terminal, y, yp)

    def solution(self, problem, t, y, yp, statistics, failure):
        """The solution from the integrated grid points (t, y, yp): the output
        times only, cut at a terminal hit (its state the last point)."""
        from .solution import Solution

        t = np.asarray(t, dtype=float)
        keep = self.requested[:len(t)].copy()
        if self.stop is not None:
            keep &= t < self.stop.time
        t, y, yp = t[keep], np.asarray(y)[keep], np.asarray(yp)[keep]
        if self.stop is not None:
            t = np.append(t, self.stop.time)
            y = np.vstack([y, self.stop.y[None, :]])
            yp = np.vstack([yp, self.stop.yp[None, :]])
            if self.stop.time < self.end:              # (at the last output time the solution is complete)
                failure = Failure(self.stop.time, self.stop.message, FailureKind.EVENT, (), self.stop.name)
        for s in self.located:
            statistics.add(s)
        known = None
        if self.state_events and all(float(tk) in self._outputs_of for tk in t):
            known = np.array([self._outputs_of[float(tk)] for tk in t]).reshape(len(t), -1)
        return Solution(problem, t, y, yp, statistics, failure, tuple(self.hits), known_outputs=known)
