"""The one representation of an input profile: pieces between breakpoints.

Every profile kind a scenario can name (constant, step, ramp, sine, table,
csv) and a measured input (calibration) is, between its breakpoints, a
function

    a + b s + A sin(w s + phi),   s = (t - tau) / lam

of the piece's own time ``s`` (``tau``: where the piece's formula starts,
``lam``: its time scale; 0 and 1 for the constant pieces).  A
:class:`Profile` holds the breakpoints ``edges`` and one row
``(a, b, A, w, phi, tau, lam)`` per piece, built once by the parser
(:func:`dualsteer.runtime.files.profiles.parse_profile`) with the constructors
here; row k holds on ``edges[k-1] <= t < edges[k]`` (row 0 before the first
edge, the last row from the last edge on).

Everything else derives from the pieces, in this module:

* :meth:`Profile.value` (Python) and :meth:`Profile.breakpoints` (the edges:
  where the solvers stop, or where IDAS restarts);
* :class:`PackedInputs`: all profiles of a run as arrays, evaluated by a numba
  kernel inside the IDA residual;
* :meth:`Profile.casadi`: the profile as a CasADi expression of t;
* :meth:`Profile.coefficients`: the IDAS form ``a + b t + A sin(w t + phi)``
  in absolute time, one column per grid interval (the CasADi/IDAS DAE takes
  these as piecewise-constant controls, see
  :mod:`dualsteer.runtime.solvers`).

The piece's own time keeps every evaluation the same arithmetic as the former
per-kind formulas: a ramp is ``from + (to - from) ((t - start) / (end -
start))``, a sine ``offset + amplitude sin(omega (t - start) + phase)``, a
table linear between its samples and held outside them.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

A, B, AMPLITUDE, OMEGA, PHASE, TAU, LAM = range(7)
ROW = 7                  # numbers per piece


def _row(a=0.0, b=0.0, amplitude=0.0, omega=0.0, phase=0.0, tau=0.0, lam=1.0) -> tuple[float, ...]:
    return (float(a), float(b), float(amplitude), float(omega), float(phase), float(tau), float(lam))


def _value_of_row(r, t, sin=math.sin):
    """A piece's formula at ``t`` (a number, or a CasADi symbol with ``sin=casadi.sin``;
    the numba kernel :func:`_evaluate` writes the same arithmetic out)."""
    v = r[A]
    if r[B] != 0.0:
        v = r[A] + r[B] * ((t - r[TAU]) / r[LAM])
    if r[AMPLITUDE] != 0.0:
        v = v + r[AMPLITUDE] * sin(r[OMEGA] * ((t - r[TAU]) / r[LAM]) + r[PHASE])
    return v


@dataclass(frozen=True)
class Profile:
    """An input profile as pieces (see the module's docstring).  ``kind`` is
    what the scenario named (``"table"`` also for a CSV file or measured
    samples)."""

    kind: str
    edges: tuple[float, ...]                   # breakpoints, strictly increasing
    rows: tuple[tuple[float, ...], ...]        # len(edges) + 1 rows (a, b, A, w, phi, tau, lam)
    source: Path | None = field(default=None, compare=False)   # the file a table was read from (CSV)

    # --- the kinds ------------------------------------------------------------------------
    @classmethod
    def constant(cls, value: float) -> Profile:
        return cls("constant", (), (_row(value),))

    @classmethod
    def step(cls, time: float, before: float, after: float) -> Profile:
        """``before`` until ``time``, ``after`` from it on."""
        return cls("step", (float(time),), (_row(before), _row(after)))

    @classmethod
    def ramp(cls, start: float, end: float, start_value: float, end_value: float) -> Profile:
        """``start_value`` until ``start``, linear to ``end_value`` at ``end``, held after it."""
        inside = _row(start_value, end_value - start_value, tau=start, lam=end - start)
        return cls("ramp", (float(start), float(end)), (_row(start_value), inside, _row(end_value)))

    @classmethod
    def sine(cls, amplitude: float, omega: float, phase: float = 0.0, offset: float = 0.0,
             start: float = 0.0) -> Profile:
        """``offset`` until ``start``, then ``offset + amplitude sin(omega (t - start) + phase)``."""
        wave = _row(offset, amplitude=amplitude, omega=omega, phase=phase, tau=start)
        return cls("sine", (float(start),), (_row(offset), wave))

    @classmethod
    def table(cls, times, values, source: Path | None = None) -> Profile:
        """Linear between the samples (``times`` strictly increasing, at least
        two), held at the first and last value outside them; ``source``: the
        file they were read from, if any."""
        ts, vs = [float(v) for v in times], [float(v) for v in values]
        inner = [_row(vs[j], vs[j + 1] - vs[j], tau=ts[j], lam=ts[j + 1] - ts[j]) for j in range(len(ts) - 1)]
        return cls("table", tuple(ts), (_row(vs[0]), *inner, _row(vs[-1])), source)

    # --- what derives from the pieces -----------------------------------------------------
    def value(self, t: float) -> float:
        return _value_of_row(self.rows[bisect.bisect_right(self.edges, t)], t)

    def breakpoints(self) -> list[float]:
        """Times where the profile or its slope may jump (the solvers stop there)."""
        return list(self.edges)

    def oscillations(self) -> list[tuple[float, float, float]]:
        """(omega [rad/s], start [s], phase [rad]) of every piece with a sine term
        (its argument omega (t - start) + phase must stay finite over a run)."""
        return [(r[OMEGA] / r[LAM], r[TAU], r[PHASE]) for r in self.rows
                if r[AMPLITUDE] != 0.0 or r[OMEGA] != 0.0]

    def casadi(self, t):
        """The profile as a CasADi SX expression of ``t``."""
        import casadi as ca

        out = ca.SX(_value_of_row(self.rows[0], t, ca.sin))
        for edge, r in zip(self.edges, self.rows[1:]):
            out = ca.if_else(t >= edge, _value_of_row(r, t, ca.sin), out)
        return out

    def coefficients(self, mids) -> np.ndarray:
        """The IDAS form (a, b, A, w, phi) of ``a + b t + A sin(w t + phi)`` in
        absolute time on the grid intervals around the times ``mids``
        (5 x len(mids); an interval never contains a breakpoint)."""
        mids = np.asarray(mids, dtype=float)
        rows = np.asarray(self.rows, dtype=float)[np.searchsorted(np.asarray(self.edges, dtype=float), mids,
                                                                  side="right")]
        slope, omega = rows[:, B] / rows[:, LAM], rows[:, OMEGA] / rows[:, LAM]
        return np.array([rows[:, A] - slope * rows[:, TAU], slope, rows[:, AMPLITUDE], omega,
                         rows[:, PHASE] - omega * rows[:, TAU]]).reshape(5, len(mids))


@dataclass(frozen=True)
class PackedInputs:
    """All input profiles of a run as arrays, for the numba kernel that the IDA
    residual calls (:meth:`evaluate`)."""

    first: np.ndarray     # int64 (n,): index of each profile's first row
    count: np.ndarray     # int64 (n,): its number of rows
    starts: np.ndarray    # float64 (rows,): where each row starts (-inf for a profile's first)
    rows: np.ndarray      # float64 (rows, 7)

    @classmethod
    def pack(cls, profiles: list[Profile]) -> PackedInputs:
        first, count, starts, rows = [], [], [], []
        for p in profiles:
            first.append(len(rows))
            count.append(len(p.rows))
            starts.extend((-math.inf, *p.edges))
            rows.extend(p.rows)
        return cls(np.array(first, dtype=np.int64), np.array(count, dtype=np.int64),
                   np.array(starts + [0.0]), np.array(rows + [_row()]).reshape(-1, ROW))

    @staticmethod
    def kernel_function():
        """The plain function behind :meth:`evaluate`, ``(t, first, count, starts, rows, out)``,
        for a caller's own numba kernel to compile in (the fixed-step solver's)."""
        return _evaluate

    def evaluate(self, t: float, out: np.ndarray) -> np.ndarray:
        (_JITTED[0] if _JITTED else _kernel())(float(t), self.first, self.count, self.starts, self.rows, out)
        return out


def _evaluate(t, first, count, starts, rows, out):
    """out[i] = profile i at t: the row found by bisection, then its formula (:func:`_value_of_row`)."""
    for i in range(first.shape[0]):
        lo = first[i]
        hi = lo + count[i] - 1
        while lo < hi:                       # the last row that starts at or before t
            mid = (lo + hi + 1) // 2
            if starts[mid] <= t:
                lo = mid
            else:
                hi = mid - 1
        v = rows[lo, 0]
        if rows[lo, 1] != 0.0:
            v = rows[lo, 0] + rows[lo, 1] * ((t - rows[lo, 5]) / rows[lo, 6])
        if rows[lo, 2] != 0.0:
            v = v + rows[lo, 2] * math.sin(rows[lo, 3] * ((t - rows[lo, 5]) / rows[lo, 6]) + rows[lo, 4])
        out[i] = v


_JITTED = []


# (t, first, count, starts, rows, out) of _evaluate: one signature, loaded from numba's cache
# like the model's functions (any layout: a caller's ``out`` may be a view)
KERNEL_SIGNATURE = "void(float64, int64[:], int64[:], float64[:], float64[:, :], float64[:])"


def _kernel():
    """:func:`_evaluate` compiled by numba for KERNEL_SIGNATURE (on first use: loading a
    scenario does not import numba; from numba's cache without its registry refresh)."""
    if not _JITTED:
        import numba

        from ..numba_cache import load_or_compile

        kernel = numba.njit(cache=True)(_evaluate)
        load_or_compile([(kernel, KERNEL_SIGNATURE)])
        _JITTED.append(kernel)
    return _JITTED[0]
