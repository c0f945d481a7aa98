"""Rigid bodies with symbolic mass, principal inertia and design mass-centre position.

Convention: every body frame is aligned with the world frame (x forward, y left,
z up) in the *design configuration* (all joint coordinates zero), and all points
are given in world coordinates of that configuration (the thesis' Table 2).  A
point's position on a body is therefore simply ``point - body.cm`` in the body
frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from .parameters import PRINCIPAL, Parameters


@dataclass
class Body:
    """A sympy RigidBody plus the design position of its mass centre."""

    name: str
    rigid: me.RigidBody
    cm: sm.Matrix            # design position of the mass centre [m], world frame
    massless: bool = False

    @property
    def frame(self) -> me.ReferenceFrame:
        return self.rigid.frame

    @property
    def masscenter(self) -> me.Point:
        return self.rigid.masscenter

    @property
    def mass(self):
        return self.rigid.mass

    def offset(self, point: sm.Matrix) -> me.Vector:
        """Vector from the mass centre to a design point, in this body's frame."""
        d = point - self.cm
        return d[0] * self.frame.x + d[1] * self.frame.y + d[2] * self.frame.z

    def point(self, name: str, design_point: sm.Matrix, newtonian: me.ReferenceFrame) -> me.Point:
        """A point fixed on the body at a design-configuration position, with its
        velocity in the Newtonian frame set from the body's motion."""
        p = self.masscenter.locatenew(f"{self.name}_{name}", self.offset(design_point))
        p.v2pt_theory(self.masscenter, newtonian, self.frame)
        return p


def rigid_body(params: Parameters, name: str, doc: str, cm: sm.Matrix | None = None) -> Body:
    """A body with parameters ``bodies.<name>.mass``, ``.inertia`` and ``.cm``.

    ``cm`` may be given to place the mass centre at an existing point instead of
    a parameter of its own.
    """
    mass = params.scalar(f"bodies.{name}.mass", "kg", f"mass of {doc}", kind="mass")
    principal = params.vector(f"bodies.{name}.inertia", "kg m^2",
                              f"principal moments of inertia of {doc} about its mass centre, "
                              "body axes (aligned with x, y, z in the design position)",
                              components=PRINCIPAL, kind="inertia")
    if cm is None:
        cm = params.vector(f"bodies.{name}.cm", "m", f"design position of the mass centre of {doc}",
                           kind="point")
    frame = me.ReferenceFrame(f"{name}_frame")
    masscenter = me.Point(f"{name}_cm")
    inertia = me.inertia(frame, *principal)
    rigid = me.RigidBody(name, masscenter=masscenter, frame=frame, mass=mass,
                         inertia=(inertia, masscenter))
    return Body(name, rigid, cm)


def massless_link(name: str, at: sm.Matrix) -> Body:
    """A massless intermediate body, used to chain two pins into a universal joint."""
    frame = me.ReferenceFrame(f"{name}_frame")
    masscenter = me.Point(f"{name}_cm")
    rigid = me.RigidBody(name, masscenter=masscenter, frame=frame, mass=sm.S.Zero,
                         inertia=(me.inertia(frame, 0, 0, 0), masscenter))
    return Body(name, rigid, at, massless=True)


def ground(name: str = "ground") -> Body:
    """The Newtonian frame as a body, origin at the world origin."""
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    rigid = me.RigidBody(name, masscenter=origin, frame=frame, mass=sm.S.Zero,
                         inertia=(me.inertia(frame, 0, 0, 0), origin))
    return Body(name, rigid, sm.zeros(3, 1), massless=True)
