"""The mechanics part of a model, derived once per mechanics source hash.

Everything of a model but its hydraulic circuit (bodies, joints, loops,
cylinders, tyres, terrain; the first stage of its builder, derive/builder.py)
taken through the whole derivation: Kane's equations and the constraint rows,
the residual's CSE, its forward-mode tangent and sparse Jacobian, the outputs,
all printed for both backends.  The cylinder forces stay the symbols
``F_<cylinder>``: the residual reads them by name, the Jacobian has one virtual
column per force (d row / d F, chained later with d F / d state), and the
circuit part (derive/circuit_part.py) assigns them.  derive/compose.py puts the
two parts together.

A :class:`MechanicsPart` is plain data (printed statements, index lists) plus the
few small sympy objects a circuit needs (parameter registry, cylinder
kinematics, the map to plain symbols), so that it pickles quickly and safely
(derive/mechanics_cache.py).  Its statements use the indices of y, y', p and u
that the whole model has: a circuit only appends states, parameters and inputs.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import sympy as sm

from .assembly import Cylinder
from .builder import StagedBuilder
from .emit.casadi_module import casadi_helpers, casadi_printer
from .emit.numba_module import _program_exprs, numba_helpers, numba_printer
from .emit.printed import PrintedJacobian, PrintedProgram, jacobian_expressions, print_jacobian, print_program
from .emit.program import cse_program, dependencies, sparse_jacobian, tangent_program
from .equations import Symbols, mechanics_tables, operation_count, program_operations, render_law
from .formulation import DAE, State, formulate
from .parameters import ParameterInfo
from .side_job import SideJob
from .substitution import Substitution
from .vehicle import record

ENERGY = sm.Symbol("E_mech", real=True)    # kinetic + gravity + mechanical stored energy [J]


@dataclass
class MechanicsPart:
    """The mechanics of a model, derived and printed (see the module docstring)."""

    key: str                                   # mechanics source hash (derive/mechanics_cache.py)
    name: str
    options: dict
    states: list[State]
    row_kinds: list[str]
    parameter_infos: list[ParameterInfo]
    inputs: list[str]
    input_docs: dict
    output_units: dict                         # the mechanics' outputs (the energy "E" comes last, composed)
    checks: list
    cylinder_pins: dict
    settle: dict
    vehicle: dict                              # the vehicle's record (derive/vehicle.py), plain data
    speed_order: list[str]
    definitions: list[str]                     # names of the definitions
    cylinders: dict[str, Cylinder]             # kinematics handed to the circuit
    plain_map: dict                            # dynamicsymbols, q', x' -> plain symbols (formulation)
    speed_rates: dict                          # u' -> y' or acceleration state (outputs)
    # the residual, printed; dependencies per row: (state indices, force names)
    residual_numba: PrintedProgram
    residual_casadi: PrintedProgram
    residual_operations: int
    row_dependencies: list[tuple[tuple[int, ...], tuple[str, ...]]]
    definition_dependencies: dict[str, tuple[int, ...]]
    # the sparse Jacobian (virtual columns: force names); column values of the tangent
    # of each definition (a circuit may read a definition)
    jacobian: PrintedJacobian
    definition_derivatives: dict[str, dict]
    tangent_terms: int
    # the outputs, printed (definitions and ENERGY among the assignments)
    outputs_numba: PrintedProgram
    outputs_casadi: PrintedProgram
    output_operations: int
    numba_residual_helpers: dict[str, list[str]]
    numba_output_helpers: dict[str, list[str]]
    casadi_helpers: dict[str, list[str]]
    # the mechanics' part of generated/<model>/equations.json (derive/equations.py)
    description: dict

    @property
    def forces(self) -> list[sm.Symbol]:
        return [c.force for c in self.cylinders.values()]


def _outputs_and_casadi(dae: DAE, residual) -> dict:
    """The outputs in symbols, their CSE, both printings, and the residual printed for
    CasADi (plain data: runs in a child process, see derive.side_job)."""
    timings = {}
    tic = time.perf_counter()
    outputs = dict(dae.outputs)
    energy = outputs.pop("E")
    timings["  outputs in symbols"] = time.perf_counter() - tic
    tic = time.perf_counter()
    program = cse_program(list(outputs.values()), list(dae.definitions) + [(ENERGY, energy)])
    timings["  CSE outputs"] = time.perf_counter() - tic
    tic = time.perf_counter()
    casadi = casadi_printer(dae)
    result = {
        "outputs_numba": print_program(numba_printer(dae), program),
        "outputs_casadi": print_program(casadi, program),
        "residual_casadi": print_program(casadi, residual),
        "output_operations": program.operation_count,
        "numba_output_helpers": numba_helpers(_program_exprs(program)),
        "casadi_helpers": casadi_helpers(_program_exprs(residual) + _program_exprs(program)),
    }
    timings["  print outputs, CasADi residual"] = time.perf_counter() - tic
    result["timings"] = timings
    return result


def derive_mechanics(builder: StagedBuilder, options: dict, key: str, timed, parallel: bool = True) -> MechanicsPart:
    """Derive the mechanics stage of ``builder``; ``timed(name, fn, *args)`` runs and
    times a stage, ``timed.note(name, seconds)`` records a time (generate.Stages).  After
    the residual's CSE the outputs and the CasADi printing run in a forked child
    (``parallel``) while this process forms the Jacobian."""
    asm = timed("build mechanics", builder.mechanics, options)
    if getattr(asm, "cylinder_forces", None):
        raise ValueError(f"{asm.name}: the mechanics stage set cylinder forces (that is the circuit's job)")
    dae = timed("Kane's equations", formulate, asm)
    for k, v in dae.timings.items():
        if k != "formulate":
            timed.note(f"  {k}", v)
    description = timed("describe mechanics", describe_mechanics, asm, dae)
    residual = timed("CSE residual", cse_program, dae.residual, dae.definitions)
    description["residual_after_cse"] = program_operations(residual)
    side = SideJob(_outputs_and_casadi, dae, residual, parallel=parallel)
    forces = [c.force for c in asm.cylinders.values()]
    active = dae.y + dae.yp + forces
    seeds = {s: f"seed_{i}" for i, s in enumerate(dae.y + dae.yp)}
    seeds.update({f: f"seed_{f.name}" for f in forces})
    tangent = timed("Jacobian (forward mode)", tangent_program, residual, active, seeds)
    jacobian = timed("sparse Jacobian", sparse_jacobian, tangent, dae.y, dae.yp, "c",
                     {tangent.seeds[f]: f.name for f in forces})

    def printed():
        printer = numba_printer(dae)
        return (print_program(printer, residual), print_jacobian(printer, jacobian),
                numba_helpers(_program_exprs(residual) + jacobian_expressions(jacobian)))

    residual_numba, jacobian_numba, residual_helpers = timed("print residual and Jacobian", printed)
    n = len(dae.y)
    definition_deps, row_deps = dependencies(residual, active)
    names = [f.name for f in forces]

    def split(d) -> tuple[tuple[int, ...], tuple[str, ...]]:
        return (tuple(sorted({j % n for j in d if j < 2 * n})),
                tuple(sorted(names[j - 2 * n] for j in d if j >= 2 * n)))

    definition_dependencies = {}
    for s, _ in dae.definitions:
        states, through = split(definition_deps[s])
        if through:
            raise ValueError(f"{asm.name}: definition {s.name} depends on cylinder forces {through}")
        definition_dependencies[s.name] = states
    step_of = {s: sm.Symbol(f"d_{s.name}", real=True) for s, _ in dae.definitions}
    definition_derivatives = {s.name: dict(jacobian.derivatives.get(step_of[s], {})) for s, _ in dae.definitions}
    second = timed("outputs and CasADi printing (waited for)", side.result)
    for k, v in second.pop("timings").items():
        timed.note(k, v)
    return MechanicsPart(
        key=key, name=dae.name, options=dict(dae.options), states=list(dae.states), row_kinds=list(dae.row_kinds),
        parameter_infos=list(dae.parameter_infos), inputs=[s.name for s in dae.inputs],
        input_docs=dict(dae.input_docs), output_units={k: u for k, u in dae.output_units.items() if k != "E"},
        checks=list(dae.checks), cylinder_pins=dict(dae.cylinder_pins), settle=dict(dae.settle),
        vehicle=record(asm), speed_order=list(dae.speed_order), definitions=[s.name for s, _ in dae.definitions],
        cylinders=dict(asm.cylinders), plain_map=dict(dae.plain_map), speed_rates=dict(dae.speed_rates),
        residual_numba=residual_numba, residual_operations=residual.operation_count,
        row_dependencies=[split(d) for d in row_deps], definition_dependencies=definition_dependencies,
        jacobian=jacobian_numba, definition_derivatives=definition_derivatives,
        tangent_terms=sum(len(t) for _, t in tangent.steps) + sum(len(r) for r in tangent.results),
        numba_residual_helpers=residual_helpers, description=description, **second)


def describe_mechanics(asm, dae: DAE) -> dict:
    """The mechanics' part of the description: bodies, joints, loops, the laws of the
    end stops and tyres, the residual's size before CSE (derive/equations.py)."""
    definitions = [s.name for s, _ in dae.definitions]
    outputs = {e.name: (k, asm.output_units[k]) for k, e in asm.outputs.items()
               if isinstance(e, sm.Symbol) and e.name in definitions}
    symbols = Symbols(dae.parameter_infos, dae.states, [s.name for s in dae.inputs], definitions, outputs)
    plain = Substitution(dae.plain_map)
    return {**mechanics_tables(asm), "laws": [render_law(law, plain, symbols) for law in asm.laws],
            "residual_before_cse": operation_count(list(dae.residual) + [e for _, e in dae.definitions])}
