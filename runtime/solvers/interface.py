"""One solver interface over both backends: ``solver(name).solve(problem,
times, sensitivities=..., events=..., step_callback=..., progress=...)`` ->
:class:`~dualsteer.runtime.solvers.solution.Solution`.

* ``"numba"`` (or ``"ida"``): SUNDIALS IDA through scikit-sundae on the numba
  residual and iteration matrix (:mod:`.ida`); ``step_callback(step)`` after
  every accepted step; no sensitivities.
* ``"casadi"`` (or ``"idas"``): SUNDIALS IDAS through CasADi on the compiled C
  of the semi-explicit form (:mod:`.idas`); sensitivities (:mod:`.sensitivities`).

A solve never raises for a solver failure: the solution holds what was
computed and its :class:`~dualsteer.runtime.solvers.solution.Failure`.  A
signal (Ctrl-C) is never a failure: :class:`~dualsteer.runtime.interrupt.Interrupted`
propagates.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..interrupt import raise_if_pending
from . import ida, idas
from .events import EventWatch
from .solution import Solution


class SolverOptionError(InputError):
    """An option the solver does not offer (one line)."""


class Solver:
    """The interface; :func:`solver` makes one."""

    name = ""

    def solve(self, problem, times=None, *, sensitivities=None, events=(), step_callback=None,
              progress=None) -> Solution:
        """Integrate ``problem`` over ``times`` (default: the problem's; they
        start at its t0).  ``sensitivities``: a
        :class:`~dualsteer.runtime.solvers.sensitivities.Sensitivities` request
        (IDAS only); ``events``: :class:`~dualsteer.runtime.solvers.events.Event`
        and :class:`~dualsteer.runtime.solvers.events.TimeEvent` objects;
        ``step_callback(step)`` after every accepted step (IDA only);
        ``progress(t)`` as the run advances."""
        times = problem.output_times(times)
        if sensitivities is not None and (events or step_callback is not None):
            raise SolverOptionError("sensitivities: not together with events or a step callback")
        try:
            if sensitivities is not None:
                return self._sensitivities(problem, times, sensitivities)
            watch = EventWatch(problem, events, times,
                               lambda t0, y0, yp0, grid: self._segment(problem, t0, y0, yp0, grid))
            t, y, yp, stats, failure = self._integrate(problem, watch.grid, watch if watch.active else None,
                                                       step_callback, progress)
        except (SystemError, TypeError):
            # a signal handler's exception inside a CasADi (SWIG) call comes out as one of these
            raise_if_pending()
            raise
        return watch.solution(problem, t, y, yp, stats, failure)

    def _integrate(self, problem, grid, watch, step_callback, progress):
        raise NotImplementedError

    def _segment(self, problem, t0, y0, yp0, grid):
        raise NotImplementedError

    def _sensitivities(self, problem, times, request) -> Solution:
        raise SolverOptionError(f"sensitivities: IDAS only (backend casadi); the {self.name} backend "
                                "integrates no sensitivities")


class IdaSolver(Solver):
    """SUNDIALS IDA (scikit-sundae) on the numba backend.

    ``persistent``: keep one IDA object alive across solves and re-initialise it
    in place at each problem's start (:class:`~.ida.Integrator`; for many short
    solves of one model and options, e.g. restarts from sample to sample: a new
    IDA object costs about a millisecond); a problem of another model or other
    options gets a new one.  The result is that of a fresh solve (IDA restarts
    at first order either way; tests/test_solvers_persistent.py).  Not for
    nested use: a ``step_callback`` must not solve with the same solver.
    ``first_step`` [s]: IDA's first step at each start (0: its own estimate)."""

    name = "numba"

    def __init__(self, persistent: bool = False, first_step: float = 0.0):
        if not (isinstance(first_step, (int, float)) and 0.0 <= first_step < float("inf")):
            raise SolverOptionError(f"first_step: a number of seconds >= 0 (0: IDA's own estimate), "
                                    f"got {first_step!r}")
        self.persistent = bool(persistent)
        self.first_step = float(first_step)
        self._integrator = None

    def _native(self, problem):
        """The IDA object for ``problem``: the kept one when it fits, else a new one (kept when persistent)."""
        if self._integrator is not None and self._integrator.fits(problem):
            return self._integrator
        integrator = ida.Integrator(problem, self.first_step)
        if self.persistent:
            self._integrator = integrator
        return integrator

    def _integrate(self, problem, grid, watch, step_callback, progress):
        return ida.integrate(problem, grid, problem.y0, problem.yp0, watch, step_callback, progress,
                             budget_times=watch.times if watch is not None else None,
                             integrator=self._native(problem))

    def _segment(self, problem, t0, y0, yp0, grid):
        # a new IDA object: the event's re-integrations run inside a solve of the kept one
        t, y, yp, stats, failure = ida.integrate(problem, grid, y0, yp0,
                                                 integrator=ida.Integrator(problem, self.first_step))
        return (None, None, stats) if failure else (y[1:], yp[1:], stats)


class IdasSolver(Solver):
    """SUNDIALS IDAS (CasADi) on the compiled C of the semi-explicit form
    (``compiled=False``: CasADi's virtual machine; None: compiled where a C
    compiler works); ``chunk`` [s]: the chunks a failed run is repeated in."""

    name = "casadi"

    def __init__(self, compiled: bool | None = None, chunk: float = 1.0):
        self.compiled = compiled
        self.chunk = chunk

    def _integrate(self, problem, grid, watch, step_callback, progress):
        if step_callback is not None:
            raise SolverOptionError("step_callback: IDA only (backend numba); IDAS steps inside CasADi")
        return idas.integrate(problem, grid, problem.y0, problem.yp0, watch, progress, self.chunk, self.compiled,
                              budget_times=watch.times if watch is not None else None)

    def _segment(self, problem, t0, y0, yp0, grid):
        return idas.segment(problem, t0, y0, yp0, grid, self.compiled)

    def _sensitivities(self, problem, times, request) -> Solution:
        from . import sensitivities

        return sensitivities.solve(problem, times, request, self.compiled)


def _trbdf2():
    """The fixed-step module, imported when first used (it imports scipy.linalg, which a
    simulate does not need: tests/test_solver_imports.py)."""
    from . import trbdf2

    return trbdf2


class FixedStepSolver(Solver):
    """TR-BDF2 in fixed steps of at most ``step`` [s] on the numba backend
    (:mod:`.trbdf2`): no error control, the local error is the caller's to bound;
    for many short solves (a filter's predictions), not a default anywhere.
    ``keep_matrix``: keep the iteration matrix's LU across solves (made anew
    whenever the simplified Newton iteration stops converging)."""

    name = "trbdf2"

    def __init__(self, step: float = 0.0, keep_matrix: bool = False):
        if not (isinstance(step, (int, float)) and 0.0 < step < float("inf")):
            raise SolverOptionError(f"step: the fixed step's largest length, a number of seconds > 0, got {step!r}")
        self.step = float(step)
        self.keep_matrix = bool(keep_matrix)
        self._integrator = None

    def _native(self, problem):
        if problem.backend.name != "numba":
            raise SolverOptionError(f"solver trbdf2: the numba backend only, the problem's is {problem.backend.name}")
        if self._integrator is None or self._integrator.model is not problem.model:
            self._integrator = _trbdf2().FixedStep(problem.model, self.step, self.keep_matrix)
        return self._integrator

    def supply_matrix(self, problem, dF_dy, dF_dyp) -> None:
        """The next solve's first iteration matrix F_y + c F_y' from its parts at (or near)
        ``problem``'s start, instead of the model's own evaluation there (a caller that has
        them: a filter's linearisation); only how fast the Newton iteration converges
        depends on it."""
        self._native(problem).supply_matrix(np.asarray(dF_dy, dtype=float), np.asarray(dF_dyp, dtype=float))

    def _integrate(self, problem, grid, watch, step_callback, progress):
        if step_callback is not None:
            raise SolverOptionError("step_callback: IDA only (backend numba)")
        integrator = self._native(problem)
        integrate = _trbdf2().integrate
        if watch is None:
            return integrate(problem, grid, problem.y0, problem.yp0, integrator, progress)
        t, y, yp, stats, failure = integrate(problem, grid, problem.y0, problem.yp0, integrator, progress)
        for k in range(1, len(t)):
            if watch.after(float(t[k]), y[k], yp[k]):
                return t[:k + 1], y[:k + 1], yp[:k + 1], stats, failure
        return t, y, yp, stats, failure

    def _segment(self, problem, t0, y0, yp0, grid):
        integrator = _trbdf2().FixedStep(problem.model, self.step, False)
        t, y, yp, stats, failure = _trbdf2().integrate(problem, grid, y0, yp0, integrator)
        return (None, None, stats) if failure else (y[1:], yp[1:], stats)


SOLVERS = {"numba": IdaSolver, "ida": IdaSolver, "casadi": IdasSolver, "idas": IdasSolver,
           "trbdf2": FixedStepSolver}


def solver(name: str = "numba", **options) -> Solver:
    """The solver of a backend: ``"numba"`` (IDA; options ``persistent``,
    ``first_step``), ``"casadi"`` (IDAS; options ``compiled``, ``chunk``) or
    ``"trbdf2"`` (fixed-step TR-BDF2 on numba; options ``step``, ``keep_matrix``)."""
    if name not in SOLVERS:
        raise SolverOptionError(f"solver {name!r}: allowed numba, casadi, trbdf2")
    return SOLVERS[name](**options)


def solve(problem, times=None, **kw) -> Solution:
    """``solver(problem's backend).solve(problem, times, ...)``."""
    return solver(problem.backend.name).solve(problem, times, **kw)
