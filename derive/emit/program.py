"""Straight-line programs: expressions after common-subexpression elimination,
and their forward-mode (tangent) derivative.

A :class:`Program` is a list of assignments ``w_k = e_k`` followed by result
expressions; both printers (numba, CasADi) print the same program, so the two
backends evaluate the same arithmetic.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm


@dataclass
class Program:
    assignments: list[tuple[sm.Symbol, sm.Expr]]
    results: list[sm.Expr]

    @property
    def operation_count(self) -> int:
        return int(sm.count_ops([e for _, e in self.assignments]) + sm.count_ops(self.results))


def _symbols(prefix):
    k = 0
    while True:
        yield sm.Symbol(f"{prefix}{k}", real=True)
        k += 1


def cse_program(exprs: list[sm.Expr], definitions=(), prefix: str = "w") -> Program:
    """Common-subexpression elimination of ``exprs``.

    ``definitions`` are (symbol, expression) pairs that ``exprs`` (and later
    definitions) use by name; they become assignments of the program, CSE'd
    together with everything else and ordered so that every symbol is assigned
    before it is used.  Deterministic for identical input.
    """
    definitions = list(definitions)
    n_def = len(definitions)
    assignments, reduced = sm.cse([e for _, e in definitions] + list(exprs),
                                  symbols=_symbols(prefix), order="none")
    assignments = list(assignments) + [(s, r) for (s, _), r in zip(definitions, reduced[:n_def])]
    return Program(_topological(assignments), list(reduced[n_def:]))


def _topological(assignments):
    """Order assignments so each symbol is defined before use (stable)."""
    defined_by = {s: i for i, (s, _) in enumerate(assignments)}
    deps = [sorted({defined_by[a] for a in e.free_symbols if a in defined_by}) for _, e in assignments]
    order, state = [], [0] * len(assignments)   # 0 new, 1 visiting, 2 done
    for start in range(len(assignments)):
        if state[start]:
            continue
        stack = [(start, 0)]
        while stack:
            node, k = stack.pop()
            if k == 0:
                if state[node] == 2:
                    continue
                state[node] = 1
            if k < len(deps[node]):
                stack.append((node, k + 1))
                child = deps[node][k]
                if state[child] == 0:
                    stack.append((child, 0))
                elif state[child] == 1:
                    raise ValueError(f"cyclic definitions at {assignments[child][0]}")
            else:
                state[node] = 2
                order.append(node)
    return [assignments[i] for i in order]


def _is_condition(e) -> bool:
    """A boolean expression (a Symbol is a sympy Boolean too, but not a condition)."""
    return isinstance(e, (sm.core.relational.Relational, sm.logic.boolalg.BooleanFunction,
                          sm.logic.boolalg.BooleanAtom))


@dataclass
class TangentProgram:
    """Forward-mode derivative of a program with respect to ``active`` inputs.

    ``coefficients``: assignments computed once (the primal and all partial
    derivatives ``c = d e_k / d a``); ``steps``: linear statements
    ``dw_k = sum c * d a`` executed once per seed direction; ``results``: the
    tangents of the program's results as linear combinations.
    Each linear combination is a list of (coefficient, tangent symbol) pairs.
    """

    coefficients: list[tuple[sm.Symbol, sm.Expr]]
    steps: list[tuple[sm.Symbol, list[tuple[sm.Expr, sm.Symbol]]]]
    results: list[list[tuple[sm.Expr, sm.Symbol]]]
    seeds: dict[sm.Symbol, sm.Symbol]       # active input -> its seed symbol


def tangent_program(program: Program, active: list[sm.Symbol], seed_names: dict[sm.Symbol, str],
                    prefix: str = "c") -> TangentProgram:
    """Build the tangent of ``program`` w.r.t. the ``active`` input symbols.

    ``seed_names`` maps each active input to the name of its seed (tangent)
    symbol.  Partial derivatives that are numbers are kept inline; the others
    become coefficient assignments, CSE'd together with the primal program.
    """
    seeds = {a: sm.Symbol(seed_names[a], real=True) for a in active}
    tangent_of: dict[sm.Symbol, sm.Symbol] = dict(seeds)
    partial_exprs: list[sm.Expr] = []
    raw_steps = []

    def linear(expr):
        terms = []
        for arg in sorted(expr.free_symbols & tangent_of.keys(), key=lambda s: s.name):
            d = sm.diff(expr, arg)
            if d == 0:
                continue
            if d.is_number:
                terms.append((d, tangent_of[arg]))
            else:
                partial_exprs.append(d)
                terms.append((len(partial_exprs) - 1, tangent_of[arg]))
        return terms

    for w, e in program.assignments:
        if _is_condition(e):
            continue        # conditions (CSE'd out of Piecewise) have no derivative
        terms = linear(e)
        if terms:
            dw = sm.Symbol(f"d_{w.name}", real=True)
            tangent_of[w] = dw
            raw_steps.append((dw, terms))
    raw_results = [linear(r) for r in program.results]

    # Partials reference primal intermediates; CSE them among themselves.
    coeff_prog = sm.cse(partial_exprs, symbols=_symbols(prefix), order="none")
    coefficient_assignments = list(program.assignments) + list(coeff_prog[0])
    partial_values = coeff_prog[1]

    def resolve(terms):
        out = []
        for c, s in terms:
            if isinstance(c, int) and not isinstance(c, bool):
                c = partial_values[c]
            out.append((c, s))
        return out

    steps = [(dw, resolve(terms)) for dw, terms in raw_steps]
    results = [resolve(terms) for terms in raw_results]
    return TangentProgram(coefficient_assignments, steps, results, seeds)
