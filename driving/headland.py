"""The narrowest headland: per steering mode and turn pattern, the narrowest
headland in which the tractor (and an implement mounted behind it) turns
from one row into the row ``skip`` over at a set speed, driven closed loop
(docs/driving.md, "The narrowest headland").

**The criterion.**  A closed-loop run of one turn (the last 3 m of a row,
the turn of radius R, ``settle`` m of the target row) *succeeds* when it
completes and ends on the target row's centre line within ``lateral`` [m],
``heading`` [rad] and ``speed`` [m/s] (issue 23: 0.1 m, 2 deg, 0.1 m/s).
The headland it needs, m(R), is the furthest point of the swept outline of
tractor and implement (:mod:`.outline`) beyond the rows' end.  A headland of
width H is enough for the mode and pattern when some turn radius R of the
pattern succeeds with m(R) <= H; the narrowest headland is therefore

    H* = min over R of m(R), among the succeeding runs,

over the radii the pattern allows: from the mode's smallest radius (or w / 2
for an omega or three-point turn of width w = skip x spacing, which need
w <= 2R) to w / 2 for a U turn (which needs w >= 2R), to twice the lower end
otherwise.

**The search.**  m(R) is not monotone in R (measured, U turn in mode both:
2.68, 2.56, 2.62 m at R = 0.95, 1.05, 1.25 m: at full lock the follower has
no curvature left to correct and the outline swings out; a wide turn reaches
further by its radius), so the width is not a bisection over the radius that
plans it.  The search brackets the minimum by a scan (``scan`` radii evenly
over the range) and narrows the bracket by golden-section steps (the
bisection of a minimum: one run per step) until it is narrower than
``tolerance`` [m] of radius.  A bisection on H itself asks the same question
("is min m(R) <= H?") and needs the same runs for each H.

The cases run on a Dask cluster of the sweep machinery
(``dualsteer.studies.sweep.connect``: one task per mode and pattern) with
``workers`` > 1, in this process otherwise.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .outline import TYRE_WIDTH, Implement, beyond_rows, planned_outline, run_outline

__all__ = ["HeadlandCase", "HeadlandRun", "HeadlandResult", "Targets", "radius_range", "turn_run", "search",
           "START_BEFORE_END"]

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
START_BEFORE_END = 3.0        # [m] of the row driven before the turn (rear axle's centre to the row's end)


@dataclass(frozen=True)
class Targets:
    """Where a turn must end: on the target row's centre line within
    ``lateral`` [m], ``heading`` [rad], at the set speed within ``speed`` [m/s]."""

    lateral: float = 0.1
    heading: float = math.radians(2.0)
    speed: float = 0.1


@dataclass(frozen=True)
class HeadlandCase:
    """One search: ``mode`` and ``pattern`` with the study's settings (plain data: sent to a Dask worker)."""

    mode: str
    pattern: str
    params: object                 # ParameterSet (model tractor)
    spacing: float                 # [m]
    skip: int
    speed: float                   # [m/s]
    implement: Implement | None
    tyre_width: float = TYRE_WIDTH
    settle: float = 10.0           # [m] of the target row driven after the turn
    tolerance: float = 0.05        # [m] of radius: the search's bracket at the end
    scan: int = 5
    targets: Targets = Targets()
    backend: str = "numba"
    rate: float = 20.0             # [Hz]

    @property
    def width(self) -> float:
        return self.skip * self.spacing


@dataclass
class HeadlandRun:
    """One closed-loop turn of radius ``radius`` [m]: whether it succeeded, the
    headland it needed ``needed_m`` (m(R)) and its kinematic plan ``planned_m``,
    its final errors and wall time."""

    mode: str
    pattern: str
    radius: float
    complete: bool
    succeeded: bool
    needed_m: float
    planned_m: float
    furthest_part: str
    lateral_m: float
    heading_rad: float
    speed_m_s: float
    max_lateral_m: float
    simulated_s: float
    wall_s: float
    why: str = ""
    outline: object = field(default=None, repr=False)    # the swept outline's corner traces (for the figure)
    path_xy: object = field(default=None, repr=False)


@dataclass
class HeadlandResult:
    """A mode and pattern's answer: the narrowest headland ``width_m`` [m] (NaN
    when no radius succeeded) at ``radius_m``, the ``runs`` it took, ``wall_s``."""

    mode: str
    pattern: str
    width_m: float
    radius_m: float
    best: HeadlandRun | None
    runs: list
    wall_s: float
    why: str = ""

    @property
    def feasible(self) -> bool:
        return self.best is not None


def radius_range(case: HeadlandCase, geometry) -> tuple[float, float] | str:
    """(R_lo, R_hi) [m] the pattern allows in the mode, or why none."""
    r_min = geometry.min_radius(case.mode)
    w = case.width
    if case.pattern == "U":
        if 2 * r_min > w + 1e-9:
            return (f"a U turn into the row {case.skip} over ({w:g} m) needs a radius <= {w / 2:.3g} m; "
                    f"{case.mode} steering turns no tighter than {r_min:.3g} m")
        return r_min * (1 + 1e-6), w / 2
    lo = max(r_min * (1 + 1e-6), w / 2)
    return lo, 2 * lo


def _duration(case: HeadlandCase, path) -> float:
    cusps = len(path.cusps())
    turn = path.length - 2 * case.settle       # the rows are settle long; the run starts 3 m before the end
    distance = START_BEFORE_END + turn + case.settle
    # a stop and a start at each change of direction (braking at 0.5 m/s^2 from the set speed: v / 0.5 s more)
    return round(distance / case.speed + cusps * (case.speed / 0.5 + 0.5) + 2.0, 2)


def turn_run(case: HeadlandCase, radius: float) -> HeadlandRun:
    """One closed-loop turn of ``radius`` [m] (a vineyard of two rows ``settle``
    long, started 3 m before the first row's end)."""
    from dualsteer.runtime.errors import InputError

    from .geometry import Geometry
    from .run import simulate_driven
    from .scenario import load_driven_scenario
    from .vineyard import Vineyard

    params = case.params
    geometry = Geometry.of(params)
    joint_x = float(params.get("points.articulation")[0])
    length = case.settle
    reach = geometry.b - joint_x
    vineyard = Vineyard(case.spacing, length, 2, 1e3, case.pattern, radius, case.skip)
    path = vineyard.path()
    planned = beyond_rows(planned_outline(path, geometry, case.mode, case.implement, case.tyre_width),
                          vineyard)["far_end_m"]
    table = {"name": f"headland_{case.mode}_{case.pattern}", "model": params.model.name,
             "duration": _duration(case, path), "output_rate": 20.0,
             "initial": {"speed": case.speed, "position": [length - START_BEFORE_END + reach, 0.0]},
             "vineyard": {"spacing": case.spacing, "length": length, "rows": 2, "headland": 1e3,
                          "turn": case.pattern, "radius": radius, "skip": case.skip},
             "speed": {"set": case.speed}, "driver": {"mode": case.mode, "rate": case.rate},
             "solver": {"rtol": 1e-5, "atol": 1.0, "max_step": 0.02}}
    tic = time.perf_counter()
    try:
        run = simulate_driven(load_driven_scenario(table), params, backend=case.backend)
    except InputError as exc:
        return HeadlandRun(case.mode, case.pattern, radius, False, False, math.nan, planned, "", math.nan, math.nan,
                           math.nan, math.nan, 0.0, time.perf_counter() - tic, why=str(exc).split(": ", 1)[-1])
    wall = time.perf_counter() - tic
    outline = run_outline(run, case.implement, case.tyre_width)
    beyond = beyond_rows(outline, vineyard)
    final = run.driving["final"]
    t = case.targets
    errors = []
    if not run.complete:
        errors.append(f"the run stopped at t = {run.failure['time']:.3g} s: {run.failure['cause']}")
    if not abs(final["lateral_error_m"]) <= t.lateral:
        errors.append(f"ends {final['lateral_error_m']:+.3f} m off the row (allowed {t.lateral:g} m)")
    if not abs(final["heading_error_rad"]) <= t.heading:
        errors.append(f"ends {math.degrees(final['heading_error_rad']):+.2f} deg off the row's heading "
                      f"(allowed {math.degrees(t.heading):.3g} deg)")
    if not abs(final["speed_error_m_s"]) <= t.speed:
        errors.append(f"ends {final['speed_error_m_s']:+.3f} m/s off the set speed (allowed {t.speed:g} m/s)")
    result = HeadlandRun(case.mode, case.pattern, radius, run.complete, not errors, beyond["far_end_m"], planned,
                         beyond["far_end_at"]["part"] if beyond["far_end_at"] else "",
                         final["lateral_error_m"], final["heading_error_rad"], final["speed_error_m_s"],
                         run.driving["max_abs_lateral_error_m"], float(run.t[-1]), wall, why="; ".join(errors))
    result.outline = {name: corners[::5] for name, corners in outline.parts.items()}    # every 0.25 s
    result.path_xy = np.column_stack(path.position(np.linspace(0.0, path.length, 400)))
    return result


def search(case: HeadlandCase) -> HeadlandResult:
    """The narrowest headland of one mode and pattern (the module's criterion and search)."""
    from .geometry import Geometry

    tic = time.perf_counter()
    geometry = Geometry.of(case.params)
    span = radius_range(case, geometry)
    if isinstance(span, str):
        return HeadlandResult(case.mode, case.pattern, math.nan, math.nan, None, [], time.perf_counter() - tic,
                              why=span)
    lo, hi = span
    runs: dict = {}

    def needed(r: float) -> float:
        key = round(r, 9)
        if key not in runs:
            runs[key] = turn_run(case, r)
        run = runs[key]
        return run.needed_m if run.succeeded else math.inf

    if hi - lo <= case.tolerance:
        radii = np.array([lo, hi]) if hi > lo else np.array([lo])
    else:
        radii = np.linspace(lo, hi, max(case.scan, 3))
    values = [needed(r) for r in radii]
    k = int(np.argmin(values))
    if math.isfinite(values[k]) and len(radii) >= 3:
        a, b = radii[max(k - 1, 0)], radii[min(k + 1, len(radii) - 1)]
        c, d = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
        fc, fd = needed(c), needed(d)
        while b - a > case.tolerance:
            if fc <= fd:
                b, d, fd = d, c, fc
                c = b - GOLDEN * (b - a)
                fc = needed(c)
            else:
                a, c, fc = c, d, fd
                d = a + GOLDEN * (b - a)
                fd = needed(d)
    done = sorted(runs.values(), key=lambda r: r.radius)
    good = [r for r in done if r.succeeded]
    wall = time.perf_counter() - tic
    if not good:
        why = "; ".join(sorted({r.why for r in done}))
        return HeadlandResult(case.mode, case.pattern, math.nan, math.nan, None, done, wall,
                              why=f"no turn of radius {lo:.3g} to {hi:.3g} m succeeded: {why}")
    best = min(good, key=lambda r: r.needed_m)
    return HeadlandResult(case.mode, case.pattern, best.needed_m, best.radius, best, done, wall)
