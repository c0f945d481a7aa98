"""Magic Formula 6.1 tyres in SymPy: the formulas of
:mod:`dualsteer.tyres.magic_formula` (written once for SymPy, CasADi and NumPy)
with every coefficient a parameter ``mf61.<KEY>`` of the model (a ``.tir``
file's keys; runtime/files/tir.py reads them), so a new ``.tir`` file needs no
regeneration.  The sign functions are :class:`smooth.Step` (derivative zero),
as the integrator needs (the magic formula's sign terms multiply terms of third
order in the slip: the forces stay C2; docs/tyres.md)."""
from __future__ import annotations

import sympy as sm
from dualsteer.tyres import magic_formula as _mf

from .smooth import Step

KEYS = _mf.KEYS
SYMPY = _mf.math_of(sm.sin, sm.cos, sm.atan, sm.exp, sm.sqrt, lambda x: 2 * Step(x) - 1, sm.pi)


def forces(p: dict, kappa, alpha_star, gamma, fz, cos_alpha, slip: str = "pure"):
    """(Fx [N], Fy [N], Mz [N m]) of MF 6.1 as SymPy expressions (:func:`magic_formula.forces`)."""
    return _mf.forces(SYMPY, p, kappa, alpha_star, gamma, fz, cos_alpha, slip)
