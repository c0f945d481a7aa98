"""The units of a ``.tir`` property file's ``[UNITS]`` section, and the SI
factor of every key the reader keeps (runtime/files/tir.py, docs/tyres.md).

A property file states its LENGTH, FORCE, MASS, TIME and ANGLE units; the
reader converts every dimensional value it keeps to SI by the key's dimension
(``DIMENSIONS``, exponents of length, force, mass and time).  The Magic
Formula coefficients and scaling factors are normalised (by R0, FNOMIN,
NOMPRES, LONGVL) and dimensionless: they are kept as written.

Unit names (case-insensitive; the spellings of published TNO/ADAMS/Chrono
files, e.g. ``'meter'``, ``'Newton'``, ``'radian'``, and ADAMS' unit names):

* LENGTH: meter, metre, m, millimeter, millimetre, mm, centimeter, centimetre,
  cm, kilometer, km, inch, in, foot, feet, ft, mile;
* FORCE: newton, n, kilonewton, kilo_newton, knewton, kn, millinewton,
  pound_force, lbf, kpound_force, kip, ounce_force, kg_force, kilogram_force,
  kgf, dyne;
* MASS: kg, kilogram, gram, g, tonne, megagram, pound_mass, lbm, kpound_mass,
  ounce_mass, slug;
* TIME: second, sec, s, millisecond, ms, minute, min, hour, h;
* ANGLE: radians, radian, rad.  A file in degrees is refused: the MF
  coefficients multiply angles (slip angle, camber: PDY3 per rad^2, PKY3,
  PEY3, ...) and are defined for radians; no key the reader keeps is an angle,
  so nothing would be converted and the coefficients would be read wrong.
"""
from __future__ import annotations

from ..errors import shown

_LB = 0.45359237                    # [kg] the pound (exact)
_LBF = _LB * 9.80665                # [N] the pound-force (exact)
_FT = 0.3048                        # [m] the foot (exact)

NAMES = {
    "LENGTH": {"meter": 1.0, "metre": 1.0, "m": 1.0, "millimeter": 1e-3, "millimetre": 1e-3, "mm": 1e-3,
               "centimeter": 1e-2, "centimetre": 1e-2, "cm": 1e-2, "kilometer": 1e3, "km": 1e3, "inch": 0.0254,
               "in": 0.0254, "foot": _FT, "feet": _FT, "ft": _FT, "mile": 1609.344},
    "FORCE": {"newton": 1.0, "n": 1.0, "kilonewton": 1e3, "kilo_newton": 1e3, "knewton": 1e3, "kn": 1e3,
              "millinewton": 1e-3, "pound_force": _LBF, "lbf": _LBF, "kpound_force": 1e3 * _LBF, "kip": 1e3 * _LBF,
              "ounce_force": _LBF / 16, "kg_force": 9.80665, "kilogram_force": 9.80665, "kgf": 9.80665,
              "dyne": 1e-5},
    "MASS": {"kg": 1.0, "kilogram": 1.0, "gram": 1e-3, "g": 1e-3, "tonne": 1e3, "megagram": 1e3, "pound_mass": _LB,
             "lbm": _LB, "kpound_mass": 1e3 * _LB, "ounce_mass": _LB / 16, "slug": _LBF / _FT},
    "TIME": {"second": 1.0, "sec": 1.0, "s": 1.0, "millisecond": 1e-3, "ms": 1e-3, "minute": 60.0, "min": 60.0,
             "hour": 3600.0, "h": 3600.0},
    "ANGLE": {"radians": 1.0, "radian": 1.0, "rad": 1.0},
}
DEGREES = ("degrees", "degree", "deg")
BASE = ("LENGTH", "FORCE", "MASS", "TIME")

_LENGTH, _FORCE, _MASS = (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0)
# exponents of (LENGTH, FORCE, MASS, TIME) of each dimensional key; every other key the
# reader keeps is dimensionless
DIMENSIONS = {
    "UNLOADED_RADIUS": _LENGTH, "WIDTH": _LENGTH, "RIM_RADIUS": _LENGTH, "RIM_WIDTH": _LENGTH,
    "BOTTOM_OFFST": _LENGTH,
    "INFLPRES": (-2, 1, 0, 0), "NOMPRES": (-2, 1, 0, 0),                   # pressures [N/m^2]
    "FNOMIN": _FORCE,
    "VERTICAL_STIFFNESS": (-1, 1, 0, 0), "BOTTOM_STIFF": (-1, 1, 0, 0),   # [N/m]
    "VERTICAL_DAMPING": (-1, 1, 0, 1),                                    # [N s/m]
    "LONGVL": (1, 0, 0, -1), "VXLOW": (1, 0, 0, -1),                      # speeds [m/s]
    "MBELT": _MASS,                                                       # belt mass [kg]
}
# MF 6.2 keys of [VERTICAL] (camber on vertical stiffness) whose unit the reader does not
# establish: a file that is not SI in length or force may not set them
UNESTABLISHED = ("Q_CAM1", "Q_CAM2", "Q_CAM3")


def unit_problem(dimension: str, name: str) -> str | None:
    """Why ``name`` is no unit of ``dimension`` ([UNITS] key), or None."""
    key = name.strip().lower()
    if dimension == "ANGLE" and key in DEGREES:
        return (f"this reader reads angles in radians only (the MF coefficients PDY3, PKY3, ... multiply angles "
                f"in radians and are not converted), got {shown(name)}; allowed: {', '.join(NAMES['ANGLE'])}")
    if key not in NAMES[dimension]:
        return f"unknown unit {shown(name)}; allowed (any case): {', '.join(NAMES[dimension])}"
    return None


def si_factors(units: dict[str, str]) -> dict[str, float]:
    """The SI value of one of each base unit (LENGTH, FORCE, MASS, TIME) of ``units``."""
    return {d: NAMES[d][units[d].strip().lower()] for d in BASE}


def si_factor(key: str, factors: dict[str, float]) -> float:
    """The number that turns ``key``'s value in the file's units into SI."""
    out = 1.0
    for d, exponent in zip(BASE, DIMENSIONS.get(key, (0, 0, 0, 0))):
        out *= factors[d] ** exponent
    return out
