"""The interface between the multibody model and a hydraulic circuit.

A circuit gets the cylinders' kinematics (pin-to-pin length and its rate, and
each cylinder's parameters) and returns the axial force on each cylinder.  It
adds its own parameters, inputs, states, state equations, outputs and stored
energy to the assembly.  Swapping the circuit never touches the multibody
derivation.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import sympy as sm

from ..assembly import Assembly, Cylinder
from . import components as hc


class Circuit(ABC):
    name: str

    @abstractmethod
    def connect(self, asm: Assembly, cylinders: dict[str, Cylinder]) -> dict[str, sm.Expr]:
        """Add the circuit to ``asm``; return the axial force [N] of each cylinder."""


class HydraulicCylinder:
    """Chamber areas, volumes, internal leakage and force of a double-acting cylinder."""

    def __init__(self, cyl: Cylinder, friction_speed: sm.Symbol):
        self.cyl = cyl
        p = cyl.params
        self.cap_area = hc.piston_area(p["bore"])
        self.rod_area = hc.annulus_area(p["bore"], p["rod_diameter"])
        self.position = cyl.length - p["closed_length"]       # from fully retracted [m]
        self.speed = cyl.rate
        self.friction = hc.seal_friction(self.speed, p["friction"], p["viscous"], friction_speed)

    def volume(self, chamber: str):
        p = self.cyl.params
        if chamber == "cap":
            return p["dead_volume"] + self.cap_area * self.position
        return p["dead_volume"] + self.rod_area * (p["stroke"] - self.position)

    def volume_rate(self, chamber: str):
        return self.cap_area * self.speed if chamber == "cap" else -self.rod_area * self.speed

    def leakage_flow(self, p_cap, p_rod):
        """Internal leakage across the piston, cap -> rod chamber [m^3/s]: laminar,
        ``leakage * (p_cap - p_rod)`` (worn seals leak more; 0: a tight piston)."""
        return self.cyl.params["leakage"] * (p_cap - p_rod)

    def force(self, p_cap, p_rod):
        return p_cap * self.cap_area - p_rod * self.rod_area - self.friction
