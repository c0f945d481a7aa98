"""Forward sensitivities of every state and output channel with respect to
named parameters, through IDAS (CasADi's augmented forward-sensitivity system,
the sensitivities in the error control), by the solver layer:
``solver("casadi").solve(problem, sensitivities=Sensitivities(...))``
(:mod:`dualsteer.runtime.solvers`; the initial state's derivatives by the
implicit-function theorem on its Newton systems, the compiled forward
derivative, the output channels' sensitivities: all there).  Here: the
directions from parameter keys, the results as a :class:`Sensitivity`.

CasADi 3.8 integrates forward sensitivities as extra states of an augmented
DAE (``Integrator::get_forward``), so they are always in the error test; its
``fsens_err_con`` option is declared but not read (casadi issue 2509 reported
it making IDAS fail), and dualsteer does not pass it.  Taking them out of the
error test by tolerances (abstol 1e8 on their components) was measured: a third
fewer steps, and ten times the error (headland_turn at its rtol 1e-5: median 1e-2,
a tenth of the channels 1e-1 off, against 1e-3 and 5e-3 with them in), so they
stay in.  Many directions are computed in one run (casadi issue 4383 reported
wrong joint Jacobians with three or more directions in cvodes):
tests/test_sensitivities.py checks nine at once against central differences and
against one direction at a time.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.files import (
    RUN_MARKER,
    ParameterSet,
    Scenario,
    load_parameters,
    load_scenario,
    output_folder,
)
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import Result, default_parameters
from dualsteer.runtime.solvers import FailureKind, InitialConditionError, Sensitivities, prepare, solver

from .parameters import Direction
from .parameters import directions as make_directions


class SimulationFailed(RuntimeError):
    """IDAS failed (with or without sensitivities): time and cause in the message."""


def _parameters(scenario: Scenario, params, model: Model) -> ParameterSet:
    if isinstance(params, ParameterSet):
        return params.for_model(model)
    if params is not None and not isinstance(params, (str, Path)):
        raise InputError(f"params: a parameter file, a bundled set or a ParameterSet, got {shown(params)}")
    return load_parameters(params or scenario.params or default_parameters(model), model)


@dataclass
class Sensitivity:
    """A run and the derivatives of its channels with respect to ``directions``.

    ``d_states[j, i, k]`` = d state i / d direction k at time t[j];
    ``d_outputs`` likewise for the output channels.  Units: channel unit per
    parameter unit."""

    result: Result
    directions: list[Direction]
    d_states: np.ndarray
    d_outputs: np.ndarray
    stats: dict

    @property
    def t(self) -> np.ndarray:
        return self.result.t

    @property
    def keys(self) -> list[str]:
        return [d.name for d in self.directions]

    def channel(self, name: str, key: str | None = None) -> np.ndarray:
        """d channel / d key over time (or all directions, len(t) x k, without ``key``)."""
        model = self.result.model
        if name in model.output_names:
            block = self.d_outputs[:, model.output_names.index(name), :]
        elif name in model.state_index:
            block = self.d_states[:, model.state_index[name], :]
        else:
            raise KeyError(f"no channel {name!r} in model {model.name}")
        if key is None:
            return block
        return block[:, self.keys.index(key)]

    def relative(self, name: str, key: str) -> np.ndarray:
        """value * d channel / d value: the change of the channel per relative change of the parameter."""
        d = self.directions[self.keys.index(key)]
        return d.value * self.channel(name, key)

    def columns(self, channels: list[str] | None = None) -> list[tuple[str, str]]:
        """(channel, key) of every column of sensitivity.csv after ``t``: ``channels``
        (default: every output, then every state that is no output) for each direction."""
        model = self.result.model
        chans = channels or model.output_names + [s for s in model.state_names if s not in model.output_names]
        return [(c, d.name) for d in self.directions for c in chans]

    def write(self, out_dir: str | Path, channels: list[str] | None = None, plots: bool = True,
              force: bool = False) -> Path:
        """sensitivity.csv (``t``, then ``d(channel)/d(key)`` for each of ``channels``
        and direction; default: every channel), units.json, sensitivity.json
        (directions, values, solver statistics) and, with ``plots``,
        sensitivity.png (``channels``; default: :meth:`default_channels`); into
        ``out_dir``, all or nothing, by the rules of run folders
        (:func:`runtime.files.run.output_folder`)."""
        out_dir = Path(out_dir)
        inputs = [*self.result.scenario.files(), *self.result.params.files()]
        for name in channels or ():
            self.channel(name)                   # KeyError for a channel the model lacks, before writing
        with output_folder(out_dir, force, kind="sensitivity", inputs=inputs) as (tmp, marker):
            cols = self.columns(channels)
            data = np.column_stack([self.t] + [self.channel(c, k) for c, k in cols])
            header = ",".join(["t"] + [f"d({c})/d({k})" for c, k in cols])
            np.savetxt(tmp / "sensitivity.csv", data, delimiter=",", header=header, comments="", fmt="%.10g")
            units = self.result.units()
            du = {"t": "s"}
            for c, k in cols:
                d = self.directions[self.keys.index(k)]
                du[f"d({c})/d({k})"] = f"{units.get(c, '') or '1'}/{d.unit or '1'}"
            (tmp / "units.json").write_text(json.dumps(du, indent=1))
            info = {"scenario": self.result.scenario.name, "model": self.result.model.name,
                    "directions": [{"key": d.name, "tied": list(d.keys[1:]), "value": d.value, "unit": d.unit}
                                   for d in self.directions],
                    "solver": self.stats, RUN_MARKER: marker}
            (tmp / "sensitivity.json").write_text(json.dumps(info, indent=2) + "\n")
            if plots:
                self.plot(channels).savefig(tmp / "sensitivity.png", dpi=90)
        return out_dir

    def default_channels(self) -> list[str]:
        """The vehicle's key channels (model.vehicle.channels), else the first four outputs."""
        model = self.result.model
        return list(model.vehicle.channels) or model.output_names[:4]

    def plot(self, channels: list[str] | None = None):
        """One panel per channel: value * d channel / d value of every direction."""
        from dualsteer.runtime.viewing import plots  # noqa: F401  (shows Figures inline in Jupyter)
        from matplotlib.figure import Figure
        channels = channels or self.default_channels()
        units = self.result.units()
        fig = Figure(figsize=(9, 2.2 * len(channels) + 0.6))
        axes = fig.subplots(len(channels), 1, sharex=True, squeeze=False)[:, 0]
        for ax, c in zip(axes, channels):
            for d in self.directions:
                ax.plot(self.t, self.relative(c, d.name), label=d.label)
            ax.set_ylabel(f"{c}\n[{units.get(c, '')}]", fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[0].legend(fontsize=7, ncol=2)
        axes[0].set_title("sensitivities: value x d(channel)/d(value), i.e. change per +100 % (linearised)",
                          fontsize=9)
        axes[-1].set_xlabel("t [s]")
        fig.tight_layout()
        return fig


def simulate_sensitivities(scenario: Scenario, params: ParameterSet, dirs: list[Direction], times=None,
                           compiled=None, per_step: bool = True) -> Sensitivity:
    """The run of ``scenario`` with ``params`` and its sensitivities at ``times``
    (default: the scenario's output times).  ``per_step``: the sensitivity
    equations linearised once per IDAS step (at its prediction, the default) or
    at every Newton iterate (:mod:`dualsteer.runtime.solvers.casadi_fwd`).  The
    initial state is made consistent on the numba backend, like a plain run.
    Raises :class:`SimulationFailed`."""
    model = Model.load(scenario.model)
    params = params.for_model(model)
    times = None if times is None else np.asarray(times, dtype=float)
    try:
        problem = prepare(model, params, scenario, backend="numba", times=times)
    except InitialConditionError as exc:
        raise SimulationFailed(f"initial conditions: {exc}") from None
    n_p = len(problem.p)
    # IDAS integrates the sensitivities to relative changes (value * d/d value; 1 * d/d value for a
    # value 0), so that all have the size of the states
    request = Sensitivities(parameters=np.column_stack([d.seed(n_p) for d in dirs]) if dirs else None,
                            scale=np.array([abs(d.value) if d.value != 0 else 1.0 for d in dirs]),
                            per_step=per_step)
    sol = solver("casadi", compiled=compiled).solve(problem, sensitivities=request)
    if sol.failure is not None:
        f = sol.failure
        raise SimulationFailed(f.cause if f.kind is FailureKind.INITIAL_CONDITIONS else f"IDAS failed: {f.cause}")
    stats = sol.statistics.as_dict()
    state = problem.initial
    result = Result(model, scenario, params, "casadi", sol.t, sol.y, sol.yp, sol.outputs(), True, stats, None,
                    initial={"settle_iterations": state.settle_iterations,
                             "consistency_iterations": state.consistency_iterations,
                             "residual_by_row_kind": state.max_residual})
    return Sensitivity(result, list(dirs), sol.sensitivities.d_states, sol.sensitivities.d_outputs, stats)


def sensitivity(scenario, wrt, params=None, compiled=None, per_step: bool = True) -> Sensitivity:
    """Sensitivities of every state and output channel of ``scenario`` (a
    :class:`Scenario`, a file or a bundled name) with respect to ``wrt``: a key
    of the parameter file (``"bodies.V2.mass"``), or a list of keys
    (``"bodies.V1.cm[0]"``) and lists of keys tied to one value
    (``["cylinders.P1.friction", "cylinders.P2.friction"]``).  ``params`` defaults to the scenario's;
    ``per_step=False`` linearises the sensitivity equations at every Newton
    iterate instead of once per step (:func:`simulate_sensitivities`)."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    if not isinstance(per_step, bool):
        raise InputError(f"sensitivity: per_step must be True or False, got {shown(per_step)}")
    model = Model.load(scenario.model)
    params = _parameters(scenario, params, model)
    dirs = make_directions(params, wrt)
    return simulate_sensitivities(scenario, params, dirs, compiled=compiled, per_step=per_step)
