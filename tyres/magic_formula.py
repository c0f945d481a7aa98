"""The formulas of Magic Formula 6.1 (MF-Tyre 6.1, Pacejka *Tire and Vehicle Dynamics*, 3rd ed.
2012, section 4.3.2, equations 4.E1 to 4.E67), steady-state forces and
aligning moment, for the coefficients of a ``.tir`` property file (FITTYP 61;
runtime/files/tir.py reads them, docs/tyres.md).

Written once for any library of functions (``m``, :func:`math_of`): SymPy in
derive/mf61.py (every coefficient a parameter ``mf61.PCX1`` ..., so a new
``.tir`` file needs no regeneration), CasADi in the fitter (:mod:`.fit`),
NumPy for figures.  This module imports nothing, so derive may use it
(tests/test_architecture.py).  Inputs: longitudinal slip ``kappa`` [1] (positive in
traction), ``alpha_star`` = tan of the slip angle in TNO's ISO convention
(positive when the patch slides to the left, +y: the force then points right,
PKY1 < 0), camber ``gamma`` [rad] (positive with the wheel top leaning to the right,
-y), load ``fz`` [N] and ``cos_alpha`` (4.E6's
cos'(alpha), Vcx / |Vc|).  Forward running (sgn Vcx = 1), no turn slip (the zetas
are 1), friction without slip-speed decay (LMUV = 0: LMU* = LMU).

What the formulas need to be smooth enough for the integrator: the sign
functions of 4.E14 and 4.E24 multiply terms of third order in the slip (x -
atan x), so the forces stay C2 at zero slip (``m.sgn``, whose derivative is
zero); |gamma*| (4.E25, 4.E40, 4.E43, 4.E47) is |x| written as x m.sgn(x), a kink
in the camber only.  Combined slip (4.E50 to 4.E67): the weighting functions
G_xa, G_yk and the kappa-induced side force S_Vyk; the aligning moment is MF's
pure-slip moment (the combined moment's equivalent slip has a sign jump at
alpha_t = 0, left out).
"""
from __future__ import annotations

from types import SimpleNamespace

AMU = 10       # 4.E8: the degressive friction factor's A_mu
EPS = 1e-6     # the epsilons of 4.E16, 4.E26, 4.E27 (Pacejka: small numbers that keep a quotient finite)

LONGITUDINAL = ("PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
                "PHX1", "PHX2", "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4")
LATERAL = ("PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5", "PKY1", "PKY2", "PKY3",
           "PKY4", "PKY5", "PKY6", "PKY7", "PHY1", "PHY2", "PVY1", "PVY2", "PVY3", "PVY4", "PPY1", "PPY2",
           "PPY3", "PPY4", "PPY5")
ALIGNING = ("QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1", "QDZ1", "QDZ2", "QDZ3", "QDZ4",
            "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11", "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1",
            "QHZ2", "QHZ3", "QHZ4", "PPZ1", "PPZ2")
COMBINED = ("RBX1", "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1", "RBY1", "RBY2", "RBY3", "RBY4", "RCY1",
            "REY1", "REY2", "RHY1", "RHY2", "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6")
SCALING = ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY", "LKYC", "LKZC",
           "LHY", "LVY", "LTR", "LRES", "LXAL", "LYKA", "LVYKA")
GENERAL = ("FNOMIN", "UNLOADED_RADIUS", "NOMPRES", "INFLPRES")
PURE = GENERAL + SCALING + LONGITUDINAL + LATERAL + ALIGNING
KEYS = {"pure": PURE, "combined": PURE + COMBINED}


def math_of(sin, cos, atan, exp, sqrt, sgn, pi) -> SimpleNamespace:
    """The functions the formulas are written in, from one library (SymPy in
    derive/mf61.py, CasADi in the fitter, NumPy for plots); ``sgn``: a sign
    whose derivative is zero (1 at x > 0, -1 otherwise)."""
    return SimpleNamespace(sin=sin, cos=cos, atan=atan, exp=exp, sqrt=sqrt, sgn=sgn, pi=pi,
                           abs=lambda x: x * sgn(x))


def _magic(m, B, C, D, E, x):
    """D sin(C atan(B x - E (B x - atan(B x)))): 4.E9, 4.E19."""
    return D * m.sin(C * m.atan(B * x - E * (B * x - m.atan(B * x))))


def _weighting(m, B, C, E, x):
    """cos(C atan(B x - E (B x - atan(B x)))): the G functions' shape (4.E51, 4.E59)."""
    return m.cos(C * m.atan(B * x - E * (B * x - m.atan(B * x))))


class Load:
    """The normalised load and pressure and the friction scalings (4.E1, 4.E2, 4.E7, 4.E8)."""

    def __init__(self, m, p: dict, fz):
        self.fz = fz
        self.fz0 = p["LFZO"] * p["FNOMIN"]                         # 4.E1
        self.dfz = (fz - self.fz0) / self.fz0                      # 4.E2a
        self.dpi = (p["INFLPRES"] - p["NOMPRES"]) / p["NOMPRES"]   # 4.E2b
        self.lmux_prime = AMU * p["LMUX"] / (1 + (AMU - 1) * p["LMUX"])    # 4.E8
        self.lmuy_prime = AMU * p["LMUY"] / (1 + (AMU - 1) * p["LMUY"])


def longitudinal_pure(m, p: dict, load: Load, kappa, gamma):
    """Fx0 [N] and the slip stiffness K_xk [N] (4.E9 to 4.E18)."""
    fz, dfz, dpi = load.fz, load.dfz, load.dpi
    shx = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]
    svx = fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * load.lmux_prime
    kx = kappa + shx
    cx = p["PCX1"] * p["LCX"]
    mux = (p["PDX1"] + p["PDX2"] * dfz) * (1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2) \
        * (1 - p["PDX3"] * gamma**2) * p["LMUX"]
    dx = mux * fz
    ex = (p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2) * (1 - p["PEX4"] * m.sgn(kx)) * p["LEX"]
    kxk = fz * (p["PKX1"] + p["PKX2"] * dfz) * m.exp(p["PKX3"] * dfz) \
        * (1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2) * p["LKX"]
    bx = kxk / (cx * dx + EPS)
    return _magic(m, bx, cx, dx, ex, kx) + svx, kxk


class Lateral:
    """The pure-slip side force and what the aligning moment and combined slip reuse (4.E19 to 4.E30)."""

    def __init__(self, m, p: dict, load: Load, alpha_star, gamma_star):
        fz, dfz, dpi, fz0 = load.fz, load.dfz, load.dpi, load.fz0
        gs = gamma_star
        self.kya = p["PKY1"] * fz0 * (1 + p["PPY1"] * dpi) * (1 - p["PKY3"] * m.abs(gs)) * m.sin(
            p["PKY4"] * m.atan(fz / fz0 / ((p["PKY2"] + p["PKY5"] * gs**2) * (1 + p["PPY2"] * dpi)))) \
            * p["LKY"]                                                                           # 4.E25
        kyg0 = fz * (p["PKY6"] + p["PKY7"] * dfz) * (1 + p["PPY5"] * dpi) * p["LKYC"]          # 4.E30
        svyg = fz * (p["PVY3"] + p["PVY4"] * dfz) * gs * p["LKYC"] * load.lmuy_prime            # 4.E28
        self.svy = fz * (p["PVY1"] + p["PVY2"] * dfz) * p["LVY"] * load.lmuy_prime + svyg     # 4.E29
        self.shy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + (kyg0 * gs - svyg) / (self.kya + EPS)   # 4.E27
        ay = alpha_star + self.shy
        self.cy = p["PCY1"] * p["LCY"]
        self.muy = (p["PDY1"] + p["PDY2"] * dfz) * (1 + p["PPY3"] * dpi + p["PPY4"] * dpi**2) \
            * (1 - p["PDY3"] * gs**2) * p["LMUY"]                                                 # 4.E23
        dy = self.muy * fz
        ey = (p["PEY1"] + p["PEY2"] * dfz) * (1 + p["PEY5"] * gs**2 - (p["PEY3"] + p["PEY4"] * gs) * m.sgn(ay)) \
            * p["LEY"]                                                                            # 4.E24
        self.by = self.kya / (self.cy * dy + EPS)                                                # 4.E26
        self.fy0 = _magic(m, self.by, self.cy, dy, ey, ay) + self.svy                              # 4.E19


def aligning_pure(m, p: dict, load: Load, lat: Lateral, upright: Lateral, alpha_star, gamma, cos_alpha):
    """Mz0 [N m] = -t0 Fy0(gamma = 0) + Mzr0 (4.E31 to 4.E49; ``upright``: the
    side force at zero camber).  Where the book and TNO's solver differ, as
    MFeval (M. Furlan) found and follows: B_t and D_t from the 2012 paper's
    (A58) and (A60) (QBZ4 gamma + QBZ5 |gamma|, QDZ3 gamma: no QBZ6, no |.| on
    QDZ3), and M_zr0 with a factor cos'(alpha) beside the one in D_r."""
    fz, dfz, dpi, fz0 = load.fz, load.dfz, load.dpi, load.fz0
    gs, r0 = m.sin(gamma), p["UNLOADED_RADIUS"]
    sht = p["QHZ1"] + p["QHZ2"] * dfz + (p["QHZ3"] + p["QHZ4"] * dfz) * gs                      # 4.E35
    at = alpha_star + sht                                                                       # 4.E34
    bt = (p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2) * (1 + p["QBZ4"] * gamma + p["QBZ5"] * m.abs(gamma)) \
        * p["LKY"] / p["LMUY"]                                                                  # (A58)
    ct = p["QCZ1"]                                                                              # 4.E41
    dt0 = fz * (r0 / fz0) * (p["QDZ1"] + p["QDZ2"] * dfz) * (1 - p["PPZ1"] * dpi) * p["LTR"]   # 4.E42
    dt = dt0 * (1 + p["QDZ3"] * gamma + p["QDZ4"] * gamma**2)                                  # (A60)
    et = (p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz**2) \
        * (1 + (p["QEZ4"] + p["QEZ5"] * gs) * 2 / m.pi * m.atan(bt * ct * at))               # 4.E44
    t0 = dt * _weighting(m, bt, ct, et, at) * cos_alpha                                           # 4.E33
    shf = lat.shy + lat.svy / (lat.kya + EPS)                                                   # 4.E38
    ar = alpha_star + shf                                                                       # 4.E37
    br = p["QBZ9"] * p["LKY"] / p["LMUY"] + p["QBZ10"] * lat.by * lat.cy                        # 4.E45
    dr = fz * r0 * ((p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"]
                    + ((p["QDZ8"] + p["QDZ9"] * dfz) * (1 + p["PPZ2"] * dpi)
                       + (p["QDZ10"] + p["QDZ11"] * dfz) * m.abs(gs)) * gs * p["LKZC"]) \
        * p["LMUY"] * cos_alpha                                                                 # 4.E47
    mzr0 = dr * m.cos(m.atan(br * ar)) * cos_alpha                                            # 4.E36 (C_r = 1)
    return -t0 * upright.fy0 + mzr0


def longitudinal_weight(m, p: dict, load: Load, kappa, alpha_star, gamma_star):
    """G_xa: the reduction of Fx by the slip angle (4.E51 to 4.E57)."""
    shxa = p["RHX1"]
    bxa = (p["RBX1"] + p["RBX3"] * gamma_star**2) * m.cos(m.atan(p["RBX2"] * kappa)) * p["LXAL"]
    cxa, exa = p["RCX1"], p["REX1"] + p["REX2"] * load.dfz
    return _weighting(m, bxa, cxa, exa, alpha_star + shxa) / _weighting(m, bxa, cxa, exa, shxa)


def lateral_weight(m, p: dict, load: Load, lat: Lateral, kappa, alpha_star, gamma_star):
    """(G_yk, S_Vyk [N]): the reduction of Fy by the longitudinal slip and the
    kappa-induced side force (4.E58 to 4.E67)."""
    dfz = load.dfz
    dvyk = lat.muy * load.fz * (p["RVY1"] + p["RVY2"] * dfz + p["RVY3"] * gamma_star) \
        * m.cos(m.atan(p["RVY4"] * alpha_star))                                               # 4.E67
    svyk = dvyk * m.sin(p["RVY5"] * m.atan(p["RVY6"] * kappa)) * p["LVYKA"]                  # 4.E66
    shyk = p["RHY1"] + p["RHY2"] * dfz
    byk = (p["RBY1"] + p["RBY4"] * gamma_star**2) * m.cos(m.atan(p["RBY2"] * (alpha_star - p["RBY3"]))) \
        * p["LYKA"]
    cyk, eyk = p["RCY1"], p["REY1"] + p["REY2"] * dfz
    return _weighting(m, byk, cyk, eyk, kappa + shyk) / _weighting(m, byk, cyk, eyk, shyk), svyk


def forces(m, p: dict, kappa, alpha_star, gamma, fz, cos_alpha, slip: str = "pure"):
    """(Fx [N], Fy [N], Mz [N m]) of MF 6.1 for pure or combined slip;
    ``gamma`` the camber angle [rad] (gamma* = sin(gamma), 4.E4)."""
    load = Load(m, p, fz)
    gamma_star = m.sin(gamma)
    fx0, _ = longitudinal_pure(m, p, load, kappa, gamma)
    lat = Lateral(m, p, load, alpha_star, gamma_star)
    mz = aligning_pure(m, p, load, lat, Lateral(m, p, load, alpha_star, 0), alpha_star, gamma, cos_alpha)
    if slip == "pure":
        return fx0, lat.fy0, mz
    gyk, svyk = lateral_weight(m, p, load, lat, kappa, alpha_star, gamma_star)
    return fx0 * longitudinal_weight(m, p, load, kappa, alpha_star, gamma_star), gyk * lat.fy0 + svyk, mz
