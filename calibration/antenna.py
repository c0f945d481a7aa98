"""A position channel logged at a point fixed on a body, not at its mass centre:
a GNSS antenna on the cab roof (``[channels."V1.x"] point = [x, y, z]`` in
calib.toml: the point's design-configuration world coordinates [m], as the
parameter file's ``points``).

The body's channels ``<body>.x .y .z`` are its mass centre and ``<body>.yaw
.pitch .roll`` its z-y-x angles (runtime/viewing/pose.py), so the point is at
X + R(yaw, pitch, roll) (p - cm), cm the body's mass centre in the design
configuration (``bodies.<body>.cm``, which the fit may move too).  Its
sensitivity to the fitted values: that of X, plus dR/d angle (p - cm) times the
angles' sensitivities, less R's column c for a fitted ``bodies.<body>.cm[c]``.
"""
from __future__ import annotations

import numpy as np
from dualsteer.runtime.viewing import rotation

ANGLES = ("yaw", "pitch", "roll")
STEP = 1e-6          # [rad] central differences of the rotation matrix (error about 1e-13)


def body_and_axis(name: str) -> tuple[str, int]:
    """("V1", 0) for channel "V1.x"."""
    body, axis = name.rsplit(".", 1)
    return body, "xyz".index(axis)


def lever(ch, params) -> np.ndarray:
    """[m] from the body's mass centre to the point, in the body's axes (p - cm)."""
    body, _ = body_and_axis(ch.name)
    return np.asarray(ch.point, dtype=float) - np.asarray(params.get(f"bodies.{body}.cm"), dtype=float)


def cm_columns(ch, dirs) -> list[tuple[int, int]]:
    """(column, component) for every fitted direction that moves the body's mass centre (a tie counts
    each of its keys)."""
    body, _ = body_and_axis(ch.name)
    out = []
    for col, d in enumerate(dirs):
        for c in range(3):
            out += [(col, c)] * d.keys.count(f"bodies.{body}.cm[{c}]")
    return out


def at_point(ch, value, block, params, dirs):
    """(values (N,), sensitivities (N, k + ...)) of the channel at the point: ``value(name)`` the
    simulated channel, ``block(name)`` its sensitivities (columns: ``dirs`` first), or None for
    values only."""
    body, a = body_and_axis(ch.name)
    angles = [value(f"{body}.{n}") for n in ANGLES]
    arm = lever(ch, params)
    R = rotation(*angles)
    values = value(ch.name) + R[:, a, :] @ arm
    if block is None:
        return values, None
    out = np.array(block(ch.name), dtype=float)
    for i, name in enumerate(ANGLES):
        up, down = list(angles), list(angles)
        up[i], down[i] = angles[i] + STEP, angles[i] - STEP
        dR = (rotation(*up)[:, a, :] - rotation(*down)[:, a, :]) / (2 * STEP)
        out += (dR @ arm)[:, None] * block(f"{body}.{name}")
    for col, c in cm_columns(ch, dirs):
        out[:, col] -= R[:, a, c]
    return values, out
