"""Straight-line programs: expressions after common-subexpression elimination,
their forward-mode (tangent) derivative, the sparse Jacobian accumulated from
it, and the order in which the statements are emitted.

A :class:`Program` is a list of assignments ``w_k = e_k`` followed by result
expressions; both printers (numba, CasADi) print the same program, so the two
backends evaluate the same arithmetic.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sm
from sympy.core.function import ArgumentIndexError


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
    return [assignments[i] for i in depth_first(deps, range(len(assignments)))]


def depth_first(deps: list[list[int]], roots) -> list[int]:
    """Statement indices in emission order: depth first from each root in turn,
    every statement right after the statements it needs (post-order), each once.

    ``deps[i]``: the statements that statement i reads, in the order it reads
    them.  Defining values close to their first use keeps few of them alive at
    a time (far fewer register spills in the compiled code than CSE's order);
    statements no root needs are left out.
    """
    state = [0] * len(deps)          # 0 new, 1 on the stack, 2 emitted
    order = []
    for root in roots:
        if state[root]:
            continue
        stack = [(root, 0)]
        state[root] = 1
        while stack:
            node, k = stack.pop()
            if k < len(deps[node]):
                stack.append((node, k + 1))
                child = deps[node][k]
                if state[child] == 0:
                    state[child] = 1
                    stack.append((child, 0))
                elif state[child] == 1:
                    raise ValueError(f"cyclic dependency at statement {child}")
            else:
                state[node] = 2
                order.append(node)
    return order


def _is_condition(e) -> bool:
    """A boolean expression (a Symbol is a sympy Boolean too, but not a condition)."""
    return isinstance(e, (sm.core.relational.Relational, sm.logic.boolalg.BooleanFunction,
                          sm.logic.boolalg.BooleanAtom))


class _NoRule(Exception):
    pass


def local_partials(expr: sm.Expr, active) -> dict:
    """{a: d expr / d a} for the symbols ``a`` of ``active`` in ``expr`` (zero
    derivatives left out), by one reverse sweep over the expression's nodes:
    much cheaper than one ``sympy.diff`` per symbol, equal to it (tests check
    against ``sympy.diff``).  Falls back to ``sympy.diff`` for node types it
    has no rule for."""
    memo = {}

    def has(e):
        if e not in memo:
            memo[e] = e in active or any(has(a) for a in e.args)
        return memo[e]

    if not has(expr):
        return {}
    post, seen, stack = [], set(), [(expr, False)]
    while stack:                           # post-order of the active nodes (a DAG)
        node, done = stack.pop()
        if done:
            post.append(node)
            continue
        if node in seen:
            continue
        seen.add(node)
        stack.append((node, True))
        if node not in active:
            stack.extend((a, False) for a in reversed(node.args) if has(a) and a not in seen)
    adjoint = {expr: sm.S.One}
    try:
        for node in reversed(post):        # every node after all the nodes that use it
            bar = adjoint.get(node)
            if bar is None or node in active:
                continue
            args = node.args
            if node.is_Add:
                parts = [(a, sm.S.One) for a in args]
            elif node.is_Mul:
                parts = [(a, sm.Mul(*args[:i], *args[i + 1:])) for i, a in enumerate(args)]
            elif node.is_Pow:
                b, e = args
                parts = [(b, e * b ** (e - 1))]
                if has(e):
                    parts.append((e, node * sm.log(b)))
            elif isinstance(node, sm.Function) and not isinstance(node, sm.Piecewise):
                parts = []
                for i, a in enumerate(args):
                    if has(a):
                        d = node.fdiff(i + 1)
                        if d.has(sm.Derivative, sm.Subs):
                            raise _NoRule(node)
                        parts.append((a, d))
            else:
                raise _NoRule(node)
            for a, d in parts:
                if has(a):
                    term = bar * d
                    adjoint[a] = adjoint[a] + term if a in adjoint else term
    except (_NoRule, ArgumentIndexError):
        out = {}
        for a in sorted(expr.free_symbols & set(active), key=lambda s: s.name):
            d = sm.diff(expr, a)
            if d != 0:
                out[a] = d
        return out
    return {a: d for a, d in adjoint.items() if a in active and d != 0}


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
        partials = local_partials(expr, tangent_of.keys())
        for arg in sorted(partials, key=lambda s: s.name):
            d = partials[arg]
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


@dataclass
class SparseJacobian:
    """The iteration matrix ``dF/dy + c dF/dyp`` accumulated from a tangent
    program one column at a time, only where a derivative is structurally
    non-zero (sparse forward mode; no work on zeros, no colouring).

    ``steps``: ``(name, combination)`` statements; ``entries``: ``(row, column,
    combination)``.  A combination is a list of ``(coefficient, value)`` terms
    summed in order, where ``coefficient`` is a sympy expression (or number)
    and ``value`` the name of an earlier step, ``"c"`` or ``None`` (1).  Its
    coefficients read ``coefficients`` (the tangent program's primal and
    partial assignments).  ``derivatives``: the column values of every tangent
    symbol (``{column: value}``), for composing this Jacobian with another.
    """

    coefficients: list[tuple[sm.Symbol, sm.Expr]]
    steps: list[tuple[str, list[tuple[object, str | None]]]]
    entries: list[tuple[int, int | str, list[tuple[object, str | None]]]]
    derivatives: dict = field(default_factory=dict, repr=False)


def _column_order(j):
    return (isinstance(j, str), j)


def sparse_jacobian(tangent: TangentProgram, y: list[sm.Symbol], yp: list[sm.Symbol],
                    c: str = "c", virtual: dict | None = None, known: dict | None = None,
                    prefix: str = "k") -> SparseJacobian:
    """Columns j of dF/dy + c dF/dyp: the seed of y_j is 1, that of yp_j is ``c``.

    ``virtual``: further seeds (active inputs of the tangent that are not states),
    seed symbol -> the name of their own column (1 in it), after the state columns:
    the program's derivatives with respect to them, to be chained with theirs.
    ``known``: tangent symbols computed elsewhere, symbol -> ``{column: value}``."""
    # value of d(tangent symbol)/d(column j): a name, "c", or None for 1
    derivative: dict[sm.Symbol, dict[int | str, str | None]] = dict(known or {})
    for j, s in enumerate(y):
        derivative[tangent.seeds[s]] = {j: None}
    for j, s in enumerate(yp):
        derivative[tangent.seeds[s]] = {j: c}
    for seed, label in (virtual or {}).items():
        derivative[seed] = {label: None}
    steps = []
    coefficients = list(tangent.coefficients)
    names = _symbols(prefix)

    def combine(terms) -> dict[int, list]:
        by_column: dict[int, list] = {}
        for coef, src in terms:
            columns = derivative[src]
            if len(columns) > 1 and not (coef.is_Atom or (coef.is_Mul and len(coef.args) == 2
                                                          and coef.args[0] == -1 and coef.args[1].is_Atom)):
                k = next(names)            # used once per column: computed once
                coefficients.append((k, coef))
                coef = k
            for j, value in columns.items():
                by_column.setdefault(j, []).append((coef, value))
        return by_column

    for dw, terms in tangent.steps:
        values = {}
        for j, combo in sorted(combine(terms).items(), key=lambda item: _column_order(item[0])):
            if len(combo) == 1 and combo[0][0] == 1:
                values[j] = combo[0][1]          # a copy: no statement
                continue
            name = f"{dw.name}__{j}"
            steps.append((name, combo))
            values[j] = name
        derivative[dw] = values
    entries = [(i, j, combo) for i, terms in enumerate(tangent.results)
               for j, combo in sorted(combine(terms).items(), key=lambda item: _column_order(item[0]))]
    return SparseJacobian(coefficients, steps, entries, derivative)


def dependencies(program: Program, inputs: list[sm.Symbol], known: dict | None = None):
    """Which of ``inputs`` each assignment and each result of ``program`` depends on
    (structurally, through the assignments): ``({symbol: frozenset of input
    indices}, [set of input indices per result])``.  ``known``: further free
    symbols of the program and the input indices they depend on."""
    index = {s: i for i, s in enumerate(inputs)}
    deps: dict[sm.Symbol, frozenset] = {s: frozenset(d) for s, d in (known or {}).items()}

    def of(e) -> set:
        d = set()
        for a in e.free_symbols:
            if a in index:
                d.add(index[a])
            elif a in deps:
                d |= deps[a]
        return d

    for s, e in program.assignments:
        deps[s] = frozenset(of(e))
    return deps, [of(e) for e in program.results]
