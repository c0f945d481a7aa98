"""A toy model for fast tests: one articulation, one cylinder, one valve.

An arm ``V2`` hangs on the ground at ``pivot`` (horizontal pin along y) and is
held against gravity by cylinder P1 (barrel on the ground, rod on the arm), a
planar loop in the x-z plane, driven by the simple circuit with one switch
valve.  Built with exactly the same builders as the tractor.
"""
from __future__ import annotations

import sympy.physics.mechanics as me

from .assembly import Assembly
from .bodies import rigid_body
from .builder import StagedBuilder
from .cylinders import hydraulic_cylinder
from .hydraulics import build_circuit
from .joints import pin


def toy_mechanics(options: dict | None = None) -> Assembly:
    """The toy without its circuit (the first stage of build_toy)."""
    asm = Assembly("toy")
    asm.options = dict(options or {})
    P = asm.params
    g = P.scalar("gravity", "m/s^2", "gravitational acceleration")
    pivot = P.point("pivot", "pin of the arm on the ground")
    barrel_mount = P.point("P1_barrel", "cylinder barrel pin on the ground")
    rod_mount = P.point("P1_rod", "cylinder rod pin on the arm")
    arm = asm.add_body(rigid_body(P, "V2", "the arm"))
    asm.add_body(asm.ground)
    asm.add_joint(pin("theta", asm.ground, arm, pivot, "y"))
    hydraulic_cylinder(asm, "P1", asm.ground, barrel_mount, arm, rod_mount, "the cylinder P1", axis="y")
    asm.gravity = g
    asm.system.apply_uniform_gravity(-g * asm.N.z)
    # at rest the cap-side pressure holds the arm against gravity
    asm.settle = {"unknowns": ["p_boom_A"], "speeds": ["theta_dot"]}
    asm.add_output("theta", me.dynamicsymbols("theta"), "rad")
    asm.vehicle.set_articulation("theta", "valve_boom", cylinders=("P1",))
    asm.vehicle.draw_frame("V2", "pivot", "P1_rod")
    return asm


def connect_circuit(asm: Assembly) -> None:
    """The circuit stage of build_toy: the simple circuit with one valve on P1
    (derive/circuits/toy/simple.toml)."""
    asm.cylinder_forces = build_circuit("toy", asm.options.get("circuit", "simple")).connect(asm, asm.cylinders)


build_toy = StagedBuilder(toy_mechanics, connect_circuit)
