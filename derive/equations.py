"""The model's equations as plain data for users: generated/<model>/equations.json.

derive records each force element's law as it builds it (``Assembly.law``: the
very expression the model uses) and this module renders it: LaTeX by
``sympy.latex`` with fixed settings, the expression once more as text in safe
symbol names (``expression``: SymPy's ``str``, which ``sympy.sympify`` reads back
with the smooth functions of derive/smooth.py), and a table of what each symbol
is (a parameter with its key and unit, a state, a state's rate, an input, a
definition of the model, the output that equals it where there is one).  The
bodies, joints and loops come from the assembly, the states, the iteration
matrix's sparsity and the operation counts from the derivation.  The runtime
reads the file (``Model.describe()``, ``dualsteer describe``) and never SymPy.

The mechanics' part of the description is made with the mechanics (and kept in
the mechanics cache with them); the circuit's with the circuit.
"""
from __future__ import annotations

import re

import sympy as sm

from . import smooth
from .substitution import Substitution

FORMAT = 1
LATEX_SETTINGS = {"mul_symbol": None, "inv_trig_style": "abbreviated", "ln_notation": False,
                  "fold_short_frac": False, "long_frac_ratio": None}


def latex(expr, names: dict) -> str:
    """``expr`` as LaTeX with ``names`` (symbol -> LaTeX) and the fixed settings."""
    return sm.latex(expr, symbol_names=names, **LATEX_SETTINGS)


def _escape(name: str) -> str:
    return re.sub(r"([_#%&$])", r"\\\1", name)


def operation_count(exprs) -> int:
    """Operations of ``exprs`` as trees (each use of a shared subexpression counted
    again: what CSE starts from): n - 1 for a sum or product of n terms, 1 for a
    power or function call, counted once per distinct node and then summed up the
    tree, so that it takes time in the number of distinct nodes (sympy.count_ops
    walks the whole tree: 15 s on the tractor's residual).  The same count of a CSE'd
    program is the operations it evaluates."""
    memo: dict = {}
    total = 0
    for root in exprs:
        stack = [(sm.sympify(root), False)]
        while stack:
            node, done = stack.pop()
            if node in memo:
                continue
            args = node.args
            if not done:
                stack.append((node, True))
                stack.extend((a, False) for a in args if a not in memo)
                continue
            own = 0
            if args:
                own = len(args) - 1 if (node.is_Add or node.is_Mul) else 1
            memo[node] = own + sum(memo[a] for a in args)
        total += memo[sm.sympify(root)]
    return total


def program_operations(program) -> int:
    """:func:`operation_count` of a CSE'd program (derive/emit/program.py)."""
    return operation_count([e for _, e in program.assignments] + list(program.results))


class Symbols:
    """What the symbols of a model's laws are: its parameters (infos), states and
    their rates (plain symbols ``y``, ``y'``), inputs and definitions (names), and
    the outputs that are exactly a definition (``outputs``: definition -> (output, unit))."""

    def __init__(self, parameter_infos, states, inputs, definitions, outputs: dict):
        self.parameters = {i.name: i for i in parameter_infos}
        self.parameter_index = {i.name: k for k, i in enumerate(parameter_infos)}
        self.states = {s.name: s for s in states}
        self.state_index = {s.name: k for k, s in enumerate(states)}
        self.inputs = set(inputs)
        self.definitions = set(definitions)
        self.outputs = dict(outputs)

    def describe(self, symbol: sm.Symbol) -> dict:
        """A symbol's entry: kind, the model's name for it, its LaTeX, unit and doc."""
        name = symbol.name
        if name in self.parameters:
            info = self.parameters[name]
            return {"kind": "parameter", "name": name, "key": info.key, "index": info.index,
                    "position": self.parameter_index[name], "unit": info.unit, "doc": info.doc}
        if name in self.states:
            s = self.states[name]
            return {"kind": "state", "name": name, "position": self.state_index[name], "unit": s.unit,
                    "doc": s.doc}
        if name.endswith("__dot") and name[:-5] in self.states:
            s = self.states[name[:-5]]
            return {"kind": "rate", "name": name[:-5], "position": self.state_index[name[:-5]],
                    "unit": f"{s.unit}/s", "doc": f"rate of {s.doc}"}
        if name in self.inputs:
            return {"kind": "input", "name": name}
        if name in self.definitions:
            output, unit = self.outputs.get(name, (None, None))
            return {"kind": "definition", "name": name, "output": output,
                    "doc": f"an intermediate quantity of the model{f', output {output}' if output else ''}",
                    **({"unit": unit} if unit else {})}
        if name == "t":
            return {"kind": "time", "name": "t", "unit": "s"}
        raise ValueError(f"a law reads {name!r}, which is no parameter, state, input or definition")


def _short_names(entries: dict[sm.Symbol, dict]) -> dict[sm.Symbol, str]:
    """LaTeX names: a parameter by the last part of its key (its component too), longer
    where two of one law would be the same; a state by its name, its rate dotted; a
    definition by its name without ``def_``."""
    names = {}
    params = {s: e for s, e in entries.items() if e["kind"] == "parameter"}
    depth = {s: 1 for s in params}

    def short(s):
        parts = params[s]["name"].split(".")
        keep = depth[s] + (1 if params[s]["index"] is not None else 0)
        return ".".join(parts[-keep:])

    while True:
        taken: dict[str, list] = {}
        for s in params:
            taken.setdefault(short(s), []).append(s)
        clashes = [s for group in taken.values() if len(group) > 1 for s in group]
        if not clashes:
            break
        for s in clashes:
            depth[s] += 1
    for s, e in entries.items():
        if e["kind"] == "parameter":
            names[s] = rf"\mathtt{{{_escape(short(s))}}}"
        elif e["kind"] == "rate":
            names[s] = rf"\dot{{\mathrm{{{_escape(e['name'])}}}}}"
        elif e["kind"] == "definition":
            names[s] = rf"\mathrm{{{_escape(e['name'].removeprefix('def_'))}}}"
        elif e["kind"] == "time":
            names[s] = "t"
        else:
            names[s] = rf"\mathrm{{{_escape(e['name'])}}}"
    return names


def _safe(symbol: sm.Symbol, entry: dict) -> str:
    """A Python identifier for ``symbol`` in ``expression`` (one per model-wide name)."""
    kind = entry["kind"]
    if kind == "parameter":
        return f"p_{entry['position']}"
    if kind == "state":
        return f"y_{entry['position']}"
    if kind == "rate":
        return f"yp_{entry['position']}"
    return symbol.name


def functions_of(expr) -> set[str]:
    """The smooth functions (derive/smooth.py) ``expr`` calls, by name."""
    return {type(f).__name__ for f in expr.atoms(sm.Function)
            if isinstance(f, (smooth.SmoothFunction, smooth.Step, smooth.FloorMax))}


def render_law(law, plain, symbols: Symbols) -> dict:
    """One law (an ``assembly.Law``) as plain data; ``plain``: its expression -> plain symbols."""
    expr = plain(law.expr)
    free = sorted(expr.free_symbols, key=lambda s: s.name)
    entries = {s: symbols.describe(s) for s in free}
    names = _short_names(entries)
    safe = {s: sm.Symbol(_safe(s, entries[s]), real=True) for s in free}
    table = []
    for s in free:
        entry = {**entries[s], "latex": names[s], "symbol": safe[s].name}
        table.append(entry)
    lhs = rf"\mathrm{{{_escape(law.quantity)}}}"
    return {"element": law.element, "kind": law.kind, "quantity": law.quantity, "unit": law.unit,
            "doc": law.doc, "latex": f"{lhs} = {latex(expr, names)}",
            "expression": str(Substitution(safe)(expr)), "symbols": table,
            "functions": sorted(functions_of(expr))}


def smooth_function_table(names) -> list[dict]:
    """The definitions of the smooth functions ``names`` (their Piecewise templates) in LaTeX."""
    x, w = sm.symbols("x w", real=True)
    out = []
    for name in sorted(names):
        cls = smooth.registered_functions().get(name)
        if cls is not None:
            template = latex(cls(x, w).as_piecewise(), {})
            out.append({"name": name, "latex": rf"\operatorname{{{name}}}(x, w) = {template}",
                        "doc": "smooth (C2) switch of derive/smooth.py"})
        elif name == "Step":
            out.append({"name": name, "latex": r"\operatorname{Step}(x) = \begin{cases} 1 & x > 0 \\ 0 & "
                                               r"\text{otherwise} \end{cases}", "doc": "unit step"})
        elif name == "FloorMax":
            out.append({"name": name, "latex": r"\operatorname{FloorMax}(x, a) = \max(x, a)",
                        "doc": "a lower bound without a branch"})
    return out


def mechanics_tables(asm) -> dict:
    """Bodies, joints and loops of an assembly as tables (plain data)."""
    params = asm.params
    child_of = {}
    joints = []
    for fj in asm.free_bodies:
        child_of[fj.name] = f"{fj.name}_free"
        joints.append({"name": f"{fj.name}_free", "type": "free (6 coordinates)", "parent": "ground",
                       "child": fj.name, "coordinates": [q.func.__name__ for q in fj.coordinates],
                       "dependent": False})
    dependent = {q.func.__name__ for q in asm.dependent}
    for j in asm.system.joints:
        coordinates = [q.func.__name__ for q in j.coordinates]
        child_of[j.child.name] = j.name
        joints.append({"name": j.name, "type": type(j).__name__.removesuffix("Joint").lower(),
                       "parent": j.parent.name, "child": j.child.name, "coordinates": coordinates,
                       "dependent": bool(coordinates) and all(c in dependent for c in coordinates)})
    bodies = []
    for name, body in asm.bodies.items():
        if body is asm.ground:
            continue
        key = f"bodies.{name}.mass"
        doc = params.info(key).doc.removeprefix("mass of ") if key in params else "massless link"
        bodies.append({"name": name, "doc": doc, "mass": key if key in params else None,
                       "massless": bool(body.massless), "joint": child_of.get(name)})
    loops: dict[str, list[str]] = {}
    for c in asm.constraints:
        loops.setdefault(c.loop, []).append(c.name)
    return {"bodies": bodies, "joints": joints,
            "loops": [{"name": k, "constraints": v, "equations": len(v)} for k, v in loops.items()]}


def equations(model: str, layout, digest: str, mech, circuit, pattern: list[list[int]], counts: dict) -> dict:
    """The whole file of ``model`` (``layout``: the composed model, derive/compose.py)."""
    laws = mech.description["laws"] + circuit.description["laws"]
    functions = sorted({f for law in laws for f in law["functions"]})
    n = len(layout.y)
    return {
        "format": FORMAT,
        "model": model,
        "source_hash": digest,
        "sympy": sm.__version__,
        **{k: mech.description[k] for k in ("bodies", "joints", "loops")},
        "laws": laws,
        "functions": smooth_function_table(functions),
        "states": [{"name": s.name, "block": s.block, "unit": s.unit, "doc": s.doc, "algebraic": s.algebraic,
                    "atol": s.atol} for s in layout.states],
        "rows": list(layout.row_kinds),
        "sparsity": {"matrix": "dF/dy + c dF/dy'", "rows": n, "columns": n, "pattern": pattern,
                     "nonzeros": sum(len(r) for r in pattern)},
        "operations": {
            "residual": {"before_cse": mech.description["residual_before_cse"]
                         + circuit.description["residual_before_cse"],
                         "after_cse": mech.description["residual_after_cse"]
                         + circuit.description["residual_after_cse"],
                         "assignments": counts["residual_assignments"]},
            "jacobian_terms": counts["jacobian_terms"],
            "outputs_after_cse": counts["output_operations"],
        },
    }
