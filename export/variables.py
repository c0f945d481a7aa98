"""The variables of an exported FMU: their names, value references, causality
and units, in the order of ``modelDescription.xml`` and of the C tables
(``model_data.h``).

Real value references, in this order:

* parameters: every numeric parameter of the model, named by its file key
  (``bodies.V2.mass``); an entry of an array key as ``key[i]``, ``i`` from 0
  (``points.P1_rod[2]`` is the z of that point), as ``--wrt`` names them;
  tunable (a change during the run re-solves the algebraic states and restarts
  the integrator);
* start values (fixed): ``initial.position[0]``, ``initial.position[1]`` [m],
  ``initial.heading`` [rad], ``initial.speed`` [m/s], ``initial.pressure`` [Pa]
  and ``initial.states.<state>`` for every other independent state (the
  articulation ``initial.states.gamma``, a steer angle, a rate), as a scenario's
  ``[initial]`` table gives them;
* solver settings (fixed): ``solver.rtol``, ``solver.atol`` (factor on each
  state's tolerance), ``solver.max_step`` [s], ``solver.min_step_ratio``;
* the model's inputs: those chosen as FMU inputs under their own names
  (``valve_central``), the others as tunable parameters ``inputs.<name>``;
* the outputs: trajectory channels by their names (``V1.x``, ``gamma``, ``FL.Fz``).

Boolean value references: ``initial.settle`` and, for a model with hydraulic
pressures, ``initial.tank_pressure`` (start every pressure at
``circuit.tank_pressure`` rather than ``initial.pressure``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from dualsteer.runtime.errors import quoted
from dualsteer.runtime.files import NON_NEGATIVE, POSITIVE, SolverOptions

from .channels import default_outputs, spin_rates, trajectory_channels, vehicle_states

SOLVER = (("rtol", "1", "relative tolerance of the integrator"),
          ("atol", "1", "factor on each state's own absolute tolerance (docs/model.md, Tolerances)"),
          ("max_step", "s", "largest integrator step"),
          ("min_step_ratio", "1", "solver-effort budget: the mean of 1000 steps must stay above this "
                                  "x min(max_step, communication step)"))


@dataclass(frozen=True)
class Variable:
    name: str
    type: str               # Real, Boolean
    vr: int
    causality: str          # parameter, input, output
    variability: str        # fixed, tunable, continuous
    start: float | bool | None
    unit: str | None
    description: str
    role: tuple = ()        # what the C tables need: ("parameter", i), ("state", i), ("output", i), ...


@dataclass
class FmuVariables:
    """Every variable of the FMU of ``model`` with the parameter set ``params``."""

    model: object
    params: object
    inputs: list[str]           # the model inputs that are FMU inputs
    outputs: list[str]          # the trajectory channels that are FMU outputs
    real: list[Variable] = field(default_factory=list)
    boolean: list[Variable] = field(default_factory=list)

    @classmethod
    def build(cls, model, params, inputs=None, outputs=None, error=ValueError) -> FmuVariables:
        inputs = list(model.input_names) if inputs is None else list(inputs)
        outputs = default_outputs(model) if outputs is None else list(outputs)
        for name in inputs:
            if name not in model.input_names:
                raise error(f"--inputs: {quoted(name)} is not an input of model {model.name} "
                            f"(allowed: {', '.join(model.input_names)})")
        channels = trajectory_channels(model)
        for name in outputs:
            if name not in channels:
                raise error(f"--outputs: {quoted(name)} is not a trajectory channel of model {model.name} "
                            f"(allowed: the columns of trajectory.csv, e.g. {', '.join(channels[:6])}, ...)")
        if len(set(inputs)) != len(inputs) or len(set(outputs)) != len(outputs):
            raise error("--inputs, --outputs: each name at most once")
        if not outputs:
            raise error("--outputs: at least one channel")
        v = cls(model, params, inputs, outputs)
        v._fill()
        return v

    # ----------------------------------------------------------------- tables
    def _fill(self) -> None:
        model, params = self.model, self.params
        real = self.real
        values = params.vector()
        for i, p in enumerate(model.manifest["parameters"]):
            name = p["key"] if p["index"] is None else f"{p['key']}[{p['index']}]"
            real.append(Variable(name, "Real", len(real), "parameter", "tunable", float(values[i]),
                                 p["unit"], p["doc"], ("parameter", i)))
        for name, default, unit, doc, role in self.start_values():
            real.append(Variable(name, "Real", len(real), "parameter", "fixed", float(default), unit, doc, role))
        options = SolverOptions()
        for k, (key, unit, doc) in enumerate(SOLVER):
            real.append(Variable(f"solver.{key}", "Real", len(real), "parameter", "fixed",
                                 float(getattr(options, key)), unit, doc, ("solver", k)))
        for i, spec in enumerate(model.manifest["inputs"]):
            if spec["name"] in self.inputs:
                real.append(Variable(spec["name"], "Real", len(real), "input", "continuous", 0.0, spec["unit"],
                                     spec["doc"], ("input", i)))
            else:
                real.append(Variable(f"inputs.{spec['name']}", "Real", len(real), "parameter", "tunable", 0.0,
                                     spec["unit"], spec["doc"] + " (held constant: not an FMU input)", ("input", i)))
        units = {**model.state_units, **model.output_units}
        docs = {s["name"]: s["doc"] for s in model.manifest["states"]}
        for name in self.outputs:
            if name in model.output_names:
                role, doc = ("output", model.output_names.index(name)), "output channel"
            else:
                role, doc = ("state", model.state_index[name]), f"state ({docs[name]})"
            real.append(Variable(name, "Real", len(real), "output", "continuous", None, units[name], doc, role))
        self.boolean.append(Variable("initial.settle", "Boolean", 0, "parameter", "fixed", True, None,
                                     "find the static equilibrium on the tyres before the run (as a "
                                     "scenario's initial.settle)", ("flag", "settle")))
        if self.pressure_states():
            self.boolean.append(Variable("initial.tank_pressure", "Boolean", 1, "parameter", "fixed", True, None,
                                         "start every hydraulic pressure at circuit.tank_pressure (false: at "
                                         "initial.pressure)", ("flag", "tank")))

    def vehicle(self) -> bool:
        """A vehicle with a base body free in space (its pose and speed start the run)."""
        return self.model.vehicle.base is not None

    def terrain(self) -> bool:
        return self.vehicle() and "terrain.slope" in self.model.parameter_keys

    def pressure_states(self) -> list[int]:
        model = self.model
        return [int(i) for i in model.states_in("x") if model.manifest["states"][i]["unit"] == "Pa"]

    def derived_states(self) -> set[str]:
        """Independent states that the initial guess sets from the start values."""
        idx = self.model.state_index
        derived = set()
        if self.vehicle():
            base = vehicle_states(self.model)
            derived |= {base[k] for k in ("x", "y", "heading", "speed", "z")}
            derived |= {s for s in spin_rates(self.model) if s in idx}
            if self.terrain():
                derived |= {base["roll"], base["pitch"]}
        derived |= {self.model.state_names[i] for i in self.pressure_states()}
        return derived

    def start_values(self) -> list[tuple]:
        """(name, default, unit, description, role) of every start value."""
        out = []
        if self.vehicle():
            out += [("initial.position[0]", 0.0, "m", "world x of V1's reference point at the start", ("start", "x")),
                    ("initial.position[1]", 0.0, "m", "world y of V1's reference point at the start", ("start", "y")),
                    ("initial.heading", 0.0, "rad", "yaw of V1 at the start", ("start", "heading")),
                    ("initial.speed", 0.0, "m/s", "forward speed at the start, wheels rolling", ("start", "speed"))]
        if self.pressure_states():
            tank = self.params.get("circuit.tank_pressure") if "circuit.tank_pressure" in self.model.parameter_keys \
                else 0.0
            out.append(("initial.pressure", float(tank), "Pa", "every hydraulic pressure at the start, when "
                        "initial.tank_pressure is false", ("start", "pressure")))
        derived = self.derived_states()
        for i in self.model.states_in("q", "u", "x"):
            s = self.model.manifest["states"][i]
            if s["name"] not in derived:
                out.append((f"initial.states.{s['name']}", 0.0, s["unit"], f"start value of state {s['name']} "
                            f"({s['doc']})", ("start_state", int(i))))
        return out

    def parameter_sign(self, i: int) -> int:
        """1: must be > 0, 0: must be >= 0, -1: any finite value (runtime.files.params' rules)."""
        last = self.model.manifest["parameters"][i]["key"].split(".")[-1]
        return 1 if last in POSITIVE or last == "inertia" else 0 if last in NON_NEGATIVE else -1

    def by_role(self, kind: str) -> list[Variable]:
        return [v for v in self.real if v.role and v.role[0] == kind]

    def first_vr(self, kind: str) -> int:
        found = self.by_role(kind)
        return found[0].vr if found else len(self.real)
