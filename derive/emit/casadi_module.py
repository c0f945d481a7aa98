"""Emit the CasADi backend: Python source that builds SX functions for the
residual, the iteration matrix (by CasADi's algorithmic differentiation) and
the outputs, from the same CSE'd programs as the numba backend."""
from __future__ import annotations

from ..smooth import _W, _X
from .numba_module import _names, _program_exprs
from .printed import PrintedProgram, print_program
from .printers import CasadiPrinter, smooth_helpers_used
from .program import Program


def casadi_printer(dae) -> CasadiPrinter:
    # sympy's own printer, not the fast one: the CasADi module is made off the critical
    # path (in the derivation's child process, or kept with the mechanics), and with the
    # same text as before, CasADi's results stay bit for bit what the calibration and
    # sensitivity tests were tuned on (reassociated sums moved a marginal fit and two
    # sensitivity checks past their limits).
    return CasadiPrinter(_names(dae))


def casadi_helpers(exprs) -> dict[str, list[str]]:
    """The CasADi helper functions of the smooth functions ``exprs`` call, by name."""
    hp = CasadiPrinter({_X: "x", _W: "w"})
    return {f"_{cls.__name__}": ["", f"def _{cls.__name__}(x, w):", f"    return {hp.doprint(cls.template)}", ""]
            for cls in smooth_helpers_used(exprs)}


def casadi_source(dae, header: str, residual: Program, outputs: Program) -> str:
    """The CasADi module from its programs (in one process)."""
    printer = casadi_printer(dae)
    return casadi_text(dae, header, print_program(printer, residual), print_program(printer, outputs),
                       casadi_helpers(_program_exprs(residual) + _program_exprs(outputs)))


def casadi_text(dae, header: str, residual: PrintedProgram, outputs: PrintedProgram,
                helpers: dict[str, list[str]]) -> str:
    """The CasADi module from its printed programs (``helpers``: casadi_helpers of their expressions)."""
    n = len(dae.y)

    def body(prog: PrintedProgram, name: str) -> list[str]:
        lines = [f"def _{name}(t, y, yp, p, u):"]
        lines += [f"    {s} = {text}" for s, text in prog.assignments]
        items = ", ".join(prog.results)
        lines += [f"    return ca.vertcat({items})", ""]
        return lines

    out = [header, f'"""CasADi backend of model {dae.name!r} (generated)."""', "import casadi as ca", "",
           f"N_STATES = {n}", f"N_PARAMETERS = {len(dae.p)}", f"N_INPUTS = {len(dae.inputs)}",
           f"N_OUTPUTS = {len(dae.output_units)}", ""]
    for name in sorted(helpers):
        out += helpers[name]
    out += [""]
    out += body(residual, "residual")
    out += [""] + body(outputs, "outputs")
    out += ["",
            "def symbols():",
            '    """Fresh SX symbols t, y, yp, p, u of the right sizes."""',
            f"    return (ca.SX.sym('t'), ca.SX.sym('y', {n}), ca.SX.sym('yp', {n}),",
            f"            ca.SX.sym('p', {len(dae.p)}), ca.SX.sym('u', {len(dae.inputs)}))",
            "",
            "",
            "def residual_expr(t, y, yp, p, u):",
            '    """Residual as an SX expression of SX arguments (for building DAEs)."""',
            "    return _residual(t, y, yp, p, u)",
            "",
            "",
            "def outputs_expr(t, y, yp, p, u):",
            "    return _outputs(t, y, yp, p, u)",
            "",
            "",
            "def build():",
            '    """CasADi Functions: residual(t, y, yp, p, u), iteration_matrix(t, y, yp, p, u, c)',
            '    = dF/dy + c dF/dyp, outputs(t, y, yp, p, u).  Orders as in the numba module."""',
            "    t, y, yp, p, u = symbols()",
            "    c = ca.SX.sym('c')",
            "    res = _residual(t, y, yp, p, u)",
            "    J = ca.jacobian(res, y) + c * ca.jacobian(res, yp)",
            "    names = ['t', 'y', 'yp', 'p', 'u']",
            "    return {",
            "        'residual': ca.Function('residual', [t, y, yp, p, u], [res], names, ['res']),",
            "        'iteration_matrix': ca.Function('iteration_matrix', [t, y, yp, p, u, c], [J],",
            "                                        names + ['c'], ['J']),",
            "        'outputs': ca.Function('outputs', [t, y, yp, p, u], [_outputs(t, y, yp, p, u)],",
            "                               names, ['out']),",
            "    }",
            ""]
    return "\n".join(out)
