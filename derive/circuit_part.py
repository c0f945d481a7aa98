"""The circuit part of a model: its hydraulic circuit connected to the cylinders
of its (cached) mechanics part, derived and printed.

The circuit stage of the builder (derive/builder.py) runs on a
:class:`CircuitShell`: an Assembly holding what the mechanics part kept of the
mechanics (parameters, inputs, cylinders, options), on which ``Circuit.connect``
adds parameters, inputs, states, outputs, definitions and stored energy as it
would on the whole assembly.  Its equations are formed in plain symbols like
the mechanics' (formulation.py), then CSE'd, differentiated (forward mode, with
respect to every state, through the definitions of the mechanics where a circuit
reads one) and printed.  The circuit's program assigns the cylinder forces
``F_<cylinder>`` that the mechanics' statements read.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me
from sympy.core.function import AppliedUndef

from .assembly import Assembly
from .builder import StagedBuilder
from .emit.casadi_module import casadi_helpers, casadi_printer
from .emit.numba_module import _program_exprs, numba_helpers, numba_printer
from .emit.printed import PrintedJacobian, PrintedProgram, jacobian_expressions, print_jacobian, print_program
from .emit.program import Program, cse_program, dependencies, sparse_jacobian, tangent_program
from .equations import Symbols, operation_count, program_operations, render_law
from .formulation import State
from .mechanics_part import ENERGY, MechanicsPart
from .parameters import Parameters
from .substitution import Substitution


class CircuitShell(Assembly):
    """What a circuit connects to: the mechanics' parameters (their order kept;
    new ones come after), inputs, cylinders and options, and empty lists for what
    the circuit adds (``states``, ``outputs``, ``definitions``, ``potential_energy``).
    Adding bodies, joints, loads or constraints is refused (:meth:`check`)."""

    def __init__(self, part: MechanicsPart, options: dict):
        super().__init__(part.name, Parameters.from_infos(part.parameter_infos))
        self.options = options
        self.cylinders = dict(part.cylinders)
        for name in part.inputs:
            self.inputs[name] = sm.Symbol(name, real=True)
        self.input_docs = dict(part.input_docs)
        self.cylinder_pins = dict(part.cylinder_pins)
        self.settle = dict(part.settle)
        self._taken_outputs = set(part.output_units) | {"E"}
        self._taken_definitions = {sm.Symbol(n, real=True) for n in part.definitions}
        self._mechanics = self._mechanics_sizes()

    def _mechanics_sizes(self) -> tuple:
        s = self.system
        return (len(s.bodies), len(s.joints), len(s.loads), len(s.actuators), len(self.bodies),
                len(self.dependent), len(self.constraints), len(self.wheels), self.terrain is None)

    def add_output(self, name: str, expr, unit: str) -> None:
        if name in self._taken_outputs:
            raise ValueError(f"output {name} defined twice (the mechanics define it)")
        super().add_output(name, expr, unit)

    def define(self, name: str, expr) -> sm.Symbol:
        if sm.Symbol(f"def_{name}", real=True) in self._taken_definitions:
            raise ValueError(f"definition {name} given twice (the mechanics define it)")
        return super().define(name, expr)

    def check(self, circuit_name: str) -> None:
        if self._mechanics_sizes() != self._mechanics:
            raise ValueError(f"{self.name}: circuit {circuit_name!r} changed the mechanics (bodies, joints, "
                             "loads or constraints); a circuit may only add parameters, inputs, states, "
                             "outputs, definitions and stored energy")
        forces = getattr(self, "cylinder_forces", None)
        if forces is None or set(forces) != set(self.cylinders):
            raise ValueError(f"{self.name}: circuit {circuit_name!r} must return the force of each cylinder "
                             f"{sorted(self.cylinders)}, got {sorted(forces or {})}")


@dataclass
class CircuitPart:
    """The circuit, derived and printed, in the whole model's layout."""

    states: list[State]
    row_kinds: list[str]
    shell: CircuitShell
    y: list[sm.Symbol]                          # the whole model's states (mechanics first)
    yp: list[sm.Symbol]
    residual_numba: PrintedProgram              # assigns the forces F_<cylinder>
    residual_casadi: PrintedProgram
    residual_operations: int
    row_dependencies: list[tuple[int, ...]]     # state indices per circuit row
    force_dependencies: dict[str, tuple[int, ...]]
    jacobian: PrintedJacobian
    force_columns: dict[str, dict]              # force name -> {column: value} of its tangent
    tangent_terms: int
    outputs_numba: PrintedProgram               # the circuit's outputs, then the energy E
    outputs_casadi: PrintedProgram
    output_operations: int
    numba_residual_helpers: dict[str, list[str]]
    numba_output_helpers: dict[str, list[str]]
    casadi_helpers: dict[str, list[str]]
    output_units: dict
    description: dict                           # the circuit's laws (derive/equations.py)


def circuit_options(part: MechanicsPart, options: dict) -> dict:
    """The model's options: the mechanics' (defaults filled in), its own circuit."""
    return {**part.options, **({"circuit": options["circuit"]} if "circuit" in options else {})}


def derive_circuit(part: MechanicsPart, builder: StagedBuilder, options: dict, timed) -> CircuitPart:
    shell = CircuitShell(part, circuit_options(part, options))
    timed("connect circuit", builder.circuit, shell)
    shell.check(shell.options.get("circuit", "?"))
    return timed("circuit equations", _circuit_part, part, shell)


class _Layout:
    """Names and orders for the printers (the whole model's)."""

    def __init__(self, t, y, yp, p, inputs):
        self.t, self.y, self.yp, self.p, self.inputs = t, y, yp, p, inputs


def _circuit_part(part: MechanicsPart, shell: CircuitShell) -> CircuitPart:
    t = me.dynamicsymbols._t
    plain_t = sm.Symbol("t", real=True)
    taken = {s.name for s in part.states}
    for s in shell.states:
        if s.state.name in taken:
            raise ValueError(f"{shell.name}: circuit state {s.state.name} is already a state of the mechanics")
        taken.add(s.state.name)
    x = [s.state for s in shell.states]
    y_x = [sm.Symbol(s.name, real=True) for s in x]
    yp_x = [sm.Symbol(f"{s.name}__dot", real=True) for s in x]
    mapping = dict(part.plain_map)
    mapping.update(zip(x, y_x))
    mapping.update({s.diff(t): d for s, d in zip(x, yp_x)})
    substitution = Substitution(mapping)

    def to_plain(expr):
        expr = substitution(expr)
        left = list(expr.atoms(sm.Derivative, AppliedUndef))
        if left:
            raise ValueError(f"{shell.name}: unreplaced time functions in the circuit {left[:4]}")
        return expr

    with_rates = Substitution(part.speed_rates)
    definitions = [(s, to_plain(e)) for s, e in shell.definitions]
    forces = [(c.force, to_plain(shell.cylinder_forces[name])) for name, c in part.cylinders.items()]
    rows = [to_plain(s.residual) for s in shell.states]
    outputs = [to_plain(with_rates(v)) for v in shell.outputs.values()]
    energy = to_plain(with_rates(sum(shell.potential_energy, sm.S.Zero)))

    y = [sm.Symbol(s.name, real=True) for s in part.states] + y_x
    yp = [sm.Symbol(f"{s.name}__dot", real=True) for s in part.states] + yp_x
    layout = _Layout(plain_t, y, yp, shell.params.symbols, list(shell.inputs.values()))
    states = [State(s.state.name, "x", s.unit, s.doc, False, s.scale, s.atol) for s in shell.states]
    definition_names = list(part.definitions) + [s.name for s, _ in shell.definitions]
    symbols = Symbols(shell.params.infos(), part.states + states, list(shell.inputs), definition_names,
                      {e.name: (k, shell.output_units[k]) for k, e in shell.outputs.items()
                       if isinstance(e, sm.Symbol) and e.name in definition_names})
    description = {"laws": [render_law(law, to_plain, symbols) for law in shell.laws],
                   "residual_before_cse": operation_count(rows + [e for _, e in definitions + forces])}
    residual = cse_program(rows, definitions + forces, prefix="h")
    description["residual_after_cse"] = program_operations(residual)
    read = _free_symbols(residual) & {sm.Symbol(n, real=True) for n in part.definitions}
    mechanics_definitions = sorted(read, key=lambda s: s.name)
    active = y + yp + mechanics_definitions
    seeds = {s: f"hseed_{i}" for i, s in enumerate(y + yp)}
    seeds.update({s: f"d_{s.name}" for s in mechanics_definitions})
    tangent = tangent_program(residual, active, seeds, prefix="hc")
    known = {tangent.seeds[s]: part.definition_derivatives[s.name] for s in mechanics_definitions}
    jacobian = sparse_jacobian(tangent, y, yp, known=known, prefix="hk")
    force_columns = {f.name: dict(jacobian.derivatives.get(sm.Symbol(f"d_{f.name}", real=True), {}))
                     for f, _ in forces}
    n = len(y)
    deps, row_deps = dependencies(residual, y + yp,
                                  {s: set(part.definition_dependencies[s.name]) for s in mechanics_definitions})
    output_program = cse_program(outputs + [ENERGY + energy], definitions + forces, prefix="h")

    printer, casadi = numba_printer(layout), casadi_printer(layout)
    units = {**shell.output_units}
    return CircuitPart(
        states=states, row_kinds=["state"] * len(rows), shell=shell, y=y, yp=yp,
        residual_numba=print_program(printer, residual), residual_casadi=print_program(casadi, residual),
        residual_operations=residual.operation_count,
        row_dependencies=[tuple(sorted({j % n for j in d})) for d in row_deps],
        force_dependencies={f.name: tuple(sorted({j % n for j in deps[f]})) for f, _ in forces},
        jacobian=print_jacobian(printer, jacobian), force_columns=force_columns,
        tangent_terms=sum(len(t) for _, t in tangent.steps) + sum(len(r) for r in tangent.results),
        outputs_numba=print_program(printer, output_program), outputs_casadi=print_program(casadi, output_program),
        output_operations=output_program.operation_count,
        numba_residual_helpers=numba_helpers(_program_exprs(residual) + jacobian_expressions(jacobian)),
        numba_output_helpers=numba_helpers(_program_exprs(output_program)),
        casadi_helpers=casadi_helpers(_program_exprs(residual) + _program_exprs(output_program)),
        output_units=units, description=description)


def _free_symbols(program: Program) -> set:
    out = set()
    for e in _program_exprs(program):
        out |= e.free_symbols
    return out
