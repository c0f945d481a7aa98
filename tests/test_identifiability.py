"""Fisher information -> rank, condition, intervals, correlations and the
parameter groups the data cannot tell apart, named in words."""
import numpy as np
from dualsteer.calibration.identifiability import Identifiability
from dualsteer.calibration.parameters import directions

import dualsteer as ds


def _dirs():
    return directions(ds.load_parameters("toy"), ["bodies.V2.mass", "bodies.P1A.mass", "cylinders.P1.friction",
                                                  "bodies.P1B.inertia[0]"])


def test_a_combination_and_an_unseen_parameter_are_named():
    rng = np.random.default_rng(0)
    a, c = rng.normal(size=200), rng.normal(size=200)
    J = np.column_stack([a, -0.8 * a, c, np.zeros(200)]) * 50        # mass and P1A mass act only as a - 0.8 b
    info = Identifiability(_dirs(), J.T @ J, 200)
    assert info.rank == 2 and info.condition > 1e6
    ok = info.identifiable()
    assert list(ok) == [False, False, True, False]
    texts = [g["text"] for g in info.groups()]
    # columns a and -0.8 a: raising P1A's mass by 1 % and V2's by 0.8 % leaves the data unchanged
    assert any("bodies.P1A.mass, bodies.V2.mass cannot be told apart" in t and "raising bodies.V2.mass by 0.8 %" in t
               for t in texts), texts
    assert any(t.startswith("bodies.P1B.inertia[0] is not seen") for t in texts), texts
    lo, hi = info.intervals()[2]
    assert lo < 50.0 < hi and (hi - lo) / 50.0 < 0.1
    assert "| cylinders.P1.friction |" in info.report()


def test_independent_parameters_have_the_cramer_rao_intervals():
    J = np.diag([100.0, 200.0, 400.0, 800.0])
    info = Identifiability(_dirs(), J.T @ J, 4)
    hw = info.half_width_scaled()
    np.testing.assert_allclose(hw, 1.959963984540054 / np.array([100.0, 200.0, 400.0, 800.0]), rtol=1e-6)
    np.testing.assert_allclose(info.correlation(), np.eye(4), atol=1e-9)
    assert info.groups() == []
