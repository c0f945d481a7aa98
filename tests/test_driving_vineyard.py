"""The vineyard block generator: turns that end on the next row's centre line
heading back, with the geometry of their closed forms."""
import math

import numpy as np
import pytest
from dualsteer.driving.vineyard import Vineyard, turn_pieces, turn_reach


def _end(v):
    x, y, heading = v.path().end
    return x, y, heading


def test_a_u_turn_is_a_half_circle_of_half_the_spacing():
    v = Vineyard(2.5, 10.0, rows=2, headland=2.0, pattern="U")
    pieces = v.path().pieces
    assert [p.kind for p in pieces] == ["line", "arc", "arc", "line"]
    assert 1.0 / pieces[1].k0 == pytest.approx(1.25) and 1.0 / pieces[2].k0 == pytest.approx(1.25)
    assert v.path().length == pytest.approx(20.0 + math.pi * 1.25)
    x, y, heading = _end(v)
    assert (x, y) == pytest.approx((0.0, 2.5), abs=1e-12) and abs(heading) == pytest.approx(math.pi)


def test_a_u_turn_wider_than_its_circle_has_a_straight_between_its_quarters():
    pieces = turn_pieces("U", 5.0, 1.5)
    assert [p.kind for p in pieces] == ["arc", "line", "arc"]
    assert pieces[1].length == pytest.approx(5.0 - 3.0)


def test_an_omega_turn_swings_out_loops_and_lands_on_the_next_row():
    R, w = 3.0, 2.5
    v = Vineyard(w, 10.0, rows=2, headland=10.0, pattern="omega", radius=R)
    p = v.path()
    swing, loop, back = p.pieces[1:4]
    beta = swing.length / R
    assert loop.length / R == pytest.approx(math.pi + 2 * beta)         # heading change pi in all
    assert back.length == pytest.approx(swing.length)
    assert swing.k0 < 0 < loop.k0                                          # away first, then the loop
    x, y, heading = p.end
    assert (x, y) == pytest.approx((0.0, w), abs=1e-9) and abs(heading) == pytest.approx(math.pi)
    # the loop's centre sits sqrt(4 R^2 - ((w + 2R)/2)^2) beyond the row's end
    assert turn_reach("omega", w, R) == pytest.approx(math.sqrt(4 * R**2 - ((w + 2 * R) / 2) ** 2) + R)
    xs, _ = p.position(np.linspace(10.0, 10.0 + swing.length + loop.length + back.length, 400))
    assert xs.max() - 10.0 == pytest.approx(turn_reach("omega", w, R), abs=1e-3)


def test_a_three_point_turn_reverses_the_difference_of_its_diameter_and_the_spacing():
    R, w = 2.0, 2.5
    v = Vineyard(w, 10.0, rows=2, headland=3.0, pattern="three_point", radius=R)
    p = v.path()
    assert [q.direction for q in p.pieces] == [1, 1, -1, 1, 1]
    assert p.pieces[2].length == pytest.approx(2 * R - w)
    x, y, heading = p.end
    assert (x, y) == pytest.approx((0.0, w), abs=1e-9) and abs(heading) == pytest.approx(math.pi)
    # while reversing the vehicle faces +y (heading pi/2) and drives toward -y
    s_mid = p.starts[2] + 0.5 * p.pieces[2].length
    assert p.heading(s_mid)[0] == pytest.approx(math.pi / 2)
    assert p.tangent(s_mid)[0] % (2 * math.pi) == pytest.approx(3 * math.pi / 2)


def test_more_rows_alternate_the_turns_and_the_skip_jumps_rows():
    v = Vineyard(2.0, 5.0, rows=3, headland=5.0, pattern="U", skip=2)
    x, y, heading = v.path().end
    assert (x, y) == pytest.approx((5.0, 8.0), abs=1e-9) and heading == pytest.approx(0.0, abs=1e-12)
    assert len(v.row_lines()) == 5


@pytest.mark.parametrize("pattern, width, radius, words", [
    ("U", 2.5, 1.5, "needs rows at least 3 m apart"),
    ("omega", 7.0, 3.0, "fits rows at most 6 m apart"),
    ("three_point", 7.0, 3.0, "fits rows at most 6 m apart"),
])
def test_a_turn_that_cannot_be_made_says_why(pattern, width, radius, words):
    with pytest.raises(ValueError, match=words):
        turn_pieces(pattern, width, radius)


def test_a_turn_beyond_the_headland_is_refused():
    with pytest.raises(ValueError, match="reaches 3 m beyond the rows; the headland is 2.5 m wide"):
        Vineyard(6.0, 10.0, rows=2, headland=2.5, pattern="U", radius=3.0).path()
