"""From an assembly to an index-1 DAE residual F(t, y, y', p, u) = 0.

Kane's method is applied to the kinematic *tree* (every coordinate and speed
independent); the loops enter as holonomic constraints g(q) = 0 with
multipliers.  Nothing is solved symbolically: the mass matrix stays a matrix
and the dependent coordinates and speeds stay unknowns of the DAE.

State vector, in this order:

=========  ==================================================  =============
block      meaning                                             rows
=========  ==================================================  =============
q          independent coordinates                             kinematic ODE
q_dep      dependent coordinates (cylinders, tie bar ...)      g(q) = 0
u          independent speeds                                  (see below)
u_dep      dependent speeds                                    G(q) u = 0
a_dep      accelerations of the dependent speeds               see below
lambda     constraint multipliers (loop-closure forces)        see below
x          tyre, hydraulic and other states                    their ODEs
=========  ==================================================  =============

Dynamic rows: ``M(q) [u_ind'; a_dep] - f(q, u, x, p, inputs) - G^T lambda = 0``;
acceleration rows: ``G [u_ind'; a_dep] + dG/dt u = 0``.  With q_dep, u_dep,
a_dep and lambda algebraic, the iteration matrix is nonsingular whenever M is
positive definite and G has full row rank: the DAE has index 1 and the
position and velocity constraints hold to Newton tolerance at every step (no
drift).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import sympy as sm
import sympy.physics.mechanics as me
from sympy.core.function import AppliedUndef

from . import kane
from .assembly import Assembly
from .substitution import Substitution


@dataclass(frozen=True)
class State:
    name: str
    block: str          # q, q_dep, u, u_dep, a_dep, lambda, x
    unit: str
    doc: str
    algebraic: bool
    scale: float        # typical magnitude (scaling of the variables)
    atol: float         # absolute tolerance of the integrator [unit] (docs/model.md, "Tolerances")


@dataclass
class DAE:
    name: str
    options: dict
    states: list[State]
    residual: list[sm.Expr]
    row_kinds: list[str]
    t: sm.Symbol
    y: list[sm.Symbol]
    yp: list[sm.Symbol]
    p: list[sm.Symbol]
    inputs: list[sm.Symbol]
    output_units: dict[str, str]     # output name -> unit, in output order
    parameter_infos: list
    input_docs: dict
    checks: list
    definitions: list[tuple[sm.Symbol, sm.Expr]]   # evaluated in order before everything else
    cylinder_pins: dict
    settle: dict
    mass_matrix: sm.Matrix           # M(q) of the tree, plain symbols (for tests)
    forcing: sm.Matrix               # f of the tree, plain symbols (for tests)
    constraint_jacobian: sm.Matrix   # G = d(gdot)/du
    constraints: list[sm.Expr]
    speed_order: list[str]           # order of the columns of M and G
    output_expressions: Callable[[], dict] = field(repr=False, default=dict)
    plots: dict = field(default_factory=dict)   # figures the model asks for (circuit data), by name
    timings: dict = field(default_factory=dict)
    # What turns further expressions of this assembly into plain symbols (the circuit
    # stage, derive/circuit_part.py): dynamicsymbols, q' and x' -> plain symbols (to_plain),
    # and the rates of the speeds outputs may use (u' -> y' or an acceleration state).
    plain_map: dict = field(repr=False, default_factory=dict)
    speed_rates: dict = field(repr=False, default_factory=dict)

    @cached_property
    def outputs(self) -> dict[str, sm.Expr]:
        """Output name -> expression in plain symbols (formed on first use: the
        residual does not need them, so they can be formed alongside its Jacobian)."""
        outputs = self.output_expressions()
        if list(outputs) != list(self.output_units):
            raise ValueError(f"{self.name}: output expressions do not match the output names")
        return outputs

    @property
    def energy(self) -> sm.Expr:
        return self.outputs["E"]


@dataclass
class _Unknowns:
    """The state vector's blocks (dynamicsymbols, in the module docstring's order)
    and their plain symbols."""

    ind_q: list
    dep_q: list
    ind_u: list
    dep_u: list
    acc: list
    lam: list
    x: list

    def __post_init__(self):
        self.dynamic = self.ind_q + self.dep_q + self.ind_u + self.dep_u + self.acc + self.lam + self.x
        self.y = [sm.Symbol(s.name, real=True) for s in self.dynamic]
        self.yp = [sm.Symbol(f"{s.name}__dot", real=True) for s in self.dynamic]
        self.plain = dict(zip(self.dynamic, self.y))

    @property
    def speed_order(self) -> list:
        return self.ind_u + self.dep_u


def _unknowns(asm: Assembly) -> _Unknowns:
    system = asm.system
    speed_of = {}
    for joint in system.joints:
        for qi, ui in zip(joint.coordinates, joint.speeds):
            speed_of[qi] = ui
    dep_q = list(asm.dependent)
    dep_u = [speed_of[q] for q in dep_q]
    if len(asm.constraints) != len(dep_q):
        raise ValueError(f"{asm.name}: {len(asm.constraints)} loop-closure equations "
                         f"for {len(dep_q)} dependent coordinates")
    return _Unknowns(ind_q=[q for q in system.q if q not in dep_q], dep_q=dep_q,
                     ind_u=[u for u in system.u if u not in dep_u], dep_u=dep_u,
                     acc=[me.dynamicsymbols(f"{u.name}_acc") for u in dep_u],
                     lam=[me.dynamicsymbols(f"lambda_{c.name}") for c in asm.constraints],
                     x=[s.state for s in asm.states])


def _plain_map(unknowns: _Unknowns, qdot_map: dict, plain_t) -> dict:
    """dynamicsymbols -> plain symbols, q' -> its expression in u, x' -> y'.

    One substitution instead of four passes: xreplace matches whole subtrees
    first, so x'(t) and q'(t) are replaced before the q(t) inside them, and the
    values are already in plain symbols."""
    t = me.dynamicsymbols._t
    plain = unknowns.plain
    state_rates = {s.diff(t): d for s, d in zip(unknowns.x, unknowns.yp[len(unknowns.y) - len(unknowns.x):])}
    to_plain_map = {**plain, t: plain_t}
    for k, v in {**qdot_map, **state_rates}.items():
        to_plain_map[k] = sm.sympify(v).xreplace(plain).xreplace({t: plain_t})
    return to_plain_map


def _loop_rows(asm: Assembly, unknowns: _Unknowns, qdot_map: dict, M, f, to_plain):
    """Position, velocity, dynamic and acceleration rows (module docstring) and G."""
    t = me.dynamicsymbols._t
    plain = unknowns.plain
    q_all = list(asm.system.q)
    qs = [plain[qi] for qi in q_all]
    us = [plain[ui] for ui in unknowns.speed_order]
    qdot = sm.Matrix([qdot_map[qi.diff(t)] for qi in q_all]).xreplace(plain)
    g = sm.Matrix([to_plain(c.expr) for c in asm.constraints])
    gdot = g.jacobian(qs) * qdot
    G = gdot.jacobian(us)
    first = len(unknowns.ind_q) + len(unknowns.dep_q)
    accel = sm.Matrix(unknowns.yp[first:first + len(unknowns.ind_u)] + [plain[a] for a in unknowns.acc])
    lam_vec = sm.Matrix([plain[lv] for lv in unknowns.lam])
    gddot = G * accel + gdot.jacobian(qs) * qdot
    dyn = M * accel - f - (G.T * lam_vec if unknowns.lam else sm.zeros(len(us), 1))
    return g, gdot, dyn, gddot, G


def _kinematic_rows(asm: Assembly, unknowns: _Unknowns) -> list:
    """Kinematic rows of the independent coordinates (dependent ones obey g = 0)."""
    t = me.dynamicsymbols._t
    ind_rates = {q.diff(t) for q in unknowns.ind_q}
    rows = []
    qdot_plain = {qi.diff(t): ypi for qi, ypi in zip(unknowns.dynamic, unknowns.yp) if qi in unknowns.ind_q}
    for kde in asm.system.kdes:
        rates = set(kde.atoms(sm.Derivative))
        if rates and rates <= ind_rates:
            rows.append(kde.xreplace(qdot_plain).xreplace(unknowns.plain))
        elif rates & ind_rates:
            raise ValueError(f"kinematic equation mixes dependent and independent rates: {kde}")
    if len(rows) != len(unknowns.ind_q):
        raise ValueError(f"{asm.name}: {len(rows)} kinematic equations for {len(unknowns.ind_q)} coordinates")
    return rows


def _states(asm: Assembly, unknowns: _Unknowns) -> list[State]:
    extra = {s.state: (s.unit, s.doc, s.scale, s.atol) for s in asm.states}
    u = unknowns
    blocks = ([(s, "q", False) for s in u.ind_q] + [(s, "q_dep", True) for s in u.dep_q]
              + [(s, "u", False) for s in u.ind_u] + [(s, "u_dep", True) for s in u.dep_u]
              + [(s, "a_dep", True) for s in u.acc] + [(s, "lambda", True) for s in u.lam]
              + [(s, "x", False) for s in u.x])
    states = []
    for s, block, alg in blocks:
        unit, doc, scale, atol = extra[s] if block == "x" else _mechanical_unit(s.name, block)
        states.append(State(s.name, block, unit, doc, alg, scale, atol))
    return states


def formulate(asm: Assembly) -> DAE:
    """The DAE of ``asm``.  The cylinder forces of ``asm.cylinder_forces`` (set by a
    circuit) are substituted for their symbols ``F_<cylinder>``; an assembly
    without a circuit (a mechanics stage, derive/builder.py) keeps the symbols."""
    timings = {}
    tic = time.perf_counter()
    t = me.dynamicsymbols._t
    system = asm.system
    unknowns = _unknowns(asm)
    plain, y, yp = unknowns.plain, unknowns.y, unknowns.yp
    plain_t = sm.Symbol("t", real=True)

    # Kane's equations of the tree.
    kane_tic = time.perf_counter()
    qdot_map = kane.qdot_map(list(system.kdes), list(system.q))
    loads = list(system.loads) + [load for act in system.actuators for load in act.to_loads()]
    M, f = kane.kane_tree(asm.N, system.bodies, loads, unknowns.speed_order, qdot_map, plain)
    timings["kane"] = time.perf_counter() - kane_tic

    conv_tic = time.perf_counter()
    to_plain_map = _plain_map(unknowns, qdot_map, plain_t)
    plain_substitution = Substitution(to_plain_map)

    def to_plain(expr):
        """dynamicsymbols -> plain symbols, q' -> its expression in u, x' -> y'."""
        expr = plain_substitution(expr)
        left = [a for a in expr.atoms(sm.Derivative, AppliedUndef)]
        if left:
            raise ValueError(f"{asm.name}: unreplaced time functions {left[:4]}")
        return expr

    definitions = [(s, to_plain(e)) for s, e in asm.definitions]
    forces = {asm.cylinders[n].force: to_plain(e)
              for n, e in getattr(asm, "cylinder_forces", {}).items()}
    with_forces = Substitution(forces)
    f = with_forces(f)
    g, gdot, dyn, gddot, G = _loop_rows(asm, unknowns, qdot_map, M, f, to_plain)
    kin_rows = _kinematic_rows(asm, unknowns)

    residual, kinds = [], []
    for rows, kind in ((kin_rows, "kinematic"), (list(g), "position"), (list(gdot), "velocity"),
                       (list(dyn), "dynamic"), (list(gddot), "acceleration"),
                       ([with_forces(to_plain(s.residual)) for s in asm.states], "state")):
        residual.extend(rows)
        kinds.extend([kind] * len(rows))

    # Outputs: body poses, the assembly's own, energy (expressions on first use).
    units = {**_body_output_units(asm), **{name: asm.output_units[name] for name in asm.outputs}, "E": "J"}
    # Outputs may use the rates of the speeds (accelerometers): u' is y' of an
    # independent speed and the acceleration state of a dependent one.
    speed_rates = {ui.diff(t): ypi for ui, ypi in zip(unknowns.dynamic, yp) if ui in unknowns.ind_u}
    speed_rates.update({ui.diff(t): plain[a] for ui, a in zip(unknowns.dep_u, unknowns.acc)})

    def output_expressions() -> dict:
        outputs = {**_body_outputs(asm), **asm.outputs, "E": _energy(asm)}
        with_rates = Substitution(speed_rates)
        return {k: with_forces(to_plain(with_rates(v))) for k, v in outputs.items()}

    timings["to_symbols"] = time.perf_counter() - conv_tic
    dae = DAE(
        name=asm.name, options=dict(asm.options), states=_states(asm, unknowns), residual=residual,
        row_kinds=kinds, t=plain_t, y=y, yp=yp, p=asm.params.symbols, inputs=list(asm.inputs.values()),
        output_units=units, parameter_infos=asm.params.infos(),
        input_docs=dict(asm.input_docs), checks=list(asm.checks), definitions=definitions,
        cylinder_pins=dict(asm.cylinder_pins), settle=dict(asm.settle),
        mass_matrix=M, forcing=f, constraint_jacobian=G, constraints=list(g),
        speed_order=[s.name for s in unknowns.speed_order], output_expressions=output_expressions,
        timings=timings, plain_map=to_plain_map, speed_rates=speed_rates, plots=dict(asm.plots))
    timings["formulate"] = time.perf_counter() - tic
    return dae


# Absolute tolerances of the mechanical states, by block, in their own units (m or rad,
# m/s or rad/s, ...): docs/model.md, "Tolerances", gives the reasons; the self-convergence
# study of docs/validation.md shows what they give.  Coordinates and speeds a hundred
# times finer than a user reads them (0.01 mm, 0.01 mrad; 0.1 mm/s), because their
# local errors add up over a run; the algebraic accelerations and loop forces only as
# fine as a user would read them (1 m/s^2, 100 N: about 1 % of a cylinder's force),
# since at index 1 their accuracy follows from that of the coordinates and speeds.
MECHANICAL_ATOL = {"q": 1e-5, "q_dep": 1e-5, "u": 1e-4, "u_dep": 1e-4, "a_dep": 1.0, "lambda": 100.0}


def _mechanical_unit(name: str, block: str) -> tuple[str, str, float, float]:
    angular = not (name.endswith("_stroke") or name.split("_")[-1] in ("x", "y", "z")
                   or name.endswith(("_stroke_dot", "_vx", "_vy", "_vz"))
                   or name.endswith(("_stroke_dot_acc", "_vx_acc")))
    atol = MECHANICAL_ATOL[block]
    if block in ("q", "q_dep"):
        return ("rad" if angular else "m", "coordinate", 1e-3, atol)
    if block in ("u", "u_dep"):
        return ("rad/s" if angular else "m/s", "speed", 1e-3, atol)
    if block == "a_dep":
        return ("rad/s^2" if angular else "m/s^2", "acceleration of a dependent speed", 1.0, atol)
    return ("N", "loop-closure force (multiplier)", 10.0, atol)


def _body_output_units(asm: Assembly) -> dict[str, str]:
    """Names and units of the body pose outputs, in the order of _body_outputs."""
    units = {}
    for name, body in asm.bodies.items():
        if not body.massless:
            units.update({f"{name}.{a}": "m" for a in "xyz"})
            units.update({f"{name}.{a}": "rad" for a in ("yaw", "pitch", "roll")})
    return units


def _body_outputs(asm: Assembly) -> dict:
    N = asm.N
    outputs = {}
    for name, body in asm.bodies.items():
        if body.massless:
            continue
        r = asm.position(body.masscenter)
        R = body.frame.dcm(N).T        # columns: body axes in world components
        for axis, comp in zip("xyz", (N.x, N.y, N.z)):
            outputs[f"{name}.{axis}"] = r.dot(comp)
        outputs[f"{name}.yaw"] = sm.atan2(R[1, 0], R[0, 0])
        outputs[f"{name}.pitch"] = sm.asin(-R[2, 0])
        outputs[f"{name}.roll"] = sm.atan2(R[2, 1], R[2, 2])
    return outputs


def _energy(asm: Assembly) -> sm.Expr:
    N = asm.N
    kinetic = sum((b.rigid.kinetic_energy(N) for b in asm.bodies.values() if not b.massless), sm.S.Zero)
    gravity = sum((b.mass * asm.gravity * asm.height(b.masscenter)
                   for b in asm.bodies.values() if not b.massless), sm.S.Zero)
    return kinetic + gravity + sum(asm.potential_energy, sm.S.Zero)
