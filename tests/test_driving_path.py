"""Paths of lines, arcs and clothoids against closed forms: arc length,
positions, the clothoid's curvature and its Fresnel-integral position,
closest-point projection of known points, reversing pieces and cusps."""
import math

import numpy as np
import pytest
from dualsteer.driving.path import Path, arc, clothoid, line, wrap
from scipy.special import fresnel


def test_a_line_then_an_arc_has_the_closed_form_length_and_positions():
    R, angle = 3.0, 1.2
    p = Path([line(5.0), arc(R, angle)], start=(1.0, 2.0), heading=0.3)
    assert p.length == pytest.approx(5.0 + R * angle, rel=1e-15)
    # the arc's centre: R to the left of the line's end
    ex, ey = 1.0 + 5.0 * math.cos(0.3), 2.0 + 5.0 * math.sin(0.3)
    cx, cy = ex - R * math.sin(0.3), ey + R * math.cos(0.3)
    s = 5.0 + np.linspace(0.0, R * angle, 7)
    x, y = p.position(s)
    np.testing.assert_allclose(np.hypot(x - cx, y - cy), R, atol=1e-12)
    np.testing.assert_allclose(p.tangent(s), 0.3 + (s - 5.0) / R, atol=1e-12)
    np.testing.assert_allclose(p.curvature(s[1:]), 1.0 / R)
    assert p.end[2] == pytest.approx(wrap(0.3 + angle), abs=1e-12)


def test_a_clothoid_s_curvature_is_linear_and_its_position_the_fresnel_integrals():
    L, k1 = 4.0, 0.5
    p = Path([clothoid(L, 0.0, k1)])
    s = np.linspace(0.0, L, 9)
    np.testing.assert_allclose(p.curvature(s), k1 * s / L, atol=1e-15)
    c = k1 / L                                    # kappa = c s, heading c s^2 / 2
    np.testing.assert_allclose(p.tangent(s), c * s**2 / 2, atol=1e-14)
    S, C = fresnel(s * math.sqrt(c / math.pi))
    x, y = p.position(s)
    np.testing.assert_allclose(x, math.sqrt(math.pi / c) * C, atol=1e-12)
    np.testing.assert_allclose(y, math.sqrt(math.pi / c) * S, atol=1e-12)


@pytest.mark.parametrize("d", [-0.4, 0.0, 0.7])
def test_a_point_off_an_arc_projects_radially_with_a_signed_lateral_error(d):
    """A left arc of radius 5 about (0, 5) from the origin: a point at radius 5 - d
    (d > 0: inside, to the left) at polar angle phi projects on s = 5 phi, lateral +d."""
    p = Path([arc(5.0, math.pi)])
    phi = 1.1
    x, y = (5.0 - d) * math.sin(phi), 5.0 - (5.0 - d) * math.cos(phi)
    pr = p.project(x, y, heading=phi + 0.2)
    assert pr.s == pytest.approx(5.0 * phi, abs=1e-9)
    assert pr.lateral == pytest.approx(d, abs=1e-9)
    assert pr.heading_error == pytest.approx(0.2, abs=1e-9)
    assert pr.curvature == pytest.approx(0.2)


def test_beyond_the_end_a_path_goes_on_straight():
    p = Path([line(2.0), arc(1.0, math.pi / 2)])     # ends at (3, 1) heading +y
    pr = p.project(3.2, 4.0)
    assert pr.s == pytest.approx(p.length + 3.0, abs=1e-9)
    assert pr.lateral == pytest.approx(-0.2, abs=1e-9)
    assert pr.curvature == 0.0


def test_a_reversing_piece_flips_the_vehicle_heading_and_runs_back_from_a_cusp():
    """Forward 3 m along +x, then 2 m in reverse: the path runs back along -x
    while the vehicle still faces +x (heading error 0 for a vehicle facing +x)."""
    p = Path([line(3.0), line(2.0, direction=-1)])
    x, y = p.position([3.0, 4.0, 5.0])
    np.testing.assert_allclose(x, [3.0, 2.0, 1.0], atol=1e-12)
    assert p.direction(4.0)[0] == -1
    assert p.heading(4.0)[0] == pytest.approx(0.0, abs=1e-12)
    pr = p.project(1.5, 0.1, heading=0.0, near=4.0, window=1.0)
    assert pr.s == pytest.approx(4.5, abs=1e-9) and pr.direction == -1
    assert pr.heading_error == pytest.approx(0.0, abs=1e-12)
    assert pr.lateral == pytest.approx(-0.1, abs=1e-9)     # left of travel (-x) is -y


def test_the_window_keeps_the_projection_on_the_part_being_driven():
    """A U: the return leg passes 2 m beside the first; near the start the
    window keeps a point 1.2 m off the first leg on it."""
    p = Path([line(10.0), arc(1.0, math.pi), line(10.0)])
    far = p.project(5.0, 1.2, near=5.0, window=3.0)
    assert far.s == pytest.approx(5.0, abs=1e-9) and far.lateral == pytest.approx(1.2, abs=1e-9)
    free = p.project(5.0, 1.2)
    assert free.s > 10.0                                  # the nearer return leg


def test_tracking_never_looks_across_a_change_of_direction():
    """Forward 4 m, back 3 m over the same line: a vehicle at x = 2 seen last at
    s = 1 stays on the forward leg, one seen at s = 5 on the reversing leg."""
    p = Path([line(4.0), line(3.0, direction=-1)])
    assert p.cusps() == [4.0]
    assert p.track(2.0, 0.0, 0.0, 1.0).s == pytest.approx(2.0, abs=1e-9)
    back = p.track(2.0, 0.0, 0.0, 5.0)
    assert back.s == pytest.approx(6.0, abs=1e-9) and back.direction == -1
