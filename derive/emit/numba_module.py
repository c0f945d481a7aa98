"""Emit the numba backend: residual, iteration matrix and outputs as ``njit``
functions that fill caller-provided buffers."""
from __future__ import annotations

import sympy as sm

from ..smooth import _W, _X
from .printers import NumbaPrinter, smooth_helpers_used
from .program import Program, TangentProgram

_ARRAYS = (("y", "y"), ("yp", "yp"), ("p", "p"), ("inputs", "u"))


def colour_columns(pattern: list[list[int]], n: int) -> list[list[int]]:
    """Greedy (largest-first) distance-2 colouring of the columns: columns in one
    group share no row of ``pattern`` (rows -> structurally non-zero columns of
    dF/dy + c dF/dy'), so one forward pass per group gives all of them."""
    rows_of = [[] for _ in range(n)]
    for i, r in enumerate(pattern):
        for j in r:
            rows_of[j].append(i)
    colour = [-1] * n
    for j in sorted(range(n), key=lambda j: (-len(rows_of[j]), j)):
        if not rows_of[j]:
            continue                      # structurally zero column: no pass at all
        taken = {colour[k] for i in rows_of[j] for k in pattern[i] if colour[k] >= 0}
        colour[j] = next(c for c in range(n) if c not in taken)
    return [[j for j in range(n) if colour[j] == g] for g in range(max(colour, default=-1) + 1)]


def _names(dae, local: bool = False) -> dict[sm.Symbol, str]:
    """Code names of the inputs: ``y[3]`` or, with ``local``, ``y_3`` (a local
    loaded once at the top of the function)."""
    names = {dae.t: "t"}
    for attr, arr in _ARRAYS:
        for i, s in enumerate(getattr(dae, attr)):
            names[s] = f"{arr}_{i}" if local else f"{arr}[{i}]"
    return names


def _loads(dae, exprs) -> list[str]:
    """Lines loading the array elements that ``exprs`` use into locals."""
    used = set()
    for e in exprs:
        used |= e.free_symbols
    lines = []
    for attr, arr in _ARRAYS:
        for i, s in enumerate(getattr(dae, attr)):
            if s in used:
                lines.append(f"    {arr}_{i} = {arr}[{i}]")
    return lines


def _program_exprs(prog: Program):
    return [e for _, e in prog.assignments] + list(prog.results)


def numba_helpers(programs) -> list[str]:
    """njit helpers for the smooth functions the programs call."""
    exprs = [e for prog in programs for e in prog]
    printer = NumbaPrinter({_X: "x", _W: "w"})
    lines = []
    for cls in smooth_helpers_used(exprs):
        lines += ["", "@nb.njit(nb.float64(nb.float64, nb.float64), cache=True)",
                  f"def _{cls.__name__}(x, w):", f"    return {printer.doprint(cls.template)}"]
    lines += ["", "@nb.njit(nb.float64(nb.float64), cache=True)", "def _step(x):",
              "    return 1.0 if x > 0.0 else 0.0", ""]
    return lines


def _docstring(dae, what: str) -> str:
    lines = [what, "", "State order (y, and y' for yp):"]
    lines += [f"    {i:3d} {s.name} [{s.unit}]{' (algebraic)' if s.algebraic else ''}"
              for i, s in enumerate(dae.states)]
    lines += ["", "Parameter order (p):"]
    lines += [f"    {i:3d} {info.name} [{info.unit}]" for i, info in enumerate(dae.parameter_infos)]
    lines += ["", "Input order (u):"]
    lines += [f"    {i:3d} {s.name} [{dae.input_docs[s.name][0]}]" for i, s in enumerate(dae.inputs)]
    return "\n".join("    " + line if line else "" for line in lines)


def _assignments(printer, assignments, indent="    "):
    return [f"{indent}{s.name} = {printer.doprint(e)}" for s, e in assignments]


def numba_source(dae, header: str, residual: Program, tangent: TangentProgram,
                 pattern: list[list[int]], outputs: Program) -> str:
    names = _names(dae, local=True)
    printer = NumbaPrinter(names)
    n = len(dae.y)
    tangent_exprs = ([e for _, e in tangent.coefficients]
                     + [c for _, terms in tangent.steps for c, _ in terms]
                     + [c for terms in tangent.results for c, _ in terms])
    out = [header, '"""numba backend of model %r (generated)."""' % dae.name,
           "import math", "", "import numba as nb", "import numpy as np", "",
           "_f = nb.float64",
           "_in = nb.types.Array(nb.float64, 1, 'C', readonly=True)",
           "_out = nb.types.Array(nb.float64, 1, 'C')",
           "_out2 = nb.types.Array(nb.float64, 2, 'C')",
           f"N_STATES = {n}", f"N_PARAMETERS = {len(dae.p)}", f"N_INPUTS = {len(dae.inputs)}",
           f"N_OUTPUTS = {len(dae.outputs)}", ""]
    out += numba_helpers([_program_exprs(residual), _program_exprs(outputs),
                          [sm.sympify(e) for e in tangent_exprs]])

    # residual
    out += ["", "@nb.njit(nb.void(_f, _in, _in, _in, _in, _out), cache=True, error_model='numpy')",
            "def residual(t, y, yp, p, u, out):",
            '    """Residual F(t, y, yp, p, u) of the DAE F = 0, written into ``out``.\n',
            _docstring(dae, ""), '    """']
    out += _loads(dae, _program_exprs(residual))
    out += _assignments(printer, residual.assignments)
    out += [f"    out[{i}] = {printer.doprint(e)}" for i, e in enumerate(residual.results)]

    # iteration matrix: forward-mode tangent, one pass per group of structurally
    # orthogonal columns (colouring of the pattern), scattered into ``out``
    seed_names = {}
    for i, s in enumerate(dae.y):
        seed_names[tangent.seeds[s]] = f"sy[{i}]"
    for i, s in enumerate(dae.yp):
        seed_names[tangent.seeds[s]] = f"syp[{i}]"
    tprinter = NumbaPrinter({**names, **seed_names})
    groups = colour_columns(pattern, n)
    gptr, gcols, sptr, srow, scol = [0], [], [0], [], []
    for g in groups:
        gcols += g
        gptr.append(len(gcols))
        members = set(g)
        for i, r in enumerate(pattern):
            for j in r:
                if j in members:
                    srow.append(i)
                    scol.append(j)
        sptr.append(len(srow))
    out += ["", "",
            "# column groups: group g seeds columns _GCOLS[_GPTR[g]:_GPTR[g + 1]] at once;",
            "# its non-zeros are (_SROW[k], _SCOL[k]) for k in _SPTR[g]:_SPTR[g + 1]",
            f"_GPTR = np.array({gptr!r}, dtype=np.int64)",
            f"_GCOLS = np.array({gcols!r}, dtype=np.int64)",
            f"_SPTR = np.array({sptr!r}, dtype=np.int64)",
            f"_SROW = np.array({srow!r}, dtype=np.int64)",
            f"_SCOL = np.array({scol!r}, dtype=np.int64)", "",
            "@nb.njit(nb.void(_f, _in, _in, _in, _in, _f, _out2), cache=True, error_model='numpy')",
            "def iteration_matrix(t, y, yp, p, u, c, out):",
            '    """Iteration matrix dF/dy + c dF/dyp (forward-mode derivative of\n'
            '    ``residual``, exact), written into the (n, n) array ``out``."""']
    out += _loads(dae, [sm.sympify(e) for e in tangent_exprs])
    out += _assignments(tprinter, tangent.coefficients)
    out += [f"    sy = np.zeros({n})", f"    syp = np.zeros({n})", f"    col = np.zeros({n})",
            "    out[:, :] = 0.0",
            f"    for g in range({len(groups)}):",
            "        for k in range(_GPTR[g], _GPTR[g + 1]):",
            "            sy[_GCOLS[k]] = 1.0",
            "            syp[_GCOLS[k]] = c"]

    def lin(terms):
        parts = []
        for coef, sym in terms:
            ss = tprinter.doprint(sym)
            if coef == 1:
                parts.append(ss)
            elif coef == -1:
                parts.append(f"-{ss}")
            else:
                parts.append(f"{tprinter.parenthesize(coef, 50)}*{ss}")
        return " + ".join(parts) if parts else "0.0"

    for dw, terms in tangent.steps:
        out.append(f"        {dw.name} = {lin(terms)}")
    for i, terms in enumerate(tangent.results):
        if terms:
            out.append(f"        col[{i}] = {lin(terms)}")
    out += ["        for k in range(_SPTR[g], _SPTR[g + 1]):",
            "            out[_SROW[k], _SCOL[k]] = col[_SROW[k]]",
            "        for k in range(_GPTR[g], _GPTR[g + 1]):",
            "            sy[_GCOLS[k]] = 0.0",
            "            syp[_GCOLS[k]] = 0.0"]

    # outputs
    out += ["", "", "@nb.njit(nb.void(_f, _in, _in, _in, _in, _out), cache=True, error_model='numpy')",
            "def outputs(t, y, yp, p, u, out):",
            '    """Named output channels (see OUTPUT_NAMES), written into ``out``."""']
    out += _loads(dae, _program_exprs(outputs))
    out += _assignments(printer, outputs.assignments)
    out += [f"    out[{i}] = {printer.doprint(e)}" for i, e in enumerate(outputs.results)]
    out += ["", "", f"STATE_NAMES = {tuple(s.name for s in dae.states)!r}",
            f"PARAMETER_NAMES = {tuple(i.name for i in dae.parameter_infos)!r}",
            f"INPUT_NAMES = {tuple(s.name for s in dae.inputs)!r}",
            f"OUTPUT_NAMES = {tuple(dae.outputs)!r}", ""]
    return "\n".join(out)
