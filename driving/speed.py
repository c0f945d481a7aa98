"""The speed controller: wheel torque on the torque-driven models.

A PI law on the forward speed v [m/s] of the front frame, with the gains
from the vehicle's mass: the total drive force

    F = m_e (v_set - v) / tau + F_i,      F_i' = m_e (v_set - v) / (4 tau)

(m_e: the mass plus the wheels' spin inertia over r^2, :class:`Geometry`),
split evenly over the driven wheels as torques F r / n.  ``tau`` [s] is the
speed loop's time constant (default 0.5 s: a driver's throttle, five times
the 0.1 s of a 20 Hz sample, slow enough that the wheels do not slip);
the integral (its zero at 1/(4 tau), a well-damped PI) carries rolling
resistance and slopes.  ``force_max`` [N] bounds the drive force (default:
0.6 of the weight, about what agricultural tyres transmit)."""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["SpeedController"]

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
