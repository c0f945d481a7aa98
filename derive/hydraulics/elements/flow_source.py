"""An ideal flow source: the seed's pump block (a constant flow from the tank)."""
from __future__ import annotations

from ..network import TANK, Network
from .base import Element


class FlowSource(Element):
    type = "flow_source"
    doc = "constant flow from the tank into ``out`` (the seed's pump block)"
    ports = ("out",)
    parameters = {"flow": ("m^3/s", "delivered flow")}

    def build(self, net: Network) -> None:
        q = net.flow(TANK, self.port["out"], self.p(net, "flow"), "pump", self.name)
        net.asm.add_output(f"Q_{self.name}", q, "m^3/s")
        net.asm.add_output(f"p_{self.port['out']}", net.pressure(self.port["out"]), "Pa")
