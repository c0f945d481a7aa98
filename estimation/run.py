"""``estimate``: the filter over a measured file -> :class:`Estimate`.

The filter steps on the grid of every multiple of 1/rate within the span and
every sample time of a sensor between them (a sample is used at its own time,
shifted by its sensor's time offset); at each step it predicts to the step,
then updates with the samples there.  A sample that is missing (an empty cell,
a GNSS outage) is no update: the prediction alone carries the state, and its
uncertainty grows.  A failed prediction ends the estimate there: what was
computed is kept and marked incomplete (``Estimate.failure``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.files import Profile
from dualsteer.runtime.interrupt import raise_if_pending
from dualsteer.runtime.solvers import InitialConditionError, prepare, solver
from threadpoolctl import threadpool_limits

from .config import EstimateConfig, load_estimate
from .filter import ExtendedKalmanFilter, FilterFailed, UpdateRecord
from .measurements import SensorModel, sensor_models
from .parameters import ParameterStates

TIME_MATCH = 1e-9        # [s] a sample this close to a grid time is at it
OUTAGE_FACTOR = 2.5      # a gap longer than this many sample intervals of a sensor is an outage
PREDICTION_STEP = 0.002  # [s] the prediction's fixed TR-BDF2 step (at most; solver("trbdf2")): 5 steps per 10 ms;
# its error against a tight IDA solution over 10 ms intervals of headland_turn: median 0.09, 95th percentile 3.0
# tolerances (rtol |x| + atol), IDA's at the scenario's tolerances 1.0 and 6.9 (docs/estimation.md)
FIRST_STEP = 0.01        # [1] IDA's first step after each re-initialisation where it predicts (PREDICTION_STEP 0):
# this fraction of 1/rate (0.1 ms at 100 Hz: 8.5 steps per 10 ms instead of 11.5 from IDA's own estimate with the
# truth statistics unchanged; 1 ms took 5.5 steps but put the articulation rate within 2 sd on 79 % of the samples
# instead of 95 %, headland_turn 4 s: docs/estimation.md)


@dataclass
class Outage:
    sensor: str
    start: float         # [s] the last sample before the gap
    end: float           # [s] the first sample after it (the span's end when none came)

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass
class Estimate:
    """The filter's estimate at every step: ``y``, ``y_sd`` (every state and its
    sd), ``outputs``, ``outputs_sd``, ``P`` (the differential states'
    covariance), the update records (NIS, rejected samples), outages, wall time;
    ``failure``: None, or the cause of an estimate that ended early."""

    config: EstimateConfig
    t: np.ndarray
    y: np.ndarray
    y_sd: np.ndarray
    outputs: np.ndarray
    outputs_sd: np.ndarray
    P: np.ndarray
    records: list[UpdateRecord]
    outages: list[Outage]
    wall_time: float
    failure: str | None = None
    info: dict = field(default_factory=dict)
    parameter_values: np.ndarray | None = None      # (steps x k) the [parameters] estimated, in their order
    parameter_sd: np.ndarray | None = None          # their sd
    parameters_clipped: int = 0                     # updates held at a bound

    @property
    def model(self):
        return self.config.model

    @property
    def complete(self) -> bool:
        return self.failure is None

    def channel(self, name: str) -> np.ndarray:
        """An output channel or state over time (outputs first, as trajectory.csv), or a
        parameter estimated jointly."""
        return self._column(name, self.outputs, self.y)

    def sd(self, name: str) -> np.ndarray:
        """Its standard deviation."""
        return self._column(name, self.outputs_sd, self.y_sd)

    def _column(self, name, outputs, states):
        model = self.model
        if name in model.output_names:
            return outputs[:, model.output_names.index(name)]
        if name in model.state_index:
            return states[:, model.state_index[name]]
        names = [e.name for e in self.config.parameters]
        if name in names:                            # a parameter estimated jointly ([parameters])
            found = self.parameter_values if outputs is self.outputs else self.parameter_sd
            return found[:, names.index(name)]
        raise InputError(f"estimate: {shown(name)} is not a channel of model {model.name} (outputs and states, "
                         "as in trajectory.csv, and the [parameters] estimated)")

    def rejected(self) -> dict[str, int]:
        """Rejected samples per sensor."""
        found = {s.name: 0 for s in self.config.sensors if any(r.sensor == s.name for r in self.records)}
        for r in self.records:
            if not r.accepted:
                found[r.sensor] = found.get(r.sensor, 0) + 1
        return found

    def write(self, out_dir, *, truth=None, plots: bool = True, force: bool = False) -> Path:
        """estimated.csv, summary.json and the plots (:mod:`.report`)."""
        from .report import write_estimate
        return write_estimate(self, out_dir, truth=truth, plots=plots, force=force)

    def summary(self, truth=None) -> dict:
        from .report import summary
        return summary(self, truth)


def _grid(config: EstimateConfig, sensors: list[SensorModel]) -> np.ndarray:
    n = int(np.floor((config.end - config.start) * config.rate + 1e-9))
    grid = config.start + np.arange(n + 1) / config.rate
    if grid[-1] < config.end - TIME_MATCH:
        grid = np.append(grid, config.end)
    extra = [s.times[(s.times > config.start) & (s.times <= config.end)] for s in sensors]
    times = np.unique(np.concatenate([grid, *extra]))
    keep = np.concatenate([[True], np.diff(times) > TIME_MATCH])       # samples at a grid time are at it
    times = times[keep]
    # ... and the step is at the grid time itself (not at a sample time a rounding away from it)
    near = np.clip(np.searchsorted(grid, times), 1, len(grid) - 1)
    near = np.where(np.abs(grid[near - 1] - times) < np.abs(grid[near] - times), near - 1, near)
    at_grid = np.abs(grid[near] - times) <= TIME_MATCH
    times[at_grid] = grid[near[at_grid]]
    return times


def _sample_rows(grid: np.ndarray, sensor: SensorModel) -> dict[int, int]:
    """grid index -> the sensor's sample row at that time."""
    inside = (sensor.times >= grid[0] - TIME_MATCH) & (sensor.times <= grid[-1] + TIME_MATCH)
    rows = np.flatnonzero(inside)
    at = np.clip(np.searchsorted(grid, sensor.times[rows] - TIME_MATCH), 0, len(grid) - 1)
    return {int(k): int(r) for k, r in zip(at, rows) if abs(grid[k] - sensor.times[r]) <= 2 * TIME_MATCH}


def outages(config: EstimateConfig, sensors: list[SensorModel]) -> list[Outage]:
    """Gaps longer than :data:`OUTAGE_FACTOR` sample intervals in a sensor's samples within the span."""
    rates = {s.name: s.rate for s in config.sensors}
    found = []
    for s in sensors:
        have = s.times[np.any(np.isfinite(s.values), axis=1)]
        have = have[(have >= config.start - TIME_MATCH) & (have <= config.end + TIME_MATCH)]
        edges = np.concatenate([[config.start], have, [config.end]])
        limit = OUTAGE_FACTOR / rates[s.name]
        for a, b in zip(edges[:-1], edges[1:]):
            if b - a > limit:
                found.append(Outage(s.name, float(a), float(b)))
    return found


def _initial_covariance(config: EstimateConfig, model) -> np.ndarray:
    diff = [i for i, a in enumerate(model.algebraic) if not a]
    names = [model.state_names[i] for i in diff]
    atol = np.asarray(model.atol, dtype=float)[diff]
    sd = np.array([config.initial_std.get(n, config.initial_factor * a) for n, a in zip(names, atol)])
    return np.diag(sd ** 2)


def _process_noise(config: EstimateConfig, model) -> tuple[np.ndarray, np.ndarray]:
    diff = [i for i, a in enumerate(model.algebraic) if not a]
    atol = np.asarray(model.atol, dtype=float)[diff]
    q = np.array([config.state_noise.get(model.state_names[i], config.state_factor * a) for i, a in zip(diff, atol)])
    u = np.array([config.input_noise.get(n, 0.0) for n in model.input_names])
    return u, q


class InputWindows:
    """The measured inputs of ``config`` over an interval: each a table of its
    samples from the last one at or before t0 to the first at or after t1 (the
    measured table's values there; held outside its samples, as it is)."""

    def __init__(self, config: EstimateConfig):
        self.series = {n: (np.asarray(config.measurement[n].t, dtype=float),
                           np.asarray(config.measurement[n].values, dtype=float)) for n in config.measured_inputs}

    def __call__(self, t0: float, t1: float) -> dict:
        found = {}
        for name, (ts, vs) in self.series.items():
            a = max(int(np.searchsorted(ts, t0, side="right")) - 1, 0)
            b = min(int(np.searchsorted(ts, t1, side="left")), len(ts) - 1)
            if b <= a:
                found[name] = Profile.constant(float(vs[a]))
            else:
                found[name] = Profile.table(ts[a:b + 1], vs[a:b + 1])
        return found


def start_problem(config: EstimateConfig):
    """The problem at the span's start: the scenario's consistent initial state
    (integrated to ``start`` when it is later), a draw of the prior with
    ``[initial] draw``.  Raises :class:`FilterFailed`."""
    model = config.model
    try:
        problem = prepare(model, config.params, config.scenario, backend="numba")
    except InitialConditionError as exc:
        raise FilterFailed(0.0, f"initial conditions: {exc}") from None
    if config.start > 0:
        sol = solver("numba").solve(problem, times=np.array([0.0, config.start]))
        if sol.failure is not None:
            raise FilterFailed(sol.failure.time, f"to the start: {sol.failure.cause}")
        problem = problem.starting_from(config.start, sol.y[-1], sol.yp[-1])
    if config.draw is not None:
        diff = np.flatnonzero(~model.algebraic)
        rng = np.random.default_rng(config.draw)
        y = np.array(problem.y0)
        y[diff] += rng.multivariate_normal(np.zeros(len(diff)), _initial_covariance(config, model))
        try:
            problem = problem.starting_from(problem.t0, y)
        except InitialConditionError as exc:
            raise FilterFailed(problem.t0, f"the drawn start: {exc}") from None
    return problem


def estimate(config, *, measured=None, mapping=None, params=None, progress=None) -> Estimate:
    """Estimate every state and output channel of ``config`` (an estimation file
    or an :class:`~.config.EstimateConfig`) from its measured file; ``measured``,
    ``mapping``, ``params`` replace the file's.  ``progress(t)`` after every step."""
    if not isinstance(config, EstimateConfig):
        config = load_estimate(config, measured=measured, mapping=mapping, params=params)
    model = config.model
    sensors = sensor_models(config)
    tic = time.perf_counter()
    grid = _grid(config, sensors)
    rows = [_sample_rows(grid, s) for s in sensors]
    ts, ys, ysd, outs, osd, Ps, pv, psd = [], [], [], [], [], [], [], []
    failure = None
    ekf = None
    with threadpool_limits(1):
        if config.method == "mhe":
            from .mhe import moving_horizon
            ekf, failure = moving_horizon(config, sensors, grid, rows, (ts, ys, ysd, outs, osd, Ps), progress,
                                          start_problem, _initial_covariance(config, model),
                                          *_process_noise(config, model))
        else:
            ekf, failure = _run(config, model, sensors, grid, rows, (ts, ys, ysd, outs, osd, Ps, pv, psd),
                                progress)
    wall = time.perf_counter() - tic
    n, n_out, nd, k = model.n, len(model.output_names), int((~model.algebraic).sum()), len(config.parameters)
    found = Estimate(config, np.array(ts), np.array(ys).reshape(-1, n), np.array(ysd).reshape(-1, n),
                     np.array(outs).reshape(-1, n_out), np.array(osd).reshape(-1, n_out),
                     np.array(Ps).reshape(-1, nd, nd), ekf.records if ekf is not None else [],
                     outages(config, sensors), wall, failure,
                     {"mhe": ekf.summary()} if config.method == "mhe" and ekf is not None else {})
    if k:
        found.parameter_values, found.parameter_sd = np.array(pv).reshape(-1, k), np.array(psd).reshape(-1, k)
        found.parameters_clipped = ekf.parameters.clipped if ekf is not None else 0
    return found


def _run(config, model, sensors, grid, rows, store, progress):
    """The filter's loop (one BLAS thread); returns (the filter or None, failure or None)."""
    ts, ys, ysd, outs, osd, Ps, pv, psd = store
    ekf = None
    try:
        problem = start_problem(config)
        u_sd, q = _process_noise(config, model)
        ekf = ExtendedKalmanFilter(problem, _initial_covariance(config, model), u_sd, q, config.gate,
                                   config.integration, InputWindows(config) if config.measured_inputs else None,
                                   first_step=FIRST_STEP / config.rate, fixed_step=PREDICTION_STEP,
                                   parameters=ParameterStates(config.parameters) if config.parameters else None)
        for k, t in enumerate(grid):
            if k:
                ekf.predict(float(t))
            ekf.update([(s, s.values[r[k]]) for s, r in zip(sensors, rows) if k in r])
            ts.append(ekf.t)
            ys.append(ekf.y.copy())
            ysd.append(ekf.state_sd())
            outs.append(ekf.out.copy())
            osd.append(ekf.output_sd())
            Ps.append(ekf.covariance())
            if ekf.parameters is not None:
                pv.append(ekf.parameters.values.copy())
                psd.append(ekf.parameters.sd(ekf.P))
            raise_if_pending()
            if progress is not None:
                progress(float(t))
    except FilterFailed as exc:
        return ekf, str(exc)
    return ekf, None
