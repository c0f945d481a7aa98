"""Every contact, stop and valve law of the models is C2 at its switching
points: the first and second derivatives from the left and from the right
agree.  Checked numerically (one-sided finite differences that never cross the
switching point, in 60-digit arithmetic), on the very functions the model
builders call, at the parameter values of params/vega85.toml; and the same
check rejects a C0 and a C1 law (so it can fail)."""
import tomllib
from pathlib import Path

import mpmath as mp
import pytest
import sympy as sm
from dualsteer.derive import pacejka, smooth, tyres
from dualsteer.derive.cylinders import end_stop_force
from dualsteer.derive.hydraulics import components as hc
from dualsteer.derive.hydraulics.elements.controller import saturation
from dualsteer.derive.tractor import oscillation_stop_torque

ROOT = Path(__file__).resolve().parent.parent
X = sm.Symbol("x", real=True)
DIGITS = 60
TOLERANCE = 1e-12        # jump of a derivative, relative to the law's own scale of that derivative


def _params(root):
    """The parameter file with every number exact (a Rational): the laws are then
    exact piecewise functions, evaluated at 60 digits."""
    def exact(v):
        return {k: exact(x) for k, x in v.items()} if isinstance(v, dict) else \
            sm.Rational(str(v)) if isinstance(v, (int, float)) else v
    with (root / "params" / "vega85.toml").open("rb") as fh:
        return exact(tomllib.load(fh))


def R(v):
    return sm.Rational(str(v))


def as_function(expr):
    """A law (sympy, in X) as an mpmath function of X."""
    return sm.lambdify(X, smooth.expand_smooth(sm.sympify(expr)), "mpmath")


def derivative_jumps(f, x0, h):
    """|f'(x0+) - f'(x0-)| and |f''(x0+) - f''(x0-)|, each side from second-order
    one-sided differences that only sample that side of x0."""
    with mp.workdps(DIGITS):
        x0, h = (mp.mpf(sm.Rational(v).p) / sm.Rational(v).q for v in (x0, h))
        right = [f(x0 + i * h) for i in range(4)]
        left = [f(x0 - i * h) for i in range(4)]
        d1 = [(-3 * s[0] + 4 * s[1] - s[2]) / (2 * h) for s in (right, left)]
        d1[1] = -d1[1]
        d2 = [(2 * s[0] - 5 * s[1] + 4 * s[2] - s[3]) / h**2 for s in (right, left)]
        return float(abs(d1[0] - d1[1])), float(abs(d2[0] - d2[1]))


def assert_c2(expr, points, width, slope):
    """C2 at every switching point; ``slope``: the law's typical first
    derivative (its second: slope / width)."""
    f = as_function(expr)
    for x0 in points:
        j1, j2 = derivative_jumps(f, x0, width * R("1e-22"))
        assert j1 <= TOLERANCE * slope, f"slope jumps by {j1:.3g} at {x0}"
        assert j2 <= TOLERANCE * slope / width, f"curvature jumps by {j2:.3g} at {x0}"


def laws():
    """(name, law in X, switching points, width, typical slope) of every switch."""
    P = _params(ROOT)
    tyre, cyl, art = P["tyre"], P["cylinders"], P["articulation"]
    k, c, w = tyre["vertical_stiffness"], tyre["vertical_damping"], tyre["contact_width"]
    ks, cs, ws = cyl["stop_stiffness"], cyl["stop_damping"], cyl["stop_width"]
    stroke = cyl["P1"]["stroke"]
    ko, co, wo, lim = (art["oscillation_stop_stiffness"], art["oscillation_stop_damping"],
                       art["oscillation_stop_width"], art["oscillation_limit"])
    central = P["circuit"]["central"]
    pr, kr, wr = central["relief_pressure"], central["relief_gain"], central["relief_width"]
    pc, km = central["makeup_cracking"], central["makeup_gain"]
    wv = central["valve_width"]
    rate = R(0.05)                               # [m/s] approaching the contact or stop
    # along the contact-force clamp: pen fixed beyond the width, pen rate (separating) varies
    pen = 2 * w
    raw0 = -k * pen / c                          # rate at which spring + damper sum to 0 (a force of 0 N)
    g_open = hc.orifice_conductance(central["valve_area"] * smooth.saturated_opening(X, wv),
                                    central["valve_discharge"], P["fluid"]["density"])
    fy = {key: P["pacejka"]["Fy"][key] for key in pacejka.COEFFICIENTS["Fy"]}
    orb, valve, ctl = P["circuit"]["orbitrol"], P["circuit"]["articulation_valve"], P["circuit"]["controller"]
    o0, o1, closing, ws_ = orb["open_start"], orb["open_full"], valve["centre_closing"], ctl["saturation_width"]
    return [
        ("ramp", smooth.ramp(X, w), (0, w), w, 1.0),
        ("fade", smooth.fade(X, w), (0, w), w, 1.0 / w),
        ("tyre vertical force vs penetration", tyres.vertical_force(X, rate, k, c, w), (0, w), w, k),
        ("tyre vertical force vs penetration rate (no-pull clamp)",
         tyres.vertical_force(pen, X, k, c, w), (raw0, raw0 + 1 / c), 1 / c, c),
        ("seed tyre lateral damper vs penetration", tyres.seed_lateral_force(R(0.1), X, tyre["lateral_damping"], w),
         (0, w), w, 100 / w),
        ("cylinder end stops vs position", end_stop_force(X, rate, stroke, ks, cs, ws),
         (-ws, 0, stroke, stroke + ws), ws, ks),
        ("oscillation stops vs roll angle", oscillation_stop_torque(X, R(0.1), lim, ko, co, wo),
         (-lim - wo, -lim, lim, lim + wo), wo, ko),
        ("relief valve flow vs pressure", hc.pressure_relief_flow(X, pr, kr, wr), (pr, pr + wr), wr, kr),
        ("anti-cavitation check valve flow vs pressure drop", hc.check_valve_flow(X, pc, km, wr),
         (pc, pc + wr), wr, km),
        ("switch valve opening vs signal", smooth.saturated_opening(X, wv), (0, wv, 1, 1 + wv), wv, 1.0),
        ("switch valve flow vs signal (closing)",
         hc.orifice_pipe_flow(R(1e6), g_open, central["pipe_resistance"], P["circuit"]["pressure_floor"]),
         (0, wv, 1, 1 + wv), wv, 1e-3),
        ("orifice flow vs pressure drop", hc.orifice_pipe_flow(X, R(1e-7), central["pipe_resistance"],
                                                               P["circuit"]["pressure_floor"]), (0,), 1e4, 1e-9),
        ("seal friction vs speed", hc.seal_friction(X, cyl["P1"]["friction"], cyl["P1"]["viscous"],
                                                    cyl["friction_speed"]), (0,),
         cyl["friction_speed"], cyl["P1"]["friction"] / cyl["friction_speed"]),
        ("orbitrol metering edge vs spool-sleeve deflection", hc.metering_opening(X, o0, o1), (o0, o1), o1 - o0,
         1 / (o1 - o0)),
        ("tandem centre opening vs signal", hc.centre_opening(X, closing), (-closing, closing), closing, 1 / closing),
        ("controller signal saturation", saturation(X, ws_), (-1, -1 + ws_, 1, 1 + ws_), ws_, 1.0),
        ("Pacejka Fy vs load (lifted wheel)", pacejka.lateral(2, X, R(0.5), fy, R(1e-6)), (0,), R(1e-3), 1000),
    ]


LAWS = laws()


@pytest.mark.parametrize("law", LAWS, ids=[law[0] for law in LAWS])
def test_law_is_c2_at_its_switching_points(law):
    name, expr, points, width, slope = law
    assert_c2(expr, points, width, slope)


def test_the_check_rejects_a_c0_and_a_c1_law():
    w = R(1e-3)
    cubic_ramp = sm.Piecewise((0, X <= 0), (X**2 * (2 * w - X) / w**2, X < w), (X, True))   # C1
    c0_fade = sm.diff(cubic_ramp, X)          # its slope, the damping fade of earlier versions: C0
    c0_contact = 300000 * cubic_ramp + 3000 * R(0.05) * c0_fade
    with pytest.raises(AssertionError, match="slope jumps"):
        assert_c2(c0_contact, (0,), w, 3e5)
    with pytest.raises(AssertionError, match="curvature jumps"):
        assert_c2(cubic_ramp, (0,), w, 1.0)
