"""Pacejka '87 in the model against the formula evaluated independently."""
import math

import numpy as np
import pytest
import sympy as sm

from derive import pacejka, smooth

# Table 5 of the thesis (Bakker, Nyborg & Pacejka 1987)
FX = dict(C=1.65, a1=-21.3, a2=1144, a3=49.6, a4=226, a5=0.069, a6=-0.006, a7=0.056, a8=0.486)
FY = dict(C=1.30, a1=-22.1, a2=1011, a3=1078, a4=1.82, a5=0.208, a6=0, a7=-0.354, a8=0.707,
          a9=0.028, a10=0, a11=14.8)
MZ = dict(C=2.40, a1=-2.72, a2=-2.28, a3=-1.86, a4=-2.73, a5=0.11, a6=-0.07, a7=0.643, a8=-4.04,
          a9=0.015, a10=-0.07, a11=0.945)


def paper_fx(s, fz):   # the paper's equations, written out directly
    C = FX["C"]; D = FX["a1"] * fz**2 + FX["a2"] * fz
    BCD = (FX["a3"] * fz**2 + FX["a4"] * fz) / math.exp(FX["a5"] * fz)
    B = BCD / (C * D); E = FX["a6"] * fz**2 + FX["a7"] * fz + FX["a8"]
    phi = (1 - E) * s + E / B * math.atan(B * s)
    return D * math.sin(C * math.atan(B * phi))


def paper_lat(c, alpha, fz, gamma, moment):
    C = c["C"]; D = c["a1"] * fz**2 + c["a2"] * fz
    if moment:
        BCD = (c["a3"] * fz**2 + c["a4"] * fz) / math.exp(c["a5"] * fz)
    else:
        BCD = c["a3"] * math.sin(c["a4"] * math.atan(c["a5"] * fz))
    B = BCD / (C * D); E = c["a6"] * fz**2 + c["a7"] * fz + c["a8"]
    Sh = c["a9"] * gamma; Sv = (c["a10"] * fz**2 + c["a11"] * fz) * gamma
    phi = (1 - E) * (alpha + Sh) + E / B * math.atan(B * (alpha + Sh))
    return D * math.sin(C * math.atan(B * phi)) + Sv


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
