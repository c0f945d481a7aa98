"""A chain of articulated units: unit U1 free in space, each further unit on a
vertical articulation pin behind the previous one, every unit on two wheels,
every articulation steered by a crossed pair of cylinders on the simple circuit.
Built with the tractor's builders.  Not generated into generated/: the scaling
benchmark derives it in a fresh process (``chain`` in bench/worker.py, part
"scaling" of ``python -m bench.run``), and tests/test_vehicle_family.py derives
it as a vehicle family of its own into a temporary folder."""
from __future__ import annotations

from . import tyres
from .assembly import Assembly
from .bodies import rigid_body
from .builder import StagedBuilder
from .cylinders import hydraulic_cylinder
from .hydraulics import DataCircuit
from .joints import pin


def chain_mechanics(options: dict | None = None) -> Assembly:
    """``options["units"]``: number of articulated units (>= 1)."""
    units = int((options or {}).get("units", 2))
    asm = Assembly(f"chain{units}")
    asm.options = {"units": units, "tyre": "pacejka87", "circuit": "simple"}
    P = asm.params
    N = asm.N
    g = P.scalar("gravity", "m/s^2", "gravitational acceleration")
    tyre = tyres.tyre_parameters(asm)
    pac = {k: tyres.pacejka_parameters(asm, k) for k in ("Fx", "Fy", "Mz")}
    frames = [rigid_body(P, "U1", "unit 1")]
    asm.add_free_body(frames[0])
    drawn = {"U1": []}
    for k in range(2, units + 1):
        prev = frames[-1]
        frame = asm.add_body(rigid_body(P, f"U{k}", f"unit {k}"))
        hitch = P.point(f"hitch{k}", f"articulation between units {k - 1} and {k}")
        asm.add_joint(pin(f"gamma{k}", prev, frame, hitch, "-z"))
        drawn[prev.name].append(f"hitch{k}")
        drawn[frame.name] = [f"hitch{k}"]
        for name, side in ((f"C{k}R", "right"), (f"C{k}L", "left")):
            hydraulic_cylinder(asm, name, prev, P.point(f"{name}_barrel", f"{side} cylinder barrel pin"),
                               frame, P.point(f"{name}_rod", f"{side} cylinder rod pin"),
                               f"the {side} cylinder of articulation {k}")
            drawn[prev.name].append(f"{name}_barrel")
            drawn[frame.name].append(f"{name}_rod")
        frames.append(frame)
    for k, frame in enumerate(frames, start=1):
        for side in ("L", "R"):
            tyres.wheel(asm, f"{k}{side}", f"W{k}{side}", frame, f"wheel {side} of unit {k}", tyre, pac,
                        side=1 if side == "L" else -1, axle=frame.name)
    asm.gravity = g
    asm.system.apply_uniform_gravity(-g * N.z)
    asm.settle = {"unknowns": ["U1_z", "U1_pitch", "U1_roll"], "speeds": ["U1_vz", "U1_wx", "U1_wy"]}
    q = {s.name: s for s in asm.system.q}
    for k in range(2, units + 1):
        asm.add_output(f"gamma{k}", q[f"gamma{k}"], "rad")
    asm.add_output("speed", frames[0].masscenter.vel(N).dot(frames[0].frame.x), "m/s")
    if units > 1:     # the vehicle's articulation: the first one
        asm.vehicle.set_articulation("gamma2", "valve_art2", cylinders=("C2R", "C2L"))
    for body, points in drawn.items():
        asm.vehicle.draw_frame(body, *points)
    return asm


def chain_circuit(asm: Assembly) -> None:
    """The circuit stage: one switch-valve block (``valve_art<k>``) per articulation."""
    units = asm.options["units"]
    blocks = {f"art{k}": {"type": "switch_valve_block", "line_a": [f"C{k}R.cap", f"C{k}L.rod"],
                          "line_b": [f"C{k}R.rod", f"C{k}L.cap"], "doc": f"articulation {k}"}
              for k in range(2, units + 1)}
    circuit = DataCircuit({"name": "simple", "blocks": blocks}, f"chain of {units} units")
    asm.cylinder_forces = circuit.connect(asm, asm.cylinders)


build_chain = StagedBuilder(chain_mechanics, chain_circuit)
