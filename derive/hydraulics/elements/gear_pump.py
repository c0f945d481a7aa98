"""A fixed-displacement gear pump driven by the engine.

Geometric flow ``D * omega`` from the tank into ``out`` (``D``: displacement per
radian of the pump shaft, ``omega``: shaft speed = engine speed x drive ratio,
a parameter: the engine runs at constant speed in these manoeuvres), less a
laminar volumetric leakage ``k_leak * (p_out - p_tank)`` back to the tank (gear
tip and side-plate clearances; it makes the volumetric efficiency fall with
pressure, ``eta_v = 1 - k_leak * dp / (D * omega)``).
"""
from __future__ import annotations

from ..network import TANK, Network
from .base import Element


class GearPump(Element):
    type = "gear_pump"
    doc = "a fixed-displacement gear pump driven by the engine"
    ports = ("out",)
    parameters = {
        "displacement": ("m^3/rad", "displacement per radian of the pump shaft"),
        "speed": ("rad/s", "pump shaft speed (engine speed x drive ratio)"),
        "leakage": ("m^3/(s Pa)", "volumetric leakage coefficient"),
    }

    def build(self, net: Network) -> None:
        out = self.port["out"]
        geometric = net.flow(TANK, out, self.p(net, "displacement") * self.p(net, "speed"), "pump", self.name)
        leak = net.flow(out, TANK, self.p(net, "leakage") * (net.pressure(out) - net.tank_pressure),
                        "leakage", self.name)
        net.asm.add_output(f"Q_{self.name}", geometric - leak, "m^3/s")
        net.asm.add_output(f"Q_{self.name}_leakage", leak, "m^3/s")
        net.asm.add_output(f"p_{out}", net.pressure(out), "Pa")
