"""Joints between bodies, built on sympy.physics.mechanics joints.

Every joint's coordinate carries the joint's name (``gamma``, ``delta_FL``,
``P1_stroke`` ...) and its speed the same name with ``_dot``; these names are
used unchanged in the manifest, the CSV columns and the plot labels.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from .bodies import Body

AXES = {"x": 0, "y": 1, "z": 2}


def frame_axis(frame: me.ReferenceFrame, axis: str) -> me.Vector:
    """'x', 'y', 'z' or '-x', '-y', '-z' of a frame."""
    sign = -1 if axis.startswith("-") else 1
    return sign * [frame.x, frame.y, frame.z][AXES[axis.lstrip("-")]]


@dataclass
class FreeJoint:
    """Six coordinates of a body free in space (sympy has no 6-DOF joint).

    Coordinates ``<body>_x, _y, _z``: world position of the body's reference point
    (the world origin in the design configuration); ``<body>_yaw, _pitch, _roll``:
    body-fixed z-y-x angles.  Speeds ``<body>_vx, _vy, _vz``: velocity of the
    reference point and ``<body>_wx, _wy, _wz``: angular velocity, both in body
    axes.
    """

    name: str
    coordinates: list
    speeds: list
    kdes: list
    reference: me.Point


def free_joint(newtonian: Body, body: Body) -> FreeJoint:
    n = body.name
    N = newtonian.frame
    x, y, z, yaw, pitch, roll = me.dynamicsymbols(
        f"{n}_x {n}_y {n}_z {n}_yaw {n}_pitch {n}_roll")
    vx, vy, vz, wx, wy, wz = me.dynamicsymbols(
        f"{n}_vx {n}_vy {n}_vz {n}_wx {n}_wy {n}_wz")
    B = body.frame
    B.orient_body_fixed(N, (yaw, pitch, roll), "zyx")
    euler_rate_omega = B.ang_vel_in(N)
    B.set_ang_vel(N, wx * B.x + wy * B.y + wz * B.z)
    reference = newtonian.masscenter.locatenew(f"{n}_ref", x * N.x + y * N.y + z * N.z)
    reference.set_vel(N, vx * B.x + vy * B.y + vz * B.z)
    body.masscenter.set_pos(reference, body.cm[0] * B.x + body.cm[1] * B.y + body.cm[2] * B.z)
    body.masscenter.v2pt_theory(reference, N, B)
    t = me.dynamicsymbols._t
    vel_world = (vx * B.x + vy * B.y + vz * B.z).express(N)
    kdes = [x.diff(t) - vel_world.dot(N.x), y.diff(t) - vel_world.dot(N.y),
            z.diff(t) - vel_world.dot(N.z)]
    kdes += [euler_rate_omega.dot(B.x) - wx, euler_rate_omega.dot(B.y) - wy,
             euler_rate_omega.dot(B.z) - wz]
    return FreeJoint(n, [x, y, z, yaw, pitch, roll], [vx, vy, vz, wx, wy, wz], kdes, reference)


def _speed(name):
    return me.dynamicsymbols(f"{name}_dot")


def pin(name: str, parent: Body, child: Body, at: sm.Matrix, axis: str = "z") -> me.PinJoint:
    """Revolute joint at design point ``at`` about ``axis`` of the parent frame."""
    q = me.dynamicsymbols(name)
    return me.PinJoint(name, parent.rigid, child.rigid, coordinates=q, speeds=_speed(name),
                       parent_point=parent.offset(at), child_point=child.offset(at),
                       joint_axis=frame_axis(parent.frame, axis))


def aligned_frame(name: str, frame: me.ReferenceFrame, direction: sm.Matrix) -> me.ReferenceFrame:
    """A frame fixed in ``frame`` whose x axis is the unit vector ``direction``
    and whose y axis lies in ``frame``'s x-y plane (explicit direction cosines,
    no trigonometry)."""
    d = [direction[0], direction[1], direction[2]]
    h = sm.sqrt(d[0] ** 2 + d[1] ** 2)
    ey = [-d[1] / h, d[0] / h, sm.S.Zero]
    ez = [d[1] * ey[2] - d[2] * ey[1], d[2] * ey[0] - d[0] * ey[2], d[0] * ey[1] - d[1] * ey[0]]
    F = me.ReferenceFrame(name)
    F.orient_dcm(frame, sm.Matrix([d, ey, ez]))
    return F


def planar_frame(name: str, frame: me.ReferenceFrame, direction: sm.Matrix) -> me.ReferenceFrame:
    """As :func:`aligned_frame` for a direction in the x-y plane: z stays frame.z."""
    d = [direction[0], direction[1]]
    F = me.ReferenceFrame(name)
    F.orient_dcm(frame, sm.Matrix([[d[0], d[1], 0], [-d[1], d[0], 0], [0, 0, 1]]))
    return F
