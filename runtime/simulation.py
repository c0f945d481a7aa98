"""One run: parameter set + scenario + backend -> a :class:`Result` with the
trajectory, the named output channels and solver statistics."""
from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from . import tipping
from .files import (
    RUN_MARKER,
    PackedInputs,
    ParameterSet,
    Scenario,
    data_path,
    load_parameters,
    load_scenario,
    output_folder,
)
from .model import Model
from .solvers import initial as ic
from .solvers.backends import backend as make_backend
from .solvers.integrate import integrate_ida, integrate_idas
from .viewing import RunViews

DEFAULT_PARAMS = {"tractor": "vega85.toml", "toy": "toy.toml"}


def default_parameters(model: Model) -> Path:
    """The bundled parameter set of the model's family."""
    return data_path(DEFAULT_PARAMS[model.family])


@dataclass
class Result(RunViews):
    model: Model
    scenario: Scenario
    params: ParameterSet
    backend: str
    t: np.ndarray
    y: np.ndarray
    yp: np.ndarray
    outputs: np.ndarray
    complete: bool
    stats: dict
    failure: dict | None
    initial: dict = field(default_factory=dict)
    constraint_residual: dict = field(default_factory=dict)
    label: str = ""          # legend name in overlaid plots; default "<scenario> (<backend>)"
    tip_over: dict | None = None   # tip-over margin (runtime.tipping.margin), None without wheels

    def channel(self, name: str) -> np.ndarray:
        """An output channel or a state by name (same names as the CSV columns)."""
        if name == "t":
            return self.t
        if name in self.model.output_names:
            return self.outputs[:, self.model.output_names.index(name)]
        if name in self.model.state_index:
            return self.y[:, self.model.state_index[name]]
        raise KeyError(f"no channel {name!r} in model {self.model.name}")

    def has(self, name: str) -> bool:
        return name == "t" or name in self.model.output_names or name in self.model.state_index

    def param(self, key: str):
        """A parameter value by file key (float, or array for a point or vector)."""
        return self.params.get(key)

    @cached_property
    def parameters(self) -> dict:
        """Every parameter value by file key (as written to parameters.json)."""
        return self.params.raw()

    def __post_init__(self):
        if not self.label:
            self.label = f"{self.scenario.name} ({self.backend})"

    @property
    def model_name(self) -> str:
        return self.model.name

    @property
    def channels(self) -> list[str]:
        return self.columns

    def unit(self, name: str) -> str:
        return self.units().get(name, "")

    @property
    def columns(self) -> list[str]:
        extra = [s for s in self.model.state_names if s not in self.model.output_names]
        return ["t"] + self.model.output_names + extra

    def units(self) -> dict[str, str]:
        return {"t": "s", **self.model.state_units, **self.model.output_units}

    def summary(self) -> dict:
        return {
            "model": self.model.name,
            "scenario": str(self.scenario.path) if self.scenario.path else self.scenario.name,
            "parameters": str(self.params.path) if self.params.path else None,
            "backend": self.backend,
            "status": "complete" if self.complete else "incomplete",
            "failure": self.failure,
            "simulated_time": float(self.t[-1]),
            "requested_time": float(self.scenario.duration),
            "output_points": int(len(self.t)),
            "solver": self.stats,
            "initial_conditions": self.initial,
            "largest_constraint_residual": self.constraint_residual,
            "tip_over": self.tip_over,
        }

    def write(self, out_dir: str | Path, plots: bool = True, force: bool = False) -> Path:
        """trajectory.csv, units.json, summary.json, parameters.json (every value
        used, by file key) and the PNG plots into ``out_dir``: a new or empty
        folder, or an earlier run folder, which is replaced as a whole; a folder
        holding other files only with ``force=True`` (see :mod:`runtime.files.run`).
        Everything is written to a temporary folder next to it first and then
        moved into place, so an interrupted write leaves no half-written run."""
        out_dir = Path(out_dir)
        with output_folder(out_dir, force, kind="simulate",
                           inputs=[*self.scenario.files(), *self.params.files()]) as (tmp, marker):
            cols = self.columns
            data = np.column_stack([self.channel(c) for c in cols])
            np.savetxt(tmp / "trajectory.csv", data, delimiter=",", header=",".join(cols),
                       comments="", fmt="%.10g")
            units = self.units()
            (tmp / "units.json").write_text(json.dumps({c: units.get(c, "") for c in cols}, indent=1))
            (tmp / "summary.json").write_text(json.dumps({**self.summary(), RUN_MARKER: marker}, indent=2) + "\n")
            (tmp / "parameters.json").write_text(json.dumps(
                {"model": self.model.name, "parameters": self.parameters}, indent=1) + "\n")
            if plots:
                from .viewing import standard_plots
                standard_plots(self, tmp)
        return out_dir


def simulate(scenario: Scenario | str | Path, params: ParameterSet | str | Path | None = None,
             backend: str = "numba", progress: bool = False, label: str = "") -> Result:
    """Run a scenario (a :class:`Scenario`, a file, or a bundled scenario by name:
    ``"figure8"``); ``params`` (a :class:`ParameterSet`, a file or a bundled set by
    name) defaults to the scenario's, else the model's bundled set; ``backend`` is
    ``"numba"`` (IDA) or ``"casadi"`` (IDAS); ``label`` names the run in overlaid plots."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    model = Model.load(scenario.model)
    if not isinstance(params, ParameterSet):
        path = params or scenario.params or default_parameters(model)
        params = load_parameters(path, model)
    else:
        params = params.for_model(model)
    be = make_backend(model, backend)
    p = params.vector()
    profiles = [scenario.inputs[name] for name in model.input_names]
    packed = PackedInputs.pack(profiles)
    u0 = packed.evaluate(0.0, np.zeros(len(profiles)))
    tic = time.perf_counter()
    y_guess = ic.initial_guess(model, params, scenario.initial)
    state = ic.consistent(model, be, p, u0, 0.0, y_guess, settle=scenario.initial.settle)
    ic_time = time.perf_counter() - tic
    times = scenario.output_times()
    bar = None
    if progress:
        from tqdm import tqdm

        class Bar(tqdm):
            # no monitor thread: in tqdm 4.70 it outlives the bar, and a live thread keeps
            # standard_plots from rendering half of the figures in a forked child
            monitor_interval = 0

        bar = Bar(total=float(times[-1]), unit="s sim", file=sys.stderr, leave=False,
                   bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]")

    def advance(t):
        if bar is not None:
            bar.update(float(t) - bar.n)

    stop = None
    if tipping.has_wheels(model):
        watch = tipping.TipWatch(model, params)
        u_stop = np.zeros(len(profiles))

        def stop(t, y, yp):
            packed.evaluate(t, u_stop)
            return watch.tipped(t, be.outputs(t, y, yp, p, u_stop))
    try:
        if backend == "numba":
            traj = integrate_ida(model, be, p, packed, state.y, state.yp, times, scenario.breakpoints(),
                                 scenario.solver, advance, stop=stop)
        else:
            traj = integrate_idas(model, be, p, profiles, state.y, state.yp, times,
                                  scenario.breakpoints(), scenario.solver, advance)
    finally:
        if bar is not None:
            bar.close()
    outputs = np.empty((len(traj.t), len(model.output_names)))
    u = np.zeros(len(profiles))
    pos_rows, vel_rows = model.rows("position"), model.rows("velocity")
    worst_pos = worst_vel = 0.0
    for k, (tk, yk, ypk) in enumerate(zip(traj.t, traj.y, traj.yp)):
        packed.evaluate(tk, u)
        be.outputs(tk, yk, ypk, p, u, outputs[k])
        r = be.residual(tk, yk, ypk, p, u)
        if len(pos_rows):
            worst_pos = max(worst_pos, float(np.max(np.abs(r[pos_rows]))))
            worst_vel = max(worst_vel, float(np.max(np.abs(r[vel_rows]))))
    tip = tipping.margin(model, params, traj.t, outputs)
    if tip is not None and tip["tipped"] is not None:        # the end of the run: the tractor tipped
        keep = traj.t <= tip["tipped"]["time"] + 1e-12
        traj.t, traj.y, traj.yp, outputs = traj.t[keep], traj.y[keep], traj.yp[keep], outputs[keep]
        traj.complete = False
        traj.failure = {"time": tip["tipped"]["time"], "cause": tip["tipped"]["message"], "status": "tipped",
                        "states": []}
    traj.stats["real_time_factor"] = float(traj.t[-1] / traj.stats["wall_time"]) \
        if traj.stats["wall_time"] > 0 else None
    traj.stats["initial_conditions_time"] = ic_time
    return Result(model, scenario, params, backend, traj.t, traj.y, traj.yp, outputs, traj.complete,
                  traj.stats, traj.failure,
                  initial={"settle_iterations": state.settle_iterations,
                           "consistency_iterations": state.consistency_iterations,
                           "residual_by_row_kind": state.max_residual},
                  constraint_residual={"position_m": worst_pos, "velocity": worst_vel}, label=label,
                  tip_over=tip)
