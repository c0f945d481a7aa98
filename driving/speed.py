"""The speed controllers: wheel torque on the torque-driven models, the hand
throttle (the governor's set speed) on the driveline model.

A PI law on the forward speed v [m/s] of the front frame, with the gains
from the vehicle's mass: the total drive force

    F = m_e (v_set - v) / tau + F_i,      F_i' = m_e (v_set - v) / (4 tau)

(m_e: the mass plus the wheels' spin inertia over r^2, :class:`Geometry`),
split evenly over the driven wheels as torques F r / n.  ``tau`` [s] is the
speed loop's time constant (default 0.5 s: a driver's throttle, five times
the 0.1 s of a 20 Hz sample, slow enough that the wheels do not slip);
the integral (its zero at 1/(4 tau), a well-damped PI) carries rolling
resistance and slopes.  ``force_max`` [N] bounds the drive force (default:
0.6 of the weight, about what agricultural tyres transmit).

On the driveline model (tractor_driveline, docs/driveline.md) the driver sets
the engine speed the governor holds, as a driver moves the hand throttle
(:class:`ThrottleController`): the engine speed of the set travel speed
through the gear, the axle and the tyre radius (``ratio`` [rad/s per m/s]),
corrected by an integral of the speed error over ``tau`` [s] (default 1 s)
that carries the governor's droop and the tyres' slip, within
[0, ``engine_speed_max``]."""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["SpeedController", "ThrottleController"]

GRAVITY = 9.80665


@dataclass
class SpeedController:
    mass: float                 # [kg] effective mass m_e
    wheel_radius: float         # [m]
    wheels: int = 4             # driven wheels
    tau: float = 0.5            # [s]
    force_max: float | None = None
    integral: float = field(default=0.0)
    saturated: bool = field(default=False)      # the last torque: at the force limit, pushing toward the set speed

    def __post_init__(self):
        if self.force_max is None:
            self.force_max = 0.6 * self.mass * GRAVITY

    def torque(self, v_set: float, v: float, dt: float) -> float:
        """The torque [N m] on each driven wheel for the next ``dt`` [s]."""
        error = v_set - v
        force = self.mass * error / self.tau + self.integral
        limit = self.force_max
        if abs(force) < limit:          # anti-windup: integrate only while not saturated
            self.integral += self.mass * error / (4 * self.tau) * dt
        self.saturated = abs(force) >= limit and force * error > 0
        force = max(-limit, min(limit, force))
        return force * self.wheel_radius / self.wheels


@dataclass
class ThrottleController:
    ratio: float                # [rad/s per m/s] engine speed per travel speed (gear x axle / tyre radius)
    engine_speed_max: float     # [rad/s] the hand throttle's end (the governor's highest setting)
    tau: float = 1.0            # [s]
    integral: float = field(default=0.0)        # [m/s]
    saturated: bool = field(default=False)      # the last setting: at an end, short of the set speed

    @classmethod
    def of(cls, params) -> ThrottleController:
        """The hand throttle of a driveline parameter set (docs/driveline.md): engine speed
        per travel speed through the selected gear, the rear axle and the tyre radius; the
        throttle's end at the governor's no-load speed above the rated speed."""
        ratio = (params.get("driveline.gearbox_ratio") * params.get("driveline.rear.axle_ratio")
                 / params.get("tyre.radius"))
        return cls(ratio, params.get("engine.rated_speed") * (1 + params.get("engine.governor_droop")))

    @property
    def top_speed(self) -> float:
        """[m/s] the travel speed at the throttle's end in the selected gear (no slip)."""
        return self.engine_speed_max / self.ratio

    def engine_speed(self, v_set: float, v: float, dt: float) -> float:
        """The governor's set speed [rad/s] for the next ``dt`` [s]."""
        error = v_set - v
        wanted = self.ratio * (v_set + self.integral)
        setting = max(0.0, min(self.engine_speed_max, wanted))
        self.saturated = setting != wanted and (wanted - setting) * error > 0
        if not self.saturated:          # anti-windup: integrate only while the throttle can follow
            self.integral += error / self.tau * dt
        return setting
