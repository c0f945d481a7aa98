"""Sweep files (TOML): the parameter set, the scenarios, what to vary, the
results to keep.  Validated completely before anything runs; every rejection
is one line naming the file, the key and what is allowed (a
:class:`SweepError`, an :class:`~dualsteer.runtime.errors.InputError`).

::

    name = "bore_x_flow"
    params = "vega85"                     # file or bundled set; default: each scenario's
    backend = "numba"                     # or "casadi"
    scenarios = ["headland_turn", { file = "figure8", duration = 5.0 }]

    [vary]
    method = "grid"                       # grid | list | lhs | sobol | covariance
    [vary.parameters]
    "cylinders.P1.bore" = { values = [0.045, 0.050, 0.055], tied = ["cylinders.P2.bore"] }
    "circuit.central.pump_flow" = { min = 1.5e-4, max = 2.5e-4, count = 3 }

    [set]                                 # the same change in every run
    "circuit.central.relief_gain" = 2e-10

    [solver]                              # overrides of every scenario's solver table
    max_steps = 20000                     # the effort limit of one output interval

    [results]
    metrics = ["peak_pressure", "time_to_90_articulation"]
    channels = { gamma = ["max", "final"] }
    keep = ["gamma", "p_P1_A"]            # full time series
    reference = "nominal"                 # lateral_deviation: the nominal run, or a CSV of x, y [m]

    [execution]
    runs_per_task = "auto"                # or a number of runs per Dask task
    workers = 2                           # size of the local cluster (default: the cores)
"""
from __future__ import annotations

import csv
import difflib
import hashlib
import json
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any, Literal

import msgspec
import numpy as np
from dualsteer.runtime.errors import InputError, reason, shown
from dualsteer.runtime.files import (
    Fault,
    Finite,
    KeyChecks,
    ParameterSet,
    Scenario,
    Table,
    integer,
    load_parameters,
    number,
    path_kind,
    read_text,
    read_toml,
    resolve_near,
    scenario_from_table,
    text,
    validate,
)
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import default_parameters

from . import metrics as M
from .fitfile import FitFile, load_fit

METHODS = ("grid", "list", "lhs", "sobol", "covariance")
BACKENDS = ("numba", "casadi")
UNSET = msgspec.UNSET


# the most runs a sweep may plan (checked before the design is made: a grid of 1e5 x 1e5
# values, or 1e9 samples, is refused by the loader, not by the memory)
MAX_RUNS = 1_000_000


def max_local_workers() -> int:
    """The most worker processes of a local cluster: 4 per core (more only slow the runs)."""
    return 4 * (os.cpu_count() or 1)


class SweepError(InputError):
    """A bad sweep file or option (one line: file, key, what is allowed)."""


@dataclass(frozen=True)
class ScenarioEntry:
    name: str                     # unique label of the scenario in the results
    scenario: Scenario            # loaded, with the sweep's overrides
    params: ParameterSet          # the nominal parameter set of this scenario ([set], fit estimates)


@dataclass(frozen=True)
class Varied:
    key: str
    unit: str
    values: tuple[float, ...] | None = None     # grid / list
    low: float | None = None                   # grid (with count), lhs, sobol
    high: float | None = None
    count: int | None = None
    log: bool = False
    tied: tuple[str, ...] = ()


@dataclass(frozen=True)
class Variation:
    method: str
    parameters: tuple[Varied, ...]
    samples: int | None = None
    seed: int = 0
    sobol_indices: bool = False
    fit: FitFile | None = None


@dataclass(frozen=True)
class Results:
    metrics: tuple[str, ...] = ()
    channels: dict[str, tuple[str, ...]] = field(default_factory=dict)
    keep: tuple[str, ...] = ()
    reference: dict[str, object] = field(default_factory=dict)   # scenario -> "nominal" | (N, 2) array
    files: tuple[Path, ...] = ()                                 # the reference paths' CSV files

    def columns(self) -> list[str]:
        return list(self.metrics) + [M.statistic_column(c, w) for c, ws in self.channels.items() for w in ws]


@dataclass(frozen=True)
class Execution:
    runs_per_task: int | None = None     # None: chosen from the measured run time
    workers: int | None = None
    flush_seconds: float = 1.0


@dataclass(frozen=True)
class SweepSpec:
    path: Path | None
    name: str
    description: str
    backend: str
    scenarios: tuple[ScenarioEntry, ...]
    vary: Variation
    fixed: dict                          # [set]: key -> value, in every run
    results: Results
    execution: Execution
    table: dict                          # the file as read (stored with the results)
    digest: str = ""                     # what a resumed sweep must match

    @property
    def where(self) -> str:
        return str(self.path) if self.path else "<sweep>"

    def files(self) -> list[Path]:
        """Every file the sweep reads: itself, the scenarios (and their input CSVs),
        the parameter files, a fit.json, reference paths."""
        found = [self.path] if self.path is not None else []
        for e in self.scenarios:
            found += e.scenario.files() + e.params.files()
        if self.vary.fit is not None:
            found.append(self.vary.fit.path)
        return found + list(self.results.files)

    def units(self) -> dict[str, str]:
        """Column -> unit of the parameter and result columns."""
        model = self.scenarios[0].params.model
        out = {}
        for v in self.vary.parameters:
            for k in (v.key, *v.tied):
                out[k] = model.parameter_keys[k][0]["unit"]
        for name in self.results.metrics:
            out[name] = M.METRICS[name].unit
        units = {**model.state_units, **model.output_units}
        for c, ws in self.results.channels.items():
            for w in ws:
                out[M.statistic_column(c, w)] = units.get(c, "")
        for c in self.results.keep:
            out[c] = units.get(c, "")
        return out


# ---------------------------------------------------------------- the schema of a sweep file

_NAMES = msgspec.Meta(extra={"allowed": "must be a list of names"})


class ScenarioRef(Table):
    """An entry of ``scenarios``: a scenario file with the sweep's changes."""
    what = "must be a scenario file, a bundled name or a table {file = ...}"
    file: Annotated[str, msgspec.Meta(description="a scenario file, relative to the sweep file, or a bundled "
                                                  "scenario", extra={
        "allowed": "required: a scenario file or the name of a bundled scenario"})]
    name: Annotated[str, msgspec.Meta(description="its label in the results (default: the scenario's name)",
                                      extra={"allowed": "must be a name without '/', '\\' or '='"})] \
        | msgspec.UnsetType = UNSET
    duration: Annotated[float, number(gt=0, unit="s", doc="instead of the scenario's")] | msgspec.UnsetType = UNSET
    output_rate: Annotated[float, number(gt=0, unit="Hz", doc="instead of the scenario's")] \
        | msgspec.UnsetType = UNSET
    solver: Annotated[dict[str, Any], msgspec.Meta(description="keys of the scenario's [solver] table")] = {}

    def check(self, context):
        if self.name is not UNSET and (not self.name or any(c in self.name for c in "/\\=")):
            raise Fault("name", f"must be a name without '/', '\\' or '=', got {shown(self.name)}")


class VaryTable(Table):
    """``[vary]``: what the design varies."""
    what = "must be a table (method, parameters, samples, seed, sobol_indices, fit)"
    method: Annotated[Literal["grid", "list", "lhs", "sobol", "covariance"],
                      msgspec.Meta(description="how the design points are made: grid, list, lhs, sobol "
                                               "or covariance")]
    parameters: Annotated[dict[str, Any], msgspec.Meta(
        description="parameter key -> {values = [...]} or {min, max} (, count, log, tied)")] \
        | msgspec.UnsetType = UNSET
    samples: Annotated[int, integer(ge=2, doc="design points of lhs, sobol, covariance")] \
        | msgspec.UnsetType = UNSET
    seed: Annotated[int, integer(ge=0, doc="random seed of the samples")] = 0
    sobol_indices: Annotated[bool, msgspec.Meta(description="the Saltelli design for Sobol indices (sobol)")] = False
    fit: Annotated[str, text("required for method \"covariance\": a fit.json written by a calibration",
                             "a fit.json (method covariance)")] | msgspec.UnsetType = UNSET

    def check(self, context):
        sampled = self.method in ("lhs", "sobol", "covariance")
        if sampled and self.samples is UNSET:
            raise Fault("samples", f"required for method {shown(self.method)}: the number of samples")
        if sampled and self.method == "sobol" and self.samples & (self.samples - 1):
            raise Fault("samples", f"must be a power of 2 for Sobol sequences (e.g. "
                                   f"{1 << self.samples.bit_length()}), got {self.samples}")
        if not sampled and self.samples is not UNSET:
            raise Fault("samples", f"only for lhs, sobol and covariance (method {shown(self.method)} makes "
                                   "its points from the parameters' values)")
        if self.sobol_indices and self.method != "sobol":
            raise Fault("sobol_indices", "needs method = \"sobol\" (the Saltelli design of Sobol samples)")
        if self.method == "covariance":
            if self.parameters is not UNSET:
                raise Fault("parameters", "not used with method \"covariance\": the fit's covariance keys are "
                                          "varied")
            if self.fit is UNSET:
                raise Fault("fit", "required for method \"covariance\": a fit.json written by a calibration")
        else:
            if self.fit is not UNSET:
                raise Fault("fit", "only for method \"covariance\"")
            if not self.parameters:
                raise Fault("parameters", "required: a table of parameter key -> {values = [...]} or {min, max}")


class ParameterRange(Table):
    """``[vary.parameters]``: how one parameter (a key of the model family) is varied."""
    what = "must be a table: {values = [...]}, {min = ..., max = ...} (, count, log, tied)"
    values: Annotated[list[Finite], msgspec.Meta(
        min_length=1, description="the values (grid, list) [unit of the key]",
        extra={"allowed": "must be a non-empty list of finite numbers"})] | msgspec.UnsetType = UNSET
    min: Annotated[float, number(doc="lower bound [unit of the key]")] | msgspec.UnsetType = UNSET
    max: Annotated[float, number(doc="upper bound [unit of the key]")] | msgspec.UnsetType = UNSET
    count: Annotated[int, integer(ge=2, doc="values from min to max (grid)")] | msgspec.UnsetType = UNSET
    log: Annotated[bool, msgspec.Meta(description="spaced (or sampled) evenly in log")] = False
    tied: Annotated[list[str], msgspec.Meta(description="keys that take the same value",
                                            extra={"allowed": "must be a list of names"})] = []

    def check(self, context):
        if len(set(self.tied)) != len(self.tied):
            raise Fault("tied", "lists a name twice")
        if self.values is not UNSET and (self.min, self.max, self.count) != (UNSET, UNSET, UNSET):
            raise Fault(None, "give either values or min, max (and count), not both")


class ResultsTable(Table):
    """``[results]``: what each run keeps."""
    metrics: Annotated[list[str], msgspec.Meta(description="metrics of each run (studies/sweep/metrics.py)",
                                               extra={"allowed": "must be a list of names"})] = []
    channels: Annotated[dict[str, Any], msgspec.Meta(
        description="channel -> statistics (max, min, mean, final, ...)")] = {}
    keep: Annotated[list[str], msgspec.Meta(description="channels kept as full time series",
                                            extra={"allowed": "must be a list of names"})] = []
    reference: Annotated[str | dict[str, Any], msgspec.Meta(
        description="lateral_deviation's reference: \"nominal\" or a CSV of x, y [m] (per scenario: a table)",
        extra={"allowed": "must be \"nominal\" or a CSV file with columns x, y [m]"})] \
        | msgspec.UnsetType = UNSET

    def check(self, context):
        for key in ("metrics", "keep"):
            names = getattr(self, key)
            if len(set(names)) != len(names):
                raise Fault(key, "lists a name twice")
        if not self.metrics and not self.channels and not self.keep:
            raise Fault(None, "nothing to keep: give metrics, channels (statistics) or keep (time series)")
        if self.reference is not UNSET and "lateral_deviation" not in self.metrics:
            raise Fault("reference", "only used by the metric lateral_deviation")


class ExecutionTable(Table):
    """``[execution]``: how the runs are spread over Dask workers."""
    runs_per_task: Annotated[Literal["auto"] | Annotated[int, msgspec.Meta(ge=1)], msgspec.Meta(
        description="runs per Dask task (auto: from the measured run time)",
        extra={"allowed": "must be \"auto\" or an integer >= 1"})] = "auto"
    workers: Annotated[int, integer(ge=1, doc="size of the local cluster (default: the cores)")] \
        | msgspec.UnsetType = UNSET
    flush_seconds: Annotated[float, number(gt=0, unit="s", doc="how often results are written")] = 1.0

    def check(self, context):
        if self.workers is not UNSET and self.workers > max_local_workers():
            raise Fault("workers", f"at most {max_local_workers()} worker processes on this machine "
                                   f"(4 per core), got {self.workers}")


class SweepTable(Table):
    """A sweep file."""
    scenarios: Annotated[str | ScenarioRef | list[str | ScenarioRef], msgspec.Meta(
        description="a list of scenario files or bundled names (e.g. [\"headland_turn\"]) or tables "
                    "{file = ...}",
        extra={"allowed": "must be a non-empty list of scenario files, names or tables {file = ...}"})]
    vary: Annotated[VaryTable, msgspec.Meta(description="what the design varies: a table with method and "
                                                        "parameters (or fit)")]
    name: Annotated[str, msgspec.Meta(description="the sweep's name (default: the file's)",
                                      extra={"allowed": "must be a non-empty name without slashes"})] \
        | msgspec.UnsetType = UNSET
    description: str = ""
    params: Annotated[str, text("must be a parameter file or the name of a bundled set (string)",
                                "the parameter set (default: each scenario's)")] | msgspec.UnsetType = UNSET
    backend: Annotated[Literal["numba", "casadi"], msgspec.Meta(description="the solver backend")] = "numba"
    set_: Annotated[dict[str, Any], msgspec.Meta(description="parameter key -> value, the same in every run")] \
        = msgspec.field(default_factory=dict, name="set")
    solver: Annotated[dict[str, Any], msgspec.Meta(description="overrides of every scenario's [solver]")] = {}
    results: ResultsTable = ResultsTable()
    execution: ExecutionTable = ExecutionTable()

    def check(self, context):
        if self.name is not UNSET and (not self.name or any(c in self.name for c in "/\\")):
            raise Fault("name", f"must be a non-empty name without slashes, got {shown(self.name)}")
        if isinstance(self.scenarios, list) and not self.scenarios:
            raise Fault("scenarios", "must be a non-empty list of scenario files, names or tables {file = ...}")

    def scenario_list(self) -> list[ScenarioRef]:
        items = self.scenarios if isinstance(self.scenarios, list) else [self.scenarios]
        return [ScenarioRef(file=item) if isinstance(item, str) else item for item in items]


# ---------------------------------------------------------------- small checks

def locate(base: Path, name: str, kind: str | None = None) -> Path:
    """A file named in a sweep file: relative to the sweep file's folder, or
    (``kind`` "scenarios" / "params") a bundled file by name."""
    return resolve_near(base, name, kind) if kind is not None else base / name


def _flat(table: dict, prefix: str = "", leaf=None) -> dict:
    """Dotted keys of a nested table; ``leaf(d)`` says which tables are values."""
    out = {}
    for k, v in table.items():
        full = f"{prefix}{k}"
        if isinstance(v, dict) and not (leaf and leaf(v)):
            out.update(_flat(v, full + ".", leaf))
        else:
            out[full] = v
    return out


# ---------------------------------------------------------------- loading

def load_sweep(source: str | Path | dict) -> SweepSpec:
    """Load and validate a sweep file (or a table with its keys; relative file
    names are then relative to the current folder)."""
    if isinstance(source, dict):
        return sweep_from_table(source, None)
    if not isinstance(source, (str, Path)):
        raise SweepError(f"sweep: a sweep file (TOML) or a table of its keys, got {shown(source)}")
    path = Path(source)
    table = read_toml(path, SweepError)
    return sweep_from_table(table, path)


def sweep_from_table(table: dict, path: Path | None) -> SweepSpec:
    where = str(path) if path else "<sweep>"
    base = path.parent if path else Path.cwd()
    ck = KeyChecks(where, SweepError)
    spec = validate(table, SweepTable, where, SweepError)
    name = spec.name if spec.name is not UNSET else (path.stem if path else "sweep")
    scenarios = _scenarios(ck, spec, base)
    models = {e.model for e in scenarios}
    families = {Model.load(m).family for m in models}
    if len(families) > 1:
        ck.fail("scenarios", f"the scenarios use models of different families ({', '.join(sorted(families))}); "
                             "a sweep varies one family's parameters")
    params = _base_parameters(ck, spec, base, scenarios)

    fixed = _fixed(ck, spec.set_, params)
    vary = _variation(ck, spec.vary, base, params, fixed)
    _check_runs(ck, vary, len(scenarios))
    nominal_changes = dict(fixed)
    if vary.fit is not None:
        nominal_changes.update(vary.fit.changes())
    entries = []
    for sc, ps in zip(scenarios, params):
        try:
            nominal = ps.replace(nominal_changes) if nominal_changes else ps
        except InputError as exc:
            source = "the fit's estimates" if vary.fit is not None else "[set]"
            ck.fail("set", f"{source} make an invalid parameter set: {reason(exc)}")
        entries.append((sc, nominal))
    results = _results(ck, spec.results, base, [sc for sc, _ in entries])
    ex = spec.execution
    execution = Execution(None if ex.runs_per_task == "auto" else ex.runs_per_task,
                          None if ex.workers is UNSET else ex.workers, ex.flush_seconds)
    sweep = SweepSpec(path, name, spec.description, spec.backend,
                      tuple(ScenarioEntry(label, sc, ps) for (sc, ps), label in
                            zip(entries, [s.name for s in scenarios])),
                      vary, fixed, results, execution, table)
    return _with_digest(sweep)


def _scenarios(ck: KeyChecks, spec: SweepTable, base: Path) -> list[Scenario]:
    out, names = [], set()
    for i, entry in enumerate(spec.scenario_list()):
        key = f"scenarios[{i}]"
        spath = locate(base, entry.file, "scenarios")
        if path_kind(spath) != "file":
            ck.fail(f"{key}.file", f"scenario {shown(entry.file)} not found (a file, relative to the sweep file, "
                                   "or a bundled scenario name)")
        try:
            stable = read_toml(spath, SweepError)
        except SweepError as exc:
            ck.fail(f"{key}.file", str(exc))
        changed = ["name"] if entry.name is not UNSET else []
        for k in ("duration", "output_rate"):
            if getattr(entry, k) is not UNSET:
                stable[k] = getattr(entry, k)
                changed.append(k)
        given = stable.get("solver", {})
        solver = {**(given if isinstance(given, dict) else {}), **spec.solver, **entry.solver}
        if solver:
            stable["solver"] = solver if isinstance(given, dict) else given
        if entry.solver:
            changed.append("solver")
        try:
            scenario = scenario_from_table(stable, spath)
        except InputError as exc:
            changed = sorted(changed) + (["solver"] if spec.solver else [])
            what = f" (with the sweep's {', '.join(changed)})" if changed else ""
            ck.fail(key, f"{spath}{what}: {reason(exc)}")
        label = scenario.name if entry.name is UNSET else entry.name
        if not label or any(c in label for c in "/\\="):
            ck.fail(f"{key}.name", f"must be a name without '/', '\\' or '=', got {shown(label)}")
        if label in names:
            ck.fail(f"{key}.name", f"two scenarios are called {shown(label)}; give one a different name")
        names.add(label)
        out.append(replace(scenario, name=label))
    return out


def _base_parameters(ck: KeyChecks, spec: SweepTable, base: Path, scenarios) -> list[ParameterSet]:
    given = None if spec.params is UNSET else spec.params
    loaded = {}
    out = []
    for sc in scenarios:
        model = Model.load(sc.model)
        if given is not None:
            source = locate(base, given, "params")
        else:
            source = sc.params or default_parameters(model)
        cache_key = (str(source), model.name)
        if cache_key not in loaded:
            try:
                loaded[cache_key] = load_parameters(source, model)
            except InputError as exc:
                ck.fail("params" if given is not None else "scenarios", str(exc))
        out.append(loaded[cache_key])
    return out


def _check_key(ck: KeyChecks, key: str, where: str, params: list[ParameterSet], scalar: bool = True) -> str:
    for ps in params:
        entries = ps.model.parameter_keys.get(key)
        if entries is None:
            close = difflib.get_close_matches(key, list(ps.model.parameter_keys), n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            ck.fail(where, f"{shown(key)} is not a parameter of model {ps.model.name}{hint}")
        if scalar and entries[0]["index"] is not None:
            ck.fail(where, f"{shown(key)} is a point or vector ({len(entries)} values); only scalar parameters "
                           "can be varied")
    return params[0].model.parameter_keys[key][0]["unit"]


def _fixed(ck: KeyChecks, fixed_t: dict, params) -> dict:
    fixed = _flat(fixed_t)
    for key, value in fixed.items():
        _check_key(ck, key, f"set.{key}", params, scalar=False)
        for ps in params:
            try:
                ps.replace({key: value})
            except InputError as exc:
                ck.fail(f"set.{key}", reason(exc))
    return fixed


def _is_param_leaf(d: dict) -> bool:
    return bool({"values", "min", "max"} & set(d))


def _variation(ck: KeyChecks, vary_t: VaryTable, base: Path, params, fixed) -> Variation:
    method, seed = vary_t.method, vary_t.seed
    samples = None if vary_t.samples is UNSET else vary_t.samples
    if method == "covariance":
        fit = load_fit(locate(base, vary_t.fit))
        tied_to = {k: first for first, ks in fit.ties.items() for k in ks}
        varied = []
        for key in fit.all_keys():
            unit = _check_key(ck, key, "vary.fit", params)
            if key in fixed:
                ck.fail(f"set.{key}", "is also set by the fit; remove it from [set]")
            if key in fit.keys:
                varied.append(Varied(key, unit, tied=fit.ties.get(key, ())))
            elif key not in tied_to and key not in fit.estimates:
                ck.fail("vary.fit", f"{shown(key)} has neither an estimate nor a tie")
        return Variation(method, tuple(varied), samples, seed, False, fit)
    raw = vary_t.parameters
    flat = _flat(raw, leaf=_is_param_leaf)
    varied, seen = [], set()
    for key, given in flat.items():
        k = f"vary.parameters.{key}"
        spec = validate(given, ParameterRange, ck.where, SweepError, prefix=k)
        unit = _check_key(ck, key, k, params)
        tied = tuple(spec.tied)
        for t in (key, *tied):
            if t in seen:
                ck.fail(k, f"{shown(t)} is varied (or tied) twice")
            if t in fixed:
                ck.fail(f"set.{t}", "is also varied; remove it from [set] or from [vary]")
            seen.add(t)
        for t in tied:
            tunit = _check_key(ck, t, f"{k}.tied", params)
            if tunit != unit:
                ck.fail(f"{k}.tied", f"{shown(t)} is in {tunit}, {shown(key)} in {unit}: a tie needs the same unit")
        values = low = high = count = None
        if spec.values is not UNSET:
            if method not in ("grid", "list"):
                ck.fail(f"{k}.values", f"method {shown(method)} samples within bounds: give min and max")
            values = tuple(spec.values)
            if len(set(values)) != len(values) and method == "grid":
                ck.fail(f"{k}.values", "lists a value twice")
            probe = values
        else:
            if method == "list":
                ck.fail(f"{k}.values", "required for method \"list\" (the runs are the values, in order)")
            for b in ("min", "max"):
                if getattr(spec, b) is UNSET:
                    ck.fail(f"{k}.{b}", f"required [{unit}]")
            low, high = spec.min, spec.max
            if not high > low:
                ck.fail(f"{k}.max", f"must be > min ({low}), got {high}")
            if spec.log and low <= 0:
                ck.fail(f"{k}.min", f"must be > 0 for log = true, got {low}")
            if method == "grid":
                if spec.count is UNSET:
                    ck.fail(f"{k}.count", "required for a grid from min and max (the number of values)")
                count = spec.count
            elif spec.count is not UNSET:
                ck.fail(f"{k}.count", f"only for grids; method {shown(method)} uses vary.samples")
            probe = (low, high)
        for value in probe:
            for ps in params:
                try:
                    ps.replace({**fixed, **{t: value for t in (key, *tied)}})
                except InputError as exc:
                    ck.fail(k, f"{value:g} is not allowed: {reason(exc)}")
        varied.append(Varied(key, unit, values, low, high, count, spec.log, tied))
    if method == "list":
        lengths = {len(v.values) for v in varied}
        if len(lengths) > 1:
            ck.fail("vary.parameters", f"method \"list\" needs the same number of values for every parameter, "
                                       f"got {', '.join(f'{v.key}: {len(v.values)}' for v in varied)}")
    return Variation(method, tuple(varied), samples, seed, vary_t.sobol_indices, None)


def design_points(vary: Variation) -> int:
    """How many design points ``vary`` makes (an exact integer, before anything is allocated)."""
    if vary.method == "grid":
        return math.prod(len(v.values) if v.values is not None else v.count for v in vary.parameters)
    if vary.method == "list":
        return len(vary.parameters[0].values)
    if vary.method == "sobol" and vary.sobol_indices:
        return vary.samples * (len(vary.parameters) + 2)       # Saltelli: A, B and one AB per parameter
    return vary.samples


def _check_runs(ck: KeyChecks, vary: Variation, scenarios: int) -> None:
    points = design_points(vary)
    runs = points * scenarios
    if runs > MAX_RUNS:
        if vary.method == "grid":
            sizes = " x ".join(str(len(v.values) if v.values is not None else v.count) for v in vary.parameters)
            what, key = f"a grid of {sizes} values", "vary.parameters"
        else:
            what, key = f"{vary.samples} samples" + (" (x (parameters + 2) for Sobol indices)"
                                                     if vary.sobol_indices else ""), "vary.samples"
        ck.fail(key, f"{what} x {scenarios} scenario(s) make {runs:.4g} runs; allowed: at most "
                     f"{MAX_RUNS:,} runs")


def _read_path(ck: KeyChecks, key: str, file: Path) -> np.ndarray:
    if path_kind(file) != "file":
        ck.fail(key, f"reference path {file} not found (a CSV with columns x, y [m], or \"nominal\")")
    try:
        rows = list(csv.reader(read_text(file, SweepError, "reference path").splitlines()))
    except SweepError as exc:
        ck.fail(key, str(exc))
    except csv.Error as exc:
        ck.fail(key, f"{file}: not a readable CSV file ({exc})")
    if not rows or [c.strip() for c in rows[0][:2]] != ["x", "y"]:
        ck.fail(key, f"{file}: the first line must be the header x,y")
    try:
        data = np.array([[float(r[0]), float(r[1])] for r in rows[1:] if r], dtype=float)
    except (ValueError, IndexError):
        ck.fail(key, f"{file}: every line after the header must hold two numbers x, y [m]")
    if len(data) < 1 or not np.all(np.isfinite(data)):
        ck.fail(key, f"{file}: needs at least one point of finite numbers")
    return data


def _results(ck: KeyChecks, res_t: ResultsTable, base: Path, scenarios) -> Results:
    metrics = res_t.metrics
    models = {sc.model: Model.load(sc.model) for sc in scenarios}
    for name in metrics:
        if name not in M.METRICS:
            ck.fail("results.metrics", f"unknown metric {shown(name)} (allowed: {', '.join(M.METRICS)})")
        for model in models.values():
            why = M.unavailable(name, model)
            if why:
                ck.fail("results.metrics", f"{name}: {why}")

    def channel_exists(key, channel):
        for model in models.values():
            if channel not in model.output_names and channel not in model.state_index:
                ck.fail(key, f"{shown(channel)} is not a channel of model {model.name} (channels: outputs and "
                             "states, as in trajectory.csv)")

    channels = {}
    for channel, which in _flat(res_t.channels).items():
        key = f"results.channels.{channel}"
        channel_exists(key, channel)
        if isinstance(which, str):
            which = [which]
        ck.string_list(which, key)
        for w in which:
            if w not in M.STATISTICS:
                ck.fail(key, f"unknown statistic {shown(w)} (allowed: {', '.join(M.STATISTICS)})")
        if not which:
            ck.fail(key, f"needs at least one of {', '.join(M.STATISTICS)}")
        channels[channel] = tuple(which)
    keep = res_t.keep
    for c in keep:
        channel_exists("results.keep", c)

    reference, files = {}, []
    ref_t = None if res_t.reference is UNSET else res_t.reference
    if "lateral_deviation" in metrics:
        ref_t = "nominal" if ref_t is None else ref_t
        per = ref_t if isinstance(ref_t, dict) else {sc.name: ref_t for sc in scenarios}
        for label in per:
            if label not in {sc.name for sc in scenarios}:
                ck.fail(f"results.reference.{label}", f"not a scenario of this sweep "
                                                      f"({', '.join(sc.name for sc in scenarios)})")
        for sc in scenarios:
            value = per.get(sc.name, "nominal")
            key = f"results.reference.{sc.name}" if isinstance(ref_t, dict) else "results.reference"
            if not isinstance(value, str):
                ck.fail(key, "must be \"nominal\" or a CSV file with columns x, y [m]")
            if value != "nominal":
                files.append(locate(base, value))
            reference[sc.name] = "nominal" if value == "nominal" else _read_path(ck, key, locate(base, value))
    return Results(tuple(metrics), channels, tuple(keep), reference, tuple(files))


def _with_digest(spec: SweepSpec) -> SweepSpec:
    """A hash of everything the results depend on: the sweep table, each
    scenario as loaded and each nominal parameter set's values."""
    blob = {
        "sweep": spec.table,
        "scenarios": [repr(e.scenario).replace(str(e.scenario.path), e.scenario.path.name
                                               if e.scenario.path else "") for e in spec.scenarios],
        "params": [e.params.raw() for e in spec.scenarios],
        "fit": None if spec.vary.fit is None else
        [spec.vary.fit.estimates, spec.vary.fit.covariance.tolist(), spec.vary.fit.ties],
        "reference": {k: (v if isinstance(v, str) else np.asarray(v).tolist())
                      for k, v in spec.results.reference.items()},
    }
    text = json.dumps(blob, sort_keys=True, default=str)
    return replace(spec, digest=hashlib.sha256(text.encode()).hexdigest()[:16])
