"""A 4/3 spring-centred directional (switch) valve, ports P, T, A, B.

Signal ``s`` in -1..+1: ``s > 0`` opens P->A and B->T, ``s < 0`` opens P->B
and A->T, each path with area ``area * opening(|s|)`` (0 at s = 0, ``s`` up
to full opening at |s| = 1, C2 near 0 over ``width``: derive/smooth.py
saturated_opening), a turbulent orifice in series with the laminar line
``pipe_resistance``.  Options (structure, in the circuit data):

* ``centre = "closed"``: all ports blocked at s = 0 (the seed's valve);
  ``"tandem"``: P->T open at s = 0 (area ``centre_area * (smootherstep of
  c^2 - s^2)``, shut once |s| >= ``centre_closing`` = c), A and B blocked, so
  a pump feeding it idles at low pressure;
* ``spool = "direct"``: the opening follows the signal at once;
  ``"lag"``: the spool position is a state following the signal with the time
  constant ``time_constant`` (solenoid and spring), ``x_<name>`` [1];
* ``signal = "input"``: the signal is the input ``valve_<name>`` (-1/0/+1
  pulses or proportional, from the scenario); or the name of a controller
  element whose output drives it.
"""
from __future__ import annotations

import sympy.physics.mechanics as me

from ... import smooth
from .. import components as hc
from ..network import Network
from .base import Element


class SwitchValve(Element):
    type = "switch_valve"
    doc = "4/3 spring-centred switch valve"
    ports = ("P", "T", "A", "B")
    parameters = {
        "area": ("m^2", "full opening area per path"),
        "discharge": ("1", "discharge coefficient"),
        "width": ("1", "opening smoothing in signal units"),
        "pipe_resistance": ("Pa s/m^3", "laminar resistance of the line from each port"),
        "centre_area": ("m^2", "P->T area of the open (tandem) centre"),
        "centre_closing": ("1", "signal at which the open centre is shut"),
        "time_constant": ("s", "time constant of the spool following its signal"),
    }
    options = {"centre": (("closed", "tandem"), "closed"), "spool": (("direct", "lag"), "direct"),
               "signal": ((), "input")}

    def build(self, net: Network) -> None:
        asm = net.asm
        source = self.option["signal"]
        if source == "input":
            signal = asm.add_input(f"valve_{self.name}", "1",
                                   f"switch valve signal of the {self.text}, -1..+1 (+: P->A, B->T)")
        elif source in net.signals:
            signal = net.signals[source]
        else:
            raise ValueError(f"{self.where}: signal = {source!r}: no such controller before this element "
                             f"(allowed: 'input', {', '.join(map(repr, net.signals)) or 'none declared'})")
        if self.option["spool"] == "lag":
            x = me.dynamicsymbols(f"x_{self.name}")
            net.add_state(f"x_{self.name}", self.p(net, "time_constant") * x.diff(net.t) - (signal - x), "1",
                          f"spool position of the {self.text} (signal units)", 1.0, atol=1e-4)
            asm.add_output(f"spool_{self.name}", x, "1")
            signal = x
        area, cd, w = self.p(net, "area"), self.p(net, "discharge"), self.p(net, "width")
        r = self.p(net, "pipe_resistance")
        g_pos = net.conductance(area * smooth.saturated_opening(signal, w), cd)
        g_neg = net.conductance(area * smooth.saturated_opening(-signal, w), cd)
        P, T, A, B = (self.port[k] for k in self.ports)
        q_pa = net.orifice(P, A, g_pos, self.name, resistance=r)
        q_bt = net.orifice(B, T, g_pos, self.name, resistance=r)
        q_pb = net.orifice(P, B, g_neg, self.name, resistance=r)
        q_at = net.orifice(A, T, g_neg, self.name, resistance=r)
        asm.add_output(f"Q_{self.name}_A", q_pa - q_at, "m^3/s")
        asm.add_output(f"Q_{self.name}_B", q_pb - q_bt, "m^3/s")
        if self.option["centre"] == "tandem":
            area = self.p(net, "centre_area")        # parameters are numbered in the order first used
            g_c = net.conductance(area * hc.centre_opening(signal, self.p(net, "centre_closing")), cd)
            q_pt = net.orifice(P, T, g_c, self.name, resistance=r)
            asm.add_output(f"Q_{self.name}_centre", q_pt, "m^3/s")
