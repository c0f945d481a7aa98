"""One run: parameter set + scenario + backend -> a :class:`Result` with the
trajectory, the named output channels and solver statistics."""
from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from . import tipping
from .files import RUN_MARKER, ParameterSet, Scenario, data_path, load_parameters, load_scenario, output_folder
from .model import Model, ModelError
from .solvers import Event, prepare, solver
from .viewing import RunViews


def default_parameters(model: Model) -> Path:
    """The model's default parameter set (its manifest's vehicle section): a file in
    the model's folder, or a bundled parameter set."""
    name = model.vehicle.parameters
    if not name:
        raise ModelError(f"model {model.name} names no default parameter set (regenerate it: `dualsteer derive`)")
    return model.own_file(name) or data_path(name)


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

    def write(self, out_dir: str | Path, plots: bool = True, force: bool = False, renderer=None) -> Path:
        """trajectory.csv, units.json, summary.json, parameters.json (every value
        used, by file key) and the PNG plots into ``out_dir``: a new or empty
        folder, or an earlier run folder, which is replaced as a whole; a folder
        holding other files only with ``force=True`` (see :mod:`runtime.files.run`).
        Everything is written to a temporary folder next to it first and then
        moved into place, so an interrupted write leaves no half-written run.
        ``renderer``: a :class:`~dualsteer.runtime.viewing.PlotProcess` started
        before the run, to render the plots in (default: this process)."""
        out_dir = Path(out_dir)
        with output_folder(out_dir, force, kind="simulate",
                           inputs=[*self.input_files(), *self.params.files()]) as (tmp, marker):
            self.write_into(tmp, marker, plots, renderer)
        return out_dir

    def input_files(self) -> list[Path]:
        """The files the run was made from (an output folder must not hold them)."""
        return self.scenario.files()

    def write_into(self, tmp: Path, marker: str, plots: bool = True, renderer=None) -> None:
        """The files of the run folder into ``tmp`` (the temporary folder of
        :meth:`write`; a run with more to show adds its files here)."""
        if plots and renderer is not None:
            renderer.start(self, tmp)           # the child renders while this process writes the rest
        cols = self.columns
        data = np.column_stack([self.channel(c) for c in cols])
        np.savetxt(tmp / "trajectory.csv", data, delimiter=",", header=",".join(cols),
                   comments="", fmt="%.10g")
        units = self.units()
        (tmp / "units.json").write_text(json.dumps({c: units.get(c, "") for c in cols}, indent=1))
        (tmp / "summary.json").write_text(json.dumps({**self.summary(), RUN_MARKER: marker}, indent=2) + "\n")
        (tmp / "parameters.json").write_text(json.dumps(
            {"model": self.model.name, "parameters": self.parameters}, indent=1) + "\n")
        if plots and renderer is not None:
            renderer.finish()
        elif plots:
            from .viewing import standard_plots
            standard_plots(self, tmp)


def simulate(scenario: Scenario | str | Path, params: ParameterSet | str | Path | None = None,
             backend: str = "numba", progress: bool = False, label: str = "") -> Result:
    """Run a scenario (a :class:`Scenario`, a file, or a bundled scenario by name:
    ``"figure8"``); ``params`` (a :class:`ParameterSet`, a file or a bundled set by
    name) defaults to the scenario's, else the model's bundled set; ``backend`` is
    ``"numba"`` (IDA) or ``"casadi"`` (IDAS); ``label`` names the run in overlaid plots.
    A run of a vehicle with wheels stops when it tips over (:func:`tip_over_event`)."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    model = Model.load(scenario.model)
    if not isinstance(params, ParameterSet):
        params = load_parameters(params or scenario.params or default_parameters(model), model)
    problem = prepare(model, params, scenario, backend=backend)
    events = [e for e in (tip_over_event(model, problem.params),) if e is not None]
    with _progress_bar(progress, float(problem.times[-1])) as advance:
        solution = solver(backend).solve(problem, events=events, progress=advance)
    outputs = solution.outputs()
    stats = solution.statistics.as_dict()
    t = solution.t
    stats["real_time_factor"] = float(t[-1] / stats["wall_time"]) if stats["wall_time"] > 0 else None
    stats["initial_conditions_time"] = problem.initial_time
    state = problem.initial
    return Result(model, scenario, problem.params, backend, t, solution.y, solution.yp, outputs, solution.complete,
                  stats, solution.failure.as_dict() if solution.failure else None,
                  initial={"settle_iterations": state.settle_iterations,
                           "consistency_iterations": state.consistency_iterations,
                           "residual_by_row_kind": state.max_residual},
                  constraint_residual=solution.constraint_residuals(), label=label,
                  tip_over=tipping.margin(model, problem.params, t, outputs))


def tip_over_event(model: Model, params: ParameterSet) -> Event | None:
    """The terminal event "tip-over" (:class:`dualsteer.runtime.tipping.TipWatch`:
    two wheels of a side or an axle lifted and the mass centre beyond the line
    through the other two); None for a model without wheels."""
    if not tipping.has_wheels(model):
        return None
    watch = tipping.TipWatch(model, params)
    return Event("tip-over", lambda t, y, yp, out: watch.tipped(t, out) is not None, direction=1, terminal=True,
                 message=watch.tipped)


@contextmanager
def _progress_bar(show: bool, total: float):
    """``advance(t)`` for the solver: a tqdm bar on stderr (or nothing)."""
    if not show:
        yield None
        return
    from tqdm import tqdm

    class Bar(tqdm):
        # no monitor thread: in tqdm 4.70 it outlives the bar, and a live thread keeps
        # standard_plots from rendering half of the figures in a forked child
        monitor_interval = 0

    bar = Bar(total=total, unit="s sim", file=sys.stderr, leave=False,
              bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]")
    try:
        yield lambda t: bar.update(float(t) - bar.n)
    finally:
        bar.close()
