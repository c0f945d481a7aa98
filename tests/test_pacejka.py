"""Pacejka '87 in the model against the formula evaluated independently."""
import numpy as np
import pytest
import sympy as sm
from dualsteer.derive import pacejka, smooth

from validation.tyres import FX, FY, MZ, paper_fx
from validation.tyres import paper_lateral as paper_lat

x, fz, g = sm.symbols("x fz g", real=True)
MODEL_FX = sm.lambdify((x, fz), pacejka.longitudinal(x, fz, FX))
MODEL_FY = sm.lambdify((x, fz, g), smooth.expand_smooth(pacejka.lateral(x, fz, g, FY)))
MODEL_MZ = sm.lambdify((x, fz, g), pacejka.aligning(x, fz, g, MZ))


@pytest.mark.parametrize("load", [2.0, 4.0, 8.0])
def test_forces_equal_the_paper_formulas(load):
    for s in np.linspace(-30, 30, 25):
        assert MODEL_FX(s, load) == pytest.approx(paper_fx(s, load), rel=1e-12, abs=1e-9)
    for a in np.linspace(-12, 12, 25):
        for cam in (0.0, 2.0):
            assert MODEL_FY(a, load, cam) == pytest.approx(paper_lat(FY, a, load, cam, False), rel=1e-12, abs=1e-9)
            assert MODEL_MZ(a, load, cam) == pytest.approx(paper_lat(MZ, a, load, cam, True), rel=1e-12, abs=1e-9)


def test_signs_iso():
    # traction slip -> forward force; positive slip angle -> force to the left, aligning moment negative
    assert MODEL_FX(5.0, 4.0) > 0 and MODEL_FX(-5.0, 4.0) < 0
    assert MODEL_FY(3.0, 4.0, 0.0) > 0 and MODEL_MZ(3.0, 4.0, 0.0) < 0
    # peak longitudinal force near mu = 1 at 4 kN (D = a1 Fz^2 + a2 Fz = 4235 N)
    assert max(MODEL_FX(s, 4.0) for s in range(1, 60)) == pytest.approx(4235.2, rel=1e-3)


def test_lifted_wheel_gives_zero_force():
    assert MODEL_FX(20.0, 0.0) == 0.0
    assert MODEL_FY(5.0, 0.0, 0.0) == 0.0
    assert MODEL_MZ(5.0, 0.0, 0.0) == 0.0
