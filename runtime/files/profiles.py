"""Typed input profiles (never Python from a file): constant, step, ramp, sine,
piecewise-linear table, CSV file.

Each profile is evaluated three ways with the same arithmetic: ``value(t)`` in
numpy, packed into arrays for the numba evaluator :func:`eval_inputs` (used
inside the IDA residual), and as a CasADi expression of t (:meth:`casadi`).
"""
from __future__ import annotations

import bisect
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numba as nb
import numpy as np

from ..errors import InputError, quoted, shown
from .textfile import path_kind, read_text

KINDS = {"constant": 0, "step": 1, "ramp": 2, "sine": 3, "table": 4, "csv": 4}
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


@dataclass(frozen=True)
class Profile:
    kind: str
    coef: tuple[float, ...]          # kind-specific coefficients (6)
    times: tuple[float, ...] = ()    # table abscissae
    values: tuple[float, ...] = ()   # table ordinates
    source: Path | None = field(default=None, compare=False)   # the CSV file of a csv profile

    def value(self, t: float) -> float:
        c = self.coef
        if self.kind == "constant":
            return c[0]
        if self.kind == "step":
            return c[1] if t < c[0] else c[2]
        if self.kind == "ramp":
            if t <= c[0]:
                return c[2]
            if t >= c[1]:
                return c[3]
            return c[2] + (c[3] - c[2]) * ((t - c[0]) / (c[1] - c[0]))
        if self.kind == "sine":
            return c[3] + (c[0] * math.sin(c[1] * (t - c[4]) + c[2]) if t >= c[4] else 0.0)
        ts, vs = self.times, self.values
        if t <= ts[0]:
            return vs[0]
        if t >= ts[-1]:
            return vs[-1]
        j = bisect.bisect_right(ts, t) - 1
        return vs[j] + (vs[j + 1] - vs[j]) * ((t - ts[j]) / (ts[j + 1] - ts[j]))

    def breakpoints(self) -> list[float]:
        """Times where the profile or its slope jumps (the solver stops there)."""
        c = self.coef
        if self.kind == "step":
            return [c[0]]
        if self.kind == "ramp":
            return [c[0], c[1]]
        if self.kind == "sine":
            return [c[4]] if c[4] > 0 else []
        if self.kind in ("table", "csv"):
            return list(self.times)
        return []

    def casadi(self, t):
        import casadi as ca
        c = self.coef
        if self.kind == "constant":
            return ca.SX(c[0])
        if self.kind == "step":
            return ca.if_else(t < c[0], c[1], c[2])
        if self.kind == "ramp":
            inner = c[2] + (c[3] - c[2]) * ((t - c[0]) / (c[1] - c[0]))
            return ca.if_else(t <= c[0], c[2], ca.if_else(t >= c[1], c[3], inner))
        if self.kind == "sine":
            return c[3] + ca.if_else(t >= c[4], c[0] * ca.sin(c[1] * (t - c[4]) + c[2]), 0.0)
        ts, vs = self.times, self.values
        out = ca.SX(vs[0])
        for k in range(len(ts) - 1):
            seg = vs[k] + (vs[k + 1] - vs[k]) * ((t - ts[k]) / (ts[k + 1] - ts[k]))
            out = ca.if_else(t >= ts[k], seg, out)
        return ca.if_else(t >= ts[-1], vs[-1], out)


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
        return Profile("constant", (_finite(where, key or "value", spec), 0, 0, 0, 0, 0))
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
        return Profile(kind, (num("value"), 0, 0, 0, 0, 0))
    if kind == "step":
        return Profile(kind, (num("time"), num("before"), num("after"), 0, 0, 0))
    if kind == "ramp":
        if num("end") <= num("start"):
            raise ProfileError(f"{where}: key {quoted(field('end'))}: must be after 'start'")
        for a, b in (("start", "end"), ("from", "to")):
            if not math.isfinite(num(b) - num(a)):
                raise ProfileError(f"{where}: key {quoted(field(b))}: {b} - {a} must be a finite "
                                   f"number, got {shown(spec[b])} - {shown(spec[a])}")
        return Profile(kind, (num("start"), num("end"), num("from"), num("to"), 0, 0))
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
        return Profile(kind, (num("amplitude"), omega, num("phase", 0.0), num("offset", 0.0),
                              num("start", 0.0), 0))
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
    return Profile("table", (0, 0, 0, 0, 0, 0), tuple(ts), tuple(vs), source)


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


@dataclass(frozen=True)
class PackedInputs:
    """All input profiles of a run as arrays for :func:`eval_inputs`."""

    kinds: np.ndarray     # int64 (n,)
    coef: np.ndarray      # float64 (n, 6)
    start: np.ndarray     # int64 (n,) offset into tab_t / tab_v
    length: np.ndarray    # int64 (n,)
    tab_t: np.ndarray
    tab_v: np.ndarray

    @classmethod
    def pack(cls, profiles: list[Profile]) -> "PackedInputs":
        n = len(profiles)
        kinds = np.array([KINDS[p.kind] for p in profiles], dtype=np.int64)
        coef = np.array([p.coef for p in profiles], dtype=float).reshape(n, 6)
        start, length, ts, vs = [], [], [], []
        for p in profiles:
            start.append(len(ts))
            length.append(len(p.times))
            ts.extend(p.times)
            vs.extend(p.values)
        return cls(kinds, coef, np.array(start, dtype=np.int64), np.array(length, dtype=np.int64),
                   np.array(ts + [0.0]), np.array(vs + [0.0]))

    def evaluate(self, t: float, out: np.ndarray) -> np.ndarray:
        eval_inputs(t, self.kinds, self.coef, self.start, self.length, self.tab_t, self.tab_v, out)
        return out


@nb.njit(cache=True)
def eval_inputs(t, kinds, coef, start, length, tab_t, tab_v, out):
    for i in range(kinds.shape[0]):
        k = kinds[i]
        c = coef[i]
        if k == 0:
            out[i] = c[0]
        elif k == 1:
            out[i] = c[1] if t < c[0] else c[2]
        elif k == 2:
            if t <= c[0]:
                out[i] = c[2]
            elif t >= c[1]:
                out[i] = c[3]
            else:
                out[i] = c[2] + (c[3] - c[2]) * ((t - c[0]) / (c[1] - c[0]))
        elif k == 3:
            out[i] = c[3] + (c[0] * math.sin(c[1] * (t - c[4]) + c[2]) if t >= c[4] else 0.0)
        else:
            s = start[i]
            m = length[i]
            if t <= tab_t[s]:
                out[i] = tab_v[s]
            elif t >= tab_t[s + m - 1]:
                out[i] = tab_v[s + m - 1]
            else:
                j = s
                while tab_t[j + 1] < t:
                    j += 1
                out[i] = tab_v[j] + (tab_v[j + 1] - tab_v[j]) * ((t - tab_t[j]) / (tab_t[j + 1] - tab_t[j]))
