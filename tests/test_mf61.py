"""Magic Formula 6.1 (tyres/magic_formula.py, derive/mf61.py): the SymPy
expressions the model is generated from against values computed by an
independent implementation (TyreDyn; tools/mf61_reference.py wrote
tests/data/mf61_reference.json), and the limits of combined slip for both tyre
models."""
import json
import math
from pathlib import Path

import pytest
import sympy as sm
from dualsteer.derive import mf61, pacejka, smooth
from dualsteer.runtime.files.tir import load_tir

DATA = Path(__file__).parent / "data"
REFERENCE = json.loads((DATA / "mf61_reference.json").read_text())
CHANNELS = ("FX0", "FY0", "MZ0", "FX", "FY")


@pytest.fixture(scope="module")
def lambdified():
    """The model's SymPy expressions with the example file's numbers, as Python functions."""
    values = load_tir(DATA / "mf61_example.tir").values
    p = {k: sm.Symbol(k) for k in mf61.KEYS["combined"]}
    ka, al, ga, fz, ca = sm.symbols("kappa alpha_star gamma fz cos_alpha")
    pure = mf61.forces(p, ka, al, ga, fz, ca, "pure")
    combined = mf61.forces(p, ka, al, ga, fz, ca, "combined")
    numbers = {p[k]: values[k] for k in p}
    exprs = dict(zip(CHANNELS, (*pure, *combined[:2])))
    return {n: sm.lambdify((ka, al, ga, fz, ca), smooth.expand_smooth(e.xreplace(numbers)), "math")
            for n, e in exprs.items()}


def test_mf61_agrees_with_an_independent_implementation(lambdified):
    """225 points (loads 1.5-7 kN, slip angles -0.2-0.15 rad, slips -0.3-0.2, cambers
    -0.05-0.04 rad): pure and combined Fx, Fy within 1e-6 relative (to |value|, or
    1e-3 Fz where the value is smaller), Mz at zero camber (docs/tyres.md: where
    TyreDyn's camber terms of Mz differ from MFeval's)."""
    assert "TyreDyn" in REFERENCE["source"] and len(REFERENCE["rows"]) == 225
    compared = 0
    for r in REFERENCE["rows"]:
        args = (r["SL"], math.tan(r["SA"]), r["IA"], r["FZ"], math.cos(r["SA"]))
        for name in CHANNELS:
            if name == "MZ0" and r["IA"] != 0.0:
                continue
            ours = lambdified[name](*args)
            assert abs(ours - r[name]) <= 1e-6 * max(abs(r[name]), 1e-3 * r["FZ"]), (name, r, ours)
            compared += 1
    assert compared == 225 * 4 + 75


def test_combined_slip_is_pure_slip_at_zero_of_the_other_slip(lambdified):
    """MF 6.1: G_xa(alpha = 0) = 1 and G_yk(kappa = 0) = 1, S_Vyk(kappa = 0) = 0 exactly;
    and each combined force is smaller than the pure one when both slips act."""
    for fz in (1500.0, 4000.0, 7000.0):
        for x in (-0.3, -0.05, 0.02, 0.2):
            for gamma in (-0.05, 0.0, 0.04):
                pure = {n: lambdified[n](x, math.tan(x), gamma, fz, math.cos(x)) for n in CHANNELS}
                assert lambdified["FX"](x, 0.0, gamma, fz, 1.0) == pytest.approx(
                    lambdified["FX0"](x, 0.0, gamma, fz, 1.0), rel=1e-14)
                assert lambdified["FY"](0.0, math.tan(x), gamma, fz, math.cos(x)) == pytest.approx(
                    pure["FY0"], rel=1e-14)
                assert abs(lambdified["FX"](0.1, math.tan(x), gamma, fz, math.cos(x))) < \
                    abs(lambdified["FX0"](0.1, 0.0, gamma, fz, 1.0))
                assert abs(lambdified["FY"](0.15, math.tan(x), 0.0, fz, math.cos(x))) < \
                    abs(lambdified["FY0"](0.0, math.tan(x), 0.0, fz, math.cos(x)))


def test_the_87_combination_is_pure_slip_at_zero_of_the_other_slip():
    """The '87 weighting functions are 1 at zero of the other slip, and reduce
    each force when the other slip acts (even in the other slip)."""
    fx0, fy0, k, t, bx, by = sm.symbols("fx0 fy0 kappa tan_alpha bx by")
    fx, fy = pacejka.combined(fx0, fy0, k, t, bx, by)
    assert sm.simplify(fx.subs(t, 0) - fx0) == 0 and sm.simplify(fy.subs(k, 0) - fy0) == 0
    f = sm.lambdify((fx0, fy0, k, t, bx, by), (fx, fy))
    for kappa, tan_alpha in ((0.1, 0.05), (-0.1, -0.05), (0.3, 0.2)):
        gx, gy = f(1.0, 1.0, kappa, tan_alpha, 10.0, 8.0)
        assert 0 < gx < 1 and 0 < gy < 1
        assert f(1.0, 1.0, -kappa, -tan_alpha, 10.0, 8.0) == pytest.approx((gx, gy))


def test_the_sign_terms_keep_the_forces_twice_differentiable_at_zero_slip():
    """4.E14's and 4.E24's sgn multiplies x - atan(x) = O(x^3): the first and second
    derivatives of Fx0 in kappa are continuous at the sign change (the integrator
    needs C2, tests/test_smooth_continuity.py)."""
    values = load_tir(DATA / "mf61_example.tir").values
    p = {k: values[k] for k in mf61.KEYS["pure"]} | {"PHX1": 0.0, "PHX2": 0.0}     # sign change at kappa = 0
    k = sm.Symbol("kappa")
    fx = smooth.expand_smooth(mf61.forces(p, k, 0.0, 0.0, 4000.0, 1.0)[0])
    d1, d2, d3 = (sm.lambdify(k, sm.diff(fx, k, order)) for order in (1, 2, 3))
    assert d1(-1e-10) == pytest.approx(d1(1e-10), rel=1e-9)
    # the curvature tends to zero from both sides (it is odd in kappa, as for E without the sign term)
    assert abs(d2(-1e-10)) < 1e-6 * abs(d2(-1e-3)) and abs(d2(1e-10)) < 1e-6 * abs(d2(1e-3))
    # the third derivative jumps with PEX4 (1 - PEX4 sgn): small, finite
    assert d3(-1e-10) != d3(1e-10) and abs(d3(-1e-10) / d3(1e-10) - 1) < 1e-2
