"""Programs printed as code text, statement by statement.

The emitters assemble their modules from printed statements, not from sympy
expressions, so that statements printed once can be kept (the mechanics part
of a model, derive/mechanics_part.py) and put together with statements printed
later (its circuit, derive/circuit_part.py; derive/compose.py).  A printed
statement reads names only (its text), never array positions that depend on the
other part: y, y', p and u of the mechanics keep their indices when a circuit
is added (the circuit's come after them).
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import sympy as sm

from .program import Program, SparseJacobian

_NAME = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


def reads(text: str) -> list[str]:
    """The names a printed expression reads, in the order it reads them."""
    return _NAME.findall(text)


@dataclass
class PrintedProgram:
    """A :class:`~program.Program` as text: ``(name, text)`` per assignment (in an
    order where every name is assigned before it is read), ``text`` per result."""

    assignments: list[tuple[str, str]]
    results: list[str]


def print_program(printer, program: Program) -> PrintedProgram:
    return PrintedProgram([(s.name, printer.doprint(e)) for s, e in program.assignments],
                          [printer.doprint(e) for e in program.results])


@dataclass
class PrintedJacobian:
    """A :class:`~program.SparseJacobian` as text: coefficient and step statements
    ``(name, text)`` and entries ``(row, column, text)`` (a column is a state index,
    or the name of a virtual column: see ``sparse_jacobian(virtual=...)``);
    ``terms``: the number of terms of its steps and entries."""

    coefficients: list[tuple[str, str]]
    steps: list[tuple[str, str]]
    entries: list[tuple[int, int | str, str]]
    terms: int


def combination(printer, combo) -> str:
    """Text of sum(coefficient * value) (``a - x*d`` for ``a + (-x)*d``: the same
    number, one operation less)."""
    text = ""
    for coef, value in combo:
        coef = sm.sympify(coef)
        negative = coef.could_extract_minus_sign()
        if negative:
            coef = -coef
        if value is None:
            term = printer.parenthesize(coef, 50) if text or negative else printer.doprint(coef)
        elif coef == 1:
            term = value
        else:
            term = f"{printer.parenthesize(coef, 50)}*{value}"
        if not text:
            text = f"-{term}" if negative else term
        else:
            text += f" - {term}" if negative else f" + {term}"
    return text


def print_jacobian(printer, jac: SparseJacobian) -> PrintedJacobian:
    terms = sum(len(c) for _, c in jac.steps) + sum(len(c) for _, _, c in jac.entries)
    return PrintedJacobian([(s.name, printer.doprint(e)) for s, e in jac.coefficients],
                           [(name, combination(printer, combo)) for name, combo in jac.steps],
                           [(i, j, combination(printer, combo)) for i, j, combo in jac.entries], terms)


def jacobian_expressions(jac: SparseJacobian) -> list:
    """Every expression a sparse Jacobian's statements contain (to find the helpers they call)."""
    return ([e for _, e in jac.coefficients]
            + [sm.sympify(c) for _, combo in jac.steps for c, _ in combo]
            + [sm.sympify(c) for _, _, combo in jac.entries for c, _ in combo])
