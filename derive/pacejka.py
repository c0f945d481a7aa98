"""Pacejka '87 (Bakker, Nyborg, Pacejka, SAE 870421) pure-slip formulas.

Units of the paper: vertical load Fz in kN, longitudinal slip in percent, slip
angle and camber in degrees; forces in N, aligning moment in N m.  Shape factors
C = 1.65 (Fx), 1.30 (Fy), 2.40 (Mz).  B = BCD / (C D) is written in a form that
stays finite as Fz -> 0 (a lifted wheel), where D -> 0.

Signs (ISO axes, z up): with slip angle alpha = atan(-V_cy / |V_cx|) (positive when
the contact patch slides to the right of the wheel heading) Fy is positive (to
the left, against the sliding) and Mz is negative (aligning); with slip
kappa = (omega r - V_cx) / |V_cx| (positive in traction) Fx is positive.
"""
from __future__ import annotations

import sympy as sm

from .smooth import smooth_abs

COEFFICIENTS = {
    "Fx": ("C", "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8"),
    "Fy": ("C", "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8", "a9", "a10", "a11"),
    "Mz": ("C", "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8", "a9", "a10", "a11"),
}


def _magic(x, B, C, D, E):
    phi = (1 - E) * x + E / B * sm.atan(B * x)
    return D * sm.sin(C * sm.atan(B * phi))


def longitudinal(slip_pct, fz_kn, a):
    """Fx [N] for longitudinal slip [%] and load [kN]; ``a`` maps 'C', 'a1'..'a8'."""
    C = a["C"]
    D = (a["a1"] * fz_kn + a["a2"]) * fz_kn
    B = (a["a3"] * fz_kn + a["a4"]) / (C * (a["a1"] * fz_kn + a["a2"]) * sm.exp(a["a5"] * fz_kn))
    E = a["a6"] * fz_kn**2 + a["a7"] * fz_kn + a["a8"]
    return _magic(slip_pct, B, C, D, E)


def lateral(alpha_deg, fz_kn, camber_deg, a, fz_small=1e-6):
    """Fy [N] for slip angle [deg], load [kN] and camber [deg]."""
    C = a["C"]
    D = (a["a1"] * fz_kn + a["a2"]) * fz_kn
    # BCD / D = a3 sin(a4 atan(a5 Fz)) / (Fz (a1 Fz + a2)); Fz in the ratio rounded off
    # as sqrt(Fz^2 + fz_small^2) [kN] (relative change < 1e-12 above 1 kN; a lifted
    # wheel: D ~ 0 and the ratio ~ its limit a4 a5), smooth (C-infinity) at Fz = 0.
    fz_b = smooth_abs(fz_kn, fz_small)
    ratio = sm.sin(a["a4"] * sm.atan(a["a5"] * fz_b)) / fz_b
    B = a["a3"] * ratio / (C * (a["a1"] * fz_kn + a["a2"]))
    E = a["a6"] * fz_kn**2 + a["a7"] * fz_kn + a["a8"]
    Sh = a["a9"] * camber_deg
    Sv = (a["a10"] * fz_kn**2 + a["a11"] * fz_kn) * camber_deg
    return _magic(alpha_deg + Sh, B, C, D, E) + Sv


def aligning(alpha_deg, fz_kn, camber_deg, a):
    """Mz [N m] for slip angle [deg], load [kN] and camber [deg]."""
    C = a["C"]
    D = (a["a1"] * fz_kn + a["a2"]) * fz_kn
    B = (a["a3"] * fz_kn + a["a4"]) / (C * (a["a1"] * fz_kn + a["a2"]) * sm.exp(a["a5"] * fz_kn))
    E = a["a6"] * fz_kn**2 + a["a7"] * fz_kn + a["a8"]
    Sh = a["a9"] * camber_deg
    Sv = (a["a10"] * fz_kn**2 + a["a11"] * fz_kn) * camber_deg
    return _magic(alpha_deg + Sh, B, C, D, E) + Sv


def combined(fx0, fy0, kappa, tan_alpha, bx_alpha, by_kappa):
    """Combined slip for the '87 tyre (docs/tyres.md): each pure-slip force
    reduced by a weighting function of the other slip, the form of MF 6.1's
    G_xa and G_yk (4.E51, 4.E59) with unit shape factor and no shift or
    curvature: Fx = Fx0 cos(atan(Bx_alpha tan(alpha))), Fy = Fy0 cos(atan(By_kappa
    kappa)); 1 at zero of the other slip (pure slip exactly), even in it."""
    return fx0 * sm.cos(sm.atan(bx_alpha * tan_alpha)), fy0 * sm.cos(sm.atan(by_kappa * kappa))
