"""Loop closure: two points on two branches of the kinematic tree must coincide.

A closed chain is cut at one joint; the tree is built through the remaining
joints and the cut joint becomes holonomic constraints g(q) = 0 (kept in the
DAE, never solved by hand).  For a planar loop (all revolute axes parallel,
prismatic axes perpendicular to them) only the two in-plane components are
independent; a spatial loop uses all three.
"""
from __future__ import annotations

import sympy.physics.mechanics as me

from .assembly import Assembly


def close_loop(asm: Assembly, loop: str, point_a: me.Point, point_b: me.Point,
               directions: list[me.Vector]) -> None:
    """Constrain ``point_a`` and ``point_b`` to coincide along ``directions``.

    ``directions`` are unit vectors fixed in one body of the loop, e.g.
    ``[V1.x, V1.y]`` for a loop in V1's x-y plane.
    """
    gap = point_a.pos_from(point_b)
    for k, direction in enumerate(directions):
        asm.add_constraint(f"{loop}_{'xyz'[k]}", gap.dot(direction), loop)


def planar(frame: me.ReferenceFrame, axis: str = "z") -> list[me.Vector]:
    """In-plane directions of a loop whose revolute axes are ``frame.<axis>``."""
    return {"z": [frame.x, frame.y], "y": [frame.z, frame.x], "x": [frame.y, frame.z]}[axis]


def spatial(frame: me.ReferenceFrame) -> list[me.Vector]:
    return [frame.x, frame.y, frame.z]
