"""A fast printer for the expressions of CSE'd programs (sums, products, powers,
numbers, symbols and function calls), as numba-lowerable Python or as CasADi
SX code.

sympy's code printers order every sum and product canonically and re-derive
precedences for each node, which made printing the tractor's programs take
several seconds.  This printer walks each node once, in the order of its
arguments (deterministic: sympy keeps arguments sorted), and falls back to the
sympy printer for anything else (the Piecewise templates of the helpers).
"""
from __future__ import annotations

import sympy as sm

from ..smooth import FloorMax, SmoothFunction, Step

ATOM, POW, NEG, MUL, ADD = 100, 60, 55, 50, 40

_FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log", "sinh", "cosh", "tanh",
              "asinh")


class FastPrinter:
    """``doprint(expr) -> str``; ``parenthesize(expr, precedence) -> str``.

    ``names``: code names of symbols (others print as their name);
    ``fallback``: the sympy printer for node types this one does not know.
    """

    module = "math"
    # The terms of a sum in sympy's printing order (as the sympy printer wrote them), not
    # in argument order: orders differ by round-off only, but the validation runs at rtol
    # 1e-9 and 1e-11 meet contact kinks (C0 laws) where whether IDA's Newton iteration
    # converges depends on round-off, and with argument order two of them failed.  Costs
    # about a second of `dualsteer derive` (sorting every sum).
    ordered_sums = True

    def __init__(self, names: dict, fallback):
        self.names = names
        self.fallback = fallback
        self.memo: dict = {}

    def doprint(self, expr) -> str:
        return self._print(sm.sympify(expr))[0]

    def parenthesize(self, expr, precedence: int) -> str:
        text, prec = self._print(sm.sympify(expr))
        return f"({text})" if prec < precedence else text

    def _wrap(self, expr, precedence: int) -> str:
        text, prec = self._print(expr)
        return f"({text})" if prec < precedence else text

    def _print(self, expr) -> tuple[str, int]:
        try:
            return self.memo[expr]
        except KeyError:
            pass
        out = self._node(expr)
        self.memo[expr] = out
        return out

    # -- numbers -----------------------------------------------------------------
    def _number(self, value: float) -> tuple[str, int]:
        text = repr(float(value))
        return (text, NEG) if text.startswith("-") else (text, ATOM)

    def _node(self, expr) -> tuple[str, int]:
        if expr.is_Symbol:
            name = self.names.get(expr)
            if name is None:
                if not expr.name.isidentifier():
                    raise ValueError(f"symbol {expr.name!r} has no code name")
                name = expr.name
            return name, ATOM
        if expr.is_Integer or expr.is_Float:
            return self._number(expr)
        if expr.is_Rational:
            text = f"{float(expr.p)!r}/{float(expr.q)!r}"
            return f"({text})", ATOM
        if expr.is_NumberSymbol:
            return self._number(float(expr))
        if expr.is_Add:
            return self._add(expr)
        if expr.is_Mul:
            return self._mul(expr)
        if expr.is_Pow:
            return self._pow(expr)
        if isinstance(expr, SmoothFunction):
            return f"_{type(expr).__name__}({', '.join(self.doprint(a) for a in expr.args)})", ATOM
        if isinstance(expr, Step):
            return self._step(self.doprint(expr.args[0])), ATOM
        if isinstance(expr, FloorMax):
            return self._max(self.doprint(expr.args[0]), self.doprint(expr.args[1])), ATOM
        if isinstance(expr, sm.Function) and expr.func.__name__ in _FUNCTIONS:
            return f"{self.module}.{expr.func.__name__}({', '.join(self.doprint(a) for a in expr.args)})", ATOM
        if isinstance(expr, sm.Abs):
            return self._abs(self.doprint(expr.args[0])), ATOM
        return f"({self.fallback.doprint(expr)})", ATOM

    # -- operators ---------------------------------------------------------------
    def _add(self, expr) -> tuple[str, int]:
        text = ""
        for term in expr.as_ordered_terms() if self.ordered_sums else expr.args:
            negative = term.could_extract_minus_sign()
            part = self._wrap(-term, MUL) if negative else self._wrap(term, ADD + 1)
            if not text:
                text = f"-{self._wrap(-term, MUL)}" if negative else part
            else:
                text += f" - {part}" if negative else f" + {part}"
        return text, ADD

    def _mul(self, expr) -> tuple[str, int]:
        coeff, factors = expr.as_coeff_mul()
        negative = coeff < 0
        coeff = -coeff if negative else coeff
        num, den = [], []
        if coeff != 1:
            if coeff.is_Rational and not coeff.is_Integer:
                if coeff.p != 1:
                    num.append(f"{float(coeff.p)!r}")
                den.append(f"{float(coeff.q)!r}")
            else:
                num.append(self._number(coeff)[0])
        for f in factors:
            if f.is_Pow and f.exp.is_Rational and f.exp.is_negative and f.exp != -sm.S.Half:
                den.append(self._wrap(sm.Pow(f.base, -f.exp, evaluate=False) if f.exp != -1 else f.base, MUL + 1))
            else:
                num.append(self._wrap(f, MUL))
        text = "*".join(num) if num else "1.0"
        if den:
            text += "/" + (den[0] if len(den) == 1 else f"({'*'.join(den)})")
        return (f"-{text}", MUL) if negative else (text, MUL)

    def _pow(self, expr) -> tuple[str, int]:
        base, exp = expr.args
        if exp == sm.S.Half:
            return f"{self.module}.sqrt({self.doprint(base)})", ATOM
        if exp == -sm.S.Half:
            return f"(1.0/{self.module}.sqrt({self.doprint(base)}))", ATOM
        if exp.is_Integer:
            n = int(exp)
            b = self._wrap(base, MUL + 1)
            if n == -1:
                return f"(1.0/{b})", ATOM
            if 2 <= n <= 4:
                return "(" + "*".join([b] * n) + ")", ATOM
            if -4 <= n <= -2:
                return "(1.0/(" + "*".join([b] * (-n)) + "))", ATOM
        return self._power(self._wrap(base, POW + 1), self._wrap(exp, POW + 1)), POW

    # -- flavour -----------------------------------------------------------------
    def _power(self, base: str, exp: str) -> str:
        return f"{base}**{exp}"

    def _step(self, x: str) -> str:
        return f"_step({x})"

    def _max(self, a: str, b: str) -> str:
        return f"max({a}, {b})"

    def _abs(self, x: str) -> str:
        return f"abs({x})"
