"""What a model's drive can do for the driver, checked against a path before
anything runs (one line saying where on the path and why), and watched while
it runs (a terminal event: the run kept and marked).

* A path needs a model the driver can drive: the articulated tractor's frames
  (states ``V1_x``, ``V1_y``, ``V1_yaw``, ``gamma``, the hubs' ``delta_FL``,
  ``delta_FR``) and wheel torques (``T_FL`` ...).  The toy arm has neither.
* Reversing: the torque-driven models reverse (a wheel torque is a drive (+)
  or brake (-) torque: the manifest's inputs); a model whose drive gives only
  forward torque (``Drive.reverses`` False: a driveline without a reverse
  gear) is refused for a path with a reversing piece, naming the piece.
* Speed: the speed controller's drive force is limited to 0.6 of the weight
  (:mod:`.speed`); the models have no rolling resistance, so what it must
  overcome is the slope along the direction of travel, m g sin(grade), on
  the terrain models' plane (``terrain.slope``, ``terrain.slope_heading``:
  grade = atan(tan(slope) cos(travel - slope_heading)), travel the path's
  tangent: the way the vehicle moves, forward or in reverse).  A piece climbing
  steeper than the limit allows is refused naming it.  What cannot be known
  before (a bump, the tyres' grip) is watched while running:
  :class:`StallWatch`, a terminal event ``speed-unreachable`` when the drive
  force has been at its limit for :data:`STALL_SECONDS` with the speed still
  more than :data:`STALL_SPEED` short of the set speed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from dualsteer.runtime.files import ScenarioError

from .speed import GRAVITY, ThrottleController

__all__ = ["Drive", "STALL_SECONDS", "STALL_SPEED", "StallWatch", "check_drivable", "check_drive"]

DRIVER_STATES = ("V1_x", "V1_y", "V1_yaw", "V1_vx", "gamma", "delta_FL", "delta_FR")
TORQUES = ("T_FL", "T_FR", "T_BL", "T_BR")
FORCE_SHARE = 0.6            # the speed controller's drive-force limit over the weight (speed.py)
STALL_SECONDS = 5.0          # [s] at the force limit: 0.6 g takes any set speed (<= 20 m/s) there in 3.4 s
STALL_SPEED = 0.1            # [m/s] short of the set speed (issue 23's speed tolerance)


@dataclass(frozen=True)
class Drive:
    """A model's drive as the driver sees it: ``torques`` (the wheel torque
    inputs), ``reverses`` (signed torques), ``kind`` (words for messages)."""

    torques: tuple
    reverses: bool = True
    kind: str = "wheel torques"
    throttle: bool = False          # the driveline: the driver sets the engine speed, the gear is fixed

    @classmethod
    def of(cls, model) -> Drive:
        torques = tuple(n for n in TORQUES if n in model.input_names)
        if "engine_speed_set" in model.input_names:     # the driveline: a forward gear and the hand throttle
            return cls(torques, reverses=False, kind="a forward gear driven by the engine's hand throttle",
                       throttle=True)
        return cls(torques)


def check_drivable(driven, model) -> Drive:
    """Refuse a model the driver cannot drive (one line naming the scenario's key 'model')."""
    missing = [s for s in DRIVER_STATES if s not in model.state_index]
    drive = Drive.of(model)
    if missing or not drive.torques:
        what = f"states {', '.join(missing)}" if missing else "wheel torque inputs (T_FL, T_FR, T_BL, T_BR)"
        raise ScenarioError(f"{driven.where}: key 'model': model {model.name} cannot drive a path (it has no "
                            f"{what}); allowed: a tractor model (tractor, tractor_orbitrol, tractor_terrain, ...)")
    return drive


def _grade(params) -> tuple[float, float] | None:
    """(slope, slope_heading) [rad] of the terrain's plane, or None on level ground / without terrain."""
    try:
        slope, heading = float(params.get("terrain.slope")), float(params.get("terrain.slope_heading"))
    except KeyError:
        return None
    return (slope, heading) if slope != 0.0 else None


def check_drive(driven, path, drive: Drive, params, geometry) -> None:
    """Refuse, before running, a reversing piece the drive cannot drive and a
    piece climbing steeper than the drive-force limit holds (one line: where, why)."""
    key = "vineyard" if driven.vineyard is not None else "path"
    if not drive.reverses:
        for j, piece in enumerate(path.pieces):
            if piece.direction < 0:
                raise ScenarioError(f"{driven.where}: key '{key}': {path.describe(j)} is driven in reverse; "
                                    f"the drive of model {params.model.name} ({drive.kind}) does not reverse")
    if drive.throttle:
        _check_top_speed(driven, params)
    plane = _grade(params)
    if plane is None:
        return
    slope, slope_heading = plane
    force = FORCE_SHARE * geometry.mass * GRAVITY          # the speed controller's limit (its effective mass)
    share = force / (geometry.body_mass * GRAVITY)         # of the weight the slope pulls back
    limit = math.degrees(math.asin(min(1.0, share)))
    for j, piece in enumerate(path.pieces):
        s = np.linspace(path.starts[j], path.starts[j] + piece.length, max(2, int(piece.length / 0.1) + 1))
        worst = -math.inf
        for sk in s:
            sk = min(float(sk), path.starts[j] + piece.length * (1 - 1e-9))    # inside the piece, not the next
            _x, _y, travel, _k, _direction = path.pose_at(sk)               # the tangent: the way it moves
            worst = max(worst, math.atan(math.tan(slope) * math.cos(travel - slope_heading)))
        if math.sin(worst) > share:
            raise ScenarioError(
                f"{driven.where}: key '{key}': {path.describe(j)} climbs {math.degrees(worst):.3g} deg (terrain.slope "
                f"{math.degrees(slope):.3g} deg); the drive force is limited to {force / 1e3:.3g} kN "
                f"({FORCE_SHARE:g} x "
                f"the weight with the wheels' spin inertia), which holds no more than {limit:.3g} deg "
                f"(the model has no rolling resistance)")


def _check_top_speed(driven, params) -> None:
    """Refuse a set speed above what the engine reaches in the selected gear (the
    throttle's end over the gear, axle and tyre radius; no slip)."""
    throttle = ThrottleController.of(params)
    top = throttle.top_speed
    profile = driven.speed
    for station, v in zip(profile.stations, profile.speeds):
        if abs(v) > top * (1 + 1e-9):
            where = f"from s = {station:.4g} m " if len(profile.stations) > 1 else ""
            raise ScenarioError(
                f"{driven.where}: key 'speed': the set speed {abs(v):.3g} m/s {where}is above the top speed "
                f"{top:.3g} m/s of model {params.model.name} in its selected gear (driveline.gearbox_ratio "
                f"{params.get('driveline.gearbox_ratio'):.4g}: the engine's highest governed speed "
                f"{throttle.engine_speed_max:.4g} rad/s over {throttle.ratio:.4g} rad/s per m/s); "
                f"allowed: up to {top:.3g} m/s, or a higher gear")


class StallWatch:
    """The terminal event's state: the driver tells it each sample whether the
    drive force was at its limit and how far the speed was from the set speed;
    after :data:`STALL_SECONDS` at the limit and more than :data:`STALL_SPEED`
    short, ``message`` says where and why (and the event fires)."""

    def __init__(self, force_max: float, seconds: float = STALL_SECONDS, speed: float = STALL_SPEED,
                 limit: str | None = None):
        self.force_max, self.seconds, self.speed = force_max, seconds, speed
        self.limit = limit or f"the drive-force limit ({force_max / 1e3:.3g} kN)"   # words for the message
        self.since: float | None = None
        self.message: str | None = None
        self.at = math.inf                 # [s] the sample at which it was found

    def sample(self, t: float, station: float, v: float, v_set: float, saturated: bool) -> None:
        short = abs(v_set - v) > self.speed
        if not (saturated and short):
            self.since = None
            return
        if self.since is None:
            self.since = t
        if t - self.since >= self.seconds - 1e-9 and self.message is None:
            self.at = t
            self.message = (f"the set speed {abs(v_set):.3g} m/s is not reached: at s = {station:.4g} m "
                            f"(t = {t:.4g} s) "
                            f"the speed is {v:.3g} m/s after {t - self.since:.3g} s at {self.limit}")

    def event(self):
        from dualsteer.runtime.solvers import Event
        return Event("speed-unreachable", lambda t, y, yp, out: t >= self.at, direction=1, terminal=True,
                     message=lambda t, out: self.message or "speed-unreachable")
