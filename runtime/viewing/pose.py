"""Body poses from a run's channels: every body frame is aligned with the world
in the design configuration and ``<body>.yaw .pitch .roll`` are its z-y-x
angles, so R = Rz(yaw) Ry(pitch) Rx(roll) maps body to world axes."""
from __future__ import annotations

import numpy as np


def rotation(yaw, pitch, roll) -> np.ndarray:
    """Rotation matrices (..., 3, 3) body -> world from z-y-x angles [rad]."""
    yaw, pitch, roll = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (yaw, pitch, roll)))
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    R = np.empty(yaw.shape + (3, 3))
    R[..., 0, 0] = cy * cp
    R[..., 0, 1] = cy * sp * sr - sy * cr
    R[..., 0, 2] = cy * sp * cr + sy * sr
    R[..., 1, 0] = sy * cp
    R[..., 1, 1] = sy * sp * sr + cy * cr
    R[..., 1, 2] = sy * sp * cr - cy * sr
    R[..., 2, 0] = -sp
    R[..., 2, 1] = cp * sr
    R[..., 2, 2] = cp * cr
    return R


def quaternion(yaw, pitch, roll) -> np.ndarray:
    """Unit quaternions (..., 4) in (x, y, z, w) order of the same rotation."""
    hy, hp, hr = (np.asarray(a, dtype=float) / 2 for a in (yaw, pitch, roll))
    cy, sy, cp, sp, cr, sr = np.cos(hy), np.sin(hy), np.cos(hp), np.sin(hp), np.cos(hr), np.sin(hr)
    return np.stack([sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy,
                     cr * cp * cy + sr * sp * sy], axis=-1)


def body_pose(run, body: str) -> tuple[np.ndarray, np.ndarray]:
    """(positions (N, 3) of the mass centre, rotations (N, 3, 3)) of a body."""
    pos = np.column_stack([run.channel(f"{body}.{a}") for a in "xyz"])
    return pos, rotation(run.channel(f"{body}.yaw"), run.channel(f"{body}.pitch"),
                         run.channel(f"{body}.roll"))


def body_point(run, body: str, point) -> np.ndarray:
    """World positions (N, 3) of a point fixed in ``body``, given by its
    design-configuration world coordinates."""
    pos, R = body_pose(run, body)
    local = np.asarray(point, dtype=float) - run.param(f"bodies.{body}.cm")
    return pos + R @ local


def contact_point(run, wheel_body: str, radius: float) -> np.ndarray:
    """Lowest point (N, 3) of a wheel of ``radius`` whose axle is its body y axis."""
    pos, R = body_pose(run, wheel_body)
    axle = R[:, :, 1]
    down = np.array([0.0, 0.0, -1.0]) - axle * (-axle[:, 2:3])
    down /= np.linalg.norm(down, axis=1, keepdims=True)
    return pos + radius * down
