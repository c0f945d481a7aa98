"""The generated files of a model from its mechanics part and its circuit part.

Both parts are printed statements in the whole model's names (y, y', p, u
indices; the circuit's come after the mechanics'), so composing is text work:

- residual: the mechanics' rows, then the circuit's; the circuit's program assigns
  the cylinder forces ``F_<cylinder>`` that the mechanics' dynamic rows read;
- iteration matrix (chain rule through the forces): entry (i, j) of a mechanics
  row is its own entry plus, for each force F it depends on, ``dres_i__F * dF/dy_j``,
  where ``dres_i__F`` is the mechanics' virtual-column entry d row_i / d F and
  dF/dy_j the circuit's column value of the tangent of F;
- outputs: the mechanics', then the circuit's, then the energy
  ``E = E_mech + the circuit's stored energy``.

The numba emitter orders every function body depth first from its stores; for
CasADi, whose bodies are printed in order, the statements of both parts are
ordered so that every name is assigned before it is read.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm

from .circuit_part import CircuitPart
from .emit.casadi_module import casadi_text
from .emit.numba_module import numba_module, numba_outputs, numba_residual
from .emit.printed import PrintedJacobian, PrintedProgram, reads
from .emit.program import depth_first
from .mechanics_part import MechanicsPart


@dataclass
class Layout:
    """The whole model's names and orders (what the emitters and the manifest read;
    the same attributes as a formulation.DAE)."""

    name: str
    options: dict
    states: list
    row_kinds: list[str]
    t: sm.Symbol
    y: list[sm.Symbol]
    yp: list[sm.Symbol]
    p: list[sm.Symbol]
    inputs: list[sm.Symbol]
    output_units: dict
    parameter_infos: list
    input_docs: dict
    checks: list
    cylinder_pins: dict
    settle: dict
    speed_order: list[str]
    plots: dict
    vehicle: dict


def layout(mech: MechanicsPart, circuit: CircuitPart) -> Layout:
    shell = circuit.shell
    return Layout(
        name=mech.name, options=dict(shell.options), states=mech.states + circuit.states,
        row_kinds=mech.row_kinds + circuit.row_kinds, t=sm.Symbol("t", real=True), y=circuit.y, yp=circuit.yp,
        p=shell.params.symbols, inputs=list(shell.inputs.values()),
        output_units={**mech.output_units, **circuit.output_units, "E": "J"},
        parameter_infos=shell.params.infos(), input_docs=dict(shell.input_docs),
        checks=mech.checks + list(shell.checks), cylinder_pins=dict(mech.cylinder_pins),
        settle=dict(shell.settle), speed_order=list(mech.speed_order), plots=dict(shell.plots),
        vehicle=mech.vehicle)


def in_order(assignments: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """The statements of both parts, each after the statements it reads (stable:
    already ordered statements keep their order)."""
    index = {name: i for i, (name, _) in enumerate(assignments)}
    deps = [[index[r] for r in reads(text) if r in index] for _, text in assignments]
    return [assignments[i] for i in depth_first(deps, range(len(assignments)))]


def _program(a: PrintedProgram, b: PrintedProgram, ordered: bool) -> PrintedProgram:
    assignments = a.assignments + b.assignments
    return PrintedProgram(in_order(assignments) if ordered else assignments, a.results + b.results)


def _jacobian(mech: MechanicsPart, circuit: CircuitPart) -> PrintedJacobian:
    direct: dict[int, dict[int, str]] = {}
    through: dict[int, list[tuple[str, str]]] = {}      # row -> [(force, name of d row / d force)]
    chain_steps = []
    for i, j, text in mech.jacobian.entries:
        if isinstance(j, str):
            name = f"dres_{i}__{j}"
            chain_steps.append((name, text))
            through.setdefault(i, []).append((j, name))
        else:
            direct.setdefault(i, {})[j] = text
    entries, terms = [], mech.jacobian.terms + circuit.jacobian.terms
    n_rows = len(mech.row_kinds)
    for i in range(n_rows):
        own = direct.get(i, {})
        chained = through.get(i, [])
        columns = set(own)
        for force, _ in chained:
            columns |= set(circuit.force_columns[force])
        for j in sorted(columns):
            text = own.get(j, "")
            for force, name in chained:
                if j not in circuit.force_columns[force]:
                    continue
                value = circuit.force_columns[force][j]
                term = name if value is None else f"{name}*{value}"
                text = f"{text} + {term}" if text else term
                terms += 1
            entries.append((i, j, text))
    entries += [(n_rows + i, j, text) for i, j, text in circuit.jacobian.entries]
    return PrintedJacobian(mech.jacobian.coefficients + circuit.jacobian.coefficients,
                           mech.jacobian.steps + chain_steps + circuit.jacobian.steps, entries, terms)


def pattern(mech: MechanicsPart, circuit: CircuitPart) -> list[list[int]]:
    """Structural Jacobian pattern: the states each residual row depends on."""
    rows = []
    for states, forces in mech.row_dependencies:
        d = set(states)
        for f in forces:
            d |= set(circuit.force_dependencies[f])
        rows.append(sorted(d))
    return rows + [list(d) for d in circuit.row_dependencies]


@dataclass
class Composed:
    layout: Layout
    numba: str
    casadi: str
    pattern: list[list[int]]
    counts: dict


def compose(mech: MechanicsPart, circuit: CircuitPart, head: str) -> Composed:
    lay = layout(mech, circuit)
    residual = _program(mech.residual_numba, circuit.residual_numba, ordered=False)
    outputs = _program(mech.outputs_numba, circuit.outputs_numba, ordered=False)
    jacobian = _jacobian(mech, circuit)
    numba = numba_module(lay, head,
                         numba_residual(lay, residual, jacobian,
                                        {**mech.numba_residual_helpers, **circuit.numba_residual_helpers}),
                         numba_outputs(lay, outputs, {**mech.numba_output_helpers, **circuit.numba_output_helpers}))
    casadi = casadi_text(lay, head, _program(mech.residual_casadi, circuit.residual_casadi, ordered=True),
                         _program(mech.outputs_casadi, circuit.outputs_casadi, ordered=True),
                         {**mech.casadi_helpers, **circuit.casadi_helpers})
    rows = pattern(mech, circuit)
    columns = sorted({j for r in rows for j in r})
    counts = {
        "states": len(lay.y), "parameters": len(lay.p), "inputs": len(lay.inputs), "outputs": len(lay.output_units),
        "residual_operations": mech.residual_operations + circuit.residual_operations,
        "residual_assignments": len(residual.assignments),
        "jacobian_columns": len(columns),
        "jacobian_nonzeros": sum(len(r) for r in rows),
        "tangent_terms": mech.tangent_terms + circuit.tangent_terms,
        "jacobian_terms": jacobian.terms,
        "output_operations": mech.output_operations + circuit.output_operations,
    }
    return Composed(lay, numba, casadi, rows, counts)
