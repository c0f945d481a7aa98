"""Time integration: SUNDIALS IDA through scikit-sundae on the numba backend,
SUNDIALS IDAS through CasADi on the CasADi backend.

Both return a :class:`Trajectory`; a failure does not raise: the trajectory
holds what was computed, ``complete`` is False and ``failure`` says when, why
and which states were moving fastest (relative to their tolerance).

Both keep to a solver-effort budget (``SolverOptions``), so that a hopeless run
fails in seconds instead of grinding on with tiny steps:

* ``min_step_ratio``: the mean step must stay above ``min_step_ratio`` x
  min(max_step, output interval) (smaller for tolerances tighter than the
  defaults: :func:`_smallest_mean_step`) - over the last :data:`STALL_WINDOW`
  steps on IDA (which is stepped from here), over each output interval on IDAS
  (as its step limit per output interval);
* ``max_wall_time`` [s]: wall-clock time of the integration (IDAS is interrupted
  by a timer signal in the main thread; in other threads the limit is checked
  between its integrator calls).
"""
from __future__ import annotations

import math
import signal
import threading
import time
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..files import PackedInputs, SolverOptions
from ..interrupt import raise_if_pending
from ..model import Model
from .backends import readonly


@dataclass
class Trajectory:
    t: np.ndarray
    y: np.ndarray            # (len(t), n)
    yp: np.ndarray
    complete: bool
    stats: dict = field(default_factory=dict)
    failure: dict | None = None


def state_tolerances(model: Model) -> np.ndarray:
    """Each state's absolute tolerance [its unit], from the manifest: what a
    user needs to resolve (docs/model.md, "Tolerances")."""
    return model.atol


def absolute_tolerances(model: Model, opts) -> np.ndarray:
    """The integrator's absolute tolerances: the scenario's ``atol`` (a factor,
    default 1) times each state's own tolerance."""
    return opts.atol * state_tolerances(model)


STALL_WINDOW = 1000      # steps over which the mean step is checked (IDA)
DEFAULT_RTOL, DEFAULT_ATOL = SolverOptions.rtol, SolverOptions.atol


def _smallest_mean_step(opts, times) -> tuple[float, str]:
    """The budget's smallest mean step [s], and how it was reached (for the
    failure report): ``min_step_ratio`` x min(max_step, output interval), times
    min(1, sqrt(rtol / 1e-5), sqrt(atol / 1)) against the default tolerances (rtol 1e-5,
    atol factor 1) - BDF steps shrink at most like
    the square root of the tolerance (order 1), so tightening the tolerances
    never makes a healthy run fail the budget."""
    interval = float(times[1] - times[0]) if len(times) > 1 else opts.max_step
    reference = min(opts.max_step, interval)
    factor = min(1.0, math.sqrt(opts.rtol / DEFAULT_RTOL), math.sqrt(opts.atol / DEFAULT_ATOL))
    h_min = opts.min_step_ratio * reference * factor
    how = f"solver.min_step_ratio {opts.min_step_ratio:g} x {reference:g} s"
    if factor < 1:
        how += f" x {factor:.3g} (tight tolerances)"
    return h_min, f"{how} = {h_min:.3g} s"


def _too_small_cause(how, advanced, steps) -> str:
    return (f"solver-effort budget: steps too small, the last {steps} steps advanced {advanced:.3g} s "
            f"(mean {advanced / steps:.3g} s, below {how}; the model is too stiff or an input is absurd)")


def _wall_clock_cause(opts) -> str:
    return (f"solver-effort budget: wall-clock limit of {opts.max_wall_time:g} s reached "
            f"(solver.max_wall_time, --max-wall-time)")


class _OverBudget(Exception):
    """The wall-clock limit was reached during an IDAS call."""


class _WallClock:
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
            raise _OverBudget()

    def check(self) -> None:
        if self.fired or time.perf_counter() > self.deadline:
            self.fired = True
            raise _OverBudget()

    @contextmanager
    def interruptible(self):
        """Around an IDAS call: a timer signal then fails the call."""
        self.check()
        self._inside = True
        try:
            yield
        except RuntimeError:
            raise_if_pending()          # CasADi turns a signal's exception into a failed call
            if self.fired:
                raise _OverBudget() from None
            raise
        finally:
            self._inside = False


def _offending(model: Model, y, yp, atol, dt, k=4):
    """States changing most over the last step, relative to their tolerance."""
    score = np.abs(yp) * max(dt, 1e-12) / atol
    order = np.argsort(score)[::-1][:k]
    return [{"state": model.state_names[i], "value": float(y[i]), "rate": float(yp[i])} for i in order]


def integrate_ida(model: Model, backend, p, inputs: PackedInputs, y0, yp0, times, breakpoints,
                  opts, progress=None, monitor=None, stop=None) -> Trajectory:
    """IDA from (y0, yp0) over the output ``times``.  The integrator stops
    exactly at the input ``breakpoints`` and at the end; the output times are
    interpolated by IDA itself (its own polynomial of the order in use), so
    the output rate does not limit the step size.  ``monitor(solver, result)``,
    if given, is called after every accepted step (diagnostics: bench/steps.py);
    ``stop(t, y, yp)``, if given, at every output time: a message it returns
    ends the run there (incomplete, the message as the cause)."""
    from sksundae.ida import IDA

    module = backend.module
    p_ro = readonly(p)
    u_buf = np.zeros(len(model.input_names))
    u_ro = u_buf.view()
    u_ro.flags.writeable = False
    counters = {"residuals": 0, "jacobians": 0}
    res_fn, jac_fn = module.residual, module.iteration_matrix
    evaluate = inputs.evaluate

    def resfn(t, y, yp, res):
        evaluate(t, u_buf)
        res_fn(t, y, yp, p_ro, u_ro, res)
        counters["residuals"] += 1

    def jacfn(t, y, yp, res, cj, JJ):
        evaluate(t, u_buf)
        jac_fn(t, y, yp, p_ro, u_ro, cj, JJ)
        counters["jacobians"] += 1

    atol = absolute_tolerances(model, opts)
    solver = IDA(resfn, jacfn=jacfn, rtol=opts.rtol, atol=atol, max_step=opts.max_step,
                 max_num_steps=opts.max_steps, algebraic_idx=np.flatnonzero(model.algebraic),
                 linsolver="dense")
    tic = time.perf_counter()
    deadline = tic + opts.max_wall_time
    h_min, how = _smallest_mean_step(opts, times)
    recent = deque([float(times[0])], maxlen=STALL_WINDOW + 1)     # times of the last steps
    solver.init_step(float(times[0]), np.array(y0, dtype=float), np.array(yp0, dtype=float))
    ts, ys, yps = [times[0]], [np.array(y0)], [np.array(yp0)]
    steps, failure = 0, None
    last_t, last_y, last_yp = float(times[0]), y0, yp0
    t_end = float(times[-1])
    stops = sorted({float(b) for b in breakpoints if times[0] < b < t_end} | {t_end})
    next_stop = 0
    for t_out in times[1:]:
        t_out = float(t_out)
        reached = 1e-12 * max(1.0, abs(t_out))
        interval_steps = 0
        while last_t < t_out - reached:
            while stops[next_stop] <= last_t + 1e-12 * max(1.0, abs(last_t)):
                next_stop += 1
            tstop = stops[next_stop]
            r = solver.step(tstop, method="onestep", tstop=tstop)
            if not r.success:
                raise_if_pending()      # a signal inside the residual fails the step
                failure = {"time": float(last_t), "cause": str(r.message), "status": int(r.status),
                           "states": _offending(model, last_y, last_yp, atol, r.t - last_t if r.t else 0)}
                break
            steps += 1
            interval_steps += 1
            if monitor is not None:
                monitor(solver, r)
            if interval_steps > opts.max_steps:
                failure = {"time": float(r.t), "status": -1,
                           "cause": f"more than {opts.max_steps} steps before the next output time "
                                    f"{t_out:g} s (too much work; step size {r.t - last_t:.3g} s)",
                           "states": _offending(model, r.y, r.yp, atol, r.t - last_t)}
                break
            recent.append(float(r.t))
            if len(recent) > STALL_WINDOW and recent[-1] - recent[0] < STALL_WINDOW * h_min:
                failure = {"time": float(r.t), "status": -2,
                           "cause": _too_small_cause(how, recent[-1] - recent[0], STALL_WINDOW),
                           "states": _offending(model, r.y, r.yp, atol, r.t - last_t)}
                break
            if time.perf_counter() > deadline:
                failure = {"time": float(r.t), "status": -3, "cause": _wall_clock_cause(opts),
                           "states": _offending(model, r.y, r.yp, atol, r.t - last_t)}
                break
            last_t, last_y, last_yp = float(r.t), r.y, r.yp
        if failure:
            break
        if abs(last_t - t_out) <= reached:
            ys.append(last_y)
            yps.append(last_yp)
        else:                                   # inside the last step: IDA's interpolant, no new step
            r = solver.step(t_out, method="normal")
            ys.append(r.y)
            yps.append(r.yp)
        ts.append(t_out)
        if progress:
            progress(ts[-1])
        reason = stop(t_out, ys[-1], yps[-1]) if stop is not None else None
        if reason:
            failure = {"time": t_out, "cause": reason, "status": "stopped", "states": []}
            break
    wall = time.perf_counter() - tic
    stats = {"solver": "SUNDIALS IDA (scikit-sundae)", "steps": steps,
             "residual_evaluations": counters["residuals"],
             "jacobian_evaluations": counters["jacobians"], "wall_time": wall,
             "rtol": opts.rtol, "atol": opts.atol, "max_step": opts.max_step,
             "min_step_ratio": opts.min_step_ratio, "max_wall_time": opts.max_wall_time}
    return Trajectory(np.array(ts), np.array(ys), np.array(yps), failure is None, stats, failure)


def semi_explicit_dae(model: Model, module, profiles: list, n_params: int):
    """The CasADi DAE dict for IDAS with the scenario's ``profiles`` substituted
    for the inputs, and maps between (y, y') and (x, z) (the per-model form with
    inputs as coefficients, which the runtime integrates, is
    :func:`dualsteer.runtime.solvers.idas.semi_explicit_dae`)."""
    import casadi as ca

    from .idas import N_COEF
    from .idas import semi_explicit_dae as form_of

    form = form_of(model)
    f = form.functions["dae_sx"]
    t, x, z, p, uc = (f.sx_in(i) for i in range(5))
    ode, alg = f(t, x, z, p, uc)[:2]
    # every coefficient block (a, b, A, w, phi) -> (profile(t), 0, 0, 0, 0)
    subs = [ca.vertcat(prof.casadi(t), *([0] * (N_COEF - 1))) for prof in profiles]
    ode, alg = ca.substitute([ode, alg], [uc], [ca.vertcat(*subs) if subs else ca.SX(0, 1)])
    dae = {"t": t, "x": x, "z": z, "p": p, "ode": ode, "alg": alg}

    def unpack(X, Z):
        return form.unpack(X, Z)[:, 0]

    return dae, form.pack, unpack


def integrate_idas(model: Model, backend, p, profiles: list, y0, yp0, times, breakpoints,
                   opts, progress=None, chunk: float = 1.0) -> Trajectory:
    """CasADi's IDAS on the semi-explicit form (:mod:`dualsteer.runtime.solvers.idas`;
    compiled C where a C compiler exists, see :mod:`dualsteer.runtime.solvers.casadi_c`).
    One integration over the whole output grid; if it fails, the run is
    repeated in chunks of ``chunk`` seconds to keep what can be computed and to
    locate the failure.  The solver-effort budget becomes IDAS's step limit per
    output interval, and the wall-clock limit interrupts a call in flight."""
    from . import idas

    form = idas.semi_explicit_dae(model)
    # the budget's smallest mean step as a step limit per output interval
    h_min, how = _smallest_mean_step(opts, times)
    interval = float(times[1] - times[0]) if len(times) > 1 else opts.max_step
    budget_steps = min(opts.max_steps, max(1, math.ceil(interval / h_min)))
    clock = _WallClock(opts.max_wall_time)
    options = idas.IdasOptions(opts.rtol, opts.atol, opts.max_step, budget_steps)
    counts = {"steps": 0, "residual_evaluations": 0, "jacobian_evaluations": 0}
    compiled = {"value": None}

    def run(t0, grid_times, yy, yyp):
        clock.check()
        grid, U, where = idas.input_grid(profiles, np.concatenate([[t0], grid_times]), breakpoints)
        x0, z0 = form.pack(yy, yyp)
        with clock.interruptible():
            sol = idas.integrate(form, p, x0, z0, grid, U, options)
        compiled["value"] = sol.compiled
        for key in counts:
            counts[key] += sol.stats[key]
        Y, YP = form.states_at(sol, p, profiles, where[1:])
        return list(zip(Y.T, YP.T))

    tic = time.perf_counter()
    y0, yp0 = np.asarray(y0, dtype=float), np.asarray(yp0, dtype=float)
    ts, ys, yps = [times[0]], [y0], [yp0]
    failure = None
    try:
        clock.arm()
        states = run(times[0], times[1:], y0, yp0)
        for g, (yy, yyp) in zip(times[1:], states):
            ts.append(g); ys.append(yy); yps.append(yyp)
        if progress:
            progress(times[-1])
    except RuntimeError:
        raise_if_pending()
        edges = sorted(set(np.concatenate([np.arange(times[0], times[-1], chunk), [times[-1]],
                                           breakpoints])))
        current = (y0, yp0)
        for a, b in zip(edges[:-1], edges[1:]):
            grid = [g for g in times if a < g <= b + 1e-12]
            if not grid or grid[-1] < b - 1e-12:
                grid.append(b)
            try:
                states = run(a, np.array(grid), *current)
            except _OverBudget:
                failure = {"time": float(ts[-1]), "status": -3, "cause": _wall_clock_cause(opts),
                           "states": _offending(model, ys[-1], yps[-1], absolute_tolerances(model, opts), b - a)}
                break
            except RuntimeError as exc:
                raise_if_pending()
                lines = [ln for ln in str(exc).strip().splitlines() if ln.strip()]
                cause = lines[-1] if lines else "IDAS failed"
                if "IDA_TOO_MUCH_WORK" in cause and budget_steps < opts.max_steps:
                    cause = (f"solver-effort budget: steps too small, more than {budget_steps} steps "
                             f"in one output interval of {interval:g} s (mean below {how}; the "
                             f"model is too stiff or an input is absurd)")
                failure = {"time": float(a), "cause": cause,
                           "states": _offending(model, ys[-1], yps[-1], absolute_tolerances(model, opts), b - a)}
                break
            current = states[-1]
            for g, (yy, yyp) in zip(grid, states):
                if any(abs(g - tt) < 1e-9 for tt in times):
                    ts.append(g); ys.append(yy); yps.append(yyp)
            if progress:
                progress(b)
    except _OverBudget:
        failure = {"time": float(ts[-1]), "status": -3, "cause": _wall_clock_cause(opts),
                   "states": _offending(model, ys[-1], yps[-1], absolute_tolerances(model, opts), interval)}
    finally:
        clock.disarm()
    wall = time.perf_counter() - tic
    engine = "compiled C" if compiled["value"] else "virtual machine"
    stats = {"solver": f"SUNDIALS IDAS (CasADi, {engine})", **counts, "wall_time": wall,
             "rtol": opts.rtol, "atol": opts.atol, "max_step": opts.max_step,
             "min_step_ratio": opts.min_step_ratio, "max_wall_time": opts.max_wall_time}
    return Trajectory(np.array(ts), np.array(ys), np.array(yps), failure is None, stats, failure)
