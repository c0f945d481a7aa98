"""Forward sensitivities of every state and output channel with respect to
named parameters, through IDAS (CasADi's augmented forward-sensitivity system,
the sensitivities in the error control).

The initial state depends on the parameters too (static settling on the tyres,
consistent initial conditions, on the numba backend like a plain run): its
derivatives follow from the implicit-function theorem on the same two Newton
systems (:func:`dualsteer.runtime.solvers.initial.derivatives`, exact to round-off).
IDAS integrates the sensitivities with the model's compiled C, including the
forward derivative that its sensitivity equations evaluate per direction
(:mod:`dualsteer.runtime.solvers.casadi_fwd`: daeF's Jacobian, once per step at the
step's prediction (or, ``per_step=False``, at every Newton iterate), times the
seeds; one small library per set of parameters, compiled on first use), on
the form of :func:`dualsteer.runtime.solvers.idas.semi_explicit_dae` made for it
(``sparse_lu``).  Output channels: the forward derivative of the model's output
function along (dx, dz, dp) at every output time, in one compiled call.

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

import dataclasses
import json
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from dualsteer.runtime.files import (
    RUN_MARKER,
    PackedInputs,
    ParameterSet,
    Scenario,
    load_parameters,
    load_scenario,
    output_folder,
)
from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.interrupt import raise_if_pending
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import Result, default_parameters
from dualsteer.runtime.solvers import casadi_c, casadi_fwd, idas
from dualsteer.runtime.solvers import initial as ic
from dualsteer.runtime.solvers.backends import backend as make_backend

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


def _initial_state(model, be, params: ParameterSet, scenario: Scenario, profiles):
    """Consistent initial conditions (settled, if the scenario says so)."""
    u0 = PackedInputs.pack(profiles).evaluate(0.0, np.zeros(len(profiles)))
    guess = ic.initial_guess(model, params, scenario.initial)
    return ic.consistent(model, be, params.vector(), u0, 0.0, guess, settle=scenario.initial.settle)


@lru_cache(maxsize=None)
def _residual_along_p(name: str, k: int):
    """(t, y, y', p, u, dp) -> dF/dp dp: the residual's forward derivative along
    k parameter directions, the columns of dp (CasADi SX, built once per model,
    k and process; one call for all directions)."""
    import casadi as ca

    model = Model.load(name)
    t, y, yp, p, u = model.casadi().symbols()
    dp = ca.SX.sym("dp", p.numel(), k)
    res = model.casadi().residual_expr(t, y, yp, p, u)
    return ca.Function("residual_along_p", [t, y, yp, p, u, dp], [ca.jtimes(res, p, dp)])


def _initial_derivatives(model, be, params: ParameterSet, scenario, profiles, dirs, state):
    """d y0 / d value and d y0' / d value (n x k): the implicit-function theorem on
    the settling and consistency systems (:func:`dualsteer.runtime.solvers.initial.derivatives`);
    the states the scenario fixes follow the initial guess (e.g. wheel spin =
    speed / tyre radius), whose derivatives are central differences of that
    closed-form guess."""
    n, k = model.n, len(dirs)
    p = params.vector()
    u0 = PackedInputs.pack(profiles).evaluate(0.0, np.zeros(len(profiles)))
    names = model.parameter_names
    D = np.column_stack([d.seed(len(p)) for d in dirs])
    d_guess = np.zeros((n, k))
    base = ic.initial_guess(model, params, scenario.initial)
    for j, d in enumerate(dirs):
        h = 1e-6 * max(abs(d.value), 1.0)
        guesses = []
        for sign in (1.0, -1.0):
            values = dict(params.values)
            for i in d.entries:
                values[names[i]] = values[names[i]] + sign * h
            guesses.append(ic.initial_guess(model, dataclasses.replace(params, values=values), scenario.initial))
            if sign > 0 and np.array_equal(guesses[0], base):
                break           # the guess does not depend on this direction (most do not)
        if len(guesses) == 2:
            d_guess[:, j] = (guesses[0] - guesses[1]) / (2 * h)
    along = _residual_along_p(model.name, k)

    def d_residual(y, yp):
        return np.asarray(along(0.0, y, yp, p, u0, D))

    return ic.derivatives(model, be, state, p, u0, 0.0, d_guess, d_residual, settle=scenario.initial.settle)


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

    def columns(self) -> list[tuple[str, str]]:
        model = self.result.model
        chans = model.output_names + [s for s in model.state_names if s not in model.output_names]
        return [(c, d.name) for d in self.directions for c in chans]

    def write(self, out_dir: str | Path, channels: list[str] | None = None, plots: bool = True,
              force: bool = False) -> Path:
        """sensitivity.csv (``t``, then ``d(channel)/d(key)`` for every channel and
        direction), units.json, sensitivity.json (directions, values, solver
        statistics) and, with ``plots``, sensitivity.png; into ``out_dir``, all or
        nothing, by the rules of run folders (:func:`runtime.files.run.output_folder`)."""
        out_dir = Path(out_dir)
        inputs = [*self.result.scenario.files(), *self.result.params.files()]
        with output_folder(out_dir, force, kind="sensitivity", inputs=inputs) as (tmp, marker):
            cols = self.columns()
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
        names = self.result.model.output_names
        preferred = [c for c in ("gamma", "delta_FL", "V1.yaw", "V1.x", "V1.y", "p_P1_A", "theta") if c in names]
        return preferred or names[:4]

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
    at every Newton iterate (:mod:`dualsteer.runtime.solvers.casadi_fwd`).  Raises
    :class:`SimulationFailed`."""
    model = Model.load(scenario.model)
    params = params.for_model(model)
    be = make_backend(model, "numba")
    form = idas.semi_explicit_dae(model, sparse_lu=True)
    profiles = [scenario.inputs[name] for name in model.input_names]
    p = params.vector()
    times = scenario.output_times() if times is None else np.asarray(times, dtype=float)
    tic = time.perf_counter()
    try:
        state = _initial_state(model, be, params, scenario, profiles)
        dy0, dyp0 = _initial_derivatives(model, be, params, scenario, profiles, dirs, state) \
            if dirs else (None, None)
    except ic.InitialConditionError as exc:
        raise SimulationFailed(f"initial conditions: {exc}") from None
    ic_time = time.perf_counter() - tic
    x0, z0 = form.pack(state.y, state.yp)
    grid, U, where = idas.input_grid(profiles, times, scenario.breakpoints())
    opts = idas.IdasOptions(scenario.solver.rtol, scenario.solver.atol, scenario.solver.max_step,
                            scenario.solver.max_steps)
    # IDAS integrates the sensitivities to relative changes (value * d/d value;
    # 1 * d/d value for a value 0), so that all have the size of the states.
    pbar = np.array([abs(d.value) if d.value != 0 else 1.0 for d in dirs])
    D = np.column_stack([d.seed(len(p)) * b for d, b in zip(dirs, pbar)]) if dirs else None
    if dirs:
        dx0 = np.column_stack([form.pack(dy0[:, k], dyp0[:, k])[0] * pbar[k] for k in range(len(dirs))])
        dz0 = np.column_stack([form.pack(dy0[:, k], dyp0[:, k])[1] * pbar[k] for k in range(len(dirs))])
    try:
        sol = idas.integrate(form, p, x0, z0, grid, U, opts, compiled,
                             directions=D, dx0=dx0 if dirs else None, dz0=dz0 if dirs else None,
                             per_step=per_step)
    except RuntimeError as exc:
        raise_if_pending()              # CasADi turns a signal's exception into a failed call
        lines = [ln for ln in str(exc).strip().splitlines() if ln.strip()]
        raise SimulationFailed(f"IDAS failed: {lines[-1] if lines else exc}") from None
    k = len(dirs)
    # every output time, t0 included: (x, z), and the input coefficients of the interval that starts there
    cols = where[1:] - 1
    npts = len(times)
    X = np.column_stack([x0, sol.X[:, cols]])
    Z = np.column_stack([z0, sol.Z[:, cols]])
    T = np.concatenate([[grid[0]], sol.grid[where[1:]]])
    Uc = np.column_stack([sol.U[:, :1], sol.U[:, cols]])
    if k:      # seeds: column j k + d is time j, direction d
        dX = np.concatenate([dx0[:, :, None], sol.dX[:, :, cols]], axis=2).transpose(0, 2, 1).reshape(form.nx, -1)
        dZ = np.concatenate([dz0[:, :, None], sol.dZ[:, :, cols]], axis=2).transpose(0, 2, 1).reshape(form.nz, -1)
    else:
        dX = dZ = D = None
    tic = time.perf_counter()
    outs, douts, Y, YP = _at_points(form, dirs, p, compiled, T, X, Z, Uc, dX, dZ, D)
    outputs_time = time.perf_counter() - tic
    y = np.column_stack([state.y, Y[:, 1:]]).T
    yp = np.column_stack([state.yp, YP[:, 1:]]).T
    outputs = outs.T
    d_states = np.zeros((npts, model.n, k))
    d_outputs = np.zeros((npts, len(model.output_names), k))
    if k:
        d_states[0] = dy0
        # every output time and direction in one call: columns (time j, direction d) -> j k + d
        block = form.unpack(sol.dX[:, :, cols].transpose(0, 2, 1).reshape(form.nx, -1),
                            sol.dZ[:, :, cols].transpose(0, 2, 1).reshape(form.nz, -1))
        d_states[1:] = block.reshape(model.n, len(cols), k).transpose(1, 0, 2) / pbar
        d_outputs[:] = np.transpose(douts.reshape(len(model.output_names), npts, k), (1, 0, 2)) / pbar
    stats = {"solver": "SUNDIALS IDAS (CasADi, " + ("compiled C" if sol.compiled else "virtual machine")
             + "), forward sensitivities", **sol.stats,
             "linearised": "per step" if (per_step and sol.compiled) else "per point",
             "wall_time": sol.wall, "directions": k,
             "initial_conditions_time": ic_time, "outputs_time": outputs_time,
             "rtol": opts.rtol, "atol": opts.atol, "max_step": opts.max_step}
    result = Result(model, scenario, params, "casadi", np.asarray(times), y, yp, outputs, True, stats, None,
                    initial={"settle_iterations": state.settle_iterations,
                             "consistency_iterations": state.consistency_iterations,
                             "residual_by_row_kind": state.max_residual})
    return Sensitivity(result, list(dirs), d_states, d_outputs, stats)


def _at_points(form, dirs, p, compiled, T, X, Z, U, dX, dZ, D):
    """Output channels, y and y' at the columns of (T, X, Z, U) and, with seeds
    dX, dZ (column j k + d: point j, direction d) and D, the output
    sensitivities: compiled (the library of this set of parameters, which IDAS
    has just used) or on CasADi's virtual machine."""
    k = len(dirs)
    n = X.shape[1]
    nout, ny = form.functions["outputs"].size1_out(0), form.functions["states"].size1_out(0)
    selected = sorted({i for d in dirs for i in d.entries})
    lib = casadi_c.sensitivity_functions(form.model, form.functions, selected, compiled) if k else None
    if lib is not None:
        return casadi_fwd.points(lib["path"], nout, ny, T, X, Z, p, U, dX, dZ, D, k=k)
    f = form.functions
    P = np.tile(np.reshape(p, (-1, 1)), (1, n))
    args = (T.reshape(1, -1), X, Z, P, U)
    outs = np.asarray(f["outputs"].map(n, "serial")(*args))
    Y, YP = (np.asarray(v) for v in f["states"].map(n, "serial")(*args))
    douts = None
    if k:
        rep = (lambda a: np.repeat(a, k, axis=1))
        douts = np.asarray(f["fwd1_outputs"].map(n * k, "serial")(
            *(rep(a) for a in args), rep(outs), np.zeros((1, n * k)), dX, dZ, np.tile(D, (1, n)),
            np.zeros((U.shape[0], n * k))))
    return outs, douts, Y, YP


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
