"""The swept outline of the tractor (and an implement behind it): the plan
outline at every output time, and how far it reaches beyond a vineyard's rows.

The parameter set has no body outline, so the tractor's plan outline is its
four tyres (as for the clearance diameter of :mod:`.turning`): each a
rectangle of the tyre's diameter (2 ``tyre.radius``) along the wheel's
heading and ``tyre_width`` [m] across, about the wheel's centre.  An
implement is a rectangle mounted rigidly on the rear frame (a three-point
hitch): its front edge ``hitch`` [m] behind the rear axle's centre, ``length``
[m] long and ``width`` [m] wide, centred on the rear frame's axis.

* :func:`run_outline` - the outline of a run (its wheel and rear-frame poses).
* :func:`planned_outline` - the same of the kinematic tractor driven exactly
  along a path, with the steering pair of the path's curvature (no lag, no
  slip): what a driver plans for.
* :func:`beyond_rows` - the outline's furthest point beyond the rows' ends
  (into each headland) [m].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from dualsteer.runtime.viewing import TYRE_WIDTH, plan_outline, plan_rectangles

__all__ = ["Implement", "Outline", "TYRE_WIDTH", "run_outline", "planned_outline", "beyond_rows"]



@dataclass(frozen=True)
class Implement:
    """A rigidly mounted implement behind the rear frame: ``length`` and
    ``width`` [m], its front edge ``hitch`` [m] behind the rear axle's centre."""

    length: float
    width: float
    hitch: float = 0.7


@dataclass
class Outline:
    """The plan outline over time: ``parts`` name -> corners (n_times, 4, 2) [m]
    (x, y of the rectangle's corners, in order around it); ``t`` [s] (or the
    station [m] for a planned outline)."""

    t: np.ndarray
    parts: dict

    def points(self) -> np.ndarray:
        """Every corner at every time: (n_times, 4 x parts, 2) [m]."""
        return np.concatenate(list(self.parts.values()), axis=1)

    def extent(self) -> dict:
        """The bounding box [m] of the swept outline: x_min, x_max, y_min, y_max."""
        p = self.points()
        return {"x_min": float(p[..., 0].min()), "x_max": float(p[..., 0].max()),
                "y_min": float(p[..., 1].min()), "y_max": float(p[..., 1].max())}


def _implement(bx, by, yaw2, implement: Implement) -> np.ndarray:
    back = implement.hitch + implement.length / 2             # its centre behind the rear axle's centre
    return plan_rectangles(bx - back * np.cos(yaw2), by - back * np.sin(yaw2), yaw2, implement.length,
                           implement.width)


def run_outline(run, implement: Implement | None = None, tyre_width: float = TYRE_WIDTH) -> Outline:
    """The outline of a run (runtime's :func:`~dualsteer.runtime.viewing.plan_outline`:
    the wheels of the vehicle description, their carriers' headings; the implement
    on the rearmost wheels' carrier behind the rear axle's centre ``rear_x``, ``rear_y``)."""
    mounted = None if implement is None else {"hitch_m": implement.hitch, "length_m": implement.length,
                                              "width_m": implement.width}
    return Outline(np.asarray(run.t, dtype=float), plan_outline(run, tyre_width, mounted))


def planned_outline(path, geometry, mode: str, implement: Implement | None = None,
                    tyre_width: float = TYRE_WIDTH, step: float = 0.05) -> Outline:
    """The outline of the kinematic tractor whose rear axle's centre runs exactly
    along ``path`` (every ``step`` [m]) with the steering pair of the path's
    curvature in ``mode`` (:meth:`Geometry.steering_for`); the wheels on the axles'
    lines ``track`` / 2 to each side, the front pair at the bicycle angle."""
    s = np.linspace(0.0, path.length, max(2, int(math.ceil(path.length / step)) + 1))
    bx, by, yaw2 = np.empty(len(s)), np.empty(len(s)), np.empty(len(s))
    gamma, delta = np.empty(len(s)), np.empty(len(s))
    for k, sk in enumerate(s):
        x, y, tangent, kappa, direction = path.pose_at(float(sk))
        bx[k], by[k] = x, y
        yaw2[k] = tangent if direction > 0 else tangent + math.pi
        # on a reversing piece the curvature along the direction of travel turns the other way
        gamma[k], delta[k] = geometry.steering_for(kappa if direction > 0 else -kappa, mode)
    g = geometry
    jx, jy = bx + g.b * np.cos(yaw2), by + g.b * np.sin(yaw2)
    yaw1 = yaw2 + gamma
    fx, fy = jx + g.a * np.cos(yaw1), jy + g.a * np.sin(yaw1)
    half = g.track / 2
    diameter = 2 * g.wheel_radius
    parts = {}
    for name, (cx, cy, yaw, heading) in {"FL": (fx, fy, yaw1, yaw1 + delta), "FR": (fx, fy, yaw1, yaw1 + delta),
                                         "BL": (bx, by, yaw2, yaw2), "BR": (bx, by, yaw2, yaw2)}.items():
        side = half if name.endswith("L") else -half
        parts[f"wheel {name}"] = plan_rectangles(cx - side * np.sin(yaw), cy + side * np.cos(yaw), heading, diameter,
                                             tyre_width)
    if implement is not None:
        parts["implement"] = _implement(bx, by, yaw2, implement)
    return Outline(s, parts)


def beyond_rows(outline: Outline, vineyard) -> dict:
    """How far [m] the swept outline reaches beyond the rows' ends of a
    vineyard block (rows along x from 0 to ``length``) into the headlands the
    path turns in: ``far_end_m`` (x > length; a block of 2 rows or more),
    ``near_end_m`` (x < 0; 3 rows or more), ``beyond_rows_m`` the larger; where
    (``..._at``: the time or station and the part).  A headland without a turn is
    not counted (the run may leave the last row there)."""
    ends = (("far_end_m", 1.0, vineyard.length), ("near_end_m", -1.0, 0.0))[:max(0, min(2, vineyard.rows - 1))]
    best = {"far_end_m": None, "far_end_at": None, "near_end_m": None, "near_end_at": None}
    for end, sign, edge in ends:
        reach, where = -math.inf, None
        for name, corners in outline.parts.items():
            d = sign * (corners[..., 0] - edge)
            k = int(np.argmax(np.max(d, axis=1)))
            if d[k].max() > reach:
                reach, where = float(d[k].max()), {"t": float(outline.t[k]), "part": name}
        best[end] = reach
        best[end.replace("_m", "_at")] = where
    reaches = [best[end] for end, _, _ in ends]
    best["beyond_rows_m"] = max(reaches) if reaches else None
    return best
