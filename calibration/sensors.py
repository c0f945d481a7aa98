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
    point = [0.2, 0.0, 2.1]        # [m] optional: the channels <body>.x/.y/.z of a point fixed on the
                                   # body (a GNSS antenna), by its design-configuration world coordinates

A channel is measured by one sensor; a sensor gives at most :data:`MAX_SAMPLES`
samples of a run (rate x duration, checked before anything is allocated).

Samples are taken from the run by linear interpolation; with sampling times
among the run's output times (an output rate that is a multiple of every
sensor rate) they are the simulated values themselves.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated

import msgspec
import numpy as np
from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import (
    RUN_MARKER,
    Fault,
    Finite,
    Table,
    integer,
    number,
    output_folder,
    read_toml,
    validate,
)
from dualsteer.runtime.model import Model
from dualsteer.runtime.viewing import body_point

from .data import Measurement, Series, as_model, channel_names, channel_unit, write_mdf


class SensorError(InputError):
    """A bad sensor set (one line: file, key, what is allowed)."""


# samples of one sensor over one run: rate x duration, checked before anything is
# allocated (10 million samples are 80 MB per channel)
MAX_SAMPLES = 10_000_000


@dataclass(frozen=True)
class Sensor:
    name: str
    channels: tuple[str, ...]
    noise: float
    bias: float
    rate: float
    seed: int | None
    point: tuple[float, float, float] | None = None     # [m] position channels at this point of their body

    def count(self, start: float, end: float) -> float:
        """How many samples :meth:`times` gives from ``start`` to ``end`` (a float:
        also for a rate that would give more than any array can hold)."""
        span = (end - start) * self.rate
        if not math.isfinite(span) or span > 1e15:          # far beyond any limit: not counted exactly
            return math.inf
        return max(math.floor(end * self.rate + 1e-9) - math.ceil(start * self.rate - 1e-9) + 1, 0)

    def times(self, start: float, end: float) -> np.ndarray:
        k0, k1 = math.ceil(start * self.rate - 1e-9), math.floor(end * self.rate + 1e-9)
        return np.arange(k0, k1 + 1) / self.rate


@dataclass
class SensorSet:
    path: Path | None
    sensors: list[Sensor]
    seed: int

    def check_samples(self, start: float, end: float, what: str) -> None:
        """Refuse a sensor whose rate gives more than :data:`MAX_SAMPLES` samples, or
        none, from ``start`` to ``end`` [s] (``what``: the run or scenario, for the message)."""
        for s in self.sensors:
            n = s.count(start, end)
            if n > MAX_SAMPLES:
                raise SensorError(f"{self.path}: key {quoted('sensors.' + s.name + '.rate')}: {s.rate:g} Hz over "
                                  f"{end - start:g} s of {what} is {n:.3g} samples (allowed: at most "
                                  f"{MAX_SAMPLES:,} per sensor); lower the rate")
            if n < 1:
                raise SensorError(f"{self.path}: key {quoted('sensors.' + s.name + '.rate')}: {s.rate:g} Hz "
                                  f"gives no sample within the {end - start:g} s of {what}")


def bundled_sensors(model: Model) -> Path:
    """The model's default sensor set (its vehicle section): a file in the model's
    folder, or one of calibration/."""
    name = model.vehicle.sensors
    if not name:
        raise SensorError(f"model {model.name} names no default sensor set (regenerate it: `dualsteer derive`)")
    return model.own_file(name) or Path(str(resources.files("dualsteer.calibration").joinpath(name)))


_SEED = "must be a non-negative integer"


class SensorTable(Table):
    """``[sensors.<name>]``: one sensor."""
    what = "must be a table (channels, noise, bias, rate, seed, point)"
    channels: Annotated[list[str], msgspec.Meta(
        min_length=1, description="the channels it measures (trajectory.csv names, or model inputs)",
        extra={"allowed": "a list of channel names is required"})]
    noise: Annotated[float, number(ge=0, doc="standard deviation, white Gaussian [channel unit]")]
    rate: Annotated[float, number(gt=0, unit="Hz", doc="sampling rate (samples at k / rate)")]
    bias: Annotated[float, number(doc="constant offset added to every sample [channel unit]")] = 0.0
    seed: Annotated[int, integer(ge=0, allowed=_SEED, doc="random seed of this sensor")] \
        | msgspec.UnsetType = msgspec.UNSET
    point: Annotated[tuple[Finite, Finite, Finite], msgspec.Meta(
        description="its channels <body>.x/y/z are the position of this point fixed on the body (a GNSS "
                    "antenna), not of its mass centre: design-configuration world coordinates, as calib.toml's "
                    "[channels] point (calibration/antenna.py)",
        extra={"allowed": "[x, y, z] in m", "unit": "m"})] | msgspec.UnsetType = msgspec.UNSET


class SensorSetTable(Table):
    """A sensor set (TOML)."""
    sensors: Annotated[dict[str, SensorTable], msgspec.Meta(
        min_length=1, description="the sensors, by any name",
        extra={"allowed": "a table of [sensors.<name>] entries is required"})]
    seed: Annotated[int, integer(ge=0, allowed=_SEED, doc="random seed of the whole set")] = 0
    description: str = ""

    def check(self, model: Model):
        allowed, measured_by = channel_names(model), {}
        for name, sensor in self.sensors.items():
            key = f"sensors.{name}.channels"
            for c in sensor.channels:
                if c not in allowed:
                    raise Fault(key, f"{shown(c)} is not a channel or input of model {model.name}")
                if c in measured_by:
                    other = "twice" if measured_by[c] == name else f"also by sensor {shown(measured_by[c])}"
                    raise Fault(key, f"{shown(c)} is measured {other}: one sensor per channel")
                measured_by[c] = name
            if sensor.point is not msgspec.UNSET:
                _check_point(model, f"sensors.{name}", sensor.channels)


def _check_point(model: Model, key: str, channels) -> None:
    """A point is for position channels <body>.x/.y/.z of a body with a pose (yaw, pitch, roll)."""
    outputs = set(model.output_names)
    for c in channels:
        body, _, axis = c.rpartition(".")
        if axis not in ("x", "y", "z") or any(f"{body}.{a}" not in outputs for a in POSE):
            bodies = sorted({n.rsplit(".", 1)[0] for n in outputs if n.endswith(".yaw")})
            raise Fault(f"{key}.point", f"a point is for a body's position channels <body>.x, .y or .z "
                                        f"(bodies: {', '.join(bodies)}), not {shown(c)}")


POSE = ("x", "y", "z", "yaw", "pitch", "roll")


def load_sensors(path: str | Path | None, model: Model) -> SensorSet:
    """A sensor set file, or (``None``) the bundled logger of the model's family.
    A channel is measured by one sensor at most."""
    if path is not None and not isinstance(path, (str, Path)):
        raise SensorError(f"sensors: a sensor-set file (TOML), got {shown(path)}")
    model = as_model(model, "load_sensors")
    path = bundled_sensors(model) if path is None else Path(path)
    table = validate(read_toml(path, SensorError), SensorSetTable, str(path), SensorError, model)
    sensors = [Sensor(name, tuple(s.channels), s.noise, s.bias, s.rate, None if s.seed is msgspec.UNSET else s.seed,
                      None if s.point is msgspec.UNSET else tuple(float(x) for x in s.point))
               for name, s in table.sensors.items()]
    return SensorSet(path, sensors, table.seed)


def measure(run, sensors: SensorSet, inputs=None) -> Measurement:
    """Synthetic measurements of ``run`` (a Result or a RunData) by ``sensors``;
    ``inputs``: a scenario whose profiles give the values of input channels."""
    if not isinstance(sensors, SensorSet):
        raise SensorError(f"measure: sensors must be a sensor set (load_sensors), got {shown(sensors)}")
    if not all(hasattr(run, a) for a in ("channel", "has", "unit", "channels")):
        raise SensorError(f"measure: run must be a run (ds.simulate) or a run folder (ds.load_run), "
                          f"got {shown(run)}")
    t = np.asarray(run.channel("t"), dtype=float)
    sensors.check_samples(float(t[0]), float(t[-1]), f"the run {getattr(run, 'path', '') or ''}".strip())
    m = Measurement(None)
    units = {name: run.unit(name) for name in run.channels}
    model = _model_of(run)
    for k, s in enumerate(sensors.sensors):
        rng = np.random.default_rng([sensors.seed if s.seed is None else s.seed, k])
        times = s.times(float(t[0]), float(t[-1]))
        for c in s.channels:
            if s.point is not None:
                clean = np.interp(times, t, _point_channel(run, c, s.point))
                unit = units.get(c, "m")
            elif run.has(c):
                clean = np.interp(times, t, np.asarray(run.channel(c), dtype=float))
                unit = units.get(c, "")
            elif inputs is not None and c in getattr(inputs, "inputs", {}):
                clean = np.array([inputs.inputs[c].value(tt) for tt in times])
                unit = channel_unit(model, c) if model is not None else ""
            else:
                raise SensorError(f"{sensors.path}: sensor {shown(s.name)}: channel {shown(c)} is not in the run "
                                  "(an input needs the run's scenario)")
            with np.errstate(over="ignore", invalid="ignore"):
                values = clean + s.bias + s.noise * rng.standard_normal(len(times))
            if not np.all(np.isfinite(values)):
                raise SensorError(f"{sensors.path}: key {quoted('sensors.' + s.name + '.noise')}: noise "
                                  f"{s.noise:g} and bias {s.bias:g} on channel {shown(c)} give values beyond "
                                  f"the range of numbers (about 1e308)")
            m.channels[c] = Series(times, values, unit)
    return m


def _point_channel(run, channel: str, point) -> np.ndarray:
    """The position channel ``<body>.x/.y/.z`` of ``point`` [m] (design-configuration world
    coordinates) fixed on the body, over the run (runtime/viewing/pose.py: body_point)."""
    body, _, axis = channel.rpartition(".")
    missing = [f"{body}.{a}" for a in POSE if not run.has(f"{body}.{a}")]
    if missing:
        raise SensorError(f"measure: a point on body {shown(body)} needs its pose channels, and the run has no "
                          f"{', '.join(missing)}")
    return body_point(run, body, point)[:, "xyz".index(axis)]


def _model_of(run) -> Model | None:
    """The model of a Result (``.model``) or a RunData (``.model_name``)."""
    model = getattr(run, "model", None)
    if isinstance(model, Model):
        return model
    name = getattr(run, "model_name", None)
    return Model.load(name) if name in Model.available() else None


def write_measurement(m: Measurement, sensors: SensorSet, out_dir: str | Path, source: str = "",
                      force: bool = False) -> Path:
    """measured.csv, measured.mf4 + mapping.toml (for reading the MDF back) and
    sensors.json (what was applied) into ``out_dir``, all or nothing, by the rules
    of output folders (:func:`runtime.files.run.output_folder`; ``source``: the
    run folder measured, an input that the folder must not hold)."""
    out = Path(out_dir)
    inputs = [p for p in (Path(source) if source else None, sensors.path) if p is not None]
    with output_folder(out, force, kind="measure", inputs=inputs) as (tmp, marker):
        m.write_csv(tmp / "measured.csv")
        write_mdf(m, tmp / "measured.mf4", tmp / "mapping.toml")
        info = {"source": source, "seed": sensors.seed,
                "sensors": [{"name": s.name, "channels": list(s.channels), "noise": s.noise, "bias": s.bias,
                             "rate": s.rate, "seed": s.seed, "point": None if s.point is None else list(s.point)}
                            for s in sensors.sensors],
                RUN_MARKER: marker}
        (tmp / "sensors.json").write_text(json.dumps(info, indent=2) + "\n")
    return out
