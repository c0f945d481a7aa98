"""The controller between front and central steering (the seed's missing
"control system ... that would track the steering wheel rotation and open the
switch valve accordingly").

It drives the articulation's switch valve with a proportional signal so that
the articulation angle ``gamma`` follows a reference made of the driver's
steering-wheel angle and the front wheels' steering angle:

    gamma_ref = wheel_gain * theta + follow_ratio * (delta_FL + delta_FR) / 2
    e = gamma_ref - gamma
    u_raw = kp * e + ki * z,      z' = e - (u_raw - u) / (ki * windup_time)
    u = sat(u_raw)                 (C2 saturation at -1 and +1, smoothed over saturation_width)

Two modes by numbers alone (no regeneration): ``follow_ratio = r`` and
``wheel_gain = 0``: the articulation follows the front steering at the ratio
``r`` (the default, r = 1: both halves of the tractor turn together);
``follow_ratio = 0`` and ``wheel_gain = g``: the articulation is commanded
from the steering wheel directly (``g`` rad of articulation per rad of wheel).
``z`` is the PI integrator with back-calculation anti-windup (the valve
saturates whenever the articulation lags a fast wheel), a DAE state
``z_<name>`` [rad s]; the signal is published under the element's name for
the switch valve (``signal = "<name>"`` in the circuit data).
"""
from __future__ import annotations

import sympy.physics.mechanics as me

from ... import smooth
from ..network import Network
from .base import Element


def saturation(u, width):
    """u for -1 + width <= u <= 1; -1 below -1 and +1 above 1 + width; C2 in the two
    smoothing intervals (-1, -1 + width) and (1, 1 + width)."""
    return smooth.ramp(u + 1, width) - smooth.ramp(u - 1, width) - 1


class ArticulationController(Element):
    type = "articulation_controller"
    doc = "PI controller of the articulation from the steering wheel and the front steering"
    ports = ()
    parameters = {
        "wheel_gain": ("rad/rad", "articulation reference per steering-wheel angle"),
        "follow_ratio": ("1", "articulation reference per front steering angle"),
        "kp": ("1/rad", "proportional gain"),
        "ki": ("1/(rad s)", "integral gain"),
        "windup_time": ("s", "time constant of the anti-windup back-calculation"),
        "saturation_width": ("1", "smoothing of the signal's saturation at -1 and +1"),
    }
    options = {"input": ((), "steering_wheel"), "angle": ((), "gamma"),
               "front": ((), ("delta_FL", "delta_FR"))}

    def build(self, net: Network) -> None:
        p = {k: self.p(net, k) for k in self.parameters}
        asm = net.asm
        theta = asm.add_input(self.option["input"], "rad",
                              "steering-wheel angle (+: counter-clockwise seen by the driver, a left turn)")
        front = [me.dynamicsymbols(name) for name in self.option["front"]]
        gamma = me.dynamicsymbols(self.option["angle"])
        reference = p["wheel_gain"] * theta + p["follow_ratio"] * sum(front) / len(front)
        error = reference - gamma
        z = me.dynamicsymbols(f"z_{self.name}")
        raw = p["kp"] * error + p["ki"] * z
        u = saturation(raw, p["saturation_width"])
        net.add_state(f"z_{self.name}", z.diff(net.t) - (error - (raw - u) / (p["ki"] * p["windup_time"])),
                      "rad s", f"integral of the articulation error, {self.text}", 0.1, atol=1e-5)
        net.signals[self.name] = u
        asm.add_output(f"gamma_ref_{self.name}", reference, "rad")
        asm.add_output(f"u_{self.name}", u, "1")
