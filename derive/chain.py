"""A chain of articulated units, for the scaling benchmark (bench/scaling.py):
unit U1 free in space, each further unit on a vertical articulation pin behind
the previous one, every unit on two wheels, every articulation steered by a
crossed pair of cylinders on the simple circuit.  Built with the tractor's
builders; not generated into generated/ (the benchmark derives it into a
temporary folder)."""
from __future__ import annotations

from . import tyres
from .assembly import Assembly
from .bodies import rigid_body
from .cylinders import hydraulic_cylinder
from .hydraulics import DataCircuit
from .joints import free_joint, pin


def build_chain(options: dict | None = None) -> Assembly:
    """``options["units"]``: number of articulated units (>= 1)."""
    units = int((options or {}).get("units", 2))
    asm = Assembly(f"chain{units}")
    asm.options = {"units": units, "tyre": "pacejka87", "circuit": "simple"}
    P = asm.params
    N = asm.N
    g = P.scalar("gravity", "m/s^2", "gravitational acceleration")
    tyre = tyres.tyre_parameters(asm)
    pac = {k: tyres.pacejka_parameters(asm, k) for k in ("Fx", "Fy", "Mz")}
    frames = [asm.add_body(rigid_body(P, "U1", "unit 1"))]
    fj = free_joint(asm.ground, frames[0])
    asm.system.add_coordinates(*fj.coordinates)
    asm.system.add_speeds(*fj.speeds)
    asm.system.add_kdes(*fj.kdes)
    blocks = {}
    for k in range(2, units + 1):
        prev = frames[-1]
        frame = asm.add_body(rigid_body(P, f"U{k}", f"unit {k}"))
        hitch = P.point(f"hitch{k}", f"articulation between units {k - 1} and {k}")
        asm.add_joint(pin(f"gamma{k}", prev, frame, hitch, "-z"))
        right, left = f"C{k}R", f"C{k}L"
        for name, side in ((right, "right"), (left, "left")):
            hydraulic_cylinder(asm, name, prev, P.point(f"{name}_barrel", f"{side} cylinder barrel pin"),
                               frame, P.point(f"{name}_rod", f"{side} cylinder rod pin"),
                               f"the {side} cylinder of articulation {k}")
        blocks[f"art{k}"] = {"type": "switch_valve_block", "line_a": [f"{right}.cap", f"{left}.rod"],
                             "line_b": [f"{right}.rod", f"{left}.cap"], "doc": f"articulation {k}"}
        frames.append(frame)
    for k, frame in enumerate(frames, start=1):
        for side in ("L", "R"):
            tyres.wheel(asm, f"{k}{side}", f"W{k}{side}", frame, f"wheel {side} of unit {k}", tyre, pac)
    circuit = DataCircuit({"name": "simple", "blocks": blocks}, f"chain of {units} units")
    asm.cylinder_forces = circuit.connect(asm, asm.cylinders)
    asm.gravity = g
    asm.system.apply_uniform_gravity(-g * N.z)
    asm.settle = {"unknowns": ["U1_z", "U1_pitch", "U1_roll"], "speeds": ["U1_vz", "U1_wx", "U1_wy"]}
    q = {s.name: s for s in asm.system.q}
    for k in range(2, units + 1):
        asm.add_output(f"gamma{k}", q[f"gamma{k}"], "rad")
    asm.add_output("speed", frames[0].masscenter.vel(N).dot(frames[0].frame.x), "m/s")
    return asm
