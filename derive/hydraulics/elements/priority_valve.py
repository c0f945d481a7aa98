"""A load-sensing priority (flow-divider) valve, ports P (from the pump), CF
(controlled flow: the steering unit, served first), EF (excess flow: here the
articulation's switch valve) and LS (the steering unit's load-sensing line).

The spool (position ``x`` from its CF-side stop, 0..``stroke``; mass ``m``)
carries the CF pressure on one end and the LS pressure plus a spring
(``preload + stiffness x``) on the other, and viscous damping (the damping
orifice of its pilot line):

    m x'' = A_s (p_CF - p_LS) - (F_0 + k x) - c x' + end stops.

At rest the spring holds the spool against its CF stop (P->CF fully open,
P->EF shut).  As soon as the steering unit takes less than the pump gives,
p_CF rises to ``p_LS + F_0 / A_s`` (the standby margin, about 7 bar) and the
spool moves over, throttling P->CF and opening P->EF: the steering unit always
sees its load pressure plus the margin, whatever the articulation or the pump
flow does.  Metering edges: P->CF area ``cf_area * (stroke - x) / stroke``,
P->EF area ``ef_area * (x - overlap) / (stroke - overlap)`` beyond the overlap,
each with C2 corners over ``edge_width`` (static load sensing: no pilot flow
from CF into the LS line, which in this model would reach the cylinder line
unmetered and make the steering creep); the end stops are the smooth
unilateral spring-dampers of the cylinders (derive/smooth.py).  The small oil
volumes the spool displaces at its ends are neglected.  States ``x_<name>``
[m], ``v_<name>`` [m/s].
"""
from __future__ import annotations

import sympy.physics.mechanics as me

from ... import smooth
from ..network import Network
from .base import Element


class PriorityValve(Element):
    type = "priority_valve"
    doc = "load-sensing priority valve"
    ports = ("P", "CF", "EF", "LS")
    parameters = {
        "spool_area": ("m^2", "pilot area of the spool ends"),
        "spool_mass": ("kg", "spool mass"),
        "preload": ("N", "spring force at x = 0"),
        "stiffness": ("N/m", "spring stiffness"),
        "damping": ("N s/m", "viscous damping of the spool (pilot damping orifice)"),
        "stroke": ("m", "spool travel between its stops"),
        "overlap": ("m", "travel before the P->EF edge opens"),
        "cf_area": ("m^2", "P->CF area with the spool on its CF stop"),
        "ef_area": ("m^2", "P->EF area with the spool on its EF stop"),
        "discharge": ("1", "discharge coefficient of the edges"),
        "edge_width": ("m", "smoothing of the metering edges' corners"),
        "stop_stiffness": ("N/m", "stiffness of the spool end stops"),
        "stop_damping": ("N s/m", "damping of the spool end stops"),
        "stop_width": ("m", "smoothing of the spool end stops"),
    }

    def build(self, net: Network) -> None:
        p = {k: self.p(net, k) for k in self.parameters}
        x = me.dynamicsymbols(f"x_{self.name}")
        v = me.dynamicsymbols(f"v_{self.name}")
        P, CF, EF, LS = (self.port[k] for k in self.ports)
        stroke, w = p["stroke"], p["edge_width"]
        stops = (smooth.unilateral(-x, -v, p["stop_stiffness"], p["stop_damping"], p["stop_width"], 1.0)
                 - smooth.unilateral(x - stroke, v, p["stop_stiffness"], p["stop_damping"], p["stop_width"], 1.0))
        force = (p["spool_area"] * (net.pressure(CF) - net.pressure(LS)) - (p["preload"] + p["stiffness"] * x)
                 - p["damping"] * v + stops)
        net.add_state(f"x_{self.name}", x.diff(net.t) - v, "m", f"spool position of the {self.text}",
                      1e-3, atol=1e-7)
        net.add_state(f"v_{self.name}", p["spool_mass"] * v.diff(net.t) - force, "m/s",
                      f"spool speed of the {self.text}", 1e-2, atol=1e-4)
        cf = p["cf_area"] * smooth.ramp(stroke - x, w) / stroke
        ef = p["ef_area"] * smooth.ramp(x - p["overlap"], w) / (stroke - p["overlap"])
        q_cf = net.orifice(P, CF, net.conductance(cf, p["discharge"]), self.name)
        q_ef = net.orifice(P, EF, net.conductance(ef, p["discharge"]), self.name)
        net.asm.add_output(f"Q_{self.name}_CF", q_cf, "m^3/s")
        net.asm.add_output(f"Q_{self.name}_EF", q_ef, "m^3/s")
        net.asm.add_output(f"spool_{self.name}", x, "m")
        net.asm.potential_energy.append(p["spool_mass"] * v**2 / 2 + p["preload"] * x + p["stiffness"] * x**2 / 2
                                        + smooth.unilateral_energy(-x, p["stop_stiffness"], p["stop_width"])
                                        + smooth.unilateral_energy(x - stroke, p["stop_stiffness"], p["stop_width"]))
