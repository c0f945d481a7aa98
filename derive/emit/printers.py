"""Code printers: the same straight-line program as numba (scalar math) and as
CasADi (SX operations) source code."""
from __future__ import annotations

import sympy as sm
from sympy.printing.pycode import PythonCodePrinter

from ..smooth import SmoothFunction


def smooth_helpers_used(exprs) -> list[type]:
    """The SmoothFunction classes called in ``exprs`` (sorted by name)."""
    found = {}
    for e in exprs:
        for call in e.atoms(SmoothFunction):
            found[type(call).__name__] = type(call)
    return [found[k] for k in sorted(found)]


class _Base(PythonCodePrinter):
    def __init__(self, names: dict[sm.Symbol, str]):
        super().__init__({"fully_qualified_modules": True, "inline": True, "full_prec": True})
        self.names = names

    def _print_Symbol(self, expr):
        try:
            return self.names[expr]
        except KeyError:
            if not expr.name.isidentifier():
                raise ValueError(f"symbol {expr.name!r} has no code name") from None
            return expr.name

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_Rational(self, expr):
        return f"({float(expr.p)!r}/{float(expr.q)!r})"

    def _print_Integer(self, expr):
        return f"{float(expr)!r}"

    def _print_Exp1(self, expr):
        return repr(float(sm.E))

    def _print_Pi(self, expr):
        return repr(float(sm.pi))

    def _print_Function(self, expr):
        if isinstance(expr, SmoothFunction):
            return f"_{type(expr).__name__}({', '.join(self._print(a) for a in expr.args)})"
        return super()._print_Function(expr)

    def _print_SmoothFunction(self, expr):
        return f"_{type(expr).__name__}({', '.join(self._print(a) for a in expr.args)})"

    def _print_Step(self, expr):
        return self._step(self._print(expr.args[0]))

    def _print_FloorMax(self, expr):
        return self._max(self._print(expr.args[0]), self._print(expr.args[1]))


class NumbaPrinter(_Base):
    """Scalar Python for numba ``njit``: math module functions."""

    def _step(self, x):
        return f"_step({x})"

    def _max(self, a, b):
        return f"max({a}, {b})"

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        b = self.parenthesize(base, 100)
        if exp == sm.S.Half:
            return f"math.sqrt({self._print(base)})"
        if exp == -sm.S.Half:
            return f"(1.0/math.sqrt({self._print(base)}))"
        if exp.is_Integer:
            n = int(exp)
            if n == -1:
                return f"(1.0/{b})"
            if 2 <= n <= 4:
                return "(" + "*".join([b] * n) + ")"
            if -4 <= n <= -2:
                return "(1.0/(" + "*".join([b] * (-n)) + "))"
        return f"({b}**{self._print(exp)})"


class CasadiPrinter(_Base):
    """Python that builds CasADi SX expressions (module alias ``ca``)."""

    _functions = {"sin": "sin", "cos": "cos", "tan": "tan", "asin": "asin", "acos": "acos",
                  "atan": "atan", "atan2": "atan2", "exp": "exp", "log": "log", "sinh": "sinh",
                  "cosh": "cosh", "tanh": "tanh", "asinh": "asinh", "sign": "sign"}

    def _step(self, x):
        return f"ca.if_else(({x}) > 0, 1.0, 0.0)"

    def _max(self, a, b):
        return f"ca.fmax({a}, {b})"

    def _print_Function(self, expr):
        if isinstance(expr, SmoothFunction):
            return _Base._print_Function(self, expr)
        name = expr.func.__name__
        if name in self._functions:
            args = ", ".join(self._print(a) for a in expr.args)
            return f"ca.{self._functions[name]}({args})"
        raise ValueError(f"no CasADi equivalent for {name}")

    _print_sin = _print_cos = _print_tan = _print_asin = _print_acos = _print_atan = _print_Function
    _print_atan2 = _print_exp = _print_log = _print_sinh = _print_cosh = _print_tanh = _print_Function
    _print_asinh = _print_sign = _print_Function

    def _print_Abs(self, expr):
        return f"ca.fabs({self._print(expr.args[0])})"

    def _print_Max(self, expr):
        out = self._print(expr.args[0])
        for a in expr.args[1:]:
            out = f"ca.fmax({out}, {self._print(a)})"
        return out

    def _print_Min(self, expr):
        out = self._print(expr.args[0])
        for a in expr.args[1:]:
            out = f"ca.fmin({out}, {self._print(a)})"
        return out

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        b = self._print(base)
        if exp == sm.S.Half:
            return f"ca.sqrt({b})"
        if exp == -sm.S.Half:
            return f"(1.0/ca.sqrt({b}))"
        if exp.is_Integer:
            n = int(exp)
            if n == -1:
                return f"(1.0/({b}))"
            if n == 2:
                return f"(({b})*({b}))"
            return f"(({b})**{n})"
        return f"(({b})**({self._print(exp)}))"

    def _print_Piecewise(self, expr):
        *pieces, (last_value, last_cond) = expr.args
        if last_cond != sm.true:
            raise ValueError("Piecewise without a default branch")
        out = self._print(last_value)
        for value, cond in reversed(pieces):
            out = f"ca.if_else({self._print(cond)}, {self._print(value)}, {out})"
        return out

    def _print_Relational(self, expr):
        op = {"==": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}[expr.rel_op]
        return f"(({self._print(expr.lhs)}) {op} ({self._print(expr.rhs)}))"

    def _print_And(self, expr):
        out = self._print(expr.args[0])
        for a in expr.args[1:]:
            out = f"ca.logic_and({out}, {self._print(a)})"
        return out

    def _print_Or(self, expr):
        out = self._print(expr.args[0])
        for a in expr.args[1:]:
            out = f"ca.logic_or({out}, {self._print(a)})"
        return out
