"""Emit the numba backend: residual, iteration matrix and outputs as ``njit``
functions that fill caller-provided buffers.

Every jitted function checks its array sizes and calls one intrinsic that
lowers the body of a plain-Python function of the same module (``_residual``,
``_iteration_matrix_1`` ...) straight to LLVM IR (the lowering is
derive/emit/straight_line.py, copied into the module): numba's front end then
types a handful of statements instead of every scalar operation, which is what
made the first compile take a minute.  The bodies are printed depth first
(every value defined right before it is first needed), which keeps few values
alive at a time in the compiled code.

The iteration matrix is accumulated in sparse forward mode (no work on
structural zeros) and split into two jitted parts that pass their shared
values in an array, so that the runtime can compile the module's functions in
two processes at once on first use (``COMPILE_GROUPS``, balanced by source
size).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import sympy as sm

from ..smooth import _W, _X
from .fast_printer import FastPrinter
from .printed import PrintedJacobian, PrintedProgram, jacobian_expressions, print_jacobian, print_program, reads
from .printers import NumbaPrinter, smooth_helpers_used
from .program import Program, SparseJacobian, depth_first

_ARRAYS = (("y", "y"), ("yp", "yp"), ("p", "p"), ("inputs", "u"))
LOWERING = (Path(__file__).with_name("straight_line.py")).read_text()
SPLIT_ABOVE = 100_000       # [characters] bodies larger than this are compiled in two processes


def _names(dae, local: bool = False) -> dict[sm.Symbol, str]:
    """Code names of the inputs: ``y[3]`` or, with ``local``, ``y_3`` (a local
    loaded from the array in the function body)."""
    names = {dae.t: "t"}
    for attr, arr in _ARRAYS:
        for i, s in enumerate(getattr(dae, attr)):
            names[s] = f"{arr}_{i}" if local else f"{arr}[{i}]"
    return names


def _load_lines(dae) -> dict[str, str]:
    """Local name -> the line loading it from its array, in array order."""
    return {f"{arr}_{i}": f"    {arr}_{i} = {arr}[{i}]"
            for attr, arr in _ARRAYS for i, _ in enumerate(getattr(dae, attr))}


def _program_exprs(prog: Program):
    return [e for _, e in prog.assignments] + list(prog.results)


def numba_helpers(exprs) -> dict[str, list[str]]:
    """Plain-Python helpers for the smooth functions ``exprs`` call, by name (the
    lowering inlines them; they are ``return expression`` of their arguments)."""
    printer = NumbaPrinter({_X: "x", _W: "w"})
    return {f"_{cls.__name__}": ["", "", f"def _{cls.__name__}(x, w):", f"    return {printer.doprint(cls.template)}"]
            for cls in smooth_helpers_used(exprs)}


def _docstring(dae, what: str) -> str:
    lines = [what, "", "State order (y, and y' for yp):"]
    lines += [f"    {i:3d} {s.name} [{s.unit}]{' (algebraic)' if s.algebraic else ''}"
              for i, s in enumerate(dae.states)]
    lines += ["", "Parameter order (p):"]
    lines += [f"    {i:3d} {info.name} [{info.unit}]" for i, info in enumerate(dae.parameter_infos)]
    lines += ["", "Input order (u):"]
    lines += [f"    {i:3d} {s.name} [{dae.input_docs[s.name][0]}]" for i, s in enumerate(dae.inputs)]
    return "\n".join("    " + line if line else "" for line in lines)


class _Body:
    """Statements of a function body, ordered depth first from its stores."""

    def __init__(self):
        self.index: dict[str, int] = {}
        self.targets: list[str | None] = []
        self.text: list[str] = []
        self.reads: list[list[str]] = []

    def assign(self, name: str, text: str) -> None:
        self.index[name] = len(self.text)
        self.targets.append(name)
        self.text.append(f"    {name} = {text}")
        self.reads.append(reads(text))

    def store(self, target: str, text: str) -> None:
        self.targets.append(None)
        self.text.append(f"    {target} = {text}")
        self.reads.append(reads(text))

    def ordered(self) -> list[int]:
        """Statement indices: each store in turn, right after what it needs."""
        deps = [[self.index[r] for r in reads if r in self.index] for reads in self.reads]
        return depth_first(deps, [i for i, t in enumerate(self.targets) if t is None])


def _function(name: str, params: str, doc: str, lines: list[str], loads: dict[str, str]) -> list[str]:
    """A plain-Python body: its array loads first (array order), then ``lines``."""
    used = set()
    for line in lines:
        used.update(reads(line))
    return (["", "", f"def {name}({params}):", f'    """{doc}"""']
            + [line for local, line in loads.items() if local in used] + lines)


def _program_function(dae, prog: PrintedProgram, name: str) -> list[str]:
    body = _Body()
    for s, text in prog.assignments:
        body.assign(s, text)
    for i, text in enumerate(prog.results):
        body.store(f"out[{i}]", text)
    lines = [body.text[i] for i in body.ordered()]
    return _function(f"_{name}", "t, y, yp, p, u, out", f"Body of ``{name}`` (plain Python).", lines,
                     _load_lines(dae))


def _jacobian_body(dae, jac: PrintedJacobian) -> tuple[_Body, list[int]]:
    n = len(dae.y)
    body = _Body()
    for name, text in jac.coefficients:
        body.assign(name, text)
    for name, text in jac.steps:
        body.assign(name, text)
    for i, j, text in jac.entries:
        body.store(f"out[{i * n + j}]", text)
    return body, body.ordered()


def _jacobian_functions(dae, body: _Body, order: list[int], first_size: int) -> tuple[list[str], int, int]:
    """The plain-Python parts of the iteration matrix; returns (lines, parts, slots).

    The depth-first statement list is cut after about ``first_size`` characters
    of source (no cut when that is all of it); values the second part reads from
    the first travel in the slot array ``s`` (stored right after they are computed)."""
    params = "t, y, yp, p, u, c, out, s"
    doc = ("Body of part {k} of ``iteration_matrix`` (plain Python): structurally non-zero entries of\n"
           "    the row-major (n, n) matrix ``out`` (flat); ``s`` passes values between the parts.")
    cut, size = 0, 0
    while cut < len(order) and size + len(body.text[order[cut]]) <= first_size:
        size += len(body.text[order[cut]])
        cut += 1
    if cut == len(order):
        lines = [body.text[i] for i in order]
        return _function("_iteration_matrix_1", params, doc.format(k=1), lines, _load_lines(dae)), 1, 0
    first, second = order[:cut], order[cut:]
    in_first = {body.targets[i] for i in first if body.targets[i]}
    needed = set()
    for i in second:
        needed.update(r for r in body.reads[i] if r in in_first)
    slot: dict[str, int] = {}
    lines1 = []
    for i in first:
        lines1.append(body.text[i])
        if body.targets[i] in needed:
            slot[body.targets[i]] = len(slot)
            lines1.append(f"    s[{slot[body.targets[i]]}] = {body.targets[i]}")
    lines2 = [f"    {v} = s[{k}]" for v, k in slot.items()] + [body.text[i] for i in second]
    out = _function("_iteration_matrix_1", params, doc.format(k=1), lines1, _load_lines(dae))
    out += _function("_iteration_matrix_2", params, doc.format(k=2), lines2, _load_lines(dae))
    return out, 2, len(slot)


def _jitted(name: str, params: str, doc: str, checks: list[str], body: list[str]) -> list[str]:
    """A jitted function of the module: size checks, then ``body``."""
    return ["", "",
            "@nb.njit(cache=True, error_model='numpy')",
            f"def {name}({params}):",
            doc,
            f"    if {' or '.join(checks)}:",
            f"        raise ValueError('{name}: array sizes differ from the orders in its docstring')",
            *body]


def _intrinsic(name: str, params: str) -> list[str]:
    return ["", "", "@_intrinsic", f"def _{name}_lowered(typingctx, {params}):",
            f"    return nb.void({params}), _lowered('_{name}')"]


_COMPILE = '''

def compile_functions(names=None):
    """Compile the jitted functions ``names`` (default: all) for their signatures in
    SIGNATURES, or load them from numba's cache; afterwards they take no other argument
    types (arrays of float64 only; read-only or writable).  The runtime calls this (see
    dualsteer.runtime.model), in two processes at once when numba's cache is empty."""
    for name in SIGNATURES if names is None else names:
        function = globals()[name]
        if not function.signatures:
            function.compile(SIGNATURES[name])
            function.disable_compile()
'''


@dataclass
class NumbaOutputs:
    """The outputs function of the numba module, printed (plain data: it can be made
    in another process while this one prints the residual and its Jacobian)."""
    lines: list[str]
    helpers: dict[str, list[str]]
    size: int                 # characters of its body


@dataclass
class NumbaResidual:
    """The residual and Jacobian parts of the numba module, printed."""
    residual_lines: list[str]
    jacobian: _Body
    order: list[int]
    helpers: dict[str, list[str]]


def numba_printer(dae) -> FastPrinter:
    """The printer of the numba module's statements (y, y', p, u as locals ``y_3`` ...)."""
    names = _names(dae, local=True)
    return FastPrinter(names, NumbaPrinter(names))


def _size_checks(dae) -> list[str]:
    return [f"y.shape[0] != {len(dae.y)}", f"yp.shape[0] != {len(dae.yp)}", f"p.shape[0] != {len(dae.p)}",
            f"u.shape[0] != {len(dae.inputs)}"]


def numba_outputs(dae, outputs: PrintedProgram, helpers: dict[str, list[str]]) -> NumbaOutputs:
    """The outputs function from its printed program (``helpers``: numba_helpers of its expressions)."""
    lines = _program_function(dae, outputs, "outputs")
    size = sum(len(line) for line in lines)
    params = "t, y, yp, p, u, out"
    lines += _intrinsic("outputs", params)
    lines += _jitted("outputs", params, '    """Named output channels (see OUTPUT_NAMES), written into '
                     '``out`` (orders as in ``residual``)."""',
                     _size_checks(dae) + [f"out.shape[0] != {len(dae.output_units)}"],
                     [f"    _outputs_lowered({params})"])
    return NumbaOutputs(lines, helpers, size)


def numba_residual(dae, residual: PrintedProgram, jacobian: PrintedJacobian,
                   helpers: dict[str, list[str]]) -> NumbaResidual:
    """The residual and Jacobian functions from their printed programs (``helpers``:
    numba_helpers of their expressions)."""
    body, order = _jacobian_body(dae, jacobian)
    return NumbaResidual(_program_function(dae, residual, "residual"), body, order, helpers)


def numba_source(dae, header: str, residual: Program, jacobian: SparseJacobian, outputs: Program) -> str:
    """The whole numba module from its programs (in one process)."""
    printer = numba_printer(dae)
    res = numba_residual(dae, print_program(printer, residual), print_jacobian(printer, jacobian),
                         numba_helpers(_program_exprs(residual) + jacobian_expressions(jacobian)))
    outs = numba_outputs(dae, print_program(printer, outputs), numba_helpers(_program_exprs(outputs)))
    return numba_module(dae, header, res, outs)


def numba_module(dae, header: str, res: NumbaResidual, outs: NumbaOutputs) -> str:
    n, n_out = len(dae.y), len(dae.output_units)
    sizes = _size_checks(dae)
    res_lines, body, order = res.residual_lines, res.jacobian, res.order
    jac_size = sum(len(body.text[i]) for i in order)
    res_size, out_size = sum(len(line) for line in res_lines), outs.size
    # two processes, residual + part 1 | outputs + part 2, with about equal source each
    first = (jac_size + out_size - res_size) // 2 if res_size + out_size + jac_size > SPLIT_ABOVE else jac_size
    jac_lines, parts, slots = _jacobian_functions(dae, body, order, first)

    out = [header,
           f'"""numba backend of model {dae.name!r} (generated).\n\n'
           "``residual``, ``iteration_matrix`` and ``outputs`` fill caller-provided arrays (orders in\n"
           "their docstrings; an output array must not overlap the inputs).  Each jitted function runs\n"
           "the plain-Python function of the same name with a leading underscore, lowered to LLVM by\n"
           "the straight-line lowering below.  Nothing is compiled at import: ``compile_functions()`` compiles\n"
           '(or loads from numba\'s cache) what ``SIGNATURES`` lists."""',
           "import math", "", "import numba as nb", "import numpy as np", "",
           LOWERING.rstrip("\n"), "",
           "_f = nb.float64",
           "_in = nb.types.Array(nb.float64, 1, 'C', readonly=True)",
           "_out = nb.types.Array(nb.float64, 1, 'C')",
           "_out2 = nb.types.Array(nb.float64, 2, 'C')",
           f"N_STATES = {n}", f"N_PARAMETERS = {len(dae.p)}", f"N_INPUTS = {len(dae.inputs)}",
           f"N_OUTPUTS = {n_out}"]
    helpers = {**res.helpers, **outs.helpers}
    for name in sorted(helpers):
        out += helpers[name]
    out += ["", "", "def _step(x):", "    return 1.0 if x > 0.0 else 0.0"]

    params = "t, y, yp, p, u, out"
    out += res_lines + _intrinsic("residual", params)
    out += _jitted("residual", params, '    """Residual F(t, y, yp, p, u) of the DAE F = 0, written into '
                   '``out``.\n\n' + _docstring(dae, "") + '\n    """',
                   sizes + [f"out.shape[0] != {n}"], [f"    _residual_lowered({params})"])

    out += outs.lines

    part_params = "t, y, yp, p, u, c, out, s"
    jac_checks = sizes + [f"out.shape[0] != {n}", f"out.shape[1] != {n}", f"s.shape[0] != {max(slots, 1)}"]
    out += jac_lines
    for k in range(1, parts + 1):
        out += _intrinsic(f"iteration_matrix_{k}", part_params)
        prologue = ["    flat = out.reshape(-1)"] + (["    flat[:] = 0.0"] if k == 1 else [])
        what = ("zero-fills ``out``, then writes its entries" if k == 1 else "writes its entries")
        out += _jitted(f"iteration_matrix_{k}", part_params,
                       f'    """Part {k} of ``iteration_matrix``: {what} (arguments as there;\n'
                       '    ``s``: scratch array of N_SLOTS values passed from part 1 to part 2)."""',
                       jac_checks, prologue + [f"    _iteration_matrix_{k}_lowered(t, y, yp, p, u, c, flat, s)"])
    calls = [f"    iteration_matrix_{k}(t, y, yp, p, u, c, out, s)" for k in range(1, parts + 1)]
    out += ["", "", f"N_SLOTS = {max(slots, 1)}", "", "",
            "def iteration_matrix(t, y, yp, p, u, c, out):",
            '    """Iteration matrix dF/dy + c dF/dyp (forward-mode derivative of ``residual``, exact,\n'
            '    accumulated only where it is structurally non-zero), written into the C-contiguous\n'
            '    (n, n) array ``out`` (orders as in ``residual``).  A Python function calling the jitted\n'
            f'    parts{"" if parts == 1 else " in turn"} (one jitted caller would make numba compile them twice)."""',
            "    s = np.empty(N_SLOTS)"] + calls
    signature = "nb.void(_f, _in, _in, _in, _in, _out)"
    part_signature = "nb.void(_f, _in, _in, _in, _in, _f, _out2, _out)"
    groups = ([("residual", "iteration_matrix_1"), ("outputs", "iteration_matrix_2")] if parts == 2
              else [("residual", "outputs", "iteration_matrix_1")])
    out += ["", "",
            "# jitted function -> its signature",
            "SIGNATURES = {",
            f"    'residual': {signature},",
            f"    'outputs': {signature},"]
    out += [f"    'iteration_matrix_{k}': {part_signature}," for k in range(1, parts + 1)]
    out += ["}",
            "# functions one process can compile while another compiles the next group",
            f"COMPILE_GROUPS = {tuple(groups)!r}"]
    out += _COMPILE.split("\n")
    out += ["", f"STATE_NAMES = {tuple(s.name for s in dae.states)!r}",
            f"PARAMETER_NAMES = {tuple(i.name for i in dae.parameter_infos)!r}",
            f"INPUT_NAMES = {tuple(s.name for s in dae.inputs)!r}",
            f"OUTPUT_NAMES = {tuple(dae.output_units)!r}", ""]
    return "\n".join(out)
