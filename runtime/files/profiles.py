"""Typed input profiles (never Python from a file): constant, step, ramp, sine,
piecewise-linear table, CSV file, parsed and validated into the one
representation of :mod:`dualsteer.runtime.files.piecewise` (pieces between
breakpoints), from which every evaluation derives."""
from __future__ import annotations

import csv
import math
from pathlib import Path

from ..errors import InputError, quoted, shown
from .piecewise import PackedInputs, Profile
from .textfile import path_kind, read_text

__all__ = ["KINDS", "PackedInputs", "Profile", "ProfileError", "parse_profile"]

KINDS = ("constant", "step", "ramp", "sine", "table", "csv")
FIELDS = {
    "constant": {"value"},
    "step": {"time", "before", "after"},
    "ramp": {"start", "end", "from", "to"},
    "sine": {"amplitude", "omega", "frequency", "phase", "offset", "start"},
    "table": {"time", "value"},
    "csv": {"file", "column", "time_column"},
}
REQUIRED = {
    "constant": {"value"},
    "step": {"time", "before", "after"},
    "ramp": {"start", "end", "from", "to"},
    "sine": {"amplitude"},
    "table": {"time", "value"},
    "csv": {"file", "column"},
}


class ProfileError(InputError):
    pass


def _finite(where, key, value) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    try:
        ok = ok and math.isfinite(value)
    except OverflowError:          # an int too large for a float
        ok = False
    if not ok:
        raise ProfileError(f"{where}: key {quoted(key)}: must be a finite number, got {shown(value)}")
    return float(value)


def parse_profile(spec, where: str, base_dir: Path, key: str = "") -> Profile:
    """A profile from a scenario table like ``{kind = "sine", amplitude = 1, omega = 0.5}``;
    a bare number is a constant.  Errors start with ``where`` (the file) and
    name ``key`` (e.g. ``inputs.valve_front``) and its fields
    (``key 'inputs.valve_front.kind'``)."""
    def field(name: str) -> str:
        return f"{key}.{name}" if key else name

    whole = f" key {quoted(key)}:" if key else ""
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return Profile.constant(_finite(where, key or "value", spec))
    if not isinstance(spec, dict):
        raise ProfileError(f"{where}:{whole} must be a number or a table with 'kind' "
                           f"({', '.join(KINDS)}), got {shown(spec)}")
    kind = spec.get("kind")
    if not isinstance(kind, str) or kind not in KINDS:
        raise ProfileError(f"{where}: key {quoted(field('kind'))}: allowed {', '.join(KINDS)}, "
                           f"got {shown(kind)}")
    extra = set(spec) - FIELDS[kind] - {"kind"}
    if extra:
        raise ProfileError(f"{where}: key {quoted(field(sorted(extra)[0]))}: not a field of a {kind} "
                           f"profile (allowed: {', '.join(sorted(FIELDS[kind]))})")
    missing = REQUIRED[kind] - set(spec)
    if missing:
        raise ProfileError(f"{where}: key {quoted(field(sorted(missing)[0]))}: required for a {kind} "
                           f"profile")
    num = lambda k, default=None: _finite(where, field(k), spec[k]) if k in spec else default
    if kind == "constant":
        return Profile.constant(num("value"))
    if kind == "step":
        return Profile.step(num("time"), num("before"), num("after"))
    if kind == "ramp":
        if num("end") <= num("start"):
            raise ProfileError(f"{where}: key {quoted(field('end'))}: must be after 'start'")
        for a, b in (("start", "end"), ("from", "to")):
            if not math.isfinite(num(b) - num(a)):
                raise ProfileError(f"{where}: key {quoted(field(b))}: {b} - {a} must be a finite "
                                   f"number, got {shown(spec[b])} - {shown(spec[a])}")
        return Profile.ramp(num("start"), num("end"), num("from"), num("to"))
    if kind == "sine":
        if "omega" in spec and "frequency" in spec:
            raise ProfileError(f"{where}: key {quoted(field('frequency'))}: give either omega "
                               f"[rad/s] or frequency [Hz]")
        omega = num("omega") if "omega" in spec else 2 * math.pi * num("frequency", 0.0)
        if not math.isfinite(omega):
            raise ProfileError(f"{where}: key {quoted(field('frequency'))}: too large, got "
                               f"{shown(spec['frequency'])}")
        if not math.isfinite(abs(num("amplitude")) + abs(num("offset", 0.0))):
            raise ProfileError(f"{where}: key {quoted(field('amplitude'))}: offset +- amplitude must "
                               f"be finite, got {shown(spec['amplitude'])}")
        return Profile.sine(num("amplitude"), omega, num("phase", 0.0), num("offset", 0.0), num("start", 0.0))
    if kind == "table":
        ts, vs = spec["time"], spec["value"]
        if not isinstance(ts, list) or not isinstance(vs, list) or len(ts) != len(vs) or len(ts) < 2:
            raise ProfileError(f"{where}: keys {quoted(field('time'))}, {quoted(field('value'))}: two "
                               f"lists of equal length >= 2, got {shown(ts)} and {shown(vs)}")
        ts = [_finite(where, field("time"), v) for v in ts]
        vs = [_finite(where, field("value"), v) for v in vs]
        if any(b <= a for a, b in zip(ts, ts[1:])):
            raise ProfileError(f"{where}: key {quoted(field('time'))}: must be strictly increasing")
        where_t, where_v = f"{where}: key {quoted(field('time'))}", f"{where}: key {quoted(field('value'))}"
        source = None
    else:
        ts, vs = _read_csv(spec, where, base_dir, field)
        path = source = base_dir / spec["file"]
        where_t = f"{path}: column {quoted(spec.get('time_column', 't'))}"
        where_v = f"{path}: column {quoted(spec['column'])}"
    for what, xs in ((where_t, ts), (where_v, vs)):
        if not all(math.isfinite(b - a) for a, b in zip(xs, xs[1:])):
            raise ProfileError(f"{what}: differences between neighbours must be finite numbers "
                               f"(values within about +-1e308)")
    return Profile.table(ts, vs, source)


def _read_csv(spec, where, base_dir: Path, field=lambda name: name):
    """Time and value columns of a CSV file (a header line naming the columns,
    then one row of numbers per line)."""
    for name, default in (("file", None), ("column", None), ("time_column", "t")):
        value = spec.get(name, default)
        if not isinstance(value, str) or not value or "\0" in value:
            raise ProfileError(f"{where}: key {quoted(field(name))}: must be a "
                               f"{'file name' if name == 'file' else 'column name'} (string), "
                               f"got {shown(value)}")
    path = base_dir / spec["file"]
    time_col, col = spec.get("time_column", "t"), spec["column"]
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
