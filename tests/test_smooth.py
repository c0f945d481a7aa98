"""The smooth switches: exact outside their width, C1, derivatives right."""
import numpy as np
import pytest
import sympy as sm
from dualsteer.derive import smooth


def numeric(f):
    return sm.lambdify((smooth._X, smooth._W), f.template, "math")


@pytest.mark.parametrize("name", ["Ramp", "RampIntegral", "Ramp_dx"])
def test_derivatives_match_finite_differences(name):
    cls = smooth.registered_functions()[name]
    f = numeric(cls)
    dfx = numeric(smooth.derivative_function(cls, 1))
    dfw = numeric(smooth.derivative_function(cls, 2))
    w, h = 0.3, 1e-7
    for x in np.linspace(-0.2, 0.6, 33):
        if min(abs(x), abs(x - w)) < 1e-6:
            continue
        assert dfx(x, w) == pytest.approx((f(x + h, w) - f(x - h, w)) / (2 * h), abs=1e-6)
        assert dfw(x, w) == pytest.approx((f(x, w + h) - f(x, w - h)) / (2 * h), abs=1e-6)


def test_ramp_is_exact_outside_its_width_and_c1():
    f, df = numeric(smooth.Ramp), numeric(smooth.RampSlope)
    w = 0.1
    assert f(-1.0, w) == 0.0 and f(0.0, w) == 0.0 and f(0.25, w) == 0.25 and f(w, w) == pytest.approx(w)
    for x0 in (0.0, w):
        assert f(x0 - 1e-12, w) == pytest.approx(f(x0 + 1e-12, w), abs=1e-10)
        assert df(x0 - 1e-12, w) == pytest.approx(df(x0 + 1e-12, w), abs=1e-9)


def test_ramp_integral_is_the_spring_potential():
    F, E = numeric(smooth.Ramp), numeric(smooth.RampIntegral)
    from scipy.integrate import quad
    for x in (0.05, 0.1, 0.7):
        assert E(x, 0.1) == pytest.approx(quad(lambda s: F(s, 0.1), 0, x, points=[0.1])[0], rel=1e-10)


def test_unilateral_contact_never_pulls():
    pen, rate = sm.symbols("pen rate", real=True)
    force = sm.lambdify((pen, rate), smooth.expand_smooth(smooth.unilateral(pen, rate, 1e5, 1e3, 1e-3, 1.0)))
    assert force(-0.1, -5.0) == 0.0 and force(-0.1, 5.0) == 0.0
    assert force(0.01, -100.0) == 0.0           # separating fast: no pull
    assert force(0.01, 0.0) == pytest.approx(1e3)
