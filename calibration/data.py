"""Measured data in: CSV and ASAM MDF4 files -> :class:`Measurement`.

CSV: a header row with ``t`` [s] first, then channel names as in a run's
trajectory.csv (outputs and states of the model, SI units); one row per time,
times strictly increasing, sampling irregular if need be; an empty cell means
the channel was not sampled at that time.

MDF4 (the format of vehicle data loggers), read with asammdf, with a mapping
table (TOML) from logged channel names to dualsteer channels::

    [channels.GNSS_east]          # name in the MDF file
    channel = "V1.x"              # dualsteer channel (trajectory.csv name) or model input
    unit = "m"                    # unit of the logged values (checked against the file)
    scale = 1.0                   # dualsteer value = scale * logged + offset
    offset = 0.0                  #   (default: from the unit, e.g. deg -> rad, bar -> Pa)

Every rejection is one line naming the file, the line (CSV) or MDF channel,
and the column or key.
"""
from __future__ import annotations

import csv
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import Profile
from dualsteer.runtime.model import Model


class DataError(InputError):
    """A bad measured-data file or mapping (one line: file, line or MDF channel, column)."""


# logged unit -> (scale, offset) to the SI unit of the channel
UNITS = {
    "m": (1.0, 0.0), "mm": (1e-3, 0.0), "cm": (1e-2, 0.0), "km": (1e3, 0.0),
    "rad": (1.0, 0.0), "deg": (math.pi / 180, 0.0), "°": (math.pi / 180, 0.0),
    "rad/s": (1.0, 0.0), "deg/s": (math.pi / 180, 0.0), "°/s": (math.pi / 180, 0.0), "rpm": (math.pi / 30, 0.0),
    "m/s": (1.0, 0.0), "km/h": (1 / 3.6, 0.0),
    "m/s^2": (1.0, 0.0), "m/s2": (1.0, 0.0), "m/s²": (1.0, 0.0), "g": (9.80665, 0.0),
    "Pa": (1.0, 0.0), "kPa": (1e3, 0.0), "MPa": (1e6, 0.0), "bar": (1e5, 0.0), "psi": (6894.757293168, 0.0),
    "N": (1.0, 0.0), "kN": (1e3, 0.0), "N m": (1.0, 0.0), "Nm": (1.0, 0.0), "N*m": (1.0, 0.0),
    "1": (1.0, 0.0), "": (1.0, 0.0), "%": (0.01, 0.0), "s": (1.0, 0.0),
    "m^3/s": (1.0, 0.0), "l/min": (1e-3 / 60, 0.0), "L/min": (1e-3 / 60, 0.0),
}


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

    def input_profile(self, name: str) -> Profile:
        """A measured input (wheel torque, valve command) as a table profile
        (linear between samples, held outside)."""
        s = self.channels[name]
        if len(s.t) < 2:
            raise DataError(f"{self.path}: column {name!r}: a measured input needs at least two samples")
        return Profile.table(s.t, s.values)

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


def _unknown(model: Model, where: str, name: str) -> DataError:
    close = sorted(n for n in channel_names(model) if n.lower() == name.lower()
                   or n.split(".")[-1] == name.split(".")[-1])[:3]
    hint = f" (did you mean {', '.join(close)}?)" if close else " (use the column names of trajectory.csv)"
    return DataError(f"{where}: column {name!r}: not a channel or input of model {model.name}{hint}")


def load_csv(path: str | Path, model: Model) -> Measurement:
    path = Path(path)
    try:
        with path.open(newline="") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise DataError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read ({exc})") from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise DataError(f"{path}: empty file (expected a header row: t, then channel names)")
    header = [c.strip() for c in rows[0]]
    if not header or header[0] != "t":
        raise DataError(f"{path}: line 1: column 1 must be 't' [s], got {header[0] if header else ''!r}")
    if len(rows) < 2:
        raise DataError(f"{path}: no data rows after the header")
    names = header[1:]
    allowed = channel_names(model)
    for name in names:
        if name not in allowed:
            raise _unknown(model, f"{path}: line 1", name)
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise DataError(f"{path}: line 1: column {dup!r}: appears twice")
    t_all, cols = [], {n: ([], []) for n in names}
    last = -math.inf
    for line, row in enumerate(rows[1:], start=2):
        if len(row) > len(header):
            raise DataError(f"{path}: line {line}: {len(row)} cells for {len(header)} columns")
        cells = [c.strip() for c in row] + [""] * (len(header) - len(row))
        try:
            t = float(cells[0])
        except ValueError:
            raise DataError(f"{path}: line {line}: column 't': not a number: {cells[0]!r}") from None
        if not math.isfinite(t):
            raise DataError(f"{path}: line {line}: column 't': must be finite, got {cells[0]!r}")
        if t <= last:
            raise DataError(f"{path}: line {line}: column 't': times must increase strictly "
                            f"({t:g} after {last:g})")
        last = t
        t_all.append(t)
        for name, cell in zip(names, cells[1:]):
            if cell == "":
                continue
            try:
                v = float(cell)
            except ValueError:
                raise DataError(f"{path}: line {line}: column {name!r}: not a number: {cell!r}") from None
            if not math.isfinite(v):
                raise DataError(f"{path}: line {line}: column {name!r}: must be finite (leave the cell "
                                f"empty where not sampled), got {cell!r}")
            cols[name][0].append(t)
            cols[name][1].append(v)
    units = {**model.state_units, **model.output_units}
    m = Measurement(path)
    for name in names:
        ts, vs = cols[name]
        if not ts:
            raise DataError(f"{path}: column {name!r}: no samples")
        m.channels[name] = Series(np.array(ts), np.array(vs), units.get(name, ""))
    return m


@dataclass
class MappingEntry:
    logged: str
    channel: str
    unit: str | None
    scale: float
    offset: float


def load_mapping(path: str | Path, model: Model) -> list[MappingEntry]:
    path = Path(path)
    try:
        with path.open("rb") as fh:
            table = tomllib.load(fh)
    except FileNotFoundError:
        raise DataError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataError(f"{path}: not valid TOML ({exc})") from None
    extra = set(table) - {"channels", "description"}
    if extra:
        raise DataError(f"{path}: key {sorted(extra)[0]!r}: unknown (allowed: channels, description)")
    chans = table.get("channels")
    if not isinstance(chans, dict) or not chans:
        raise DataError(f"{path}: key 'channels': a table of [channels.<logged name>] entries is required")
    allowed = channel_names(model)
    out = []
    for logged, spec in chans.items():
        where = f"{path}: key 'channels.{logged}"
        if not isinstance(spec, dict):
            raise DataError(f"{where}': must be a table with 'channel' (and unit, scale, offset)")
        bad = set(spec) - {"channel", "unit", "scale", "offset"}
        if bad:
            raise DataError(f"{where}.{sorted(bad)[0]}': unknown (allowed: channel, unit, scale, offset)")
        name = spec.get("channel")
        if not isinstance(name, str):
            raise DataError(f"{where}.channel': required, the dualsteer channel name")
        if name not in allowed:
            raise _unknown(model, f"{where}.channel'", name)
        unit = spec.get("unit")
        if unit is not None and (not isinstance(unit, str) or unit not in UNITS):
            raise DataError(f"{where}.unit': unknown unit {unit!r} (known: {', '.join(k for k in UNITS if k)})")
        s0, o0 = UNITS[unit] if unit is not None else (1.0, 0.0)
        scale, offset = spec.get("scale", s0), spec.get("offset", o0)
        for k, v in (("scale", scale), ("offset", offset)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise DataError(f"{where}.{k}': must be a finite number, got {v!r}")
        out.append(MappingEntry(logged, name, unit, float(scale), float(offset)))
    return out


def load_mdf(path: str | Path, mapping: str | Path, model: Model) -> Measurement:
    """An MDF4 file through a mapping table (see the module docstring)."""
    path = Path(path)
    entries = load_mapping(mapping, model)
    if not path.exists():
        raise DataError(f"{path}: file not found")
    try:
        from asammdf import MDF
        mdf = MDF(str(path))
    except Exception as exc:       # asammdf raises many kinds on a file that is not MDF
        raise DataError(f"{path}: not a readable MDF file ({type(exc).__name__}: {exc})") from None
    m = Measurement(path)
    units = {**model.state_units, **model.output_units}
    try:
        for e in entries:
            try:
                sig = mdf.get(e.logged)
            except Exception:
                have = ", ".join(sorted(mdf.channels_db)[:8])
                raise DataError(f"{path}: MDF channel {e.logged!r}: not in the file (mapping {mapping}; "
                                f"the file has: {have}, ...)") from None
            file_unit = (sig.unit or "").strip()
            if e.unit is not None and file_unit and file_unit != e.unit:
                raise DataError(f"{path}: MDF channel {e.logged!r}: unit {file_unit!r} in the file, the mapping "
                                f"{mapping} says {e.unit!r}")
            try:
                values = np.asarray(sig.samples, dtype=float)
            except (TypeError, ValueError):
                raise DataError(f"{path}: MDF channel {e.logged!r}: samples are not numbers") from None
            t = np.asarray(sig.timestamps, dtype=float)
            ok = np.isfinite(values) & np.isfinite(t)
            t, values = t[ok], values[ok]
            if len(t) == 0:
                raise DataError(f"{path}: MDF channel {e.logged!r}: no finite samples")
            if np.any(np.diff(t) <= 0):
                k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
                raise DataError(f"{path}: MDF channel {e.logged!r}: sample {k}: times must increase strictly")
            m.channels[e.channel] = Series(t, e.scale * values + e.offset, units.get(e.channel, ""))
    finally:
        mdf.close()
    return m


def load_measurement(path: str | Path, model: Model | str, mapping: str | Path | None = None) -> Measurement:
    """A measured file: ``.csv``, or ``.mf4``/``.mdf`` with a ``mapping`` TOML."""
    model = model if isinstance(model, Model) else Model.load(model)
    path = Path(path)
    if path.suffix.lower() in (".mf4", ".mdf", ".dat"):
        if mapping is None:
            raise DataError(f"{path}: an MDF file needs a mapping table (TOML) from logged channel names to "
                            f"dualsteer channels")
        return load_mdf(path, mapping, model)
    if path.suffix.lower() != ".csv":
        raise DataError(f"{path}: unknown file type {path.suffix!r} (allowed: .csv, .mf4)")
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
            lines += [f'unit = "{s.unit}"', ""] if s.unit in UNITS else [""]
        Path(mapping_path).write_text("\n".join(lines))
    return path
