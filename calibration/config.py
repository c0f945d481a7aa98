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

    [free."bodies.V2.mass"]                # a key of the parameter file, or key[i]
    min = 300.0                            # bounds [SI]
    max = 1500.0
    # prior = 650.0, prior_sd = 100.0      # optional Gaussian prior (within the bounds)
    # tie = ["..."]                        # keys that share this value

    [channels."V1.x"]
    noise = 0.01                           # [channel unit] standard deviation (or weight = 1/noise^2)
    # offset = true                        # estimate a constant sensor offset per test

    [fit]
    max_iterations = 25
    max_relative = 0.5                     # 95 % half-width above which a parameter is not identifiable
    accept_lack_of_fit = false             # true: keep a fit whose cost the noise cannot explain
    shooting = "auto"                      # "single", "multiple"; auto: multiple for a test over 6 s
    segment = 2.0                          # [s] multiple-shooting segment length
    keep = false                           # true: keep a fit with an estimate on a bound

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

from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import (
    KeyChecks,
    ParameterSet,
    Scenario,
    load_parameters,
    load_scenario,
    path_kind,
    read_toml,
    resolve_near,
)
from dualsteer.runtime.model import Model

from .data import Measurement, load_measurement
from .parameters import Direction, checked_values, directions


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
    directions: list[Direction] = field(default_factory=list)

    def files(self) -> list[Path]:
        """Every file the calibration reads: itself, the scenarios (and their input
        CSVs), the measured files and mappings, the parameter files."""
        found = [self.path] if self.path is not None else []
        for t in self.tests:
            found += t.scenario.files() + t.measurement.files()
        return found + self.params.files()


TOP = {"params", "description", "tests", "free", "channels", "fit"}
TEST_KEYS = {"name", "scenario", "measured", "mapping", "inputs", "windows"}
FREE_KEYS = {"min", "max", "prior", "prior_sd", "tie"}
CHANNEL_KEYS = {"noise", "weight", "offset"}
FIT_KEYS = {"max_iterations", "max_relative", "tolerance", "accept_lack_of_fit", "shooting", "segment", "keep"}
SHOOTING = ("auto", "single", "multiple")
MAX_ITERATIONS = 1000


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
    ck = KeyChecks(where, ConfigError)
    bad = sorted(set(table) - TOP)
    if bad:
        ck.fail(bad[0], f"unknown (allowed: {', '.join(sorted(TOP))})")
    if not isinstance(table.get("description", ""), str):
        ck.fail("description", f"must be a string, got {shown(table['description'])}")
    tests_t = table.get("tests")
    if not isinstance(tests_t, list) or not tests_t:
        ck.fail("tests", f"at least one [[tests]] table is required, got {shown(tests_t)}")
    tests, model = [], None
    for k, t in enumerate(tests_t):
        key = f"tests[{k}]"
        ck.table(t, key, TEST_KEYS, "scenario, measured, ...")
        scenario_name = ck.string(t.get("scenario"), f"{key}.scenario", "required: a scenario file or bundled name")
        measured = ck.string(t.get("measured"), f"{key}.measured", "required: the measured file (.csv or .mf4)")
        scenario = load_scenario(resolve_near(base, scenario_name, "scenarios"))
        m_here = Model.load(scenario.model)
        if model is not None and m_here.name != model.name:
            ck.fail(f"{key}.scenario", f"model {m_here.name}, but the first test uses {model.name}")
        model = m_here
        mapping = None
        if "mapping" in t:
            mapping = base / ck.string(t["mapping"], f"{key}.mapping", "the mapping table of an MDF file")
        measured_path = base / measured
        suffix = measured_path.suffix.lower()
        if suffix not in (".csv", ".mf4", ".mdf"):
            ck.fail(f"{key}.measured", f"a measured file .csv or .mf4, got {shown(measured)}")
        kind = path_kind(measured_path)
        if kind != "file":
            ck.fail(f"{key}.measured", f"{measured_path} " + {"folder": "is a folder", "missing": "not found"}
                    .get(kind, "cannot be read"))
        if suffix != ".csv" and mapping is None:
            ck.fail(f"{key}.mapping", "required for an MDF file: the table from logged channel names to "
                                      "dualsteer channels")
        measurement = load_measurement(measured_path, model, mapping)
        name = t.get("name", scenario.name)
        if not isinstance(name, str) or not name.strip() or not name.isprintable() or len(name) > 100 \
                or any(c in name for c in "/\\"):
            ck.fail(f"{key}.name", f"a plain name of up to 100 characters without / or \\, got {shown(name)}")
        inputs = t.get("inputs", [])
        if not isinstance(inputs, list) or not all(isinstance(i, str) for i in inputs):
            ck.fail(f"{key}.inputs", f"a list of model input names, got {shown(inputs)}")
        for input_name in inputs:
            if input_name not in model.input_names:
                ck.fail(f"{key}.inputs", f"{shown(input_name)} is not an input of model {model.name} "
                                         f"(allowed: {', '.join(model.input_names)})")
            if input_name not in measurement.channels:
                ck.fail(f"{key}.inputs", f"{shown(input_name)} is not in {measurement.path}")
        if len(set(inputs)) != len(inputs):
            ck.fail(f"{key}.inputs", "lists an input twice")
        tests.append(TestSpec(name, scenario, measurement, inputs, _windows(ck, t, key, scenario.duration)))
    names = [t.name for t in tests]
    for k, n in enumerate(names):
        if names.index(n) != k:
            ck.fail(f"tests[{k}].name", f"two tests are called {shown(n)}; give one another name")
    params = _parameters(ck, table, base, tests, model)
    for t in tests:
        for input_name in t.inputs:
            t.scenario.inputs[input_name] = t.measurement.input_profile(input_name)
    free, dirs = _free(ck, table.get("free"), params)
    channels = _channels(ck, table.get("channels"), model, tests)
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
            ck.fail(f"tests[{k}].windows" if "windows" in tests_t[k] else f"tests[{k}].measured",
                    f"no sample of the fitted channels ({', '.join(fitted)}) lies in the test's windows "
                    f"{shown([list(w) for w in t.windows])} s")
    cal = Calibration(file, params, tests, free, channels, directions=dirs)
    _fit_options(ck, table.get("fit", {}), cal)
    return cal


def _windows(ck: KeyChecks, t: dict, key: str, duration: float) -> list[tuple[float, float]]:
    """The fitted time windows of a test: [start, end] pairs within 0..duration [s]."""
    if "windows" not in t:
        return [(0.0, duration)]
    windows = t["windows"]
    key = f"{key}.windows"
    if not isinstance(windows, list) or not windows or \
            not all(isinstance(x, list) and len(x) == 2 for x in windows):
        ck.fail(key, f"a non-empty list of [start, end] pairs in s, got {shown(windows)}")
    out = []
    for a, b in windows:
        a, b = ck.number(a, key), ck.number(b, key)
        if b <= a:
            ck.fail(key, f"end must be after start, got [{a:g}, {b:g}]")
        if a < 0 or b > duration * (1 + 1e-12):
            ck.fail(key, f"[{a:g}, {b:g}] must lie within the test, 0 to {duration:g} s (the scenario's "
                         f"duration)")
        out.append((a, b))
    return out


def _parameters(ck: KeyChecks, table: dict, base: Path, tests: list[TestSpec], model: Model) -> ParameterSet:
    given = table.get("params")
    if given is None:
        if tests[0].scenario.params is None:
            ck.fail("params", "required (the parameter set with the start values)")
        return load_parameters(tests[0].scenario.params, model)
    ck.string(given, "params", "the parameter set with the start values: a file or a bundled name")
    return load_parameters(resolve_near(base, given, "params"), model)


def _free(ck: KeyChecks, free_t, params: ParameterSet) -> tuple[list[FreeParameter], list[Direction]]:
    if not isinstance(free_t, dict) or not free_t:
        ck.fail("free", f"at least one [free.\"<key>\"] table is required, got {shown(free_t)}")
    free = []
    for key, spec in free_t.items():
        k = f"free.{key}"
        ck.table(spec, k, FREE_KEYS, "min, max, prior, prior_sd, tie")
        for req in ("min", "max"):
            if req not in spec:
                ck.fail(f"{k}.{req}", "required (bound in SI units)")
        lo, hi = ck.number(spec["min"], f"{k}.min"), ck.number(spec["max"], f"{k}.max")
        if hi <= lo:
            ck.fail(f"{k}.max", f"must be above min ({lo:g}), got {hi:g}")
        tie = spec.get("tie", [])
        if not isinstance(tie, list) or not all(isinstance(x, str) for x in tie):
            ck.fail(f"{k}.tie", f"a list of keys, got {shown(tie)}")
        prior, prior_sd = spec.get("prior"), spec.get("prior_sd")
        if (prior is None) != (prior_sd is None):
            ck.fail(k, "give both prior and prior_sd, or neither")
        if prior is not None:
            prior, prior_sd = ck.number(prior, f"{k}.prior"), ck.number(prior_sd, f"{k}.prior_sd", positive=True)
            if not lo <= prior <= hi:
                ck.fail(f"{k}.prior", f"must lie within the bounds [{lo:g}, {hi:g}], got {prior:g}")
        free.append(FreeParameter(key, tie, lo, hi, prior, prior_sd))
    dirs = directions(params, [[f.key] + f.tie for f in free], where=f"{ck.where}: free")
    for f, d in zip(free, dirs):
        k = f"free.{f.key}"
        if not f.low <= d.value <= f.high:
            ck.fail(k, f"start value {d.value:g} (parameter set) is outside [{f.low:g}, {f.high:g}]")
        if d.positive and f.low <= 0:
            ck.fail(f"{k}.min", f"a positive quantity needs min > 0, got {f.low:g}")
        for bound, value in (("min", f.low), ("max", f.high)):      # the fit may reach either
            checked_values(params, [d], [value], f"{ck.where}: key {quoted(f'{k}.{bound}')}")
    return free, dirs


def _channels(ck: KeyChecks, chans_t, model: Model, tests: list[TestSpec]) -> list[ChannelSpec]:
    if not isinstance(chans_t, dict) or not chans_t:
        ck.fail("channels", f"at least one [channels.\"<name>\"] table is required, got {shown(chans_t)}")
    channels = []
    for name, spec in chans_t.items():
        k = f"channels.{name}"
        if name not in model.output_names and name not in model.state_index:
            ck.fail(k, f"not a channel of model {model.name} (outputs and states, as in trajectory.csv)")
        ck.table(spec, k, CHANNEL_KEYS, "noise or weight, offset")
        if ("noise" in spec) == ("weight" in spec):
            ck.fail(k, "give either noise (standard deviation) or weight")
        if "noise" in spec:
            noise, weighted = ck.number(spec["noise"], f"{k}.noise", positive=True), False
        else:
            noise, weighted = 1.0 / math.sqrt(ck.number(spec["weight"], f"{k}.weight", positive=True)), True
        if not 0 < noise < math.inf:
            ck.fail(f"{k}.weight", f"must give a finite noise level 1/sqrt(weight), got {shown(spec['weight'])}")
        offset = ck.flag(spec.get("offset", False), f"{k}.offset")
        if not any(name in t.measurement.channels for t in tests):
            ck.fail(k, "no test's measured file has this channel")
        channels.append(ChannelSpec(name, noise, weighted, offset))
    return channels


def _fit_options(ck: KeyChecks, fit_t, cal: Calibration) -> None:
    ck.table(fit_t, "fit", FIT_KEYS, "max_iterations, max_relative, tolerance, accept_lack_of_fit, shooting, "
             "segment, keep")
    if "max_iterations" in fit_t:
        v = fit_t["max_iterations"]
        if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= MAX_ITERATIONS:
            ck.fail("fit.max_iterations", f"an integer from 1 to {MAX_ITERATIONS}, got {shown(v)}")
        cal.max_iterations = v
    if "max_relative" in fit_t:
        cal.max_relative = ck.number(fit_t["max_relative"], "fit.max_relative", positive=True)
    if "tolerance" in fit_t:
        cal.tolerance = ck.number(fit_t["tolerance"], "fit.tolerance", positive=True)
    if "accept_lack_of_fit" in fit_t:
        cal.accept_lack_of_fit = ck.flag(fit_t["accept_lack_of_fit"], "fit.accept_lack_of_fit")
    if "shooting" in fit_t:
        if fit_t["shooting"] not in SHOOTING:
            ck.fail("fit.shooting", f"one of {', '.join(SHOOTING)}, got {shown(fit_t['shooting'])}")
        cal.shooting = fit_t["shooting"]
    if "segment" in fit_t:
        cal.segment = ck.number(fit_t["segment"], "fit.segment", positive=True)
        if not 0.05 <= cal.segment <= 60.0:
            ck.fail("fit.segment", f"a segment length from 0.05 to 60 s, got {shown(fit_t['segment'])}")
    if "keep" in fit_t:
        cal.keep = ck.flag(fit_t["keep"], "fit.keep")
