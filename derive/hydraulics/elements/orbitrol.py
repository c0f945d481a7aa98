"""A hydrostatic steering unit (orbitrol), closed-centre load-sensing with a
static LS signal; ports P (from the priority valve's CF), T, L and R (the two
cylinder lines: L pressurised for a left turn, positive steering-wheel angle)
and LS (to the priority valve's spring chamber).

Why closed-centre load-sensing: a priority valve needs an LS signal to know
what the steering needs (open-centre units are fed a constant flow and
circulate it to the tank in neutral); with LS the steering is served first and
the rest of the pump flow goes on to the articulation, which is the layout the
seed describes (a flow divider ahead of the orbitrol).

The driver turns the spool (steering-wheel angle ``theta``, an input: the
column is taken as rigid and the driver as imposing the angle).  The sleeve
(angle ``phi``, a state) is turned by the metering gerotor (displacement ``D``
per radian) through the cardan shaft; the spool-sleeve deflection
``delta = theta - phi`` opens the metering edges:

* ``delta > 0`` (left):  P->M1 (inlet), M2->L (cylinder port), R->T (return),
  L->LS (load sensing);
* ``delta < 0`` (right): P->M2, M1->R, L->T, R->LS;

each with area ``A_max * opening(|delta|)`` (0 below ``open_start``, full at
``open_full``: the C2 smootherstep; the seed's 20-sim model read the areas from
tables instead).  The load-sensing edges act first, within the dead band: LS->T
is open in neutral and shut once ``|delta| >= open_start``
(``ls_drain_area * (1 - fade(|delta|, open_start))``), while the cylinder
port->LS edge opens over the same interval, so the priority valve sees the load
before any oil is metered and no oil leaks from the line to the tank while
steering.
M1 and M2 are the gerotor's two sides (internal nodes ``<name>_M1``,
``<name>_M2``, volume ``gerotor_volume`` each); the gerotor carries
``Q_g = D phi'`` from M1 to M2.  The sleeve is massless; its torque balance is

    c_s phi' = D (p_M1 - p_M2) + k_c delta + tau_stop(delta)

(gerotor torque, centring springs ``k_c``, and the cross pin's stop at
``|delta| = max_deflection``, a stiff C2 spring ``stop_stiffness``; ``c_s``:
viscous drag of spool and sleeve).  In power steering the sleeve follows the
spool and the gerotor meters ``Q = D theta'`` to the cylinders (at a steady
wheel speed exactly that); with no pump flow the deflection reaches the stop
and the driver turns the gerotor as a hand pump (manual steering), the
inlet side refilled from the tank through the unit's suction check valves
(T->M1, T->M2, parameters ``suction_*``).  Shock and anti-cavitation valves at
L and R are separate elements in the circuit data (relief_valve, check_valve).
States ``phi_<name>`` [rad]; outputs ``delta_<name>``, ``Q_<name>_meter`` and
the driver's input as ``steering_wheel_angle``.
"""
from __future__ import annotations

import sympy.physics.mechanics as me

from ... import smooth
from .. import components as hc
from ..network import Network
from .base import Element


class Orbitrol(Element):
    type = "orbitrol"
    doc = "hydrostatic steering unit (closed-centre load-sensing)"
    ports = ("P", "T", "L", "R", "LS")
    parameters = {
        "displacement": ("m^3/rad", "gerotor displacement per radian of the steering wheel"),
        "gerotor_volume": ("m^3", "oil volume on each side of the gerotor"),
        "inlet_area": ("m^2", "P->gerotor area fully open"),
        "port_area": ("m^2", "gerotor->cylinder port area fully open"),
        "return_area": ("m^2", "cylinder port->T area fully open"),
        "ls_area": ("m^2", "cylinder port->LS area fully open"),
        "ls_drain_area": ("m^2", "LS->T area in neutral"),
        "discharge": ("1", "discharge coefficient of the metering edges"),
        "open_start": ("rad", "spool-sleeve deflection where the edges start to open"),
        "open_full": ("rad", "spool-sleeve deflection where the edges are fully open"),
        "centring_stiffness": ("N m/rad", "stiffness of the centring springs"),
        "sleeve_damping": ("N m s/rad", "viscous drag of spool and sleeve"),
        "max_deflection": ("rad", "spool-sleeve deflection at the cross pin's stop"),
        "stop_stiffness": ("N m/rad", "stiffness of the cross pin's stop"),
        "stop_width": ("rad", "smoothing of the cross pin's stop"),
        "suction_cracking": ("Pa", "cracking pressure of the suction check valves"),
        "suction_gain": ("m^3/(s Pa)", "flow gain of the suction check valves"),
        "suction_width": ("Pa", "smoothing of the suction check valves"),
    }
    options = {"input": ((), "steering_wheel")}

    def build(self, net: Network) -> None:
        p = {k: self.p(net, k) for k in self.parameters}
        asm = net.asm
        theta = asm.add_input(self.option["input"], "rad",
                              "steering-wheel angle (+: counter-clockwise seen by the driver, a left turn)")
        phi = me.dynamicsymbols(f"phi_{self.name}")
        delta = theta - phi
        m1, m2 = f"{self.name}_M1", f"{self.name}_M2"
        for node, side in ((m1, "inlet side for a left turn"), (m2, "inlet side for a right turn")):
            net.add_node(node, p["gerotor_volume"], f"the gerotor of the {self.text}, {side}")
        P, T, L, R, LS = (self.port[k] for k in self.ports)
        left = hc.metering_opening(delta, p["open_start"], p["open_full"])
        right = hc.metering_opening(-delta, p["open_start"], p["open_full"])

        def edge(a, b, area, opening, kind="valve"):
            return net.orifice(a, b, net.conductance(area * opening, p["discharge"]), self.name, kind)

        edge(P, m1, p["inlet_area"], left)
        edge(m2, L, p["port_area"], left)
        edge(R, T, p["return_area"], left)
        ls_left = smooth.fade(delta, p["open_start"])
        ls_right = smooth.fade(-delta, p["open_start"])
        edge(L, LS, p["ls_area"], ls_left)
        edge(P, m2, p["inlet_area"], right)
        edge(m1, R, p["port_area"], right)
        edge(L, T, p["return_area"], right)
        edge(R, LS, p["ls_area"], ls_right)
        edge(LS, T, p["ls_drain_area"], 1 - ls_left - ls_right)
        for node in (m1, m2):
            dp = net.tank_pressure - net.pressure(node)
            net.flow(T, node, hc.check_valve_flow(dp, p["suction_cracking"], p["suction_gain"],
                                                  p["suction_width"]), "check", self.name)
        stop = p["stop_stiffness"] * (smooth.ramp(delta - p["max_deflection"], p["stop_width"])
                                      - smooth.ramp(-delta - p["max_deflection"], p["stop_width"]))
        torque = p["displacement"] * (net.pressure(m1) - net.pressure(m2)) + p["centring_stiffness"] * delta + stop
        sleeve_speed = torque / p["sleeve_damping"]
        net.add_state(f"phi_{self.name}", phi.diff(net.t) - sleeve_speed, "rad",
                      f"sleeve (gerotor) angle of the {self.text}", 1.0, atol=1e-5)
        q_meter = net.flow(m1, m2, p["displacement"] * sleeve_speed, "gerotor", self.name)
        asm.add_output(f"delta_{self.name}", delta, "rad")
        asm.add_output(f"Q_{self.name}_meter", q_meter, "m^3/s")
        asm.add_output(f"{self.option['input']}_angle", theta, "rad")
