"""Body poses from the output channels: the rotation convention matches the
model (points fixed in one body stay where the joints put them)."""
import numpy as np
import pytest
from dualsteer.runtime.viewing.pose import body_point, contact_point, quaternion, rotation
from dualsteer.runtime.viewing.video import rotations


def test_rotation_is_z_y_x_and_orthonormal(rng):
    yaw, pitch, roll = rng.uniform(-3, 3, (3, 20))
    R = rotation(yaw, pitch, roll)
    assert np.allclose(R @ np.swapaxes(R, -1, -2), np.eye(3), atol=1e-14)
    assert np.allclose(np.linalg.det(R), 1.0)

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    def ry(a):
        return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])

    def rx(a):
        return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    for k in range(20):
        assert np.allclose(R[k], rz(yaw[k]) @ ry(pitch[k]) @ rx(roll[k]), atol=1e-14)


def test_quaternion_is_the_same_rotation(rng):
    yaw, pitch, roll = rng.uniform(-3, 3, (3, 50))
    q = quaternion(yaw, pitch, roll)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert np.allclose(rotations(q), rotation(yaw, pitch, roll), atol=1e-13)


def test_joints_coincide_in_both_bodies(short_tractor_run):
    """The articulation point C seen from V1 and from V2, a rear wheel centre
    seen from V2 and from the wheel, a kingpin from V1 and from its hub."""
    run = short_tractor_run
    c = run.param("points.articulation")
    assert np.max(np.abs(body_point(run, "V1", c) - body_point(run, "V2", c))) < 1e-9
    w = run.param("bodies.VBL.cm")
    assert np.max(np.abs(body_point(run, "V2", w) - body_point(run, "VBL", w))) < 1e-9
    k = run.param("points.kingpin_FL")
    assert np.max(np.abs(body_point(run, "V1", k) - body_point(run, "VAL", k))) < 1e-9
    # and the frames really moved (the check is not trivially true)
    assert np.ptp(run.channel("V1.yaw")) > 0.05


def test_contact_points_are_on_the_ground(short_tractor_run):
    run = short_tractor_run
    r = run.param("tyre.radius")
    for wheel in ("VFL", "VFR", "VBL", "VBR"):
        z = contact_point(run, wheel, r)[:, 2]
        # the unloaded radius reaches below the ground by the tyre's deflection (9 to 29 mm)
        deflection = run.channel(f"{wheel[1:]}.penetration")
        assert np.max(deflection) > 5e-3
        assert np.max(np.abs(z + deflection)) < 1e-5
    # an upright wheel's contact point is straight under its centre
    pos = np.column_stack([run.channel(f"VBL.{a}") for a in "xyz"])
    assert contact_point(run, "VBL", r)[0, :2] == pytest.approx(pos[0, :2], abs=1e-4)
