"""Hydraulic components as smooth flow laws (SI: Pa, m^3, m^3/s).

All pressures are gauge pressures.  Flows are positive in the direction named
(``from`` -> ``to``).
"""
from __future__ import annotations

import sympy as sm

from .. import smooth


def orifice_pipe_flow(dp, conductance, resistance, dp_floor):
    """Flow through a sharp-edged orifice in series with a laminar pipe.

    Solves dp = R Q + Q |Q| / g^2 for Q (g = Cd A sqrt(2 / rho): orifice
    conductance, R: pipe resistance) in a form that is finite and smooth for
    g -> 0 (closed valve, Q -> 0) and for dp -> 0 (laminar limit Q = dp / R):

        Q = 2 g dp / (g R + sqrt(g^2 R^2 + 4 |dp|))

    with |dp| rounded off below ``dp_floor``.
    """
    gr = conductance * resistance
    return 2 * conductance * dp / (gr + sm.sqrt(gr**2 + 4 * smooth.smooth_abs(dp, dp_floor)))


def orifice_conductance(area, discharge_coefficient, density):
    """g = Cd A sqrt(2 / rho) [m^3/s per sqrt(Pa)]."""
    return discharge_coefficient * area * sm.sqrt(2 / density)


def pressure_relief_flow(p, setting, gain, width):
    """A direct-acting relief valve: closed below ``setting``, then flow = gain x
    overpressure (``width``: smoothing of the opening, C2) [m^3/s]."""
    return gain * smooth.ramp(p - setting, width)


def check_valve_flow(dp, cracking, gain, width):
    """Flow through a check valve for pressure drop ``dp`` across it [m^3/s]
    (closed below ``cracking``, C2 opening over ``width``)."""
    return gain * smooth.ramp(dp - cracking, width)


def seal_friction(speed, coulomb, viscous, friction_speed):
    """Seal friction of a cylinder [N], positive along ``speed`` (the cylinder
    force subtracts it): the Coulomb force rounded off below ``friction_speed``
    (smooth everywhere, no switch) plus viscous friction."""
    return coulomb * smooth.smooth_sign(speed, friction_speed) + viscous * speed


def compression_energy(p, volume, bulk_modulus):
    """Energy stored in oil of ``volume`` compressed to gauge pressure ``p``
    with constant bulk modulus: beta V (exp(p / beta) - 1 - p / beta) [J].
    With dp/dt = beta / V (Q_in - dV/dt) and Q_in = 0 its rate is -p dV/dt, the
    work done on the oil, so oil plus mechanical energy is conserved."""
    x = p / bulk_modulus
    return bulk_modulus * volume * (sm.exp(x) - 1 - x)


def annulus_area(bore, rod):
    return sm.pi * (bore**2 - rod**2) / 4


def piston_area(bore):
    return sm.pi * bore**2 / 4


def metering_opening(deflection, start, full):
    """Opening 0..1 of a metering edge that starts to open at ``start`` and is
    fully open at ``full`` (the quintic smootherstep in between: monotone, C2)."""
    return smooth.fade(deflection - start, full - start)


def centre_opening(signal, closing):
    """Opening 0..1 of an open (tandem) centre: 1 at signal 0, shut for
    |signal| >= ``closing`` (the smootherstep of closing^2 - signal^2: C2, even
    in the signal)."""
    return smooth.fade(closing**2 - signal**2, closing**2)
