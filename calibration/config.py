"""The calibration file (``calib.toml``): parameter set, tests, free
parameters, channels, windows.  Relative file names are relative to the
calibration file (a scenario or parameter set may also be a bundled name).
Everything not named stays as in the parameter set.

::

    params = "../params/vega85.toml"       # start values; the fitted set extends it

    [[tests]]
    name = "slalom"
    scenario = "slalom.toml"               # inputs, initial state, solver settings
    measured = "slalom/measured.csv"       # or .mf4 with mapping = "mapping.toml"
    inputs = []                            # model inputs taken from the measured file instead
    windows = [[0.5, 8.0]]                 # [s] only these times are fitted (default: all)

    [[tests]]                              # a static test: wheel-scale weighings (calibration/static.py)
    kind = "static"
    weighings = "weighings.toml"           # articulation, raised axle, height, one reading per wheel [N]
    # noise = 0.005, noise_floor = 20.0    # [1], [N] a reading's sd: this fraction of it, at least the floor

    [free."bodies.V2.mass"]                # a key of the parameter file, or key[i]
    min = 300.0                            # bounds [SI]
    max = 1500.0
    # prior = 650.0, prior_sd = 100.0      # optional Gaussian prior (within the bounds)
    # tie = ["..."]                        # keys that share this value

    [channels."V1.x"]
    noise = 0.01                           # [channel unit] standard deviation (or weight = 1/noise^2)
    # offset = true                        # estimate a constant sensor offset per test

    [streams.gnss]                         # a logged stream with a clock of its own (optional)
    channels = ["V1.x", "V1.y"]            # its time offset is estimated per test

    [fit]
    max_iterations = 25
    max_relative = 0.5                     # 95 % half-width above which a parameter is not identifiable
    accept_lack_of_fit = false             # true: keep a fit whose cost the noise cannot explain
    shooting = "auto"                      # "single", "multiple"; auto: multiple for a test over 6 s
    segment = 2.0                          # [s] multiple-shooting segment length
    keep = false                           # true: keep a fit with an estimate on a bound
    loss = "squares"                       # or "huber": a robust loss for outliers (calibration/loss.py)
    huber_threshold = 3.0                  # [noise sd] Huber's loss is linear beyond this

Everything is checked here, before any simulation: the types of all keys;
the windows within each test; every sample of the fitted channels and measured
inputs within its test (:meth:`~.data.Measurement.check_span`) and some of them
in the windows; bounds, priors and start values of the free parameters valid
for the parameter set (both bounds are tried).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import msgspec
from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import (
    Fault,
    Finite,
    ParameterSet,
    Scenario,
    Table,
    check_table,
    convert_table,
    flag,
    integer,
    load_parameters,
    load_scenario,
    number,
    path_kind,
    plain_name,
    read_toml,
    resolve_near,
    text,
)
from dualsteer.runtime.model import Model

from .data import Measurement, load_measurement
from .loss import HUBER_THRESHOLD
from .parameters import Direction, checked_values, directions
from .static import Weighing, load_weighings


class ConfigError(InputError):
    """A bad calibration file (one line: file, key, what is allowed)."""


@dataclass
class FreeParameter:
    key: str
    tie: list[str]
    low: float
    high: float
    prior: float | None = None
    prior_sd: float | None = None


@dataclass
class ChannelSpec:
    name: str
    noise: float                       # [channel unit]
    weighted: bool = False             # given as a weight (noise level unknown: scale by the residuals)
    offset: bool = False
    point: tuple | None = None         # [m] logged at this point of the channel's body (calibration/antenna.py)


@dataclass
class StaticTest:
    """``[[tests]]`` of kind static: wheel-scale weighings (:mod:`.static`)."""
    name: str
    path: Path
    weighings: list[Weighing]
    noise: float                       # [1] a reading's sd relative to it
    noise_floor: float                 # [N] at least this

    def files(self) -> list[Path]:
        return [self.path]


@dataclass
class TestSpec:
    name: str
    scenario: Scenario
    measurement: Measurement
    inputs: list[str]
    windows: list[tuple[float, float]]


@dataclass
class Calibration:
    path: Path | None
    params: ParameterSet
    tests: list[TestSpec]
    free: list[FreeParameter]
    channels: list[ChannelSpec]
    max_iterations: int = 25
    max_relative: float = 0.5
    tolerance: float = 1e-4
    accept_lack_of_fit: bool = False
    shooting: str = "auto"             # "auto", "single" or "multiple" (calibration/shooting.py)
    segment: float = 2.0               # [s] length of a multiple-shooting segment
    keep: bool = False                 # keep a fit with an estimate on a bound or a lack of fit
    streams: dict = field(default_factory=dict)   # logged stream -> its channels (a time offset each, per test)
    loss: str = "squares"              # "squares" or "huber" (calibration/loss.py)
    huber_threshold: float = HUBER_THRESHOLD   # [noise sd] where Huber's loss turns linear
    directions: list[Direction] = field(default_factory=list)
    static: list[StaticTest] = field(default_factory=list)    # [[tests]] of kind static (:mod:`.static`)

    def files(self) -> list[Path]:
        """Every file the calibration reads: itself, the scenarios (and their input
        CSVs), the measured files and mappings, the parameter files."""
        found = [self.path] if self.path is not None else []
        for t in self.tests:
            found += t.scenario.files() + t.measurement.files()
        for t in self.static:
            found += t.files()
        return found + self.params.files()


MAX_ITERATIONS = 1000
UNSET = msgspec.UNSET


# -- the schema of calib.toml -----------------------------------------------------------------------

class TestTable(Table):
    """``[[tests]]``: one test, its scenario and its measured file."""
    what = "must be a table (kind, scenario, measured, ...; or kind = \"static\", weighings)"
    kind: Annotated[Literal["dynamic", "static"], msgspec.Meta(
        description="dynamic: a run against a measured file; static: wheel-scale weighings "
                    "(calibration/static.py)")] = "dynamic"
    scenario: Annotated[str, text("required: a scenario file or bundled name (a string)",
                                  "the test's scenario (inputs, initial state, solver settings); "
                                  "required for a dynamic test")] | msgspec.UnsetType = UNSET
    measured: Annotated[str, text("required: the measured file (.csv or .mf4) (a string)",
                                  "the measured file, .csv or .mf4; required for a dynamic test")] \
        | msgspec.UnsetType = UNSET
    weighings: Annotated[str, text("the weighings file (TOML) of a static test (a string)",
                                   "a static test's weighings: articulation [rad], raised axle, height [m], "
                                   "one scale reading per wheel [N] (calibration/static.py)")] \
        | msgspec.UnsetType = UNSET
    noise: Annotated[float, number(gt=0, le=0.5, doc="a static test's scale noise: standard deviation "
                                                     "relative to the reading")] = 0.005
    noise_floor: Annotated[float, number(gt=0, unit="N", doc="a static test's scale noise: at least this "
                                                             "standard deviation")] = 20.0
    name: Annotated[str, msgspec.Meta(description="the test's name (default: the scenario's)",
                                      extra={"allowed": "a plain name of up to 100 characters without / or \\"})] \
        | msgspec.UnsetType = UNSET
    mapping: Annotated[str, text("the mapping table of an MDF file (a string)",
                                 "the mapping of an MDF file's channels (required for .mf4)")] \
        | msgspec.UnsetType = UNSET
    inputs: Annotated[list[str], msgspec.Meta(description="model inputs taken from the measured file",
                                              extra={"allowed": "a list of model input names"})] = []
    windows: Annotated[list[tuple[Finite, Finite]], msgspec.Meta(
        description="only these times are fitted (default: all)", extra={
            "allowed": "a non-empty list of [start, end] pairs in s", "unit": ""})] | msgspec.UnsetType = UNSET

    def check(self, context: _Context):
        if self.name is not UNSET and not plain_name(self.name):
            raise Fault("name", f"a plain name of up to 100 characters without / or \\, got {shown(self.name)}")
        if self.kind == "static":
            if self.inputs or self.windows is not UNSET:
                raise Fault("inputs" if self.inputs else "windows", "not for a static test (kind = \"static\")")
            return
        scenario, measurement = context.scenarios[self.scenario], context.measurements[self.measured]
        model = context.model
        for input_name in self.inputs:
            if input_name not in model.input_names:
                raise Fault("inputs", f"{shown(input_name)} is not an input of model {model.name} "
                                      f"(allowed: {', '.join(model.input_names)})")
            if input_name not in measurement.channels:
                raise Fault("inputs", f"{shown(input_name)} is not in {measurement.path}")
        if len(set(self.inputs)) != len(self.inputs):
            raise Fault("inputs", "lists an input twice")
        if self.windows is not UNSET:
            if not self.windows:
                raise Fault("windows", "a non-empty list of [start, end] pairs in s, got []")
            for a, b in self.windows:
                if b <= a:
                    raise Fault("windows", f"end must be after start, got [{a:g}, {b:g}]")
                if a < 0 or b > scenario.duration * (1 + 1e-12):
                    raise Fault("windows", f"[{a:g}, {b:g}] must lie within the test, 0 to "
                                           f"{scenario.duration:g} s (the scenario's duration)")

    def spans(self, duration: float) -> list[tuple[float, float]]:
        return [(0.0, duration)] if self.windows is UNSET else [(float(a), float(b)) for a, b in self.windows]


class FreeTable(Table):
    """``[free."<key>"]``: a fitted parameter (a key of the parameter file, or key[i])."""
    what = "must be a table (min, max, prior, prior_sd, tie)"
    required = "required (bound in SI units)"
    min: Annotated[float, number(doc="lower bound [SI unit of the key]")]
    max: Annotated[float, number(doc="upper bound [SI unit of the key]")]
    prior: Annotated[float, number(doc="mean of a Gaussian prior (within the bounds)")] \
        | msgspec.UnsetType = UNSET
    prior_sd: Annotated[float, number(gt=0, doc="its standard deviation")] | msgspec.UnsetType = UNSET
    tie: Annotated[list[str], msgspec.Meta(description="keys that share this value",
                                           extra={"allowed": "a list of keys"})] = []

    def check(self, context):
        if self.max <= self.min:
            raise Fault("max", f"must be above min ({self.min:g}), got {self.max:g}")
        if (self.prior is UNSET) != (self.prior_sd is UNSET):
            raise Fault(None, "give both prior and prior_sd, or neither")
        if self.prior is not UNSET and not self.min <= self.prior <= self.max:
            raise Fault("prior", f"must lie within the bounds [{self.min:g}, {self.max:g}], got {self.prior:g}")


class ChannelTable(Table):
    """``[channels."<name>"]``: a fitted channel (outputs and states, as in trajectory.csv)."""
    what = "must be a table (noise or weight, offset)"
    noise: Annotated[float, number(gt=0, doc="standard deviation [channel unit]")] | msgspec.UnsetType = UNSET
    weight: Annotated[float, number(gt=0, doc="1/noise^2 (the noise level unknown: scaled by the "
                                              "residuals)")] | msgspec.UnsetType = UNSET
    offset: Annotated[bool, flag("estimate a constant sensor offset per test")] = False
    point: Annotated[tuple[Finite, Finite, Finite], msgspec.Meta(
        description="a <body>.x/y/z channel logged at this point fixed on the body (a GNSS antenna), "
                    "not at its mass centre: design-configuration world coordinates",
        extra={"allowed": "[x, y, z] in m", "unit": "m"})] | msgspec.UnsetType = UNSET

    def check(self, context):
        if (self.noise is UNSET) == (self.weight is UNSET):
            raise Fault(None, "give either noise (standard deviation) or weight")
        if self.noise is UNSET and not 0 < 1.0 / math.sqrt(self.weight) < math.inf:
            raise Fault("weight", f"must give a finite noise level 1/sqrt(weight), got {shown(self.weight)}")

    def spec(self, name: str) -> ChannelSpec:
        point = None if self.point is UNSET else tuple(float(x) for x in self.point)
        if self.noise is not UNSET:
            return ChannelSpec(name, self.noise, False, self.offset, point)
        return ChannelSpec(name, 1.0 / math.sqrt(self.weight), True, self.offset, point)


class StreamTable(Table):
    """``[streams.<name>]``: a logged stream (GNSS, CAN, analogue inputs) with a clock of its own:
    its time offset is estimated per test (:mod:`.streams`)."""
    what = "must be a table (channels)"
    channels: Annotated[list[str], msgspec.Meta(
        min_length=1, description="the fitted channels the stream logs; its time stamps are late by an "
                                  "offset estimated per test [s]",
        extra={"allowed": "a non-empty list of fitted channel names (keys of [channels])"})]


class FitTable(Table):
    """``[fit]``: options of the fit."""
    what = ("must be a table (max_iterations, max_relative, tolerance, accept_lack_of_fit, shooting, segment, keep, "
            "loss, huber_threshold)")
    max_iterations: Annotated[int, integer(ge=1, le=MAX_ITERATIONS, doc="iterations of the fit",
                                           allowed=f"an integer from 1 to {MAX_ITERATIONS}")] \
        = Calibration.max_iterations
    max_relative: Annotated[float, number(gt=0, doc="95 % half-width (relative) above which a parameter "
                                                   "is not identifiable")] = Calibration.max_relative
    tolerance: Annotated[float, number(gt=0, doc="relative change of the cost that ends the fit")] \
        = Calibration.tolerance
    accept_lack_of_fit: Annotated[bool, flag("keep a fit whose cost the noise cannot explain")] \
        = Calibration.accept_lack_of_fit
    shooting: Annotated[Literal["auto", "single", "multiple"], msgspec.Meta(
        description="single or multiple shooting; auto: multiple for a fitted span over 6 s "
                    "(calibration/shooting.py)")] = "auto"
    segment: Annotated[float, number(ge=0.05, le=60.0, unit="s", doc="multiple-shooting segment length")] \
        = Calibration.segment
    keep: Annotated[bool, flag("keep a fit with an estimate on a bound or a lack of fit")] = Calibration.keep
    loss: Annotated[Literal["squares", "huber"], msgspec.Meta(
        description="least squares, or Huber's robust loss for outliers such as GNSS multipath jumps "
                    "(calibration/loss.py)")] = "squares"
    huber_threshold: Annotated[float, number(ge=0.5, le=100.0, unit="noise sd",
                                             doc="Huber's loss is quadratic up to this many noise standard "
                                                 "deviations, linear beyond")] = Calibration.huber_threshold


def _channel_tables() -> str:
    return "at least one [channels.\"<name>\"] table is required"


class CalibrationTable(Table):
    """A calibration file (calib.toml)."""
    tests: Annotated[list[TestTable], msgspec.Meta(
        min_length=1, description="the tests (a scenario and a measured file each, or a static test's weighings)",
        extra={"allowed": "at least one [[tests]] table is required"})]
    free: Annotated[dict[str, FreeTable], msgspec.Meta(
        min_length=1, description="the fitted parameters",
        extra={"allowed": "at least one [free.\"<key>\"] table is required"})]
    channels: Annotated[dict[str, ChannelTable], msgspec.Meta(
        description="the fitted channels (required with a dynamic test)",
        extra={"allowed": _channel_tables})] = {}
    params: Annotated[str, text("the parameter set with the start values: a file or a bundled name (a string)",
                                "the parameter set with the start values (default: the first "
                                "scenario's)")] | msgspec.UnsetType = UNSET
    streams: Annotated[dict[str, StreamTable], msgspec.Meta(
        description="logged streams whose time offsets are estimated",
        extra={"allowed": "tables [streams.\"<name>\"] with channels"})] = {}
    description: str = ""
    fit: FitTable = FitTable()

    def check(self, context: _Context):
        model = context.model
        if not self.channels and any(t.kind == "dynamic" for t in self.tests):
            raise Fault("channels", _channel_tables())
        if self.fit.shooting == "multiple" and all(t.kind == "static" for t in self.tests):
            raise Fault("fit.shooting", "\"single\" or \"auto\" with static tests only (multiple shooting "
                                        "cuts a dynamic test's run into segments)")
        for name in self.channels:
            if name not in model.output_names and name not in model.state_index:
                raise Fault(f"channels.{name}", f"not a channel of model {model.name} (outputs and states, "
                                                f"as in trajectory.csv)")
        for name, table in self.channels.items():
            if table.point is UNSET:
                continue
            body, _, axis = name.rpartition(".")
            if axis not in ("x", "y", "z") or any(f"{body}.{a}" not in model.output_names
                                                  for a in ("x", "y", "z", "yaw", "pitch", "roll")):
                bodies = sorted({n.rsplit(".", 1)[0] for n in model.output_names if n.endswith(".yaw")})
                raise Fault(f"channels.{name}.point", f"a point is for a body's position channel "
                                                      f"<body>.x, .y or .z (bodies: {', '.join(bodies)})")
        logged: dict[str, str] = {}
        for stream, table in self.streams.items():
            if not plain_name(stream):
                raise Fault(f"streams.{stream}", "a plain name of up to 100 characters without / or \\")
            for name in table.channels:
                if name not in self.channels:
                    raise Fault(f"streams.{stream}.channels", f"{shown(name)} is not a fitted channel (allowed: "
                                                              f"{', '.join(self.channels)})")
                if name in logged:
                    raise Fault(f"streams.{stream}.channels", f"{shown(name)} is logged by stream "
                                                              f"{shown(logged[name])} too; a channel has one clock")
                logged[name] = stream


@dataclass
class _Context:
    """What the checks of calib.toml's tables are made against: the model, the
    scenarios and the measured files the tests name."""
    model: Model
    scenarios: dict[str, Scenario]
    measurements: dict[str, Measurement]
    weighings: dict[str, list[Weighing]] = field(default_factory=dict)


def load_calibration(path: str | Path | dict, base: Path | None = None) -> Calibration:
    """A calibration file, or a table with its keys (``base``: folder for relative names)."""
    if isinstance(path, dict):
        table, file = path, None
        if base is not None and not isinstance(base, (str, Path)):
            raise ConfigError(f"load_calibration: base must be a folder name, got {shown(base)}")
        base = Path(base) if base else Path.cwd()
        where = "<calibration>"
    elif isinstance(path, (str, Path)):
        file = Path(path)
        table = read_toml(file, ConfigError)
        base = file.parent
        where = str(file)
    else:
        raise ConfigError(f"load_calibration: a calibration file (TOML) or a table of its keys, got "
                          f"{shown(path)}")
    spec = convert_table(table, CalibrationTable, where, ConfigError)
    context = _files(spec, base, where)
    check_table(spec, where, ConfigError, context)          # the checks between keys and against the files
    tests = [TestSpec(t.name if t.name is not UNSET else context.scenarios[t.scenario].name,
                      context.scenarios[t.scenario], context.measurements[t.measured], list(t.inputs),
                      t.spans(context.scenarios[t.scenario].duration)) for t in spec.tests if t.kind == "dynamic"]
    static = [StaticTest(t.name if t.name is not UNSET else Path(t.weighings).stem, base / t.weighings,
                         context.weighings[t.weighings], t.noise, t.noise_floor)
              for t in spec.tests if t.kind == "static"]
    model = context.model
    dynamic = [k for k, t in enumerate(spec.tests) if t.kind == "dynamic"]     # spec index of each TestSpec
    by_name = iter(tests), iter(static)
    names = [next(by_name[t.kind == "static"]).name for t in spec.tests]
    for k, n in enumerate(names):
        if names.index(n) != k:
            _fail(where, f"tests[{k}].name", f"two tests are called {shown(n)}; give one another name")
    params = _parameters(where, spec, base, tests, model)
    for t in tests:
        for input_name in t.inputs:
            t.scenario.inputs[input_name] = t.measurement.input_profile(input_name)
    free, dirs = _free(where, spec.free, params)
    channels = [c.spec(name) for name, c in spec.channels.items()]
    for c in channels:
        if not any(c.name in t.measurement.channels for t in tests):
            _fail(where, f"channels.{c.name}", "no test's measured file has this channel")
    for k, t in enumerate(tests):
        fitted = [c.name for c in channels]
        t.measurement.check_span(fitted + t.inputs, t.scenario.duration,
                                 f"test {shown(t.name)} (scenario {t.scenario.path or t.scenario.name})")
        in_windows = 0
        for c in fitted:
            if c in t.measurement.channels:
                ts = t.measurement.channels[c].t
                in_windows += sum(int(((ts >= a) & (ts <= b)).sum()) for a, b in t.windows)
        if not in_windows:
            j = dynamic[k]
            _fail(where, f"tests[{j}].windows" if spec.tests[j].windows is not UNSET else f"tests[{j}].measured",
                  f"no sample of the fitted channels ({', '.join(fitted)}) lies in the test's windows "
                  f"{shown([list(w) for w in t.windows])} s")
    fit = spec.fit
    return Calibration(file, params, tests, free, channels, fit.max_iterations, fit.max_relative, fit.tolerance,
                       fit.accept_lack_of_fit, fit.shooting, fit.segment, fit.keep,
                       {k: list(v.channels) for k, v in spec.streams.items()}, fit.loss, fit.huber_threshold, dirs,
                       static)


def _fail(where: str, key: str, what: str):
    raise ConfigError(f"{where}: key {quoted(key)}: {what}")


def _files(spec: CalibrationTable, base: Path, where: str) -> _Context:
    """The scenarios and measured files the tests name (one model for all)."""
    model, scenarios, measurements = None, {}, {}
    for k, t in enumerate(spec.tests):
        key = f"tests[{k}]"
        if t.kind == "static":
            for other in ("scenario", "measured", "mapping"):
                if getattr(t, other) is not UNSET:
                    _fail(where, f"{key}.{other}", "not for a static test (kind = \"static\": weighings)")
            if t.weighings is UNSET:
                _fail(where, f"{key}.weighings", "required for a static test: the weighings file (TOML)")
            continue
        for needed in ("scenario", "measured"):
            if getattr(t, needed) is UNSET:
                _fail(where, f"{key}.{needed}", "required for a dynamic test (or kind = \"static\" with weighings)")
        if t.weighings is not UNSET:
            _fail(where, f"{key}.weighings", "only for a static test (kind = \"static\")")
        scenario = scenarios.get(t.scenario) or load_scenario(resolve_near(base, t.scenario, "scenarios"))
        m_here = Model.load(scenario.model)
        if model is not None and m_here.name != model.name:
            _fail(where, f"{key}.scenario", f"model {m_here.name}, but the first test uses {model.name}")
        model = m_here
        scenarios[t.scenario] = scenario
        measured_path = base / t.measured
        suffix = measured_path.suffix.lower()
        if suffix not in (".csv", ".mf4", ".mdf"):
            _fail(where, f"{key}.measured", f"a measured file .csv or .mf4, got {shown(t.measured)}")
        kind = path_kind(measured_path)
        if kind != "file":
            _fail(where, f"{key}.measured", f"{measured_path} " + {"folder": "is a folder", "missing": "not found"}
                  .get(kind, "cannot be read"))
        if suffix != ".csv" and t.mapping is UNSET:
            _fail(where, f"{key}.mapping", "required for an MDF file: the table from logged channel names to "
                                           "dualsteer channels")
        mapping = None if t.mapping is UNSET else base / t.mapping
        if t.measured not in measurements:
            measurements[t.measured] = load_measurement(measured_path, model, mapping)
    if model is None:                 # static tests only: the parameter set's model (or the default)
        model = _static_model(spec, base, where)
    weighings = {}
    for k, t in enumerate(spec.tests):
        if t.kind == "static" and t.weighings not in weighings:
            path = base / t.weighings
            kind = path_kind(path)
            if kind != "file":
                _fail(where, f"tests[{k}].weighings", f"{path} " + {"folder": "is a folder", "missing": "not found"}
                      .get(kind, "cannot be read"))
            if len(model.vehicle.wheels) < 3:
                _fail(where, f"tests[{k}].kind", f"a static test needs a model with wheels, not {model.name}")
            weighings[t.weighings] = load_weighings(path, model)
    return _Context(model, scenarios, measurements, weighings)


def _static_model(spec: CalibrationTable, base: Path, where: str) -> Model:
    """The model of a calibration of static tests only: the default model (``Model.default()``)."""
    if spec.params is UNSET:
        _fail(where, "params", "required with static tests only (the parameter set with the start values)")
    return Model.load(Model.default())


def _parameters(where: str, spec: CalibrationTable, base: Path, tests: list[TestSpec], model: Model) -> ParameterSet:
    if spec.params is UNSET:
        if not tests or tests[0].scenario.params is None:
            _fail(where, "params", "required (the parameter set with the start values)")
        return load_parameters(tests[0].scenario.params, model)
    return load_parameters(resolve_near(base, spec.params, "params"), model)


def _free(where: str, free_t: dict[str, FreeTable],
          params: ParameterSet) -> tuple[list[FreeParameter], list[Direction]]:
    free = [FreeParameter(key, list(f.tie), f.min, f.max, None if f.prior is UNSET else f.prior,
                          None if f.prior_sd is UNSET else f.prior_sd) for key, f in free_t.items()]
    dirs = directions(params, [[f.key] + f.tie for f in free], where=f"{where}: free")
    for f, d in zip(free, dirs):
        k = f"free.{f.key}"
        if not f.low <= d.value <= f.high:
            _fail(where, k, f"start value {d.value:g} (parameter set) is outside [{f.low:g}, {f.high:g}]")
        if d.positive and f.low <= 0:
            _fail(where, f"{k}.min", f"a positive quantity needs min > 0, got {f.low:g}")
        for bound, value in (("min", f.low), ("max", f.high)):      # the fit may reach either
            checked_values(params, [d], [value], f"{where}: key {quoted(f'{k}.{bound}')}")
    return free, dirs
