"""The estimation file (``estimate.toml``): what is estimated from which
measured file, with which sensor models and noise.  Relative file names are
relative to the file (a scenario, parameter set or sensor set may also be a
bundled name).

::

    scenario = "../scenarios/headland_turn.toml"   # model, initial state, solver settings, the inputs
                                                   #   that are not logged
    params = "../params/vega85.toml"               # default: the scenario's
    measured = "measured/measured.csv"             # or .mf4 with mapping = "measured/mapping.toml"
                                                   #   (or the command's --measured, --mapping)
    sensors = "sensors.toml"                       # the sensor models (calibration's sensor-set format:
                                                   #   noise, bias, rate, point); default: the model's logger
    rate = 100.0                                   # [Hz] filter rate: a prediction to every multiple of
                                                   #   1/rate (and every sample between them)
    gate = 0.9999                                  # chi-square gate: a sensor's sample whose NIS exceeds
                                                   #   this quantile is rejected (1: no gate)
    # start = 0.0, end = 10.0                      # [s] the span estimated (default: the scenario's)

    [time_offset]                                  # [s] per sensor: its samples are of time t - offset
    gnss = 0.0

    [initial]
    std_factor = 100.0                             # [1] initial sd of each differential state: this
                                                   #   factor times its absolute tolerance (manifest atol)
    std = { V1_x = 0.05, V1_y = 0.05 }             # [state unit] these states' initial sd instead
    # draw = 1                                     # start from a draw of this prior (seed): a
                                                   #   consistency check on synthetic data

    [process]
    state_factor = 0.0                             # [1/sqrt(s)] white noise on every differential state:
                                                   #   this factor times its absolute tolerance
    states = { V1_vy = 0.01 }                      # [state unit/sqrt(s)] on these states instead
    inputs = { T_FL = 2.0 }                        # [input unit] sd of an input over a sample interval
                                                   #   (default: its sensor's noise when logged, else 0)
    integration = 0.1                              # [1] the prediction's local error before it is measured
                                                   #   (every 10th interval is integrated again at 100 x
                                                   #   tighter tolerances): this factor times rtol |x| + atol;
                                                   #   0: no integration noise

    [tipover]
    threshold = 0.2                                # [1] warn when the lower 2-sigma bound of the
                                                   #   smallest normalised wheel load falls below this

    method = "ekf"                                 # (a top-level key) or "mhe": moving-horizon estimation
    [mhe]                                          # only with method = "mhe" (estimation/mhe_config.py)
    window = 1.0                                   # [s] a whole number of filter intervals
    shift = 0.1                                    # [s] likewise, at most the window
    iterations = 3                                 # IPOPT iterations per shift
    [parameters]                                   # estimated jointly, as random walks (.parameters)
    "bodies.V2.mass" = { sd = 10.0, random_walk = 0.0, value = 90.0, bounds = [50.0, 200.0] }
                                                   # [kg], [kg/sqrt(s)], [kg], [kg]: prior sd, walk,
                                                   #   starting value (default: the set's), bounds

Every check is made here, before any integration: the types and bounds of all
keys, the names of states, inputs and sensors, the measured file against the
sensors (a sensor's channels in the file), the span within the measured file.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import msgspec
from dualsteer.calibration.data import Measurement, load_measurement
from dualsteer.calibration.sensors import Sensor, load_sensors
from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import (
    Fault,
    ParameterSet,
    Scenario,
    Table,
    integer,
    load_parameters,
    load_scenario,
    number,
    path_kind,
    read_toml,
    resolve_near,
    text,
    validate,
)
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import default_parameters

from .mhe_config import MheTable, check_mhe
from .parameters import EstimatedParameter, ParameterEntry, estimated_parameters

UNSET = msgspec.UNSET
MAX_RATE = 10_000.0             # [Hz] filter rate
MAX_SAMPLES = 10_000_000        # filter steps of one estimate (rate x span)


class EstimateError(InputError):
    """A bad estimation file or option (one line: file, key, what is allowed)."""


def _stds(doc: str, unit: str):
    return msgspec.Meta(description=doc, extra={"allowed": f"a table of names and numbers >= 0 [{unit}]",
                                                "unit": unit})


class InitialTable(Table):
    """``[initial]``: the prior of the differential states."""
    what = "must be a table (std_factor, std, draw)"
    std_factor: Annotated[float, number(gt=0, doc="initial sd of each differential state: this factor times "
                                                  "its absolute tolerance (manifest atol) [1]")] = 100.0
    std: Annotated[dict[str, Annotated[float, number(ge=0)]], _stds("initial sd of these states", "state unit")] = {}
    draw: Annotated[int, integer(ge=0, allowed="must be a non-negative integer (a random seed)",
                                 doc="start from a draw of the prior (seed)")] | msgspec.UnsetType = UNSET

    def check(self, model: Model):
        _check_states(model, "std", self.std)


class ProcessTable(Table):
    """``[process]``: the process noise."""
    what = "must be a table (state_factor, states, inputs, integration)"
    state_factor: Annotated[float, number(ge=0, doc="white noise on every differential state: this factor "
                                                    "times its absolute tolerance [1/sqrt(s)]")] = 0.0
    states: Annotated[dict[str, Annotated[float, number(ge=0)]],
                      _stds("white noise on these states", "state unit/sqrt(s)")] = {}
    inputs: Annotated[dict[str, Annotated[float, number(ge=0)]],
                      _stds("sd of these inputs over a sample interval", "input unit")] = {}
    integration: Annotated[float, number(ge=0, doc="the prediction's local error before it is measured: this factor "
                                                   "times rtol |x| + atol of each state (0: no integration noise) "
                                                   "[1]")] = 0.1

    def check(self, model: Model):
        _check_states(model, "states", self.states)
        for name in self.inputs:
            if name not in model.input_names:
                raise Fault(f"inputs.{name}", f"not an input of model {model.name} (allowed: "
                                              f"{', '.join(model.input_names)})")


class TipoverTable(Table):
    """``[tipover]``: the live tip-over warning."""
    what = "must be a table (threshold)"
    threshold: Annotated[float, number(ge=0, le=1, doc="warn when the lower 2-sigma bound of the smallest "
                                                      "normalised wheel load falls below this [1]")] = 0.2


class EstimateTable(Table):
    """An estimation file (TOML)."""
    scenario: Annotated[str, text("required: a scenario file or bundled name (a string)",
                                  "model, initial state, solver settings, the inputs that are not logged")]
    measured: Annotated[str, text("the measured file (.csv or .mf4) (a string)",
                                  "the measured file (or the command's --measured)")] | msgspec.UnsetType = UNSET
    params: Annotated[str, text("a parameter file or bundled name (a string)",
                                "the parameter set (default: the scenario's)")] | msgspec.UnsetType = UNSET
    mapping: Annotated[str, text("the mapping table of an MDF file (a string)",
                                 "the mapping of an MDF file's channels")] | msgspec.UnsetType = UNSET
    sensors: Annotated[str, text("a sensor-set file (TOML) (a string)",
                                 "the sensor models (default: the model's logger)")] | msgspec.UnsetType = UNSET
    rate: Annotated[float, number(gt=0, le=MAX_RATE, unit="Hz", doc="filter rate")] = 100.0
    gate: Annotated[float, number(gt=0, le=1, doc="chi-square gate probability (1: no gate) [1]")] = 0.9999
    start: Annotated[float, number(ge=0, unit="s", doc="start of the span estimated")] = 0.0
    end: Annotated[float, number(gt=0, unit="s", doc="end of the span estimated (default: the scenario's "
                                                     "duration)")] | msgspec.UnsetType = UNSET
    time_offset: Annotated[dict[str, Annotated[float, number(ge=-1, le=1)]], msgspec.Meta(
        description="per sensor: its samples are of time t - offset [s]",
        extra={"allowed": "a table of sensor names and numbers from -1 to 1 [s]", "unit": "s"})] = {}
    initial: InitialTable = msgspec.field(default_factory=InitialTable)
    process: ProcessTable = msgspec.field(default_factory=ProcessTable)
    tipover: TipoverTable = msgspec.field(default_factory=TipoverTable)
    method: Annotated[Literal["ekf", "mhe"], msgspec.Meta(
        description="the extended Kalman filter or moving-horizon estimation (estimation/mhe.py)")] = "ekf"
    mhe: MheTable = msgspec.field(default_factory=MheTable)
    parameters: dict[str, ParameterEntry] = {}

    def check(self, model: Model):
        if self.end is not UNSET and self.end <= self.start:
            raise Fault("end", f"must be after start ({self.start:g} s), got {self.end:g}")


def _check_file(where: str, key: str, path: Path, suffixes: tuple[str, ...]) -> None:
    """A file of one of ``suffixes`` that exists (``key``: the key or option that names it)."""
    named = f"option {key}" if key.startswith("--") else f"key {quoted(key)}"
    if path.suffix.lower() not in suffixes:
        raise EstimateError(f"{where}: {named}: a {' or '.join(suffixes)} file, got {shown(str(path))}")
    kind = path_kind(path)
    if kind != "file":
        raise EstimateError(f"{where}: {named}: {shown(str(path))} " + {"folder": "is a folder", "missing": "not found"}
                            .get(kind, "cannot be read"))


def _check_states(model: Model, key: str, table: dict) -> None:
    diff = {s for s, a in zip(model.state_names, model.algebraic) if not a}
    for name in table:
        if name not in diff:
            raise Fault(f"{key}.{name}", f"not a differential state of model {model.name} (allowed: "
                                         f"{', '.join(s for s in model.state_names if s in diff)})")


@dataclass
class EstimateConfig:
    """A checked estimation file: the scenario (its measured inputs replaced),
    parameter set, measurement, sensors and the filter's settings."""

    path: Path | None
    scenario: Scenario
    params: ParameterSet
    measurement: Measurement
    sensors: list[Sensor]
    sensors_path: Path | None
    rate: float
    gate: float
    start: float
    end: float
    time_offset: dict[str, float]
    initial_std: dict[str, float]
    initial_factor: float
    draw: int | None
    state_noise: dict[str, float]
    state_factor: float
    input_noise: dict[str, float]
    tipover_threshold: float
    integration: float = 0.1
    measured_inputs: list[str] = field(default_factory=list)
    method: str = "ekf"
    mhe: MheTable | None = None
    parameters: list[EstimatedParameter] = field(default_factory=list)   # estimated jointly ([parameters])

    @property
    def model(self) -> Model:
        return Model.load(self.scenario.model)

    def files(self) -> list[Path]:
        """The input files (the output folder must hold none of them)."""
        found = [p for p in (self.path, self.scenario.path, self.sensors_path) if p is not None]
        return found + self.measurement.files() + self.params.files()


def load_estimate(path: str | Path, *, measured=None, mapping=None, params=None) -> EstimateConfig:
    """An estimation file; ``measured``, ``mapping``, ``params`` (file names)
    replace the file's (the command line's ``--measured``, ``--mapping``, ``--params``)."""
    if not isinstance(path, (str, Path)):
        raise EstimateError(f"estimate: an estimation file (TOML), got {shown(path)}")
    for what, value in (("measured", measured), ("mapping", mapping)):
        if value is not None and not isinstance(value, (str, Path)):
            raise EstimateError(f"estimate: {what} must be a file name, got {shown(value)}")
    file = Path(path)
    where = str(file)
    table = read_toml(file, EstimateError)
    base = file.parent
    scenario_name = table.get("scenario") if isinstance(table, dict) else None
    if not isinstance(scenario_name, str) or not scenario_name.strip() or "\0" in scenario_name:
        validate(table, EstimateTable, where, EstimateError, None)      # the schema's own message
        raise EstimateError(f"{where}: key 'scenario': required: a scenario file or bundled name (a string)")
    try:
        scenario = load_scenario(resolve_near(base, scenario_name, "scenarios"))
    except InputError as exc:
        raise EstimateError(f"{where}: key 'scenario': {exc}") from None
    model = Model.load(scenario.model)
    spec = validate(table, EstimateTable, where, EstimateError, model)
    if spec.method == "mhe":
        check_mhe(spec.mhe, spec.rate, where, EstimateError)
        if spec.parameters:
            raise EstimateError(f"{where}: key 'parameters': parameters are estimated jointly by the filter only "
                                "(method = \"ekf\"), not by moving-horizon estimation")
    elif "mhe" in table:
        raise EstimateError(f"{where}: key 'mhe': only with method = \"mhe\" (method is \"{spec.method}\")")
    if params is not None:
        pset = params.for_model(model) if isinstance(params, ParameterSet) else load_parameters(params, model)
    else:
        name = resolve_near(base, spec.params, "params") if spec.params is not UNSET else None
        pset = load_parameters(name or scenario.params or default_parameters(model), model)
    if measured is None and spec.measured is UNSET:
        raise EstimateError(f"{where}: key 'measured': required: the measured file (.csv or .mf4), or give it "
                            "with --measured (ds.estimate(..., measured=...))")
    measured_file = Path(measured) if measured is not None else base / spec.measured
    mapping_file = Path(mapping) if mapping is not None else (
        base / spec.mapping if spec.mapping is not UNSET else None)
    _check_file(where, "--measured" if measured is not None else "measured", measured_file, (".csv", ".mf4", ".mdf"))
    if measured_file.suffix.lower() != ".csv":
        if mapping_file is None:
            raise EstimateError(f"{where}: key 'mapping': required for an MDF file ({measured_file}): the table "
                                "from logged channel names to dualsteer channels")
        _check_file(where, "--mapping" if mapping is not None else "mapping", mapping_file, (".toml",))
    measurement = load_measurement(measured_file, model, mapping_file)
    sensors_file = base / spec.sensors if spec.sensors is not UNSET else None
    if sensors_file is not None:
        _check_file(where, "sensors", sensors_file, (".toml",))
    sensor_set = load_sensors(sensors_file, model)
    end = scenario.duration if spec.end is UNSET else float(spec.end)
    if end > scenario.duration * (1 + 1e-12):
        raise EstimateError(f"{where}: key 'end': must be within the scenario's {scenario.duration:g} s, got {end:g}")
    if spec.start >= end:
        raise EstimateError(f"{where}: key 'start': must be before the end ({end:g} s), got {spec.start:g}")
    steps = (end - spec.start) * spec.rate
    if steps > MAX_SAMPLES:
        raise EstimateError(f"{where}: key 'rate': {spec.rate:g} Hz over {end - spec.start:g} s is {steps:.3g} "
                            f"filter steps (allowed: at most {MAX_SAMPLES:,}); lower the rate")
    names = {s.name for s in sensor_set.sensors}
    for name in spec.time_offset:
        if name not in names:
            raise EstimateError(f"{where}: key {quoted('time_offset.' + name)}: not a sensor of "
                                f"{sensor_set.path} (allowed: {', '.join(sorted(names))})")
    used = [s for s in sensor_set.sensors if any(c in measurement.channels for c in s.channels)]
    measured_states = [s for s in used if any(c not in model.input_names for c in s.channels)]
    if not measured_states:
        raise EstimateError(f"{where}: key 'measured': {measurement.path} has no channel of the sensors of "
                            f"{sensor_set.path} but inputs (nothing to estimate from)")
    for s in used:
        missing = [c for c in s.channels if c not in measurement.channels]
        if missing:
            raise EstimateError(f"{measurement.path}: column {quoted(missing[0])}: missing, but sensor "
                                f"{shown(s.name)} of {sensor_set.path} measures it with "
                                f"{', '.join(c for c in s.channels if c != missing[0])} (its channels come together)")
    inputs = [c for s in used for c in s.channels if c in model.input_names]
    measurement.check_span([c for s in used for c in s.channels], scenario.duration,
                           f"scenario {scenario.path or scenario.name}")
    for name in inputs:
        scenario.inputs[name] = measurement.input_profile(name)
    noise = {c: s.noise for s in used for c in s.channels if c in model.input_names}
    noise.update(spec.process.inputs)
    if not all(math.isfinite(v) for v in noise.values()):
        raise EstimateError(f"{where}: an input's noise is not a finite number")
    return EstimateConfig(file, scenario, pset, measurement, used, sensor_set.path, float(spec.rate), float(spec.gate),
                          float(spec.start), end, {k: float(v) for k, v in spec.time_offset.items()},
                          dict(spec.initial.std), float(spec.initial.std_factor),
                          None if spec.initial.draw is UNSET else int(spec.initial.draw),
                          dict(spec.process.states), float(spec.process.state_factor), noise,
                          float(spec.tipover.threshold), float(spec.process.integration), inputs, spec.method,
                          spec.mhe if spec.method == "mhe" else None,
                          estimated_parameters(spec.parameters, pset, where, EstimateError))
