"""A direct-acting pressure relief valve from ``in`` to ``out``: shut below its
setting, then a flow proportional to the overpressure (``gain``: the valve's
pressure override, flow per pascal above the setting), opened smoothly (C2)
over ``width``.  Main relief, port (shock) reliefs and the orbitrol's shock
valves are all this element."""
from __future__ import annotations

from .. import components as hc
from ..network import Network
from .base import Element


class ReliefValve(Element):
    type = "relief_valve"
    doc = "pressure relief valve"
    ports = ("in", "out")
    parameters = {
        "setting": ("Pa", "cracking pressure (setting)"),
        "gain": ("m^3/(s Pa)", "flow gain above the setting"),
        "width": ("Pa", "smoothing of the opening"),
    }

    def build(self, net: Network) -> None:
        dp = net.pressure(self.port["in"]) - net.pressure(self.port["out"])
        q = hc.pressure_relief_flow(dp, self.p(net, "setting"), self.p(net, "gain"), self.p(net, "width"))
        net.flow(self.port["in"], self.port["out"], q, "relief", self.name)
        net.asm.add_output(f"Q_{self.name}", q, "m^3/s")
