"""Measured data in: CSV and ASAM MDF4 files -> :class:`Measurement`.

CSV: a header row with ``t`` [s] first, then channel names as in a run's
trajectory.csv (outputs and states of the model, SI units); one row per time,
times strictly increasing, sampling irregular if need be; an empty cell means
the channel was not sampled at that time.

MDF4 (the format of vehicle data loggers), read with asammdf, with a mapping
table (TOML) from logged channel names to dualsteer channels::

    [channels.GNSS_east]          # name in the MDF file
    channel = "V1.x"              # dualsteer channel (trajectory.csv name) or model input
    unit = "m"                    # unit of the logged values (checked against the file
                                  #   and against the channel's unit: m, mm, km ... for V1.x)
    scale = 1.0                   # dualsteer value = scale * logged + offset
    offset = 0.0                  #   (default: from the unit, e.g. deg -> rad, bar -> Pa: UNITS)

Each dualsteer channel has one source (one column, one mapping entry), a
mapping's scale is not 0, and the calibration checks that the samples lie
within each test (:meth:`Measurement.check_span`: none before 0 or after the
end, a time column in milliseconds recognised).  Every rejection is one line
naming the file, the line (CSV) or MDF channel, and the column or key.
"""
from __future__ import annotations

import csv
import gc
import logging
import math
import sys
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import msgspec
import numpy as np
from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import Fault, Profile, Table, number, path_kind, read_text, read_toml, validate
from dualsteer.runtime.model import Model


class DataError(InputError):
    """A bad measured-data file or mapping (one line: file, line or MDF channel, column)."""


# a logged unit -> (scale to the SI unit, that SI unit as the model's manifest writes it);
# dualsteer value = scale * logged value (+ offset, 0 for all of these)
UNITS = {
    "m": (1.0, "m"), "mm": (1e-3, "m"), "cm": (1e-2, "m"), "km": (1e3, "m"),
    "rad": (1.0, "rad"), "deg": (math.pi / 180, "rad"), "°": (math.pi / 180, "rad"),
    "rad/s": (1.0, "rad/s"), "deg/s": (math.pi / 180, "rad/s"), "°/s": (math.pi / 180, "rad/s"),
    "rpm": (math.pi / 30, "rad/s"),
    "rad/s^2": (1.0, "rad/s^2"), "deg/s^2": (math.pi / 180, "rad/s^2"),
    "m/s": (1.0, "m/s"), "km/h": (1 / 3.6, "m/s"),
    "m/s^2": (1.0, "m/s^2"), "m/s2": (1.0, "m/s^2"), "m/s²": (1.0, "m/s^2"), "g": (9.80665, "m/s^2"),
    "Pa": (1.0, "Pa"), "kPa": (1e3, "Pa"), "MPa": (1e6, "Pa"), "bar": (1e5, "Pa"), "mbar": (1e2, "Pa"),
    "psi": (6894.757293168, "Pa"),
    "N": (1.0, "N"), "kN": (1e3, "N"),
    "N m": (1.0, "N m"), "Nm": (1.0, "N m"), "N*m": (1.0, "N m"), "kN m": (1e3, "N m"),
    "m^3/s": (1.0, "m^3/s"), "l/min": (1e-3 / 60, "m^3/s"), "L/min": (1e-3 / 60, "m^3/s"),
    "m^3": (1.0, "m^3"), "l": (1e-3, "m^3"), "L": (1e-3, "m^3"),
    "W": (1.0, "W"), "kW": (1e3, "W"), "J": (1.0, "J"), "kJ": (1e3, "J"),
    "1": (1.0, "1"), "": (1.0, "1"), "%": (0.01, "1"), "s": (1.0, "s"),
}
# what a quantity is, for messages: SI unit -> name
QUANTITIES = {"m": "length", "rad": "angle", "rad/s": "angular rate", "rad/s^2": "angular acceleration",
              "m/s": "speed", "m/s^2": "acceleration", "Pa": "pressure", "N": "force", "N m": "torque",
              "m^3/s": "flow", "m^3": "volume", "W": "power", "J": "energy", "1": "dimensionless",
              "s": "time"}
# a measured time column whose last sample exceeds this many test durations, while its
# thousandth fits the test, is taken for milliseconds
MILLISECONDS = 100.0
TIME_TOLERANCE = 1e-9          # [s] samples this close to 0 or to the end count as inside


@dataclass
class Series:
    t: np.ndarray
    values: np.ndarray
    unit: str = ""


@dataclass
class Measurement:
    """Measured channels, each sampled at its own times."""

    path: Path | None
    channels: dict[str, Series] = field(default_factory=dict)
    mapping: Path | None = None

    def names(self) -> list[str]:
        return list(self.channels)

    def __getitem__(self, name: str) -> Series:
        return self.channels[name]

    @property
    def start(self) -> float:
        return min(float(s.t[0]) for s in self.channels.values())

    @property
    def end(self) -> float:
        return max(float(s.t[-1]) for s in self.channels.values())

    def files(self) -> list[Path]:
        """The files it was read from (the measured file and its mapping)."""
        return [p for p in (self.path, self.mapping) if p is not None]

    def input_profile(self, name: str) -> Profile:
        """A measured input (wheel torque, valve command) as a table profile
        (linear between samples, held outside)."""
        s = self.channels[name]
        if len(s.t) < 2:
            raise DataError(f"{self.path}: column {quoted(name)}: a measured input needs at least two samples")
        return Profile.table(s.t, s.values, self.path)

    def check_span(self, channels, duration: float, test: str) -> None:
        """Every sample of ``channels`` (those of them in the file) lies in the test's
        0..``duration`` [s] (``test`` names it); a time column in milliseconds is
        recognised.  Raises :class:`DataError` (one line), never drops samples."""
        used = [c for c in channels if c in self.channels]
        if not used:
            return
        last = max(float(self.channels[c].t[-1]) for c in used)
        if last > MILLISECONDS * duration and last / 1000.0 <= duration * (1 + 1e-6) + TIME_TOLERANCE:
            raise DataError(f"{self.path}: column 't': runs to {last:g} for {test} of {duration:g} s: "
                            f"it looks like milliseconds; t must be in seconds")
        for c in used:
            t = self.channels[c].t
            early = int(np.count_nonzero(t < -TIME_TOLERANCE))
            if early:
                raise DataError(f"{self.path}: column {quoted(c)}: {early} of {len(t)} samples before "
                                f"t = 0 (first at {t[0]:g} s); {test} starts at 0 s: shift the times")
            late = int(np.count_nonzero(t > duration + TIME_TOLERANCE))
            if late:
                raise DataError(f"{self.path}: column {quoted(c)}: {late} of {len(t)} samples after the "
                                f"end of {test} at {duration:g} s (last at {t[-1]:g} s); trim the "
                                f"file or lengthen the scenario's duration")

    def write_csv(self, path: str | Path) -> Path:
        """One CSV with ``t`` and every channel; empty cells where a channel was not sampled."""
        path = Path(path)
        times = np.unique(np.concatenate([s.t for s in self.channels.values()]))
        names = self.names()
        index = {n: dict(zip(np.round(s.t, 9), s.values)) for n, s in self.channels.items()}
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t"] + names)
            for t in times:
                key = round(float(t), 9)
                w.writerow([f"{t:.6f}"] + [f"{index[n][key]:.10g}" if key in index[n] else "" for n in names])
        return path


def channel_names(model: Model) -> set[str]:
    """Names a measured file may use: trajectory.csv channels and model inputs."""
    return set(model.output_names) | set(model.state_names) | set(model.input_names)


def channel_unit(model: Model, name: str) -> str:
    """The SI unit of a channel or input of ``model`` (as its manifest writes it)."""
    units = {**{i["name"]: i.get("unit", "1") for i in model.manifest["inputs"]},
             **model.state_units, **model.output_units}
    return units.get(name, "")


def _unknown(model: Model, where: str, name: str) -> DataError:
    return DataError(f"{where}: {_not_a_channel(model, name)}")


def _not_a_channel(model: Model, name: str) -> str:
    close = sorted(n for n in channel_names(model) if n.lower() == name.lower()
                   or n.split(".")[-1] == name.split(".")[-1])[:3]
    hint = f" (did you mean {', '.join(close)}?)" if close else " (use the column names of trajectory.csv)"
    return f"column {quoted(name)}: not a channel or input of model {model.name}{hint}"


def load_csv(path: str | Path, model: Model) -> Measurement:
    path = Path(path)
    text = read_text(path, DataError, "measured file")
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as exc:
        raise DataError(f"{path}: not a readable CSV file ({exc})") from None
    numbered = [(k, r) for k, r in enumerate(rows, start=1) if any(c.strip() for c in r)]
    if not numbered:
        raise DataError(f"{path}: line 1: empty file (expected a header row: t, then channel names)")
    header_line, first = numbered[0]
    header = [c.strip() for c in first]
    if header[0].startswith("\ufeff"):
        header[0] = header[0][1:]
    if not header or header[0] != "t":
        raise DataError(f"{path}: line {header_line}: column 1 must be 't' [s], got "
                        f"{shown(header[0] if header else '')}")
    if len(numbered) < 2:
        raise DataError(f"{path}: line {header_line + 1}: no data rows after the header")
    names = header[1:]
    allowed = channel_names(model)
    for name in names:
        if name not in allowed:
            raise _unknown(model, f"{path}: line {header_line}", name)
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise DataError(f"{path}: line {header_line}: column {quoted(dup)}: appears twice")
    cols = {n: ([], []) for n in names}
    last = -math.inf
    for line, row in numbered[1:]:
        if len(row) > len(header):
            raise DataError(f"{path}: line {line}: {len(row)} cells for {len(header)} columns")
        cells = [c.strip() for c in row] + [""] * (len(header) - len(row))
        try:
            t = float(cells[0])
        except ValueError:
            raise DataError(f"{path}: line {line}: column 't': not a number: {shown(cells[0])}") from None
        if not math.isfinite(t):
            raise DataError(f"{path}: line {line}: column 't': must be finite, got {shown(cells[0])}")
        if t <= last:
            raise DataError(f"{path}: line {line}: column 't': times must increase strictly "
                            f"({t:g} after {last:g})")
        last = t
        for name, cell in zip(names, cells[1:]):
            if cell == "":
                continue
            try:
                v = float(cell)
            except ValueError:
                raise DataError(f"{path}: line {line}: column {quoted(name)}: not a number: "
                                f"{shown(cell)}") from None
            if not math.isfinite(v):
                raise DataError(f"{path}: line {line}: column {quoted(name)}: must be finite (leave the "
                                f"cell empty where not sampled), got {shown(cell)}")
            cols[name][0].append(t)
            cols[name][1].append(v)
    m = Measurement(path)
    for name in names:
        ts, vs = cols[name]
        if not ts:
            raise DataError(f"{path}: column {quoted(name)}: no samples")
        m.channels[name] = Series(np.array(ts), np.array(vs), channel_unit(model, name))
    return m


@dataclass
class MappingEntry:
    logged: str
    channel: str
    unit: str | None
    scale: float | None          # None: from the unit (the mapping's, else the MDF file's)
    offset: float


def _unit_mismatch(where: str, unit: str, channel: str, channel_si: str) -> DataError:
    return DataError(f"{where}: {_wrong_unit(unit, channel, channel_si)}")


def _wrong_unit(unit: str, channel: str, channel_si: str) -> str:
    si = UNITS[unit][1]
    return (f"unit {shown(unit)} is a unit of {QUANTITIES.get(si, si)} [{si}], but "
            f"channel {quoted(channel)} is a {QUANTITIES.get(channel_si, channel_si)} "
            f"[{channel_si}] (allowed units: "
            f"{', '.join(u for u, (_, s) in UNITS.items() if s == channel_si and u) or channel_si})")


class MappingEntryTable(Table):
    """``[channels."<logged name>"]`` of a mapping: the dualsteer channel a logged
    channel is, and how its values convert (dualsteer value = scale * logged + offset)."""
    what = "must be a table with 'channel' (and unit, scale, offset)"
    channel: Annotated[str, msgspec.Meta(description="the dualsteer channel (trajectory.csv names, inputs)",
                                         extra={"allowed": "required, the dualsteer channel name"})]
    unit: Annotated[str, msgspec.Meta(description="the logged unit (default: the MDF file's)")] \
        | msgspec.UnsetType = msgspec.UNSET
    scale: Annotated[float, number(doc="factor to the channel's SI unit (default: from the unit)")] \
        | msgspec.UnsetType = msgspec.UNSET
    offset: Annotated[float, number(doc="added after the scale [SI unit of the channel]")] = 0.0

    def check(self, model: Model):
        if self.unit is not msgspec.UNSET and self.unit not in UNITS and self.scale is msgspec.UNSET:
            raise Fault("unit", f"unknown unit {shown(self.unit)} (known: {', '.join(k for k in UNITS if k)}; "
                                f"another unit needs an explicit scale)")
        if self.scale is not msgspec.UNSET and self.scale == 0:
            raise Fault("scale", "must not be 0 (dualsteer value = scale * logged + offset)")


class MappingTable(Table):
    """A mapping (TOML) from logged MDF channel names to dualsteer channels."""
    channels: Annotated[dict[str, MappingEntryTable], msgspec.Meta(
        min_length=1, description="one entry per logged channel",
        extra={"allowed": "a table of [channels.<logged name>] entries is required"})]
    description: str = ""

    def check(self, model: Model):
        allowed, source = channel_names(model), {}
        for logged, entry in self.channels.items():
            key = f"channels.{logged}"
            if entry.channel not in allowed:
                raise Fault(f"{key}.channel", _not_a_channel(model, entry.channel))
            if entry.channel in source:
                raise Fault(f"{key}.channel", f"channel {quoted(entry.channel)} is also the target of "
                                              f"{quoted('channels.' + source[entry.channel])}: one logged "
                                              f"channel per dualsteer channel")
            source[entry.channel] = logged
            if entry.unit in UNITS and UNITS[entry.unit][1] != channel_unit(model, entry.channel):
                raise Fault(f"{key}.unit", _wrong_unit(entry.unit, entry.channel, channel_unit(model, entry.channel)))


def load_mapping(path: str | Path, model: Model) -> list[MappingEntry]:
    """A mapping table (TOML) from logged MDF channel names to dualsteer channels:
    each entry's unit checked against its channel's unit, one logged channel per
    dualsteer channel, a non-zero finite scale."""
    path = Path(path)
    table = validate(read_toml(path, DataError), MappingTable, str(path), DataError, model)
    return [MappingEntry(logged, e.channel, None if e.unit is msgspec.UNSET else e.unit,
                         None if e.scale is msgspec.UNSET else e.scale, e.offset)
            for logged, e in table.channels.items()]


@contextmanager
def _asammdf_quiet():
    """asammdf logs what it finds wrong in a file (``asammdf - ERROR - Expected "##FH"
    block ...``) besides raising: the one-line DataError says it."""
    logger = logging.getLogger("asammdf")
    level, logger.level = logger.level, logging.CRITICAL + 1
    try:
        yield
    finally:
        logger.setLevel(level)


def _open_mdf(path: Path):
    """asammdf's MDF of ``path``, or DataError (one line).  A file that asammdf gives
    up on leaves a half-made object whose ``__del__`` fails as well; that happens
    here, quietly, not as an "Exception ignored" traceback later."""
    from asammdf import MDF

    error, hook = None, sys.unraisablehook
    sys.unraisablehook = lambda unraisable: None
    try:
        with _asammdf_quiet():
            try:
                return MDF(str(path))
            except Exception as exc:       # asammdf raises many kinds on a file that is not MDF
                error = f"{type(exc).__name__}: {shown(str(exc))}"
            gc.collect()
    finally:
        sys.unraisablehook = hook
    raise DataError(f"{path}: not a readable MDF file ({error})")


def load_mdf(path: str | Path, mapping: str | Path, model: Model) -> Measurement:
    """An MDF4 file through a mapping table (see the module docstring)."""
    path, mapping = Path(path), Path(mapping)
    entries = load_mapping(mapping, model)
    kind = path_kind(path)
    if kind != "file":
        why = {"folder": "is a folder, not a measured file", "missing": "measured file not found"}
        raise DataError(f"{path}: {why.get(kind, 'not a usable file name')}")
    mdf = _open_mdf(path)
    m = Measurement(path, mapping=mapping)
    try:
        _read_mdf_channels(mdf, entries, m, path, mapping, model)
    finally:
        with _asammdf_quiet():
            mdf.close()
    return m


def _read_mdf_channels(mdf, entries: list[MappingEntry], m: Measurement, path: Path, mapping: Path,
                       model: Model) -> None:
    with _asammdf_quiet():
        for e in entries:
            try:
                sig = mdf.get(e.logged)
            except Exception:      # asammdf: MdfException, KeyError ... for a channel it does not have
                have = ", ".join(shown(n) for n in sorted(mdf.channels_db)[:8])
                raise DataError(f"{path}: MDF channel {quoted(e.logged)}: not in the file (mapping {mapping}; "
                                f"the file has: {have}, ...)") from None
            unit = e.unit
            try:
                file_unit = str(sig.unit or "").strip()
            except Exception:      # noqa: BLE001 - a unit that asammdf cannot decode
                file_unit = ""
            if unit is not None and file_unit and file_unit != unit:
                raise DataError(f"{path}: MDF channel {quoted(e.logged)}: unit {shown(file_unit)} in the file, "
                                f"the mapping {mapping} says {shown(unit)}")
            if unit is None and file_unit:
                unit = file_unit
                if unit in UNITS and UNITS[unit][1] != channel_unit(model, e.channel):
                    raise _unit_mismatch(f"{path}: MDF channel {quoted(e.logged)} (unit in the file)",
                                         unit, e.channel, channel_unit(model, e.channel))
            scale = e.scale
            if scale is None:
                if unit is not None and unit not in UNITS:
                    raise DataError(f"{path}: MDF channel {quoted(e.logged)}: unknown unit {shown(unit)} in "
                                    f"the file; the mapping {mapping} needs unit or scale for it")
                scale = UNITS[unit][0] if unit is not None else 1.0
            try:
                values = np.asarray(sig.samples, dtype=float)
                t = np.asarray(sig.timestamps, dtype=float)
            except (TypeError, ValueError):
                raise DataError(f"{path}: MDF channel {quoted(e.logged)}: samples are not numbers") from None
            if values.ndim != 1 or t.shape != values.shape:
                raise DataError(f"{path}: MDF channel {quoted(e.logged)}: not a channel of one number per "
                                f"time stamp (shape {values.shape})")
            ok = np.isfinite(values) & np.isfinite(t)
            t, values = t[ok], values[ok]
            if len(t) == 0:
                raise DataError(f"{path}: MDF channel {quoted(e.logged)}: no finite samples")
            if np.any(np.diff(t) <= 0):
                k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
                raise DataError(f"{path}: MDF channel {quoted(e.logged)}: sample {k}: times must increase strictly")
            with np.errstate(over="ignore", invalid="ignore"):
                converted = scale * values + e.offset
            if not np.all(np.isfinite(converted)):
                raise DataError(f"{path}: MDF channel {quoted(e.logged)}: scale {scale:g} x logged + offset "
                                f"{e.offset:g} is not finite for every sample (mapping {mapping})")
            m.channels[e.channel] = Series(t, converted, channel_unit(model, e.channel))


def as_model(model, where: str) -> Model:
    """A :class:`Model` from a Model or a model name (InputError naming ``where`` otherwise)."""
    if isinstance(model, Model):
        return model
    if not isinstance(model, str):
        raise DataError(f"{where}: model must be a Model or a model name ({', '.join(Model.available())}), "
                        f"got {shown(model)}")
    return Model.load(model)


def load_measurement(path: str | Path, model: Model | str, mapping: str | Path | None = None) -> Measurement:
    """A measured file: ``.csv``, or ``.mf4``/``.mdf`` with a ``mapping`` TOML."""
    model = as_model(model, "load_measurement")
    if not isinstance(path, (str, Path)) or (mapping is not None and not isinstance(mapping, (str, Path))):
        raise DataError(f"load_measurement: the measured file and the mapping must be file names, got "
                        f"{shown(path)} and {shown(mapping)}")
    path = Path(path)
    if path.suffix.lower() in (".mf4", ".mdf", ".dat"):
        if mapping is None:
            raise DataError(f"{path}: an MDF file needs a mapping table (TOML) from logged channel names to "
                            f"dualsteer channels")
        return load_mdf(path, mapping, model)
    if path.suffix.lower() != ".csv":
        raise DataError(f"{path}: unknown file type {shown(path.suffix)} (allowed: .csv, .mf4)")
    return load_csv(path, model)


def write_mdf(measurement: Measurement, path: str | Path, mapping_path: str | Path | None = None) -> Path:
    """Write the channels to an MDF4 file (each channel its own time base, named
    as in dualsteer, SI units) and, with ``mapping_path``, the matching mapping TOML."""
    from asammdf import MDF, Signal

    path = Path(path)
    mdf = MDF(version="4.10")
    signals = [Signal(samples=s.values.astype(float), timestamps=s.t.astype(float), name=name,
                      unit=s.unit or "") for name, s in measurement.channels.items()]
    for sig in signals:
        mdf.append([sig], comment=f"dualsteer channel {sig.name}")
    mdf.save(str(path), overwrite=True)
    mdf.close()
    if mapping_path is not None:
        lines = ["# Mapping of the logged channels of " + path.name + " to dualsteer channels (written by "
                 "dualsteer measure).", ""]
        for name, s in measurement.channels.items():
            lines += [f'[channels."{name}"]', f'channel = "{name}"']
            lines += [f'unit = "{s.unit}"', ""] if s.unit in UNITS and s.unit else [""]
        Path(mapping_path).write_text("\n".join(lines))
    return path
