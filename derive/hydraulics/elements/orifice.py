"""A fixed restriction between two nodes: a sharp-edged orifice (turbulent,
``Q = Cd A sqrt(2 dp / rho)``) in series with a laminar line resistance
``R`` (``dp = R Q``), solved for Q in closed form and laminarised smoothly
below ``circuit.pressure_floor`` (derive/hydraulics/components.py)."""
from __future__ import annotations

from ..network import Network
from .base import Element


class Orifice(Element):
    type = "orifice"
    doc = "a fixed orifice in series with a laminar line"
    ports = ("in", "out")
    parameters = {
        "area": ("m^2", "orifice area"),
        "discharge": ("1", "discharge coefficient"),
        "resistance": ("Pa s/m^3", "laminar resistance of the line"),
    }

    def build(self, net: Network) -> None:
        g = net.conductance(self.p(net, "area"), self.p(net, "discharge"))
        q = net.orifice(self.port["in"], self.port["out"], g, self.name, "line", self.p(net, "resistance"))
        net.asm.add_output(f"Q_{self.name}", q, "m^3/s")
