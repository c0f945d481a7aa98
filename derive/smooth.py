"""Smooth (C2) building blocks for contacts, stops and valves.

Events are not used anywhere (CasADi's IDAS ignores them), so every switch in the
model is one of these functions, and each is twice continuously differentiable
(C2) at its switching points: value, slope and curvature match on both sides.
A jump in the slope (a C0 law) or in the curvature (C1) is a jump in the
Jacobian or in its rate; every engagement then costs the integrator a cascade
of rejected steps (tests/test_smooth_continuity.py checks each law).

* ``ramp(x, w)``: 0 for ``x <= 0``, exactly ``x`` for ``x >= w``, a quintic in
  between (``w s^3 (6 - 8 s + 3 s^2)``, ``s = x / w``);
* ``fade(x, w)``: 0 for ``x <= 0``, 1 for ``x >= w``, the quintic
  "smootherstep" ``s^3 (10 - 15 s + 6 s^2)`` in between (monotone);
* ``ramp_integral``: the integral of ``ramp`` (the potential of a spring built
  on it);
* ``cube(x)``: ``x^3`` for ``x > 0``, else 0 (the terrain's bump profile).

The piecewise functions are sympy Functions of their own (``Ramp``, ``Fade``
...) rather than inline ``Piecewise`` expressions: their derivatives are exact
(derived from the template), and the generated code calls one small helper per
use instead of branching inline (inline branches are what make numba compile
slowly).
"""
from __future__ import annotations

import sympy as sm

_X, _W = sm.symbols("x w", real=True)


class SmoothFunction(sm.Function):
    """A function f(x, w) given by a Piecewise template in (x, w).

    Derivatives are new SmoothFunctions whose templates are the derivatives of
    the template (made on demand, cached by name), so any order is exact.
    """

    nargs = 2
    is_real = True
    template: sm.Expr = sm.S.Zero

    @classmethod
    def eval(cls, x, w):
        if x.is_number and w.is_number:
            return cls.template.subs({_X: x, _W: w})
        return None

    def fdiff(self, argindex=1):
        return derivative_function(type(self), argindex)(*self.args)

    def as_piecewise(self):
        x, w = self.args
        return self.template.xreplace({_X: x, _W: w})


_REGISTRY: dict[str, type] = {}


def smooth_function(name: str, template: sm.Expr) -> type:
    if name not in _REGISTRY:
        _REGISTRY[name] = type(name, (SmoothFunction,), {"template": template})
    return _REGISTRY[name]


def derivative_function(cls: type, argindex: int):
    """The SmoothFunction that is d cls / d (x or w); a zero function if it vanishes."""
    var = (_X, _W)[argindex - 1]
    name = f"{cls.__name__}_d{'xw'[argindex - 1]}"
    if name not in _REGISTRY:
        d = sm.piecewise_fold(sm.diff(cls.template, var))
        d = sm.Piecewise(*[(sm.factor(e), c) for e, c in d.args]) if isinstance(d, sm.Piecewise) else d
        smooth_function(name, d)
    return _REGISTRY[name]


def registered_functions() -> dict[str, type]:
    return dict(_REGISTRY)


def python_functions() -> dict:
    """Plain-Python versions of the smooth functions (their Piecewise templates,
    lambdified), by name: the namespace ``sympy.lambdify`` needs for derived
    expressions (tests and the lambdify benchmark baseline)."""
    ns = {name: sm.lambdify((_X, _W), cls.template, "math") for name, cls in _REGISTRY.items()}
    ns["Step"] = lambda x: 1.0 if x > 0 else 0.0
    ns["FloorMax"] = max
    return ns


Ramp = smooth_function("Ramp", sm.Piecewise(
    (0, _X <= 0), (_X**3 * (6 * _W**2 - 8 * _W * _X + 3 * _X**2) / _W**4, _X < _W), (_X, True)))
RampIntegral = smooth_function("RampIntegral", sm.Piecewise(
    (0, _X <= 0),
    (_X**4 * (15 * _W**2 - 16 * _W * _X + 5 * _X**2) / (10 * _W**4), _X < _W),
    (_X**2 / 2 - _W**2 / 10, True)))
RampSlope = derivative_function(Ramp, 1)
Fade = smooth_function("Fade", sm.Piecewise(
    (0, _X <= 0), (_X**3 * (10 * _W**2 - 15 * _W * _X + 6 * _X**2) / _W**5, _X < _W), (1, True)))


Cube = smooth_function("Cube", sm.Piecewise((0, _X <= 0), (_X**3, True)))   # x^3 for x > 0 (w unused)


class Step(sm.Function):
    """1 for x > 0, else 0 (derivative of FloorMax); its own derivative is 0."""

    nargs = 1
    is_real = True

    @classmethod
    def eval(cls, x):
        if x.is_number:
            return sm.S.One if x > 0 else sm.S.Zero
        return None

    def fdiff(self, argindex=1):
        return sm.S.Zero


class FloorMax(sm.Function):
    """max(x, lo): keeps a denominator away from zero without a branch."""

    nargs = 2
    is_real = True

    @classmethod
    def eval(cls, x, lo):
        if x.is_number and lo.is_number:
            return sm.Max(x, lo)
        return None

    def fdiff(self, argindex=1):
        x, lo = self.args
        return Step(x - lo) if argindex == 1 else Step(lo - x)


def smaller(a, b):
    """min(a, b), as FloorMax (for parameter expressions: a kink where a = b)."""
    return -FloorMax(-a, -b)


def expand_smooth(expr):
    """Replace the smooth functions by Piecewise / Max expressions (for tests)."""
    expr = expr.replace(lambda e: isinstance(e, SmoothFunction), lambda e: e.as_piecewise())
    expr = expr.replace(lambda e: isinstance(e, Step),
                        lambda e: sm.Piecewise((1, e.args[0] > 0), (0, True)))
    return expr.replace(lambda e: isinstance(e, FloorMax), lambda e: sm.Max(*e.args))


def ramp(x, w):
    return Ramp(x, w)


def fade(x, w):
    return Fade(x, w)


def ramp_integral(x, w):
    return RampIntegral(x, w)


def unilateral(penetration, penetration_rate, stiffness, damping, width, force_width):
    """Force of a unilateral spring-damper contact, never negative (never a pull).

    Spring ``k * ramp(pen)``; damping ``c * pen_rate`` faded in over the first
    ``width`` of penetration (``fade``); the sum passed through ``ramp`` again
    (over ``force_width`` [N]) so that a separating contact cannot pull.  C2 in
    (pen, pen_rate) everywhere: at first contact, at the end of the smoothing
    width and where the clamp takes over.
    """
    raw = (stiffness * ramp(penetration, width)
           + damping * penetration_rate * fade(penetration, width))
    return ramp(raw, force_width)


def unilateral_energy(penetration, stiffness, width):
    """Potential energy stored in the spring part of :func:`unilateral`."""
    return stiffness * ramp_integral(penetration, width)


def cube(x):
    """x^3 for x > 0, else 0: C2 at 0 (the profile of the terrain's bumps)."""
    return Cube(x, sm.S.One)


def smooth_abs(x, eps):
    """sqrt(x^2 + eps^2): |x| rounded off below eps."""
    return sm.sqrt(x**2 + eps**2)


def smooth_sign(x, eps):
    """x / sqrt(x^2 + eps^2): sign(x) rounded off below eps."""
    return x / sm.sqrt(x**2 + eps**2)


def saturated_opening(s, w):
    """Valve opening for a signal s: 0 for s <= 0, s in (w, 1), 1 for s >= 1 + w
    (C2; at most 1 + 0.2 w just above s = 1, where the two ramps overlap)."""
    return ramp(s, w) - ramp(s - 1, w)
