"""The speed controller on a point mass with rolling resistance: it reaches
the set speed with no offset (the integral carries the resistance) and
stays within its force limit."""
import pytest
from dualsteer.driving.speed import SpeedController


def _drive(controller, v0, v_set, resistance, seconds, dt=0.05):
    v = v0
    for _ in range(int(seconds / dt)):
        torque = controller.torque(v_set, v, dt)
        force = torque * controller.wheels / controller.wheel_radius
        assert abs(force) <= controller.force_max * (1 + 1e-12)
        for _ in range(10):                                    # the mass between samples
            v += (force - resistance) / controller.mass * dt / 10
    return v


def test_the_set_speed_is_reached_without_offset_against_rolling_resistance():
    c = SpeedController(2500.0, 0.423, wheels=4)
    v = _drive(c, 0.0, 1.5, resistance=0.03 * 2500 * 9.81, seconds=15.0)
    assert v == pytest.approx(1.5, abs=2e-3)
    assert c.integral == pytest.approx(0.03 * 2500 * 9.81, rel=0.02)


def test_a_saturated_start_does_not_wind_the_integral_up():
    c = SpeedController(2500.0, 0.423, wheels=4, force_max=2000.0)
    v = _drive(c, 0.0, 5.0, resistance=500.0, seconds=30.0)
    assert v == pytest.approx(5.0, abs=0.02)
    overshoot = max(_drive(SpeedController(2500.0, 0.423, force_max=2000.0), 0.0, 5.0, 500.0, t)
                    for t in (8.0, 10.0, 12.0, 14.0))
    assert overshoot < 5.0 * 1.05
