"""Synthetic measurements from a run: a sensor set (TOML) -> a
:class:`~dualsteer.calibration.data.Measurement` with realistic noise, bias
and sampling rate per sensor, written as CSV and ASAM MDF4.

A sensor set::

    seed = 1                       # random seed of the whole set (per-sensor `seed` overrides)
    [sensors.gnss]                 # any name
    channels = ["V1.x", "V1.y"]    # trajectory.csv names (or model inputs)
    noise = 0.01                   # [channel unit] standard deviation, white Gaussian
    bias = 0.0                     # [channel unit] constant offset added to every sample
    rate = 10.0                    # [Hz] sampling rate (samples at k / rate)

Samples are taken from the run by linear interpolation; with sampling times
among the run's output times (an output rate that is a multiple of every
sensor rate) they are the simulated values themselves.
"""
from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import RUN_MARKER, output_folder
from dualsteer.runtime.model import Model

from .data import Measurement, Series, channel_names, write_mdf


class SensorError(InputError):
    """A bad sensor set (one line: file, key, what is allowed)."""


@dataclass(frozen=True)
class Sensor:
    name: str
    channels: tuple[str, ...]
    noise: float
    bias: float
    rate: float
    seed: int | None

    def times(self, start: float, end: float) -> np.ndarray:
        k0, k1 = math.ceil(start * self.rate - 1e-9), math.floor(end * self.rate + 1e-9)
        return np.arange(k0, k1 + 1) / self.rate


@dataclass
class SensorSet:
    path: Path | None
    sensors: list[Sensor]
    seed: int

    def noise_of(self, channel: str) -> float | None:
        for s in self.sensors:
            if channel in s.channels:
                return s.noise
        return None


def bundled_sensors(model: Model) -> Path:
    """The model's default sensor set (its vehicle section): a file in the model's
    folder, or one of calibration/."""
    name = model.vehicle.sensors
    if not name:
        raise SensorError(f"model {model.name} names no default sensor set (regenerate it: `dualsteer derive`)")
    return model.own_file(name) or Path(str(resources.files("dualsteer.calibration").joinpath(name)))


def load_sensors(path: str | Path | None, model: Model) -> SensorSet:
    """A sensor set file, or (``None``) the bundled logger of the model's family."""
    path = bundled_sensors(model) if path is None else Path(path)
    try:
        with path.open("rb") as fh:
            table = tomllib.load(fh)
    except FileNotFoundError:
        raise SensorError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise SensorError(f"{path}: not valid TOML ({exc})") from None
    bad = set(table) - {"seed", "sensors", "description"}
    if bad:
        raise SensorError(f"{path}: key {sorted(bad)[0]!r}: unknown (allowed: description, seed, sensors)")
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SensorError(f"{path}: key 'seed': must be a non-negative integer, got {seed!r}")
    specs = table.get("sensors")
    if not isinstance(specs, dict) or not specs:
        raise SensorError(f"{path}: key 'sensors': a table of [sensors.<name>] entries is required")
    allowed = channel_names(model)
    sensors = []
    for name, spec in specs.items():
        where = f"{path}: key 'sensors.{name}"
        if not isinstance(spec, dict):
            raise SensorError(f"{where}': must be a table (channels, noise, bias, rate, seed)")
        bad = set(spec) - {"channels", "noise", "bias", "rate", "seed"}
        if bad:
            raise SensorError(f"{where}.{sorted(bad)[0]}': unknown (allowed: bias, channels, noise, rate, seed)")
        chans = spec.get("channels")
        if not isinstance(chans, list) or not chans or not all(isinstance(c, str) for c in chans):
            raise SensorError(f"{where}.channels': a list of channel names is required")
        for c in chans:
            if c not in allowed:
                raise SensorError(f"{where}.channels': {c!r} is not a channel or input of model {model.name}")
        vals = {}
        for key, default, positive in (("noise", None, False), ("bias", 0.0, False), ("rate", None, True)):
            v = spec.get(key, default)
            if v is None:
                raise SensorError(f"{where}.{key}': required")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or (positive and v <= 0) or (key == "noise" and v < 0):
                what = "> 0" if positive else (">= 0" if key == "noise" else "a finite number")
                raise SensorError(f"{where}.{key}': must be {what}, got {v!r}")
            vals[key] = float(v)
        s_seed = spec.get("seed")
        if s_seed is not None and (isinstance(s_seed, bool) or not isinstance(s_seed, int) or s_seed < 0):
            raise SensorError(f"{where}.seed': must be a non-negative integer, got {s_seed!r}")
        sensors.append(Sensor(name, tuple(chans), vals["noise"], vals["bias"], vals["rate"], s_seed))
    return SensorSet(path, sensors, seed)


def measure(run, sensors: SensorSet, inputs=None) -> Measurement:
    """Synthetic measurements of ``run`` (a Result or a RunData) by ``sensors``;
    ``inputs``: a scenario whose profiles give the values of input channels."""
    t = np.asarray(run.channel("t"), dtype=float)
    m = Measurement(None)
    units = {name: run.unit(name) for name in run.channels}
    for k, s in enumerate(sensors.sensors):
        rng = np.random.default_rng([sensors.seed if s.seed is None else s.seed, k])
        times = s.times(float(t[0]), float(t[-1]))
        for c in s.channels:
            if run.has(c):
                clean = np.interp(times, t, np.asarray(run.channel(c), dtype=float))
                unit = units.get(c, "")
            elif inputs is not None and c in inputs.inputs:
                clean = np.array([inputs.inputs[c].value(tt) for tt in times])
                unit = ""
            else:
                raise SensorError(f"{sensors.path}: sensor {s.name!r}: channel {c!r} is not in the run "
                                  "(an input needs the run's scenario)")
            m.channels[c] = Series(times, clean + s.bias + s.noise * rng.standard_normal(len(times)), unit)
    return m


def write_measurement(m: Measurement, sensors: SensorSet, out_dir: str | Path, source: str = "",
                      force: bool = False) -> Path:
    """measured.csv, measured.mf4 + mapping.toml (for reading the MDF back) and
    sensors.json (what was applied) into ``out_dir``, all or nothing, by the rules
    of run folders (:func:`runtime.files.run.output_folder`)."""
    out = Path(out_dir)
    with output_folder(out, force) as (tmp, marker):
        m.write_csv(tmp / "measured.csv")
        write_mdf(m, tmp / "measured.mf4", tmp / "mapping.toml")
        info = {"source": source, "seed": sensors.seed,
                "sensors": [{"name": s.name, "channels": list(s.channels), "noise": s.noise, "bias": s.bias,
                             "rate": s.rate, "seed": s.seed} for s in sensors.sensors],
                RUN_MARKER: marker}
        (tmp / "sensors.json").write_text(json.dumps(info, indent=2) + "\n")
    return out
