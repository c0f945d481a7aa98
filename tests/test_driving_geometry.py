"""The kinematic articulated tractor of a parameter set: steering limits from
the cylinders' strokes (the numbers params/vega85.toml states), rates from
the pump flows, curvature closed forms and their inverse."""
import math

import numpy as np
import pytest
from dualsteer.driving.geometry import Geometry, curvature

import dualsteer as ds


@pytest.fixture(scope="module")
def simple(vega85):
    return Geometry.of(vega85)


@pytest.fixture(scope="module")
def orbitrol(root):
    model = ds.Model.load("tractor_orbitrol")
    return Geometry.of(ds.load_parameters(root / "params" / "vega85.toml", model))


def test_the_limits_are_the_strokes_the_parameter_file_states(simple):
    """vega85.toml: +-34.1 deg articulation, 41.7 deg inner and 30.7 deg outer front wheel."""
    assert math.degrees(simple.gamma_max) == pytest.approx(34.1, abs=0.05)
    assert math.degrees(simple.delta_inner_max) == pytest.approx(41.7, abs=0.05)
    assert math.degrees(simple.delta_outer_max) == pytest.approx(30.7, abs=0.05)
    assert (simple.a, simple.b) == pytest.approx((0.65, 0.845))


def test_the_rates_are_the_pump_flow_over_the_swept_volume_per_radian(simple, orbitrol):
    """Central pair 50/25 mm on a 0.105 m lever, 12 L/min; front pair 40/20 mm."""
    swept = math.pi / 4 * (2 * 0.05**2 - 0.025**2) * 0.105
    assert simple.gamma_rate == pytest.approx(2.0e-4 / swept, rel=1e-9)
    # front pair on the left hub: the kingpin (0, 0.375) to the line of P4 (0.04, 0.05) - (0.085, 0.39)
    lever = abs(-0.04 * 0.34 - 0.325 * 0.045) / math.hypot(0.045, 0.34)
    front = math.pi / 4 * (2 * 0.04**2 - 0.02**2) * lever
    assert simple.delta_rate == pytest.approx(1.333e-4 / front, rel=1e-9)
    # orbitrol: 80 cm^3/rev over the front pair's swept volume per radian of the hubs
    assert orbitrol.steer_per_wheel == pytest.approx(1.273e-5 / front, rel=1e-9)


def test_the_curvature_has_the_closed_forms_of_each_mode():
    a, b = 0.65, 0.845
    d = np.linspace(-0.6, 0.6, 7)
    np.testing.assert_allclose(curvature(a, b, 0.0, d), np.tan(d) / (a + b), atol=1e-15)
    np.testing.assert_allclose(curvature(a, b, d, 0.0), np.sin(d) / (a + b * np.cos(d)), atol=1e-15)


def test_the_curvature_is_the_rear_axle_s_circle_about_the_instant_centre():
    """Both steered: the instantaneous centre on the rear axle's line, at 1/kappa,
    is the same distance along the front wheel's normal from the front axle."""
    a, b, g, dl = 0.65, 0.845, 0.4, 0.3
    k = float(curvature(a, b, g, dl))
    centre = np.array([0.0, 1.0 / k])
    front = np.array([b + a * math.cos(g), a * math.sin(g)])
    wheel = np.array([math.cos(g + dl), math.sin(g + dl)])
    assert float(np.dot(centre - front, wheel)) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("mode", ["both", "front", "articulation"])
def test_steering_for_inverts_the_curvature_and_saturates_at_lock(simple, mode):
    k_max = simple.max_curvature(mode)
    for k in (-0.9 * k_max, -0.2 * k_max, 0.0, 0.5 * k_max):
        g, d = simple.steering_for(k, mode)
        assert float(curvature(simple.a, simple.b, g, d)) == pytest.approx(k, abs=1e-9)
    assert simple.steering_for(2 * k_max, mode) == pytest.approx(simple.lock(mode))


def test_both_systems_turn_tighter_than_either_alone(simple):
    both, front, art = (simple.min_radius(m) for m in ("both", "front", "articulation"))
    assert both < front < art
    assert front == pytest.approx((0.65 + 0.845) / math.tan(simple.delta_max))
