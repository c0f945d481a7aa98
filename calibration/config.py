"""The calibration file (``calib.toml``): parameter set, tests, free
parameters, channels, windows.  Relative file names are relative to the
calibration file.  Everything not named stays as in the parameter set.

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
    # prior = 650.0, prior_sd = 100.0      # optional Gaussian prior
    # tie = ["..."]                        # keys that share this value

    [channels."V1.x"]
    noise = 0.01                           # [channel unit] standard deviation (or weight = 1/noise^2)
    # offset = true                        # estimate a constant sensor offset per test

    [fit]
    max_iterations = 25
    max_relative = 0.5                     # 95 % half-width above which a parameter is not identifiable
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from dualsteer.runtime.errors import InputError, finite_number
from dualsteer.runtime.files import ParameterSet, Scenario, load_parameters, load_scenario, resolve
from dualsteer.runtime.model import Model

from .data import Measurement, load_measurement
from .parameters import Direction, directions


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
    directions: list[Direction] = field(default_factory=list)


TOP = {"params", "description", "tests", "free", "channels", "fit"}
FIT_KEYS = {"max_iterations", "max_relative", "tolerance"}


def _num(where, value, positive=False):
    if not finite_number(value):
        raise ConfigError(f"{where}: must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(f"{where}: must be > 0, got {value!r}")
    return float(value)


def load_calibration(path: str | Path | dict, base: Path | None = None) -> Calibration:
    """A calibration file, or a table with its keys (``base``: folder for relative names)."""
    if isinstance(path, dict):
        table, file = path, None
        base = Path(base) if base else Path.cwd()
        where = "<calibration>"
    else:
        file = Path(path)
        try:
            with file.open("rb") as fh:
                table = tomllib.load(fh)
        except FileNotFoundError:
            raise ConfigError(f"{file}: file not found") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{file}: not valid TOML ({exc})") from None
        base = file.parent
        where = str(file)
    bad = set(table) - TOP
    if bad:
        raise ConfigError(f"{where}: key {sorted(bad)[0]!r}: unknown (allowed: {', '.join(sorted(TOP))})")
    tests_t = table.get("tests")
    if not isinstance(tests_t, list) or not tests_t:
        raise ConfigError(f"{where}: key 'tests': at least one [[tests]] table is required")
    tests, model = [], None
    for k, t in enumerate(tests_t):
        w = f"{where}: key 'tests[{k}]"
        if not isinstance(t, dict):
            raise ConfigError(f"{w}': must be a table")
        bad = set(t) - {"name", "scenario", "measured", "mapping", "inputs", "windows"}
        if bad:
            raise ConfigError(f"{w}.{sorted(bad)[0]}': unknown (allowed: inputs, mapping, measured, name, "
                              "scenario, windows)")
        for req in ("scenario", "measured"):
            if not isinstance(t.get(req), str):
                raise ConfigError(f"{w}.{req}': required (a file name)")
        sc_path = base / t["scenario"]
        scenario = load_scenario(sc_path if sc_path.exists() else t["scenario"])
        m_here = Model.load(scenario.model)
        if model is not None and m_here.name != model.name:
            raise ConfigError(f"{w}.scenario': model {m_here.name}, but the first test uses {model.name}")
        model = m_here
        mapping = base / t["mapping"] if isinstance(t.get("mapping"), str) else None
        measurement = load_measurement(base / t["measured"], model, mapping)
        inputs = t.get("inputs", [])
        if not isinstance(inputs, list) or not all(isinstance(i, str) for i in inputs):
            raise ConfigError(f"{w}.inputs': a list of model input names")
        for name in inputs:
            if name not in model.input_names:
                raise ConfigError(f"{w}.inputs': {name!r} is not an input of model {model.name} "
                                  f"(allowed: {', '.join(model.input_names)})")
            if name not in measurement.channels:
                raise ConfigError(f"{w}.inputs': {name!r} is not in {measurement.path}")
            scenario.inputs[name] = measurement.input_profile(name)
        windows = t.get("windows", [[0.0, scenario.duration]])
        if not isinstance(windows, list) or not all(isinstance(x, list) and len(x) == 2 for x in windows):
            raise ConfigError(f"{w}.windows': a list of [start, end] pairs in s")
        wins = []
        for a, b in windows:
            a, b = _num(f"{w}.windows'", a), _num(f"{w}.windows'", b)
            if b <= a:
                raise ConfigError(f"{w}.windows': end must be after start, got [{a}, {b}]")
            wins.append((a, min(b, scenario.duration)))
        tests.append(TestSpec(str(t.get("name", scenario.name)), scenario, measurement, inputs, wins))
    p = table.get("params") or (str(tests[0].scenario.params) if tests[0].scenario.params else None)
    if p is None:
        raise ConfigError(f"{where}: key 'params': required (the parameter set with the start values)")
    pp = base / p
    params = load_parameters(pp if pp.exists() else resolve(p, "params"), model)

    free_t = table.get("free")
    if not isinstance(free_t, dict) or not free_t:
        raise ConfigError(f"{where}: key 'free': at least one [free.\"<key>\"] table is required")
    free = []
    for key, spec in free_t.items():
        w = f"{where}: key 'free.{key}"
        if not isinstance(spec, dict):
            raise ConfigError(f"{w}': must be a table (min, max, prior, prior_sd, tie)")
        bad = set(spec) - {"min", "max", "prior", "prior_sd", "tie"}
        if bad:
            raise ConfigError(f"{w}.{sorted(bad)[0]}': unknown (allowed: max, min, prior, prior_sd, tie)")
        for req in ("min", "max"):
            if req not in spec:
                raise ConfigError(f"{w}.{req}': required (bound in SI units)")
        lo, hi = _num(f"{w}.min'", spec["min"]), _num(f"{w}.max'", spec["max"])
        if hi <= lo:
            raise ConfigError(f"{w}.max': must be above min ({lo}), got {hi}")
        tie = spec.get("tie", [])
        if not isinstance(tie, list) or not all(isinstance(x, str) for x in tie):
            raise ConfigError(f"{w}.tie': a list of keys")
        prior = spec.get("prior")
        prior_sd = spec.get("prior_sd")
        if (prior is None) != (prior_sd is None):
            raise ConfigError(f"{w}': give both prior and prior_sd, or neither")
        if prior is not None:
            prior, prior_sd = _num(f"{w}.prior'", prior), _num(f"{w}.prior_sd'", prior_sd, positive=True)
        free.append(FreeParameter(key, tie, lo, hi, prior, prior_sd))
    dirs = directions(params, [[f.key] + f.tie for f in free], where=f"{where}: free")
    for f, d in zip(free, dirs):
        if not f.low <= d.value <= f.high:
            raise ConfigError(f"{where}: key 'free.{f.key}': start value {d.value:g} (parameter set) is outside "
                              f"[{f.low:g}, {f.high:g}]")
        if d.positive and f.low <= 0:
            raise ConfigError(f"{where}: key 'free.{f.key}.min': a positive quantity needs min > 0, got {f.low:g}")

    chans_t = table.get("channels")
    if not isinstance(chans_t, dict) or not chans_t:
        raise ConfigError(f"{where}: key 'channels': at least one [channels.\"<name>\"] table is required")
    channels = []
    for name, spec in chans_t.items():
        w = f"{where}: key 'channels.{name}"
        if name not in model.output_names and name not in model.state_index:
            raise ConfigError(f"{w}': not a channel of model {model.name}")
        if not isinstance(spec, dict):
            raise ConfigError(f"{w}': must be a table (noise or weight, offset)")
        bad = set(spec) - {"noise", "weight", "offset"}
        if bad:
            raise ConfigError(f"{w}.{sorted(bad)[0]}': unknown (allowed: noise, offset, weight)")
        if ("noise" in spec) == ("weight" in spec):
            raise ConfigError(f"{w}': give either noise (standard deviation) or weight")
        if "noise" in spec:
            noise, weighted = _num(f"{w}.noise'", spec["noise"], positive=True), False
        else:
            noise, weighted = 1.0 / math.sqrt(_num(f"{w}.weight'", spec["weight"], positive=True)), True
        offset = spec.get("offset", False)
        if not isinstance(offset, bool):
            raise ConfigError(f"{w}.offset': true or false")
        if not any(name in t.measurement.channels for t in tests):
            raise ConfigError(f"{w}': no test's measured file has this channel")
        channels.append(ChannelSpec(name, noise, weighted, offset))

    fit_t = table.get("fit", {})
    bad = set(fit_t) - FIT_KEYS
    if bad:
        raise ConfigError(f"{where}: key 'fit.{sorted(bad)[0]}': unknown (allowed: {', '.join(sorted(FIT_KEYS))})")
    cal = Calibration(file, params, tests, free, channels, directions=dirs)
    if "max_iterations" in fit_t:
        v = fit_t["max_iterations"]
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ConfigError(f"{where}: key 'fit.max_iterations': a positive integer, got {v!r}")
        cal.max_iterations = v
    if "max_relative" in fit_t:
        cal.max_relative = _num(f"{where}: key 'fit.max_relative'", fit_t["max_relative"], positive=True)
    if "tolerance" in fit_t:
        cal.tolerance = _num(f"{where}: key 'fit.tolerance'", fit_t["tolerance"], positive=True)
    return cal
