"""A hydraulic cylinder as a mechanism: barrel and rod bodies, their joints, the
loop closure at the rod end, end stops, and the axial force from the circuit.

Barrel pinned to body A at its mount, rod sliding in the barrel, rod end pinned
to body B.  The rod-end pin is the cut joint of the loop.  Planar mounting: the
barrel swings about A's z axis (coordinates ``<name>_swing``, ``<name>_stroke``;
two in-plane closure equations).  Spatial mounting (body B can roll or pitch
relative to A): the barrel sits in a universal joint (``<name>_yaw``,
``<name>_pitch``), the rod end in a ball joint (three closure equations).
"""
from __future__ import annotations

import sympy as sm
import sympy.physics.mechanics as me

from . import loops, smooth
from .assembly import Assembly, Cylinder
from .bodies import Body, massless_link, rigid_body
from .joints import aligned_frame, pin, planar_frame


def cylinder_parameters(asm: Assembly, name: str, doc: str) -> dict[str, sm.Symbol]:
    P = asm.params
    key = f"cylinders.{name}"
    return {
        "closed_length": P.scalar(f"{key}.closed_length", "m",
                                  f"pin-to-pin length of {doc} fully retracted"),
        "stroke": P.scalar(f"{key}.stroke", "m", f"stroke of {doc}"),
        "bore": P.scalar(f"{key}.bore", "m", f"piston (bore) diameter of {doc}"),
        "rod_diameter": P.scalar(f"{key}.rod_diameter", "m", f"rod diameter of {doc}"),
        "dead_volume": P.scalar(f"{key}.dead_volume", "m^3",
                                f"oil volume of each chamber of {doc} at its end of stroke"),
        "friction": P.scalar(f"{key}.friction", "N", f"Coulomb (seal) friction of {doc}"),
        "viscous": P.scalar(f"{key}.viscous", "N s/m", f"viscous friction of {doc}"),
        "leakage": P.scalar(f"{key}.leakage", "m^3/(s Pa)",
                            f"internal (cross-piston) leakage coefficient of {doc}: "
                            "flow from cap to rod chamber per pressure difference"),
    }


def stop_parameters(asm: Assembly) -> dict[str, sm.Symbol]:
    P = asm.params
    return {
        "k": P.scalar("cylinders.stop_stiffness", "N/m", "stiffness of the cylinder end stops"),
        "c": P.scalar("cylinders.stop_damping", "N s/m", "damping of the cylinder end stops"),
        "w": P.scalar("cylinders.stop_width", "m",
                      "smoothing width of the end-stop contact (exact beyond it)"),
    }


def end_stop_force(position, rate, stroke, stiffness, damping, width):
    """Axial force of the two end stops [N] (+: extends) for the piston
    ``position`` from fully retracted [m] and its ``rate``: a unilateral
    spring-damper below 0 and above ``stroke``, C2 at first contact."""
    return (smooth.unilateral(-position, -rate, stiffness, damping, width, 1.0)
            - smooth.unilateral(position - stroke, rate, stiffness, damping, width, 1.0))


def end_stop_energy(position, stroke, stiffness, width):
    """Potential energy of the end-stop springs [J]."""
    return (smooth.unilateral_energy(-position, stiffness, width)
            + smooth.unilateral_energy(position - stroke, stiffness, width))


def hydraulic_cylinder(asm: Assembly, name: str, body_a: Body, mount_a: sm.Matrix,
                       body_b: Body, mount_b: sm.Matrix, doc: str, *, spatial: bool = False,
                       axis: str = "z") -> Cylinder:
    """Build cylinder ``name`` from ``mount_a`` on ``body_a`` (barrel) to ``mount_b``
    on ``body_b`` (rod end); returns its kinematics for the circuit.  ``axis``:
    the pin axis of a planar mounting, an axis of ``body_a``'s frame."""
    barrel = asm.add_body(rigid_body(asm.params, f"{name}A", f"the barrel of {doc}"))
    rod = asm.add_body(rigid_body(asm.params, f"{name}B", f"the rod of {doc}"))
    span = mount_b - mount_a
    design_length = sm.sqrt(span.dot(span))
    direction = span / design_length
    if spatial:
        yoke = asm.add_body(massless_link(f"{name}_yoke", mount_a))
        yoke_frame = planar_frame(f"{name}_yoke_axes", body_a.frame, direction)
        asm.add_joint(me.PinJoint(
            f"{name}_yaw", body_a.rigid, yoke.rigid, coordinates=me.dynamicsymbols(f"{name}_yaw"),
            speeds=me.dynamicsymbols(f"{name}_yaw_dot"), parent_point=body_a.offset(mount_a),
            child_point=yoke.offset(mount_a), parent_interframe=yoke_frame,
            child_interframe=yoke.frame, joint_axis=yoke_frame.z), dependent=True)
        asm.add_joint(me.PinJoint(
            f"{name}_pitch", yoke.rigid, barrel.rigid, coordinates=me.dynamicsymbols(f"{name}_pitch"),
            speeds=me.dynamicsymbols(f"{name}_pitch_dot"), parent_point=yoke.offset(mount_a),
            child_point=barrel.offset(mount_a), parent_interframe=yoke.frame,
            child_interframe=planar_frame(f"{name}_barrel_axes", barrel.frame, direction),
            joint_axis=yoke.frame.y), dependent=True)
    else:
        asm.add_joint(pin(f"{name}_swing", body_a, barrel, mount_a, axis), dependent=True)
    barrel_axes = aligned_frame(f"{name}_barrel_slide", barrel.frame, direction)
    rod_axes = aligned_frame(f"{name}_rod_slide", rod.frame, direction)
    stroke_q = me.dynamicsymbols(f"{name}_stroke")
    asm.add_joint(me.PrismaticJoint(
        f"{name}_stroke", barrel.rigid, rod.rigid, coordinates=stroke_q,
        speeds=me.dynamicsymbols(f"{name}_stroke_dot"), parent_point=barrel.offset(mount_a),
        child_point=rod.offset(mount_a), parent_interframe=barrel_axes,
        child_interframe=rod_axes), dependent=True)

    # Pin points: barrel end on the barrel, rod end on the rod (design length along the axis).
    N = asm.N
    barrel_pin = barrel.point(f"{name}_barrel_pin", mount_a, N)
    rod_on_a = rod.point(f"{name}_rod_origin", mount_a, N)
    rod_pin = rod_on_a.locatenew(f"{name}_rod_pin", design_length * rod_axes.x)
    rod_pin.v2pt_theory(rod_on_a, N, rod.frame)
    mount_on_b = body_b.point(f"{name}_mount", mount_b, N)
    directions = loops.spatial(body_a.frame) if spatial else loops.planar(body_a.frame, axis)
    loops.close_loop(asm, name, rod_pin, mount_on_b, directions)

    length = design_length + stroke_q
    rate = stroke_q.diff(me.dynamicsymbols._t)
    cp = cylinder_parameters(asm, name, doc)
    stops = stop_parameters(asm)
    x = length - cp["closed_length"]           # piston position from fully retracted [m]
    stop_force = asm.law(name, "end stops", f"stop_{name}",
                         end_stop_force(x, rate, cp["stroke"], stops["k"], stops["c"], stops["w"]), "N",
                         f"axial force of the end stops of cylinder {name} (+: extends)")
    asm.potential_energy.append(end_stop_energy(x, cp["stroke"], stops["k"], stops["w"]))
    force = sm.Symbol(f"F_{name}", real=True)   # axial force from the circuit, replaced later
    asm.add_actuator(me.ForceActuator(force + stop_force, me.LinearPathway(barrel_pin, rod_pin)))
    asm.add_output(f"cyl_{name}", length, "m")
    asm.add_output(f"stop_{name}", stop_force, "N")
    keys = (point_key(asm, mount_a), point_key(asm, mount_b))
    asm.cylinder_pins[name] = keys
    asm.add_check("distinct", keys, f"the two mounts of cylinder {name}")
    if not spatial:
        asm.add_check(f"same_{axis}", keys,
                      f"cylinder {name} (a planar mounting needs its axis perpendicular to the pins)")
    bodies = (barrel.name, rod.name) + ((f"{name}_yoke",) if spatial else ())
    cyl = Cylinder(name, length, rate, cp, force, bodies)
    asm.cylinders[name] = cyl
    return cyl


def point_key(asm: Assembly, point: sm.Matrix) -> str:
    """Parameter key of a design point given as its symbols."""
    return asm.params.info(point[0].name).key
