"""Loop closure against independent closed-form geometry: the tie-bar four-bar
and the cylinder lengths."""
import numpy as np
import pytest

from helpers import rot, solve_positions


def four_bar(D, E, N0, M0, delta_left, M_prev):
    """Planar four-bar: left arm D-N turned by delta_left; right arm E-M of fixed
    length, coupler N-M of fixed length; the branch nearest M_prev."""
    N = D + rot(delta_left) @ (N0 - D)
    r1, r2 = np.linalg.norm(M0 - E), np.linalg.norm(M0 - N0)
    d = np.linalg.norm(N - E)
    a = (r1**2 - r2**2 + d**2) / (2 * d)
    h = np.sqrt(r1**2 - a**2)
    base = E + a * (N - E) / d
    perp = np.array([-(N - E)[1], (N - E)[0]]) / d
    M = min((base + h * perp, base - h * perp), key=lambda m: np.linalg.norm(m - M_prev))
    ang = np.arctan2(*(M - E)[::-1]) - np.arctan2(*(M0 - E)[::-1])
    return M, (ang + np.pi) % (2 * np.pi) - np.pi


def test_tie_bar_and_front_cylinders_match_four_bar_geometry(tractor, vega85, tractor_numba):
    P = lambda k: vega85.get(f"points.{k}")[:2]
    D, E, N0, M0 = P("kingpin_FL"), P("kingpin_FR"), P("tiebar_FL"), P("tiebar_FR")
    idx = tractor.state_index
    p = vega85.vector()
    out_names = tractor.output_names
    M_prev = M0
    y = np.zeros(tractor.n)
    worst = 0.0
    for dl in np.linspace(-0.55, 0.8, 19):   # the steering range the cylinder stops allow
        y[idx["delta_FL"]] = dl
        y = solve_positions(tractor, tractor_numba, p, y)
        M_prev, dr = four_bar(D, E, N0, M0, dl, M_prev)
        worst = max(worst, abs(y[idx["delta_FR"]] - dr))
        out = tractor_numba.outputs(0.0, y, np.zeros(tractor.n), p, np.zeros(6))
        I = D + rot(dl) @ (P("P4_rod") - D)
        L = E + rot(dr) @ (P("P3_rod") - E)
        assert out[out_names.index("cyl_P4")] == pytest.approx(np.linalg.norm(I - P("P4_barrel")), abs=1e-10)
        assert out[out_names.index("cyl_P3")] == pytest.approx(np.linalg.norm(L - P("P3_barrel")), abs=1e-10)
    assert worst < 1e-10
    # an Ackermann trapezoid: the inner wheel turns more (left turn: delta_FL > delta_FR > 0)
    y[idx["delta_FL"]] = 0.5
    y = solve_positions(tractor, tractor_numba, p, y)
    assert 0 < y[idx["delta_FR"]] < 0.5


def test_central_cylinders_follow_the_articulation(tractor, vega85, tractor_numba):
    P = lambda k: vega85.get(f"points.{k}")[:2]
    C = P("articulation")
    idx = tractor.state_index
    p = vega85.vector()
    y = np.zeros(tractor.n)
    for g in np.linspace(-0.6, 0.6, 13):
        y[idx["gamma"]] = g
        y = solve_positions(tractor, tractor_numba, p, y)
        out = tractor_numba.outputs(0.0, y, np.zeros(tractor.n), p, np.zeros(6))
        for cyl, barrel, rod in (("P1", "P1_barrel", "P1_rod"), ("P2", "P2_barrel", "P2_rod")):
            rod_pin = C + rot(-g) @ (P(rod) - C)          # V2 turns by -gamma relative to V1
            expected = np.linalg.norm(rod_pin - P(barrel))
            assert out[tractor.output_names.index(f"cyl_{cyl}")] == pytest.approx(expected, abs=1e-10)
    # extending the right cylinder P1 turns V1 left relative to V2 (gamma > 0)
    y[idx["gamma"]] = 0.2
    y = solve_positions(tractor, tractor_numba, p, y)
    out = tractor_numba.outputs(0.0, y, np.zeros(tractor.n), p, np.zeros(6))
    assert out[tractor.output_names.index("cyl_P1")] > 0.353 > out[tractor.output_names.index("cyl_P2")]
