"""A check (anti-return, anti-cavitation or load-holding) valve from ``in`` to
``out``: shut until the pressure drop across it exceeds its cracking pressure,
then a flow proportional to the excess (C2 opening over ``width``); never a
flow backwards."""
from __future__ import annotations

from .. import components as hc
from ..network import Network
from .base import Element


class CheckValve(Element):
    type = "check_valve"
    doc = "check valve"
    ports = ("in", "out")
    parameters = {
        "cracking": ("Pa", "cracking pressure"),
        "gain": ("m^3/(s Pa)", "flow gain above the cracking pressure"),
        "width": ("Pa", "smoothing of the opening"),
    }

    def build(self, net: Network) -> None:
        dp = net.pressure(self.port["in"]) - net.pressure(self.port["out"])
        q = hc.check_valve_flow(dp, self.p(net, "cracking"), self.p(net, "gain"), self.p(net, "width"))
        net.flow(self.port["in"], self.port["out"], q, "check", self.name)
        net.asm.add_output(f"Q_{self.name}", q, "m^3/s")
