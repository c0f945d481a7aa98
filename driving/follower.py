"""The path follower: curvature preview plus state feedback in path
coordinates, on the rear axle's centre of the kinematic articulated tractor
(:mod:`.geometry`).

Why the rear axle: the rear wheels are never steered, so the rear axle's
centre B always moves along V2's heading, in either steering mode and in
reverse, and its path curvature is a static function of the steering pair,
kappa_B(gamma, delta).  In path coordinates (lateral error e, + left;
heading error theta, both against the direction of travel) B obeys
e' = sin(theta), theta' = kappa - kappa_path (per metre driven), so the law

    kappa = kappa_path(s + d) - e / L^2 - 2 sin(theta) / L

makes the errors decay critically damped over a distance L, and the
preview d lets the steering start before the path's curvature changes.
Both come from the vehicle, not from a scenario:

* L = (a + b) + |v| T_lock: the wheelbase plus the distance driven while the
  hydraulics take the steering from straight to full lock at their full rate
  (:meth:`Geometry.lock_time`): the errors are corrected no faster than the
  steering can follow;
* d = |v| (T_loop + T_lock / 4): the driver's loop lag (the steering servo's
  time constant plus one sample) and half the time the steering takes to
  half lock (the turns of a vineyard block need half to three quarters of
  the lock), so that a change of curvature is half made when the path's
  curvature changes.  Measured on the headland turn (docs/driving.md):
  T_lock x 0, 1/8, 1/4, 1/2, 1 gave 0.33, 0.22, 0.13, 0.35, 0.86 m of
  largest lateral error.

Pure pursuit (tried first) cuts a tight U turn when its look-ahead is longer
than the turn's diameter (2.6 m here against 2.5 m at 1 m/s: 0.55 m off);
Stanley control needs the front wheels' velocity direction, which the
articulation turns too; MPC would need the hydraulics' lag modelled.  The
curvature becomes the steering pair of the mode (:meth:`Geometry.steering_for`),
saturated at full lock.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .geometry import Geometry
from .path import Path, Projection

__all__ = ["PreviewFollower", "Pose", "rear_axle"]


@dataclass(frozen=True)
class Pose:
    """What the driver sees: the front frame's reference point (x, y) [m] and
    yaw [rad], the articulation ``gamma`` and the mean front angle ``delta``
    [rad], the forward speed ``v`` [m/s]."""

    x: float
    y: float
    yaw: float
    gamma: float
    delta: float
    v: float


def rear_axle(pose: Pose, geometry: Geometry, joint_x: float) -> tuple[float, float, float]:
    """(x, y, yaw) of the rear axle's centre and of V2 (``joint_x`` [m]: the
    articulation's x in V1, the reference point at 0)."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    jx, jy = pose.x + c * joint_x, pose.y + s * joint_x
    yaw2 = pose.yaw - pose.gamma
    return jx - geometry.b * math.cos(yaw2), jy - geometry.b * math.sin(yaw2), yaw2


@dataclass
class PreviewFollower:
    path: Path
    geometry: Geometry
    mode: str = "both"
    loop_lag: float = 0.2                  # [s] the steering servo's time constant + one sample
    distance_min: float | None = None      # [m] L at standstill, default the wheelbase a + b
    station: float = 0.0                   # [m] the last projection's station (tracking)

    def distance(self, v: float) -> float:
        """L [m]: the distance over which the errors decay."""
        base = self.geometry.wheelbase if self.distance_min is None else self.distance_min
        return base + abs(v) * self.geometry.lock_time(self.mode)

    def preview(self, v: float) -> float:
        """d [m]: how far ahead the path's curvature is taken."""
        return abs(v) * (self.loop_lag + 0.25 * self.geometry.lock_time(self.mode))

    def track(self, x: float, y: float, heading: float) -> Projection:
        """The projection of (x, y) near the last station (2 m behind to 4 m ahead of it)."""
        pr = self.path.track(x, y, heading, self.station)
        self.station = pr.s
        return pr

    def curvature(self, pr: Projection, v: float) -> float:
        """kappa [1/m] asked of the rear axle's centre, against its forward heading."""
        s_ahead = pr.s + self.preview(v)
        cusp = next((c for c in self.path.cusps() if c > pr.s + 1e-9), None)
        if cusp is not None:
            s_ahead = min(s_ahead, cusp - 1e-6)      # never preview across a change of direction
        L = self.distance(v)
        kappa = float(self.path.curvature(s_ahead)[0]) - pr.lateral / L**2 - 2.0 * math.sin(pr.heading_error) / L
        return kappa if pr.direction > 0 else -kappa

    def steering(self, pr: Projection, v: float) -> tuple[float, float]:
        """(gamma, delta) [rad] to steer for at projection ``pr``."""
        return self.geometry.steering_for(self.curvature(pr, v), self.mode)
