"""The driver: what a tractor driver commands, sampled at a controller rate.

Each sample (every ``dt`` = 1 / rate seconds) the driver reads the pose,
asks the path follower (:mod:`.follower`) for a steering pair (gamma,
delta) and the speed controller (:mod:`.speed`) for the wheel torque, and
turns the steering pair into the circuit's inputs:

* simple circuit (model ``tractor``): the valve signals are rate commands
  (an open valve moves the cylinders at about the pump flow over their swept
  area), so each valve gets a proportional law on its angle's error,
  ``valve = sat((angle_ref - angle) / (rate_max T_c))``, with ``rate_max``
  the hydraulics' full rate (:class:`Geometry`) and ``T_c = 3 dt``: the
  sampled loop on an integrator then settles without overshoot (its pole at
  1 - dt / T_c = 0.67).
* orbitrol circuit (``tractor_orbitrol``): the orbitrol meters oil in
  proportion to the steering wheel's turn, so the wheel's rate is the
  command: ``theta' = sat((delta_ref - delta) / (g T_c))`` with ``g`` the
  front steering per wheel angle (displacement over the cylinders' swept
  area per radian) and the saturation a driver's 1 turn/s (or the pump);
  the articulation follows the front wheels by the circuit's own controller.

Every command is held continuous: over each sample interval an input runs
linearly from its last value to the new one (a ramp).  So the state at a
sample is consistent for the new inputs too (the inputs do not jump), which
is what lets a solver continue (numba) or restart (CasADi) there without a
new consistent initialisation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .drive import StallWatch
from .follower import Pose, PreviewFollower, rear_axle
from .geometry import Geometry
from .path import Path, wrap
from .speed import SpeedController, ThrottleController

__all__ = ["Driver", "SpeedProfile", "Sample", "LOG_CHANNELS", "set_speed", "next_cusp"]

LOG_CHANNELS = {"path_s": "m", "path_lateral_error": "m", "path_heading_error": "rad", "speed_set": "m/s",
                "speed_error": "m/s", "gamma_ref": "rad", "delta_ref": "rad"}


@dataclass(frozen=True)
class SpeedProfile:
    """The set speed [m/s] (> 0; the path's direction gives the sign) against
    the station: ``stations`` [m] and ``speeds``, linear between them, held
    outside; one speed for a constant set speed.  ``decel`` [m/s^2]: how hard
    the driver slows for a change of direction."""

    stations: tuple[float, ...]
    speeds: tuple[float, ...]
    decel: float = 0.5

    @classmethod
    def constant(cls, v: float) -> SpeedProfile:
        return cls((0.0,), (float(v),))

    def at(self, s: float) -> float:
        return float(np.interp(s, self.stations, self.speeds))


@dataclass
class Sample:
    """One sample of the driver: its inputs (reached at the end of the sample
    interval), what it saw (LOG_CHANNELS) and the inputs before (``previous``)."""

    t: float
    inputs: dict
    log: dict
    previous: dict = field(default_factory=dict)


@dataclass
class Driver:
    """Drives ``path`` at ``speed`` with the steering ``mode`` on a model with
    ``circuit`` "simple" (valve inputs) or "orbitrol" (steering wheel)."""

    path: Path
    geometry: Geometry
    speed: SpeedProfile
    joint_x: float                   # [m] articulation's x in V1
    state_index: dict
    input_names: tuple
    circuit: str = "simple"
    mode: str = "both"
    rate: float = 20.0               # [Hz]
    distance_min: float | None = None   # [m] the follower's L at standstill (default a + b)
    samples: list = field(default_factory=list)
    throttle: ThrottleController | None = None   # the driveline model: the hand throttle, not wheel torques

    def __post_init__(self):
        self.follower = PreviewFollower(self.path, self.geometry, self.mode, loop_lag=self.time_constant + self.dt,
                                        distance_min=self.distance_min)
        driven = sum(1 for n in ("T_FL", "T_FR", "T_BL", "T_BR") if n in self.input_names)
        self.speed_loop = SpeedController(self.geometry.mass, self.geometry.wheel_radius, wheels=driven)
        self.last = {n: 0.0 for n in self.input_names}
        limit = None
        if self.throttle is not None:
            limit = f"the hand throttle's end ({self.throttle.engine_speed_max:.4g} rad/s engine speed)"
        self.stall = StallWatch(self.speed_loop.force_max, limit=limit)

    @property
    def dt(self) -> float:
        return 1.0 / self.rate

    @property
    def time_constant(self) -> float:
        return 6.0 * self.dt

    def pose(self, y) -> Pose:
        i = self.state_index
        delta = 0.5 * (y[i["delta_FL"]] + y[i["delta_FR"]])
        return Pose(float(y[i["V1_x"]]), float(y[i["V1_y"]]), float(y[i["V1_yaw"]]), float(y[i["gamma"]]),
                    float(delta), float(y[i["V1_vx"]]))

    def command(self, t: float, y) -> Sample:
        """The inputs from ``t`` to the next sample (their values at its end)."""
        pose = self.pose(y)
        bx, by, yaw2 = rear_axle(pose, self.geometry, self.joint_x)
        pr = self.follower.track(bx, by, yaw2)
        cusp = next_cusp(self.path, pr.s)
        if cusp is not None and cusp - pr.s < 0.15:      # at a change of direction: go on beyond it
            self.follower.station = cusp
            pr = self.path.track(bx, by, yaw2, cusp, behind=0.0, ahead=1.0)
            self.follower.station = pr.s
        gamma_ref, delta_ref = self.follower.steering(pr, pose.v)
        v_set = set_speed(self.path, self.speed, pr.s, pr.direction)
        new = {}
        if self.throttle is not None:
            new["engine_speed_set"] = self.throttle.engine_speed(v_set, pose.v, self.dt)
            self.stall.sample(float(t), pr.s, pose.v, v_set, self.throttle.saturated)
        else:
            torque = self.speed_loop.torque(v_set, pose.v, self.dt)
            self.stall.sample(float(t), pr.s, pose.v, v_set, self.speed_loop.saturated)
            for n in ("T_FL", "T_FR", "T_BL", "T_BR"):
                if n in self.input_names:
                    new[n] = torque
        tc = self.time_constant
        g = self.geometry
        if self.circuit == "orbitrol":
            rate = (delta_ref - pose.delta) / (g.steer_per_wheel * tc)
            rate = max(-g.wheel_rate_max, min(g.wheel_rate_max, rate))
            new["steering_wheel"] = self.last.get("steering_wheel", 0.0) + rate * self.dt
        else:
            new["valve_central"] = _sat((gamma_ref - pose.gamma) / (g.gamma_rate * tc))
            new["valve_front"] = _sat((delta_ref - pose.delta) / (g.delta_rate * tc))
        log = {"path_s": pr.s, "path_lateral_error": pr.lateral, "path_heading_error": float(wrap(pr.heading_error)),
               "speed_set": v_set, "speed_error": pose.v - v_set, "gamma_ref": gamma_ref, "delta_ref": delta_ref}
        sample = Sample(float(t), new, log)
        self.samples.append(sample)
        return sample


def next_cusp(path: Path, s: float) -> float | None:
    """The first change of direction [m] at or after station ``s``, if any."""
    return next((c for c in path.cusps() if c > s - 1e-9), None)


def set_speed(path: Path, speed: SpeedProfile, s: float, direction: int) -> float:
    """The signed set speed [m/s] at station ``s``: the profile's, slowed to stop
    at the next change of direction (sqrt(2 decel d), at least 0.3 m/s)."""
    v = speed.at(s)
    cusp = next_cusp(path, s)
    if cusp is not None:
        v = min(v, max(0.3, math.sqrt(2 * speed.decel * max(cusp - s, 0.0))))
    return direction * v


def _sat(x: float) -> float:
    return max(-1.0, min(1.0, x))
