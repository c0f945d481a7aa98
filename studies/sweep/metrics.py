"""The scalar results of one run: built-in metrics and channel statistics.

Each metric is a function of a run (anything with ``t``, ``channel(name)``,
``has(name)``, ``param(key)``, ``scenario`` and ``model``: a
:class:`~dualsteer.runtime.simulation.Result`) built from small array
functions that are tested against closed-form cases.  Which channels a metric
reads the model's vehicle says (``model.vehicle``: its articulation angle and
valve, its front axle's wheels); :func:`unavailable` says before a sweep
starts why a metric does not fit a model.
"""
from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

STATISTICS = ("min", "max", "final", "mean")
SIGNAL_TOL = 1e-9                 # |valve signal| above this counts as "open"


# ---------------------------------------------------------------- array functions

def circle_radius(x: np.ndarray, y: np.ndarray) -> float:
    """Radius of the least-squares circle through the points (algebraic fit:
    x^2 + y^2 + D x + E y + F = 0, solved for D, E, F)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    xm, ym = x.mean(), y.mean()          # centred for conditioning
    u, v = x - xm, y - ym
    A = np.column_stack([u, v, np.ones_like(u)])
    (D, E, F), *_ = np.linalg.lstsq(A, -(u * u + v * v), rcond=None)
    r2 = (D * D + E * E) / 4.0 - F
    return float(np.sqrt(r2)) if r2 > 0 else float("nan")


def turning_radius(x, y, angle, fraction: float = 0.9, min_turn: float = 0.05) -> float:
    """Radius of the path while the articulation ``angle`` is within
    ``fraction`` of its largest magnitude (the turn at lock); NaN if the path
    turns by less than ``min_turn`` rad there (standing, or driving straight)."""
    x, y, angle = (np.asarray(a, float) for a in (x, y, angle))
    big = np.abs(angle) >= fraction * np.max(np.abs(angle)) if len(angle) else np.zeros(0, bool)
    idx = np.flatnonzero(big)
    if len(idx) < 5 or np.max(np.abs(angle)) <= 0:
        return float("nan")
    xs, ys = x[idx[0]:idx[-1] + 1], y[idx[0]:idx[-1] + 1]
    dx, dy = np.diff(xs), np.diff(ys)
    moving = np.hypot(dx, dy) > 1e-9
    if moving.sum() < 4:
        return float("nan")
    heading = np.unwrap(np.arctan2(dy[moving], dx[moving]))
    if abs(heading[-1] - heading[0]) < min_turn:
        return float("nan")
    return circle_radius(xs, ys)


def _bisect(pred: Callable[[float], bool], a: float, b: float, tol: float = 1e-9) -> float:
    """The first time in (a, b] where ``pred`` holds (pred(a) false, pred(b) true)."""
    while b - a > tol * max(1.0, abs(b)):
        m = 0.5 * (a + b)
        if pred(m):
            b = m
        else:
            a = m
    return b


def actuation_window(profile, times, t_end: float) -> tuple[float, float] | None:
    """(onset, end) of the first actuation of an input signal: from the time it
    leaves zero until it returns to zero or reverses (or the run ends); None if
    it never leaves zero.  Exact at the profile's breakpoints, bisection elsewhere."""
    cands = sorted({float(t) for t in times if 0.0 <= t <= t_end}
                   | {float(b) for b in profile.breakpoints() if 0.0 <= b <= t_end})
    vals = [profile.value(c) for c in cands]
    k = next((i for i, v in enumerate(vals) if abs(v) > SIGNAL_TOL), None)
    if k is None:
        return None
    sign = np.sign(vals[k])

    def is_open(t):
        return abs(profile.value(t)) > SIGNAL_TOL

    onset = cands[0] if k == 0 else _bisect(is_open, cands[k - 1], cands[k])

    def is_closed(t):
        return profile.value(t) * sign <= SIGNAL_TOL

    j = next((i for i in range(k + 1, len(cands)) if vals[i] * sign <= SIGNAL_TOL), None)
    end = t_end if j is None else _bisect(is_closed, cands[j - 1], cands[j])
    return onset, end


def time_to_fraction(t, angle, onset: float, end: float, fraction: float = 0.9) -> float:
    """Time from ``onset`` until ``angle`` has moved by ``fraction`` of the
    largest change it makes in [onset, end] (linear between samples); NaN if it
    does not move."""
    t, angle = np.asarray(t, float), np.asarray(angle, float)
    a0 = float(np.interp(onset, t, angle))
    inside = (t > onset) & (t <= end)
    ts = np.concatenate([[onset], t[inside]])
    change = np.abs(np.concatenate([[a0], angle[inside]]) - a0)
    if len(ts) < 2 or change.max() <= 1e-9:
        return float("nan")
    target = fraction * change.max()
    i = int(np.argmax(change >= target))
    t_hit = ts[i - 1] + (target - change[i - 1]) / (change[i] - change[i - 1]) * (ts[i] - ts[i - 1])
    return float(t_hit - onset)


def pump_energy(t, pressure, flow: float) -> float:
    """Energy a constant-flow pump delivers: integral of p Q dt [J] (trapezoids)."""
    return float(np.trapezoid(np.asarray(pressure, float) * flow, np.asarray(t, float)))


def path_deviation(x, y, reference: np.ndarray) -> float:
    """Largest distance of the points (x, y) from the polyline ``reference`` (N x 2) [m]."""
    P = np.column_stack([np.asarray(x, float), np.asarray(y, float)])
    R = np.asarray(reference, float)
    if len(R) == 1:
        return float(np.max(np.linalg.norm(P - R[0], axis=1)))
    a, b = R[:-1], R[1:]
    ab = b - a
    length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    best = np.full(len(P), np.inf)
    for start in range(0, len(P), 512):          # blocks keep memory small for long runs
        p = P[start:start + 512, None, :]
        s = np.clip(np.sum((p - a) * ab, axis=2) / length2, 0.0, 1.0)
        d = np.linalg.norm(p - (a + s[..., None] * ab), axis=2)
        best[start:start + 512] = d.min(axis=1)
    return float(best.max())


def lift_margin(loads: list[np.ndarray]) -> float:
    """Smallest wheel load over its static value (the load at t = 0, settled):
    1 nothing changes, 0 a wheel lifts."""
    return float(min(np.min(np.asarray(f, float)) / float(f[0]) for f in loads))


def statistic(t, values, which: str) -> float:
    values = np.asarray(values, float)
    if which == "min":
        return float(values.min())
    if which == "max":
        return float(values.max())
    if which == "final":
        return float(values[-1])
    if which == "mean":           # time average
        t = np.asarray(t, float)
        span = t[-1] - t[0]
        return float(np.trapezoid(values, t) / span) if span > 0 else float(values[0])
    raise KeyError(which)


def statistic_column(channel: str, which: str) -> str:
    return f"{which}({channel})"


# ---------------------------------------------------------------- metrics of a run

def path_channels(model) -> tuple[str, ...]:
    """The channels of the path followed: the front axle's wheel centres (model.vehicle)."""
    return tuple(f"{w.body}.{a}" for w in model.vehicle.front_axle for a in "xy")


def front_axle_path(run) -> tuple[np.ndarray, np.ndarray]:
    """x, y of the front axle centre (the mean of the front wheel centres) [m]."""
    bodies = [w.body for w in run.model.vehicle.front_axle]
    return tuple(sum(run.channel(f"{b}.{a}") for b in bodies) / len(bodies) for a in "xy")


@lru_cache(maxsize=32)
def _matching(outputs: tuple[str, ...], pattern: str, group: int = 0) -> tuple[str, ...]:
    """The output names that match ``pattern`` (or their ``group``), once per model."""
    rx = re.compile(pattern)
    return tuple(m.group(group) for n in outputs if (m := rx.fullmatch(n)))


def _chambers(model) -> tuple[str, ...]:
    return _matching(tuple(model.output_names), r"p_P\d+_[AB]")


def _pumps(model) -> tuple[str, ...]:
    return _matching(tuple(model.output_names), r"p_(\w+)_pump", 1)


def _wheel_loads(model) -> tuple[str, ...]:
    return _matching(tuple(model.output_names), r"\w+\.Fz")


def _needs_articulation(model):
    art = model.vehicle.articulation
    if art is None:
        return f"model {model.name} has no articulation (its vehicle description names none)"
    if art.valve is None:
        return f"model {model.name} has no valve input of its own for the articulation {art.angle}"
    return None


def _needs_path(model):
    channels = path_channels(model)
    if not channels:
        return f"model {model.name} has no wheels (no front axle path)"
    missing = [c for c in channels if c not in model.output_names]
    return f"model {model.name} has no channel {missing[0]}" if missing else None


def _needs_nonempty(finder, what):
    def check(model):
        return None if finder(model) else f"model {model.name} has no {what}"
    return check


def _turning_radius(run, ctx):
    return turning_radius(*front_axle_path(run), run.channel(run.model.vehicle.articulation.angle))


def _peak_pressure(run, ctx):
    return float(max(np.max(run.channel(n)) for n in _chambers(run.model)))


def _time_to_90(run, ctx):
    art = run.model.vehicle.articulation
    angle, valve = art.angle, art.valve
    window = actuation_window(run.scenario.inputs[valve], run.t, float(run.t[-1]))
    if window is None:
        return float("nan")
    return time_to_fraction(run.t, run.channel(angle), *window)


def _energy_used(run, ctx):
    if not _pumps(run.model):             # a circuit of pump elements (tractor_orbitrol): their power
        return float(np.trapezoid(run.channel("P_pumps"), run.t))
    return sum(pump_energy(run.t, run.channel(f"p_{c}_pump"), run.param(f"circuit.{c}.pump_flow"))
               for c in _pumps(run.model))


def _lateral_deviation(run, ctx):
    ref = ctx.get("reference")
    if ref is None:
        return float("nan")
    return path_deviation(*front_axle_path(run), ref)


def _wheel_lift(run, ctx):
    return lift_margin([run.channel(n) for n in _wheel_loads(run.model)])


@dataclass(frozen=True)
class Metric:
    name: str
    unit: str
    doc: str
    check: Callable          # model -> None, or why the metric does not fit it
    compute: Callable        # (run, context) -> float


METRICS = {m.name: m for m in (
    Metric("turning_radius", "m", "radius of the path of the front axle centre while the articulation "
           "is within 90 % of its largest angle (least-squares circle)",
           lambda m: _needs_articulation(m) or _needs_path(m), _turning_radius),
    Metric("peak_pressure", "Pa", "highest pressure in any cylinder chamber",
           _needs_nonempty(_chambers, "cylinder chamber pressures"), _peak_pressure),
    Metric("time_to_90_articulation", "s", "time from the articulation valve opening until the "
           "articulation has made 90 % of the change it makes before the valve closes or reverses",
           _needs_articulation, _time_to_90),
    Metric("energy_used", "J", "hydraulic energy the pumps delivered (integral of pump pressure x pump "
           "flow, relief losses included)",
           _needs_nonempty(lambda m: _pumps(m) or "P_pumps" in m.output_names, "pumps"), _energy_used),
    Metric("lateral_deviation", "m", "largest distance of the front axle centre from the reference path "
           "(the nominal run's, or a CSV file of x, y)", _needs_path, _lateral_deviation),
    Metric("wheel_lift_margin", "1", "smallest wheel load Fz over its static value (1: unchanged, 0: a "
           "wheel lifts)", _needs_nonempty(_wheel_loads, "wheel loads"), _wheel_lift),
)}


def unavailable(name: str, model) -> str | None:
    """Why metric ``name`` cannot be computed for ``model`` (None: it can)."""
    return METRICS[name].check(model)


def run_results(run, metrics: list[str], channels: dict[str, list[str]], context: dict) -> dict:
    """Metric and statistic values of a run by column name (NaN where undefined)."""
    out = {}
    for name in metrics:
        try:
            out[name] = float(METRICS[name].compute(run, context))
        except (ValueError, FloatingPointError, np.linalg.LinAlgError, ZeroDivisionError):
            out[name] = float("nan")
    for channel, which in channels.items():
        values = run.channel(channel)
        for w in which:
            out[statistic_column(channel, w)] = statistic(run.t, values, w)
    return out
