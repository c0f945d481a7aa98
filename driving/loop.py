"""The closed loop: a :class:`~.driver.Driver` sampled at its rate through the
solver layer (``dualsteer.runtime.solvers``), on either backend.

Two ways, the same discrete-time driver (its inputs ramp over each sample
interval from the last command to the new one, so the inputs are continuous
and a state at a sample is consistent for the next interval's inputs):

* ``"restart"`` (both backends): one solve per sample interval,
  ``problem.starting_from(t_k, y_k, y'_k, inputs=ramps)``; on numba one IDA
  object re-initialised in place (``solver("numba", persistent=True)``).  Each
  restart starts the integrator afresh (first order, a small first step): measured on
  the headland turn, about 5 ms a sample on numba and 11 ms on CasADi
  (docs/driving.md), i.e. below 20x real time at 20 Hz.
* ``"stepping"`` (numba only): one solve; the inputs are profiles with a
  breakpoint at every sample instant (IDA stops exactly there) whose next
  piece the ``step_callback`` writes when IDA's step reaches the sample.  IDA
  keeps its order and step size across the samples (as it does at any
  profile's breakpoint): the bench measures it.

The driven run is then the one problem whose inputs are the driver's
commands as tables over the sample instants (``Profile.table``): its
outputs, constraint residuals and plots are those of any run.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from dualsteer.runtime.files import Profile
from dualsteer.runtime.solvers import Solution, solver

from .driver import Driver

__all__ = ["METHODS", "ClosedLoop", "drive"]

METHODS = ("auto", "restart", "stepping")


@dataclass
class ClosedLoop:
    """A driven solution: ``solution`` (of ``problem``, whose inputs are the
    commands as tables), the driver's samples, ``method`` and the wall time."""

    problem: object
    solution: Solution
    samples: list
    method: str
    wall_time: float
    restarts: int


def _sample_times(t0: float, duration: float, rate: float) -> np.ndarray:
    n = int(math.floor(duration * rate + 1e-9))
    times = t0 + np.arange(n + 1) / rate
    if times[-1] < t0 + duration - 1e-9:
        times = np.append(times, t0 + duration)
    return times


def _ramps(names, t0, t1, last, new) -> dict:
    return {n: (Profile.ramp(t0, t1, last[n], new[n]) if new[n] != last[n] else Profile.constant(last[n]))
            for n in names}


def _tables(names, samples, t_end) -> dict:
    """The commands as tables over the sample instants (value at t_k: the last
    command, reached at the end of its interval)."""
    times = [s.t for s in samples] + [t_end]
    return {n: Profile.table(times, [samples[0].previous[n]] + [s.inputs[n] for s in samples]) for n in names}


def drive(problem, driver: Driver, duration: float, *, method: str = "auto", events=()) -> ClosedLoop:
    """Drive ``problem`` (prepared at rest or rolling, inputs 0 or as the
    scenario says) for ``duration`` [s] with ``driver``; ``method`` one of
    :data:`METHODS` ("auto": stepping on numba, restart on CasADi)."""
    backend = problem.backend.name
    if method == "auto":
        method = "stepping" if backend == "numba" else "restart"
    if method not in METHODS[1:]:
        raise ValueError(f"closed-loop method {method!r}: allowed {', '.join(METHODS)}")
    if method == "stepping" and backend != "numba":
        raise ValueError("closed-loop method stepping: numba only (IDAS steps inside CasADi)")
    t0 = float(problem.t0)
    samples_at = _sample_times(t0, duration, driver.rate)
    out_times = problem.times[(problem.times >= t0 - 1e-12) & (problem.times <= t0 + duration + 1e-9)]
    # a sample at an output time is that time exactly (both grids are multiples of their rates)
    k = np.clip(np.searchsorted(out_times, samples_at), 1, max(len(out_times) - 1, 1))
    for j, t in enumerate(samples_at):
        for c in (k[j] - 1, min(k[j], len(out_times) - 1)):
            if len(out_times) and abs(out_times[c] - t) <= 1e-9 * max(1.0, abs(t)):
                samples_at[j] = out_times[c]
    if len(out_times) < 2 or out_times[-1] < samples_at[-1] - 1e-9:
        out_times = np.union1d(out_times, [samples_at[-1]])
    names = [n for n in problem.model.input_names if n in _controlled(problem.model.input_names)]
    driver.last = {n: float(problem.profiles[problem.model.input_names.index(n)].value(t0)) for n in names}
    tic = time.perf_counter()
    if method == "restart":
        solution, restarts = _by_restarts(problem, driver, samples_at, out_times, names, events)
    else:
        solution, restarts = _by_stepping(problem, driver, samples_at, out_times, names, events)
    wall = time.perf_counter() - tic
    return ClosedLoop(solution.problem, solution, driver.samples, method, wall, restarts)


def _controlled(names) -> set:
    return {"T_FL", "T_FR", "T_BL", "T_BR", "valve_central", "valve_front", "steering_wheel",
            "engine_speed_set"} & set(names)


def _command(driver, t, y, names):
    sample = driver.command(t, y)
    sample.previous = dict(driver.last)
    new = {n: float(sample.inputs.get(n, driver.last[n])) for n in names}
    sample.inputs = new
    return new


def _by_restarts(problem, driver, samples_at, out_times, names, events):
    # on numba one IDA object, re-initialised in place at each sample (no new object per restart)
    run = solver("numba", persistent=True) if problem.backend.name == "numba" else solver(problem.backend.name)
    t, y, yp = float(samples_at[0]), problem.y0, problem.yp0
    ts, ys, yps = [t], [np.array(y)], [np.array(yp)]
    stats = None
    failure = None
    for t1 in samples_at[1:]:
        t1 = float(t1)
        new = _command(driver, t, y, names)
        inside = out_times[(out_times > t + 1e-9) & (out_times < t1 - 1e-9)]
        grid = np.concatenate([[t], inside, [t1]])
        segment = problem.starting_from(t, y, yp, inputs=_ramps(names, t, t1, driver.last, new), times=grid)
        sol = run.solve(segment, events=events)
        if stats is None:
            stats = sol.statistics
        else:
            stats.add(sol.statistics)
            stats.wall_time += sol.statistics.wall_time
        driver.last = new
        keep = np.isin(sol.t[1:], out_times)
        ts.extend(sol.t[1:][keep])
        ys.extend(sol.y[1:][keep])
        yps.extend(sol.yp[1:][keep])
        if sol.failure is not None:
            failure = sol.failure
            if not keep[-1] if len(keep) else True:
                ts.append(float(sol.t[-1]))
                ys.append(sol.y[-1])
                yps.append(sol.yp[-1])
            break
        t, y, yp = t1, sol.y[-1], sol.yp[-1]
    t_end = float(samples_at[len(driver.samples)])
    final = problem.starting_from(float(samples_at[0]), problem.y0, problem.yp0,
                                  inputs=_tables(names, driver.samples, t_end), times=np.array(ts))
    return Solution(final, np.array(ts), np.array(ys), np.array(yps), stats, failure), len(driver.samples)


def _by_stepping(problem, driver, samples_at, out_times, names, events):
    edges = tuple(float(t) for t in samples_at)
    # placeholder pieces: the rows are written as the samples come (row 1 + k: [t_k, t_k+1))
    profiles = {n: Profile("table", edges, tuple((driver.last[n], 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
                                                for _ in range(len(edges) + 1))) for n in names}
    stepped = problem.starting_from(edges[0], problem.y0, problem.yp0, inputs=profiles,
                                    times=np.array(out_times))
    packed = stepped.packed
    index = {n: int(packed.first[problem.model.input_names.index(n)]) for n in names}
    state = {"k": 0}

    def write(k, t, y):
        new = _command(driver, t, y, names)
        t1 = edges[k + 1]
        for n in names:
            row = index[n] + 1 + k
            last = driver.last[n]
            packed.rows[row] = (last, new[n] - last, 0.0, 0.0, 0.0, t, t1 - t)
            packed.rows[row + 1] = (new[n], 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)      # held until the next sample
        driver.last = new

    write(0, edges[0], problem.y0)

    def on_step(step):
        k = state["k"] + 1
        if k < len(edges) - 1 and abs(step.t - edges[k]) <= 1e-9 * max(1.0, abs(edges[k])):
            state["k"] = k
            write(k, edges[k], step.y)

    sol = solver("numba").solve(stepped, events=events, step_callback=on_step)
    if sol.complete and state["k"] != len(edges) - 2:      # IDA stops at every breakpoint: never expected
        raise RuntimeError(f"closed loop (stepping): the driver's sample at t = {edges[state['k'] + 1]:g} s was "
                           f"not reached by a step; use method restart")
    final = problem.starting_from(edges[0], problem.y0, problem.yp0,
                                  inputs=_tables(names, driver.samples, edges[len(driver.samples)]), times=sol.t)
    return Solution(final, sol.t, sol.y, sol.yp, sol.statistics, sol.failure, sol.events), 0

