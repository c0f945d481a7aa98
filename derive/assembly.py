"""The assembly: what the builders (bodies, joints, loops, cylinders, tyres,
circuits) contribute, collected in one place for the formulation step.

Builders only *add* to an :class:`Assembly`; :mod:`derive.formulation` turns it
into the DAE.  Nothing here is specific to one vehicle.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from .bodies import Body, ground
from .joints import FreeJoint, free_joint
from .parameters import Parameters
from .vehicle import VehicleSketch


@dataclass
class StateEquation:
    """A non-mechanical state (tyre deflection, pressure ...) and its residual.

    ``residual`` may contain the state, its time derivative, mechanical
    coordinates and speeds (dynamicsymbols), inputs and parameters.
    """

    state: sm.Function
    residual: sm.Expr
    unit: str
    doc: str
    scale: float = 1.0     # typical magnitude (scaling of the variables, CasADi backend)
    atol: float | None = None   # absolute tolerance [unit]: what a user needs to resolve (docs/model.md)

    def __post_init__(self):
        if self.atol is None or not self.atol > 0:
            raise ValueError(f"state {self.state}: an absolute tolerance (atol > 0, in {self.unit}) is required")


@dataclass
class Law:
    """A force element's law as derive builds it (``expr``: the very expression the
    model uses, in dynamicsymbols, parameters, inputs and definitions), recorded for
    the model's description (derive/equations.py, generated/<model>/equations.json)."""

    element: str           # the element: a cylinder, a wheel, a circuit element
    kind: str              # what law: "end stops", "tyre vertical", "relief", ...
    quantity: str          # what it gives, e.g. "F_P1" (an output's name where there is one)
    expr: sm.Expr
    unit: str
    doc: str


@dataclass
class Constraint:
    """A holonomic constraint g(q) = 0 closing a kinematic loop."""

    name: str
    expr: sm.Expr          # in dynamicsymbols of joint coordinates
    loop: str


@dataclass
class GeometryCheck:
    """A check the parameter loader runs on the design points (see manifest)."""

    kind: str              # "distinct" or "same_height"
    points: tuple[str, ...]
    what: str
    plane: str | None = None   # "xy": distance measured in the x-y plane only


@dataclass
class Cylinder:
    """Kinematics of a hydraulic cylinder, handed to the circuit."""

    name: str
    length: sm.Expr        # pin-to-pin length [m]
    rate: sm.Expr          # d length / dt [m/s]
    params: dict           # closed_length, stroke, bore, rod_diameter, dead_volume, friction, viscous
    force: sm.Symbol       # axial (expansile) force placeholder, filled in by the circuit [N]
    bodies: tuple[str, ...] = ()   # its bodies (barrel, rod, yoke): what moves with it


class Assembly:
    def __init__(self, name: str, params: Parameters | None = None):
        self.name = name
        self.params = params if params is not None else Parameters()
        self.ground = ground()
        self.system = me.System(self.ground.frame, self.ground.masscenter)
        self.bodies: dict[str, Body] = {}
        self.dependent: list = []              # dependent coordinates (dynamicsymbols)
        self.constraints: list[Constraint] = []
        self.laws: list[Law] = []              # force elements' laws, for the description
        self.free_bodies: list = []            # joints.FreeJoint of the bodies free in space
        self.states: list[StateEquation] = []
        self.inputs: dict[str, sm.Symbol] = {}
        self.input_docs: dict[str, tuple[str, str]] = {}
        self.outputs: dict[str, sm.Expr] = {}
        self.output_units: dict[str, str] = {}
        self.potential_energy: list[sm.Expr] = []
        self.checks: list[GeometryCheck] = []
        self.cylinders: dict[str, Cylinder] = {}
        self.wheels: dict[str, dict] = {}
        self.options: dict = {}
        self.terrain = None                    # None: flat ground z = 0; else a terrain.HeightField
        self.definitions: list[tuple[sm.Symbol, sm.Expr]] = []
        self.cylinder_pins: dict[str, tuple[str, str]] = {}   # cylinder -> (barrel, rod) point keys
        self.plots: dict[str, dict] = {}       # figure name -> {"title", "unit", "channels"} (manifest)
        # Static settling: these states are solved for so that the dynamic
        # equations of these speeds hold at rest (see runtime.solvers.initial).
        self.settle: dict[str, list[str]] = {"unknowns": [], "speeds": []}
        self.vehicle = VehicleSketch()         # what the runtime needs to know (derive/vehicle.py)

    @property
    def N(self) -> me.ReferenceFrame:
        return self.ground.frame

    @property
    def origin(self) -> me.Point:
        return self.ground.masscenter

    def add_body(self, body: Body) -> Body:
        self.bodies[body.name] = body
        if body.rigid not in self.system.bodies:
            self.system.add_bodies(body.rigid)
        return body

    def add_free_body(self, body: Body) -> FreeJoint:
        """Add ``body`` free in space (six coordinates and speeds, :func:`joints.free_joint`):
        the vehicle's base, whose pose and speed start a run."""
        self.add_body(body)
        fj = free_joint(self.ground, body)
        self.free_bodies.append(fj)
        self.system.add_coordinates(*fj.coordinates)
        self.system.add_speeds(*fj.speeds)
        self.system.add_kdes(*fj.kdes)
        self.vehicle.set_base(body.name, fj.coordinates, fj.speeds)
        return fj

    def add_joint(self, joint, dependent: bool = False):
        self.system.add_joints(joint)
        for body in (joint.parent, joint.child):
            if body.name not in self.bodies:
                raise ValueError(f"joint {joint.name}: body {body.name} was not added")
        self._set_velocities(joint)
        if dependent:
            self.dependent.extend(joint.coordinates)
        return joint

    def _set_velocities(self, joint) -> None:
        """Velocities in the Newtonian frame along the tree (sympy joints set
        them relative to the parent only; automatic point-velocity search would
        differentiate positions, slowly and ambiguously)."""
        N = self.N
        parent, child = joint.parent, joint.child
        joint.parent_point.v2pt_theory(parent.masscenter, N, parent.frame)
        if isinstance(joint, me.PrismaticJoint):
            joint.child_point.v1pt_theory(joint.parent_point, N, parent.frame)
        else:
            joint.child_point.set_vel(N, joint.parent_point.vel(N))
        child.masscenter.v2pt_theory(joint.child_point, N, child.frame)

    def define(self, name: str, expr) -> sm.Symbol:
        """A named intermediate quantity: later expressions use the returned
        symbol, the generated code evaluates ``expr`` once, in order.  Keeps
        expressions small (and sympy fast) where smooth switches act on large
        kinematic expressions."""
        symbol = sm.Symbol(f"def_{name}", real=True)
        if any(s == symbol for s, _ in self.definitions):
            raise ValueError(f"definition {name} given twice")
        self.definitions.append((symbol, sm.sympify(expr)))
        return symbol

    def law(self, element: str, kind: str, quantity: str, expr, unit: str, doc: str):
        """Record ``expr`` as the law of a force element (for the description) and
        return it unchanged: ``force = asm.law("P1", "end stops", "stop_P1", ...)``."""
        expr = sm.sympify(expr)
        self.laws.append(Law(element, kind, quantity, expr, unit, doc))
        return expr

    def add_input(self, name: str, unit: str, doc: str) -> sm.Symbol:
        symbol = sm.Symbol(name, real=True)
        self.inputs[name] = symbol
        self.input_docs[name] = (unit, doc)
        return symbol

    def add_output(self, name: str, expr, unit: str) -> None:
        if name in self.outputs:
            raise ValueError(f"output {name} defined twice")
        self.outputs[name] = sm.sympify(expr)
        self.output_units[name] = unit

    def add_state(self, eq: StateEquation) -> None:
        self.states.append(eq)

    def add_constraint(self, name: str, expr, loop: str) -> None:
        self.constraints.append(Constraint(name, expr, loop))

    def add_load(self, *loads) -> None:
        self.system.add_loads(*loads)

    def add_actuator(self, actuator) -> None:
        self.system.add_actuators(actuator)

    def add_check(self, kind: str, points, what: str, plane: str | None = None) -> None:
        self.checks.append(GeometryCheck(kind, tuple(points), what, plane))

    def position(self, point: me.Point) -> me.Vector:
        return point.pos_from(self.origin)

    def height(self, point: me.Point):
        return self.position(point).dot(self.N.z)
