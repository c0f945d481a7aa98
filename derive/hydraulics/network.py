"""A lumped-volume hydraulic network: the machinery every circuit is built on.

A circuit is a set of *nodes* (volumes of oil at one pressure each: a hose, a
valve's internal passage, the chambers of the cylinders connected to it) and
*elements* (pumps, orifices, valves, controllers) that move oil between nodes
or compute signals.  The tank is a node at fixed pressure
(``circuit.tank_pressure``).

Each element adds flows ``Q`` [m^3/s] from one node to another
(:meth:`Network.flow`); the network then writes, for every node ``k``, the
pressure equation of a compressible volume

    V_k / beta * dp_k/dt = sum(Q into k) - sum(Q out of k) - dV_k/dt

(``V_k``: the node's own volume plus the volumes of the cylinder chambers on
it, ``dV_k/dt`` their rate from the piston speeds, ``beta`` the effective bulk
modulus of oil and hoses).  Internal piston leakage is a flow from each
cylinder's cap node to its rod node.  Every flow is counted once out of one node
and once into another, so oil is conserved by construction; with
``oil_balance`` the network also integrates the pumped, returned, compressed
and swept volumes as states, so a run can show it (docs/hydraulics.md,
"Conservation").  Output ``P_pumps`` is the hydraulic power the pumps deliver
(geometric flow x pressure rise) [W].
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sm
import sympy.physics.mechanics as me

from ..assembly import Assembly, Cylinder, StateEquation
from . import components as hc
from .circuit import HydraulicCylinder

PRESSURE_ATOL = 100.0   # [Pa] absolute tolerance of every pressure: 0.001 bar, a tenth of the
                        # 0.01 bar a user reads off a pressure trace (docs/model.md, "Tolerances")
TANK = "tank"


@dataclass
class Node:
    name: str
    volume: sm.Expr                 # own volume (hose, passage) [m^3]
    doc: str
    chambers: tuple = ()            # (cylinder, "cap" | "rod")
    pressure: sm.Expr | None = None  # the state p_<name>


@dataclass(frozen=True)
class Flow:
    source: str          # node the oil leaves
    target: str          # node the oil enters
    rate: sm.Expr        # [m^3/s], positive from source to target
    kind: str            # "pump", "relief", "leakage", "valve", "check", ...
    element: str


@dataclass
class Network:
    """Nodes, flows and signals of one circuit on one assembly."""

    asm: Assembly
    cylinders: dict[str, Cylinder]
    nodes: dict[str, Node] = field(default_factory=dict)
    flows: list[Flow] = field(default_factory=list)
    signals: dict[str, sm.Expr] = field(default_factory=dict)

    def __post_init__(self):
        P = self.asm.params
        self.t = me.dynamicsymbols._t
        self.beta = P.scalar("fluid.bulk_modulus", "Pa", "effective bulk modulus of oil and hoses")
        self.density = P.scalar("fluid.density", "kg/m^3", "oil density")
        self.tank_pressure = P.scalar("circuit.tank_pressure", "Pa", "tank (return) pressure, gauge")
        self.pressure_floor = P.scalar(
            "circuit.pressure_floor", "Pa",
            "pressure difference below which orifice flow is laminarised (numerical)")
        friction_speed = P.scalar("cylinders.friction_speed", "m/s",
                                  "speed below which Coulomb friction is rounded off")
        self.hydraulic = {n: HydraulicCylinder(c, friction_speed) for n, c in self.cylinders.items()}
        self.chamber_node: dict[tuple[str, str], str] = {}

    # -- building -----------------------------------------------------------------
    def add_node(self, name: str, volume, doc: str, chambers=()) -> Node:
        if name == TANK or name in self.nodes:
            raise ValueError(f"hydraulic node {name!r} declared twice")
        for chamber in chambers:
            if chamber[0] not in self.hydraulic:
                raise ValueError(f"node {name!r}: no cylinder {chamber[0]!r} "
                                 f"(allowed: {', '.join(self.hydraulic)})")
            if chamber in self.chamber_node:
                raise ValueError(f"node {name!r}: chamber {chamber[0]}.{chamber[1]} is already "
                                 f"on node {self.chamber_node[chamber]!r}")
            self.chamber_node[chamber] = name
        node = Node(name, sm.sympify(volume), doc, tuple(chambers), me.dynamicsymbols(f"p_{name}"))
        self.nodes[name] = node
        return node

    def pressure(self, node: str) -> sm.Expr:
        if node == TANK:
            return self.tank_pressure
        if node not in self.nodes:
            raise ValueError(f"no hydraulic node {node!r} (declared: {', '.join(self.nodes)}, tank)")
        return self.nodes[node].pressure

    def flow(self, source: str, target: str, rate, kind: str, element: str) -> sm.Expr:
        """Add a flow from node ``source`` to node ``target``; returns its rate."""
        self.pressure(source), self.pressure(target)        # both must exist
        self.flows.append(Flow(source, target, sm.sympify(rate), kind, element))
        self.asm.law(element, f"{kind} flow", f"Q_{element}[{source}->{target}]", rate, "m^3/s",
                     f"{kind} flow of {element} from {source} to {target}")
        return self.flows[-1].rate

    def orifice(self, source: str, target: str, conductance, element: str, kind: str = "valve",
                resistance=0) -> sm.Expr:
        """Turbulent orifice (conductance ``g = Cd A sqrt(2/rho)``), optionally in series
        with a laminar line of ``resistance``, between two nodes; returns its flow."""
        dp = self.pressure(source) - self.pressure(target)
        q = hc.orifice_pipe_flow(dp, conductance, resistance, self.pressure_floor)
        return self.flow(source, target, q, kind, element)

    def conductance(self, area, discharge):
        return hc.orifice_conductance(area, discharge, self.density)

    def add_state(self, name: str, residual, unit: str, doc: str, scale: float, atol: float) -> None:
        self.asm.add_state(StateEquation(me.dynamicsymbols(name), residual, unit, doc, scale, atol=atol))

    def cylinder_chambers_ok(self) -> None:
        missing = [f"{c}.{ch}" for c in self.hydraulic for ch in ("cap", "rod")
                   if (c, ch) not in self.chamber_node]
        if missing:
            raise ValueError(f"cylinder chambers on no node: {', '.join(missing)}")

    # -- closing --------------------------------------------------------------------
    def finish(self, oil_balance: bool) -> dict[str, sm.Expr]:
        """Write the node equations (and the oil balance); return the cylinder forces."""
        self.cylinder_chambers_ok()
        asm = self.asm
        for name, h in self.hydraulic.items():
            cap, rod = self.chamber_node[(name, "cap")], self.chamber_node[(name, "rod")]
            if cap != rod:
                self.flow(cap, rod, h.leakage_flow(self.pressure(cap), self.pressure(rod)),
                          "leakage", name)
        net_inflow = {name: sm.S.Zero for name in self.nodes}
        for f in self.flows:
            if f.source in net_inflow:
                net_inflow[f.source] -= f.rate
            if f.target in net_inflow:
                net_inflow[f.target] += f.rate
        compression = []
        for node in self.nodes.values():
            volume = node.volume + sum(self.hydraulic[c].volume(ch) for c, ch in node.chambers)
            volume_rate = sum(self.hydraulic[c].volume_rate(ch) for c, ch in node.chambers)
            p = node.pressure
            rate = volume / self.beta * p.diff(self.t)
            compression.append(rate)
            asm.add_state(StateEquation(p, rate - (net_inflow[node.name] - volume_rate), "Pa",
                                        f"pressure of {node.doc}", 1e5, atol=PRESSURE_ATOL))
            asm.potential_energy.append(hc.compression_energy(p, volume, self.beta))
        if oil_balance:
            self._oil_balance(compression)
        pumps = [f for f in self.flows if f.kind == "pump" and f.source == TANK]
        asm.add_output("P_pumps", sum((f.rate * (self.pressure(f.target) - self.tank_pressure) for f in pumps),
                                      sm.S.Zero), "W")
        forces = {}
        for name, h in self.hydraulic.items():
            p_cap = self.pressure(self.chamber_node[(name, "cap")])
            p_rod = self.pressure(self.chamber_node[(name, "rod")])
            asm.add_output(f"p_{name}_A", p_cap, "Pa")
            asm.add_output(f"p_{name}_B", p_rod, "Pa")
            forces[name] = asm.law(name, "cylinder force", f"F_{name}", h.force(p_cap, p_rod), "N",
                                   f"axial force of cylinder {name} from its chamber pressures, less "
                                   f"seal friction (+: extends); its end stops add stop_{name}")
            asm.add_output(f"F_{name}", forces[name], "N")
        return forces

    def _oil_balance(self, compression) -> None:
        """Volumes integrated over the run [m^3]: pumped (geometric pump flow), returned
        to the tank (net of what is drawn from it other than by pumps), stored by
        compression and taken up by the cylinders' chambers.  Oil is conserved when
        pumped = returned + compressed + swept."""
        pumped = sum(f.rate for f in self.flows if f.kind == "pump" and f.source == TANK)
        returned = (sum(f.rate for f in self.flows if f.target == TANK)
                    - sum(f.rate for f in self.flows if f.source == TANK and f.kind != "pump"))
        swept = sum(self.hydraulic[c].volume_rate(ch) for node in self.nodes.values()
                    for c, ch in node.chambers)
        for name, rate, doc in (("oil_pumped", pumped, "oil volume delivered by the pumps (geometric)"),
                                ("oil_returned", returned, "oil volume returned to the tank, net"),
                                ("oil_compressed", sum(compression), "oil volume stored by compression"),
                                ("oil_swept", swept, "oil volume taken up by the cylinder chambers")):
            # integrals for book-keeping only: a loose tolerance keeps them out of the step control
            self.add_state(name, me.dynamicsymbols(name).diff(self.t) - rate, "m^3", doc, 1e-3, atol=1.0)
