"""Typed input profiles (never Python from a file): constant, step, ramp, sine,
piecewise-linear table, CSV file.  A profile of a scenario is a number (a
constant) or a table with ``kind``, declared by the schemas below
(:data:`PROFILE`), and built into the one representation of
:mod:`dualsteer.runtime.files.piecewise` (pieces between breakpoints), from
which every evaluation derives."""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Annotated

import msgspec

from ..errors import InputError, quoted, shown
from .piecewise import PackedInputs, Profile
from .schema import UNSET, Fault, Finite, Table, field, number, text, validate
from .textfile import path_kind, read_text

__all__ = ["KINDS", "PROFILE", "PackedInputs", "Profile", "ProfileError", "parse_profile", "build_profile"]


class ProfileError(InputError):
    pass


class ProfileTable(Table, tag_field="kind"):
    """A profile given as a table; ``kind`` names which.  Each kind builds its
    :class:`Profile` with ``profile(where, base_dir, key)``."""


def _finite_difference(spec, b: str, a: str) -> None:
    if not math.isfinite(getattr(spec, b) - getattr(spec, a)):
        raise Fault(b.rstrip("_"), f"{b.rstrip('_')} - {a.rstrip('_')} must be a finite number, got "
                                   f"{shown(getattr(spec, b))} - {shown(getattr(spec, a))}")


class Constant(ProfileTable, tag="constant"):
    unknown = "not a field of a constant profile"
    required = "required for a constant profile"
    value: Annotated[float, number(doc="the value [input unit]")]

    def profile(self, where, base_dir, key):
        return Profile.constant(self.value)


class Step(ProfileTable, tag="step"):
    unknown = "not a field of a step profile"
    required = "required for a step profile"
    time: Annotated[float, number(unit="s", doc="when the value changes")]
    before: Annotated[float, number(doc="the value before `time` [input unit]")]
    after: Annotated[float, number(doc="the value from `time` on [input unit]")]

    def profile(self, where, base_dir, key):
        return Profile.step(self.time, self.before, self.after)


class Ramp(ProfileTable, tag="ramp"):
    unknown = "not a field of a ramp profile"
    required = "required for a ramp profile"
    start: Annotated[float, number(unit="s", doc="when the ramp starts")]
    end: Annotated[float, number(unit="s", doc="when it ends (after start)")]
    from_: Annotated[float, number(doc="the value until start [input unit]")] = field(name="from")
    to: Annotated[float, number(doc="the value from end on [input unit]")]

    def check(self, context):
        if self.end <= self.start:
            raise Fault("end", "must be after 'start'")
        _finite_difference(self, "end", "start")
        _finite_difference(self, "to", "from_")

    def profile(self, where, base_dir, key):
        return Profile.ramp(self.start, self.end, self.from_, self.to)


class Sine(ProfileTable, tag="sine"):
    unknown = "not a field of a sine profile"
    required = "required for a sine profile"
    amplitude: Annotated[float, number(doc="half the peak-to-peak value [input unit]")]
    omega: Annotated[float, number(unit="rad/s", doc="angular frequency (or `frequency`)")] | msgspec.UnsetType = UNSET
    frequency: Annotated[float, number(unit="Hz", doc="frequency (or `omega`); default 0")] | msgspec.UnsetType = UNSET
    phase: Annotated[float, number(unit="rad", doc="phase at `start`")] = 0.0
    offset: Annotated[float, number(doc="the mean value [input unit]")] = 0.0
    start: Annotated[float, number(unit="s", doc="when the sine starts (the value is offset before)")] = 0.0

    @property
    def angular(self) -> float:
        return self.omega if self.omega is not UNSET else 2 * math.pi * (self.frequency or 0.0)

    def check(self, context):
        if self.omega is not UNSET and self.frequency is not UNSET:
            raise Fault("frequency", "give either omega [rad/s] or frequency [Hz]")
        if not math.isfinite(self.angular):
            raise Fault("frequency", f"too large, got {shown(self.frequency)}")
        if not math.isfinite(abs(self.amplitude) + abs(self.offset)):
            raise Fault("amplitude", f"offset +- amplitude must be finite, got {shown(self.amplitude)}")

    def profile(self, where, base_dir, key):
        return Profile.sine(self.amplitude, self.angular, self.phase, self.offset, self.start)


_TABLE_LISTS = "must be two lists of equal length >= 2 (time [s], value) of finite numbers"


class TableProfile(ProfileTable, tag="table"):
    unknown = "not a field of a table profile"
    required = "required for a table profile"
    time: Annotated[list[Finite], msgspec.Meta(description="sample times, strictly increasing [s]",
                                               extra={"allowed": _TABLE_LISTS})]
    value: Annotated[list[Finite], msgspec.Meta(description="the values at those times, linear between "
                                                            "them, held outside [input unit]",
                                                extra={"allowed": _TABLE_LISTS})]

    def check(self, context):
        if len(self.time) != len(self.value) or len(self.time) < 2:
            raise Fault("time", f"{_TABLE_LISTS}, got {shown(self.time)} and {shown(self.value)}")
        if any(b <= a for a, b in zip(self.time, self.time[1:])):
            raise Fault("time", "must be strictly increasing")
        for name, xs in (("time", self.time), ("value", self.value)):
            if not all(math.isfinite(b - a) for a, b in zip(xs, xs[1:])):
                raise Fault(name, "differences between neighbours must be finite numbers (values within "
                                  "about +-1e308)")

    def profile(self, where, base_dir, key):
        return Profile.table(self.time, self.value, None)


class CsvProfile(ProfileTable, tag="csv"):
    unknown = "not a field of a csv profile"
    required = "required for a csv profile"
    file: Annotated[str, text("must be a file name (string)", "a CSV file, relative to the scenario")]
    column: Annotated[str, text("must be a column name (string)", "the column of the values")]
    time_column: Annotated[str, text("must be a column name (string)", "the column of the times [s]")] = "t"

    def profile(self, where, base_dir, key):
        ts, vs = _read_csv(self, where, base_dir, lambda name: f"{key}.{name}" if key else name)
        path = base_dir / self.file
        for column, xs in ((self.time_column, ts), (self.column, vs)):
            if not all(math.isfinite(b - a) for a, b in zip(xs, xs[1:])):
                raise ProfileError(f"{path}: column {quoted(column)}: differences between neighbours must be "
                                   f"finite numbers (values within about +-1e308)")
        return Profile.table(ts, vs, path)


KINDS = ("constant", "step", "ramp", "sine", "table", "csv")
# A profile: a number (a constant) or a table with `kind`.
PROFILE = Annotated[Finite | Constant | Step | Ramp | Sine | TableProfile | CsvProfile,
                    msgspec.Meta(description="a number (constant) or a table with kind",
                                 extra={"allowed": f"must be a number or a table with 'kind' ({', '.join(KINDS)})"})]


def build_profile(spec, where: str, base_dir: Path, key: str = "") -> Profile:
    """The :class:`Profile` of a profile converted by the schema (:data:`PROFILE`)."""
    if isinstance(spec, ProfileTable):
        return spec.profile(where, base_dir, key)
    return Profile.constant(spec)


def parse_profile(spec, where: str, base_dir: Path, key: str = "") -> Profile:
    """A profile from a scenario table like ``{kind = "sine", amplitude = 1, omega = 0.5}``;
    a bare number is a constant.  Errors start with ``where`` (the file) and
    name ``key`` (e.g. ``inputs.valve_front``) and its fields
    (``key 'inputs.valve_front.kind'``)."""
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        spec = validate(spec, PROFILE, where, ProfileError, prefix=key or "value")
        return Profile.constant(spec)
    return build_profile(validate(spec, PROFILE, where, ProfileError, prefix=key), where, base_dir, key)


def _read_csv(spec: CsvProfile, where, base_dir: Path, field=lambda name: name):
    """Time and value columns of a CSV file (a header line naming the columns,
    then one row of numbers per line)."""
    path = base_dir / spec.file
    time_col, col = spec.time_column, spec.column
    if path_kind(path) != "file":
        why = {"folder": "is a folder", "missing": "not found"}.get(path_kind(path), "not a usable file name")
        raise ProfileError(f"{where}: key {quoted(field('file'))}: cannot read {path} ({why})")
    text = read_text(path, ProfileError, "CSV file")
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as exc:
        raise ProfileError(f"{path}: not a readable CSV file ({exc})") from None
    header = [h.strip() for h in rows[0]] if rows else []
    if time_col not in header or col not in header:
        have = ", ".join(shown(h) for h in header[:12]) if header else "no header line"
        raise ProfileError(f"{path}: line 1: columns {quoted(time_col)} and {quoted(col)} needed "
                           f"(keys {quoted(field('time_column'))}, {quoted(field('column'))}; "
                           f"have: {have})")
    for name in (time_col, col):
        if header.count(name) > 1:
            raise ProfileError(f"{path}: line 1: column {quoted(name)} appears {header.count(name)} "
                               f"times")
    it, iv = header.index(time_col), header.index(col)
    ts, vs, lines = [], [], []
    for k, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue                       # blank line
        if len(row) != len(header):
            raise ProfileError(f"{path}: line {k}: {len(row)} cells, the header has {len(header)}")
        try:
            t, v = float(row[it]), float(row[iv])
        except ValueError:
            raise ProfileError(f"{path}: line {k}: not a number in column {quoted(time_col)} or "
                               f"{quoted(col)}: {shown(row[it])}, {shown(row[iv])}") from None
        if not (math.isfinite(t) and math.isfinite(v)):
            raise ProfileError(f"{path}: line {k}: non-finite value in column {quoted(time_col)} or "
                               f"{quoted(col)}")
        ts.append(t)
        vs.append(v)
        lines.append(k)
    if len(ts) < 2:
        raise ProfileError(f"{path}: column {quoted(col)}: at least two rows of numbers needed, "
                           f"got {len(ts)}")
    for k in range(1, len(ts)):
        if ts[k] <= ts[k - 1]:
            raise ProfileError(f"{path}: line {lines[k]}: column {quoted(time_col)} must be strictly "
                               f"increasing, got {ts[k - 1]:g} then {ts[k]:g}")
    return ts, vs
