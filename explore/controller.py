"""The logic of the exploration app, without widgets: :class:`Explorer`.

The widgets (:mod:`.app`) drive it and the tests call it directly: ``set`` a
control's value (refused with the validator's one-line message, or accepted),
``run`` the scenario with the accepted values (the model stays loaded and
compiled between runs), ``pin`` the current run for comparison, ``save`` the
variant and its run folder.  A run that fails keeps the last good one as the
current run and says why in one line (:attr:`Outcome.message`).
"""
from __future__ import annotations

import copy
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import (
    ParameterSet,
    Scenario,
    load_parameters,
    output_folder,
    read_toml,
    resolve,
    scenario_from_table,
)
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import Result, default_parameters, simulate
from dualsteer.runtime.solvers import InitialConditionError

from .controls import (
    Control,
    ExploreError,
    input_controls,
    parameter_change,
    parameter_control,
    profile_field,
    with_profile_field,
)
from .variant import SCENARIO, VARIANT, scenario_toml, variant_toml

BACKENDS = ("numba", "casadi")
DRIVEN_KEYS = ("path", "vineyard", "driver", "speed")    # a scenario by path (driving/): not explored here


@dataclass
class Run:
    """One finished run of the app: the result, every control's value and the
    backend it ran with, and the wall time of the run [s]."""

    result: Result
    values: dict[str, float]
    backend: str
    wall: float
    number: int

    @property
    def message(self) -> str:
        """The one-line note of a run that ended early (an event such as tip-over), else ""."""
        f = self.result.failure
        return f"t = {f['time']:.3f} s: {f['cause']}" if f else ""


@dataclass
class Outcome:
    """What ``run`` did: ``ok`` (a new current run) or not, with the one-line
    ``message`` of a refusal or failure, and the wall time [s]."""

    ok: bool
    message: str = ""
    run: Run | None = None
    wall: float = 0.0


def scenario_table(scenario) -> tuple[dict, Path | None]:
    """The keys of a scenario (a file, a bundled name, or a table of its keys) and its file."""
    if isinstance(scenario, Mapping):
        return copy.deepcopy(dict(scenario)), None
    if isinstance(scenario, Scenario):
        if scenario.path is None:
            raise ExploreError("explore: scenario: a Scenario read from a file, a file, a bundled name or a "
                               "table of scenario keys (this Scenario has no file)")
        scenario = scenario.path
    if not isinstance(scenario, (str, Path)) or not str(scenario).strip():
        raise ExploreError(f"explore: scenario: a scenario file, the name of a bundled scenario or a table of "
                           f"its keys, got {shown(scenario)}")
    path = resolve(scenario, "scenarios")
    return read_toml(path, InputError), path


def _failure_line(result: Result) -> str:
    f = result.failure or {}
    states = ", ".join(f"{o['state']} = {o['value']:.4g}" for o in f.get("states", []))
    return (f"solver failed at t = {f.get('time', float('nan')):.4f} s: {f.get('cause', '?')}"
            + (f" (fastest-changing states: {states})" if states else ""))


@dataclass
class _Applied:
    params: ParameterSet
    scenario: Scenario
    table: dict


@dataclass
class Explorer:
    """The exploration of one scenario (see the module docstring).  Build it with
    :meth:`Explorer.of`."""

    model: Model
    base_params: ParameterSet
    base_table: dict
    scenario_path: Path | None
    controls: dict[str, Control]
    backend: str = "numba"
    values: dict[str, float] = field(default_factory=dict)
    refused: dict[str, str] = field(default_factory=dict)     # control -> the validator's message
    current: Run | None = None
    pins: list[Run] = field(default_factory=list)
    message: str = ""                                         # the last refusal or failure ("" after a good run)
    runs: int = 0
    _applied: _Applied | None = None

    @classmethod
    def of(cls, scenario, params=None, vary: Mapping | None = None, backend: str = "numba") -> Explorer:
        """An exploration of ``scenario`` (a scenario file, a bundled name or a table of
        its keys) with ``params`` (a file, a bundled name or a ParameterSet; default:
        the scenario's, else the model's); ``vary``: parameter key (or ``key[i]``) ->
        None (a range about its value) or (low, high) or (low, high, step), or a
        sequence of keys; the scenario's inputs and duration always get controls."""
        table, path = scenario_table(scenario)
        driven = [k for k in DRIVEN_KEYS if k in table]
        if driven:
            raise ExploreError(f"{path or '<scenario>'}: key {quoted(driven[0])}: a scenario by path is not "
                               "explored (yet): explore takes a scenario with [inputs]")
        base = scenario_from_table(table, path)
        model = Model.load(base.model)
        if isinstance(params, ParameterSet):
            base_params = params.for_model(model)
        else:
            base_params = load_parameters(params or base.params or default_parameters(model), model)
        if backend not in BACKENDS:
            raise ExploreError(f"explore: backend: allowed {', '.join(BACKENDS)}, got {shown(backend)}")
        if vary is None:
            vary = {}
        elif isinstance(vary, (str, bytes)) or not isinstance(vary, Mapping) and not hasattr(vary, "__iter__"):
            raise ExploreError(f"explore: vary: a table of parameter key -> None, (low, high) or (low, high, step), "
                               f"or a list of keys, got {shown(vary)}")
        elif not isinstance(vary, Mapping):
            vary = dict.fromkeys(vary)
        controls: dict[str, Control] = {}
        for name, spec in vary.items():
            if not isinstance(name, str):
                raise ExploreError(f"explore: vary: keys are parameter keys (strings), got {shown(name)}")
            controls[name] = parameter_control(model, base_params, name, spec)
        for control in input_controls(model, table):
            controls[control.name] = control
        explorer = cls(model, base_params, table, path, controls, backend)
        explorer.values = {n: c.value for n, c in controls.items()}
        explorer._applied = _Applied(base_params, base, table)
        return explorer

    # -- setting values -------------------------------------------------------------------------

    def set(self, name: str, value: float) -> str | None:
        """Set control ``name`` to ``value``: None when accepted (the next :meth:`run`
        uses it), else the validator's one-line message (the value is not taken)."""
        if name not in self.controls:
            raise ExploreError(f"explore: no control {quoted(name)} (allowed: {', '.join(self.controls)})")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            why = f"{self.controls[name].label}: must be a number, got {shown(value)}"
            self.refused[name] = self.message = why
            return why
        values = {**self.values, name: float(value)}
        try:
            applied = self._apply(values)
        except InputError as exc:
            self.refused[name] = self.message = str(exc)
            return str(exc)
        self.refused.pop(name, None)
        self.values, self._applied = values, applied
        self.message = ""
        return None

    def set_backend(self, backend: str) -> None:
        if backend not in BACKENDS:
            raise ExploreError(f"explore: backend: allowed {', '.join(BACKENDS)}, got {shown(backend)}")
        self.backend = backend

    def _apply(self, values: Mapping[str, float]) -> _Applied:
        """The parameter set and scenario of ``values`` (validated: InputError when refused)."""
        changes: dict[str, object] = {}
        params = self.base_params
        for name, value in values.items():
            control = self.controls[name]
            if control.kind == "parameter" and value != control.value:
                key, new = parameter_change(lambda k: changes[k] if k in changes else params.get(k), name, value)
                changes[key] = new
        if changes:
            params = params.replace(changes)
        table = copy.deepcopy(self.base_table)
        for name, value in values.items():
            control = self.controls[name]
            if control.kind == "duration":
                table["duration"] = float(value)
            elif control.kind == "input":
                _, input_name, *rest = name.split(".")
                spec = table["inputs"][input_name]
                if rest:
                    if profile_field(spec, rest[0]) != value:
                        table["inputs"][input_name] = with_profile_field(spec, rest[0], value)
                else:
                    table["inputs"][input_name] = float(value)
        scenario = scenario_from_table(table, self.scenario_path)
        return _Applied(params, scenario, table)

    # -- running ---------------------------------------------------------------------------------

    def run(self) -> Outcome:
        """Run the scenario with the accepted values: a new current run, or (a
        failure) the message, the last good run kept."""
        applied = self._applied
        assert applied is not None
        tic = time.perf_counter()
        try:
            result = simulate(applied.scenario, applied.params, backend=self.backend)
        except InitialConditionError as exc:
            return self._failed(f"initial conditions: {exc}", tic)
        except InputError as exc:
            return self._failed(str(exc), tic)
        wall = time.perf_counter() - tic
        if not result.complete and (result.failure or {}).get("kind") != "event":
            return self._failed(_failure_line(result), tic)
        self.runs += 1
        self.current = Run(result, dict(self.values), self.backend, wall, self.runs)
        self.message = self.current.message
        return Outcome(True, self.message, self.current, wall)

    def _failed(self, message: str, tic: float) -> Outcome:
        self.message = message
        return Outcome(False, message, None, time.perf_counter() - tic)

    # -- comparing and saving ------------------------------------------------------------------

    def pin(self) -> Run:
        """Keep the current run for comparison (overlaid on the figures)."""
        if self.current is None:
            raise ExploreError("explore: nothing to pin: no run has finished yet")
        if self.current not in self.pins:
            self.pins.append(self.current)
        return self.current

    def unpin(self, run: Run | None = None) -> None:
        """Forget one pinned run (default: every one)."""
        self.pins = [] if run is None else [p for p in self.pins if p is not run]

    def shown(self) -> list[Run]:
        """The runs on the figures: the current one first, then the pinned ones."""
        runs = [self.current] if self.current is not None else []
        return runs + [p for p in self.pins if p is not self.current]

    def differences(self, runs: list[Run] | None = None) -> list[str]:
        """The controls (and "backend") whose values differ between ``runs`` (default: those shown)."""
        runs = self.shown() if runs is None else runs
        names = [n for n in self.controls if len({r.values.get(n) for r in runs}) > 1]
        return names + (["backend"] if len({r.backend for r in runs}) > 1 else [])

    def label(self, run: Run, runs: list[Run] | None = None) -> str:
        """The legend of ``run`` among ``runs``: what differs between them, with its units."""
        runs = self.shown() if runs is None else runs
        parts = []
        for name in self.differences(runs):
            if name == "backend":
                parts.append(run.backend)
            else:
                c = self.controls[name]
                parts.append(f"{name} = {run.values[name]:.4g}" + (f" {c.unit}" if c.unit not in ("", "1") else ""))
        head = "now" if run is self.current else f"pin {run.number}"
        return f"{head}: {', '.join(parts)}" if parts else head

    def labelled(self) -> list[Result]:
        """The results shown, each labelled by what differs (for the figures' legends)."""
        runs = self.shown()
        for r in runs:
            r.result.label = self.label(r, runs)
        return [r.result for r in runs]

    def save(self, folder: str | Path, force: bool = False) -> Path:
        """Write the current run as a run folder (all or nothing, the rules of
        ``dualsteer simulate --out``) with ``variant.toml`` (an ``extends``
        parameter file of the changed keys) and ``scenario.toml`` (the scenario
        as run, with ``params = "variant.toml"``)."""
        run = self.current
        if run is None:
            raise ExploreError("explore: nothing to save: no run has finished yet")
        folder = Path(folder)
        result = run.result
        note = ", ".join(f"{n} = {run.values[n]:.6g}" for n in self.controls
                         if run.values[n] != self.controls[n].value) or "as loaded"
        table = _absolute_files(self._table_of(run), self.scenario_path)
        with output_folder(folder, force, kind="simulate",
                           inputs=[*result.input_files(), *result.params.files()]) as (tmp, marker):
            result.write_into(tmp, marker, plots=True)
            (tmp / VARIANT).write_text(variant_toml(result.params, folder, note))
            (tmp / SCENARIO).write_text(scenario_toml(table, VARIANT, note))
        return folder

    def _table_of(self, run: Run) -> dict:
        return self._apply(run.values).table


def _absolute_files(table: dict, scenario_path: Path | None) -> dict:
    """``table`` with the CSV files of its profiles named by absolute paths (the
    saved scenario lies elsewhere)."""
    base = scenario_path.parent if scenario_path else Path.cwd()
    table = copy.deepcopy(table)
    table.pop("params", None)
    for name, spec in table.get("inputs", {}).items():
        if isinstance(spec, dict) and spec.get("kind") == "csv":
            table["inputs"][name] = {**spec, "file": str((base / spec["file"]).resolve())}
    return table
