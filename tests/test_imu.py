"""The IMU channels against the IMU point's path (from the body poses and the
mount point) and the body rates."""
import numpy as np
from dualsteer.runtime.viewing.pose import rotation
from scipy.integrate import cumulative_trapezoid

import dualsteer as ds


def test_accelerometer_and_gyro_follow_the_imu_point_and_the_frame():
    sc = ds.load_scenario({
        "name": "imu", "model": "tractor", "params": str(ds.data_path("vega85")), "duration": 1.5,
        "output_rate": 1000.0, "initial": {"speed": 1.0},
        "inputs": {"T_FL": 60.0, "T_FR": 60.0, "valve_central": {"kind": "sine", "amplitude": 1.0, "omega": 2.0},
                   "valve_front": {"kind": "sine", "amplitude": 1.0, "omega": 2.0}},
        "solver": {"rtol": 1e-7, "atol": 1e-2}})
    r = ds.simulate(sc, backend="casadi")
    t = r.t
    R = np.array([rotation(*(r.channel(f"V1.{a}")[k] for a in ("yaw", "pitch", "roll"))) for k in range(len(t))])
    arm = np.asarray(r.param("points.imu")) - np.asarray(r.param("bodies.V1.cm"))
    pos = np.column_stack([r.channel(f"V1.{c}") for c in "xyz"]) + np.einsum("kij,j->ki", R, arm)
    vel = np.gradient(pos, t, axis=0)
    a_body = np.column_stack([r.channel(f"imu.a{c}") for c in "xyz"])
    # the accelerometer, turned to the world frame and less gravity, integrates to the
    # IMU point's velocity (robust to the brief friction and valve events of this run) ...
    a_world = np.einsum("kij,kj->ki", R, a_body) - [0.0, 0.0, r.param("gravity")]
    v_int = vel[1] + cumulative_trapezoid(a_world[1:], t[1:], axis=0, initial=0.0)
    assert np.max(np.abs(v_int - vel[1:])[:-2]) < 1e-3                     # [m/s] over 1.5 s
    # ... and agrees pointwise with the second difference of the path, except in the
    # few milliseconds that a 1 kHz second difference cannot resolve
    body = np.einsum("kji,kj->ki", R, np.gradient(vel, t, axis=0) + [0.0, 0.0, r.param("gravity")])
    inner = slice(20, -20)
    for i, c in enumerate("xyz"):
        assert np.percentile(np.abs(body[inner, i] - a_body[inner, i]), 99) < 0.02, c   # [m/s^2]
    # gyro: rate of the frame's yaw (pitch and roll stay small here)
    yaw_rate = np.gradient(np.unwrap(r.channel("V1.yaw")), t)
    assert np.max(np.abs(yaw_rate[inner] - r.channel("imu.yaw_rate")[inner])) < 0.01


def test_accelerometer_reads_plus_g_upwards_at_rest_on_level_ground():
    sc = ds.load_scenario({
        "name": "imu-rest", "model": "tractor", "params": str(ds.data_path("vega85")), "duration": 0.5,
        "output_rate": 100.0, "inputs": {}})
    r = ds.simulate(sc)
    # settled on its tyres the frame sits slightly pitched (the axles carry different loads):
    # the accelerometer reads gravity, +g upwards, turned into the frame
    R = rotation(*(r.channel(f"V1.{a}")[-1] for a in ("yaw", "pitch", "roll")))
    expected = R.T @ [0.0, 0.0, r.param("gravity")]
    measured = [r.channel(f"imu.a{c}")[-1] for c in "xyz"]
    assert np.max(np.abs(np.subtract(measured, expected))) < 1e-3                 # [m/s^2]
    assert abs(r.channel("V1.pitch")[-1]) < 0.05                                   # [rad]
