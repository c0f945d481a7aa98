"""ISO 789-3 turning diameters: the steady circle at full lock and 0.5 m/s is
within 2 % of the kinematic closed form for each steering mode, the same to
both sides; the closed form against an independent construction."""
import math

import numpy as np
import pytest
from dualsteer.driving.geometry import Geometry
from dualsteer.driving.turning import closed_form, fit_circle, turning


def test_the_circle_fit_recovers_a_known_circle():
    phi = np.linspace(0.3, 5.0, 50)
    xc, yc, r = fit_circle(2.0 + 3.5 * np.cos(phi), -1.0 + 3.5 * np.sin(phi))
    assert (xc, yc, r) == pytest.approx((2.0, -1.0, 3.5), abs=1e-12)


def test_the_articulation_only_closed_form_is_the_textbook_radius(vega85):
    """Front wheels straight: the outer front wheel's centre runs at
    R_F = (a cos g + b) / sin g from the centre, plus the offset to that wheel."""
    g = Geometry.of(vega85)
    gamma = g.gamma_max
    cf = closed_form(g, vega85, "articulation")
    r_front_axle = (g.a * math.cos(gamma) + g.b) / math.sin(gamma)
    half = 0.575                                              # wheel centre from the front axle's middle
    assert cf["turning_diameter"] / 2 == pytest.approx(r_front_axle + half, abs=1e-9)
    assert cf["rear_axle_radius"] == pytest.approx((g.a + g.b * math.cos(gamma)) / math.sin(gamma))


@pytest.mark.slow
def test_turning_diameters_at_half_a_metre_per_second_match_the_closed_form(vega85):
    study = turning(vega85, speed=0.5, turns=1.2)
    by = {(c.mode, c.side): c for c in study.circles}
    for mode in ("both", "front", "articulation"):
        left, right = by[(mode, "left")], by[(mode, "right")]
        for c in (left, right):
            assert c.complete
            assert abs(c.difference) < 0.02, (mode, c.side, c.turning_diameter, c.closed_form_turning)
            assert c.clearance_diameter > c.turning_diameter
        assert left.turning_diameter == pytest.approx(right.turning_diameter, rel=1e-3)
    assert by[("both", "left")].turning_diameter < by[("front", "left")].turning_diameter
