"""Scenario files (TOML): duration, output rate, initial conditions, input
profiles and solver settings.  Validated completely before anything runs; every
rejection is one line naming file, key and what is allowed."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import msgspec

from ..errors import InputError, shown
from ..model import Model
from .data import resolve, resolve_near
from .profiles import PROFILE, Profile, ProfileError, Sine, build_profile
from .schema import UNSET, Fault, Table, integer, number, plain_name, text, validate
from .textfile import read_toml

# The results of a run are held in memory (t, y, y', outputs) before they are
# written: a scenario whose output grid would need more than this is refused.
MAX_RESULT_BYTES = 2 * 1024**3
MAX_STEPS_LIMIT = 2**31 - 1     # SUNDIALS takes the step limit as a C int


class ScenarioError(InputError):
    pass


@dataclass
class SolverOptions:
    rtol: float = 1e-5
    atol: float = 1.0           # factor on each state's own absolute tolerance (manifest, docs/model.md)
    max_step: float = 0.02      # [s]
    max_steps: int = 200_000    # per output interval
    # The solver-effort budget (runtime/solvers/budget.py): a run fails, with the usual
    # failure report, when its steps become too small to get anywhere
    # (min_step_ratio) or when it has taken too long (max_wall_time).
    min_step_ratio: float = 5e-4   # [1] of min(max_step, output interval), less for tight tolerances
    max_wall_time: float = 3600.0  # [s] of wall-clock time for the integration


@dataclass
class Initial:
    position: tuple[float, float] = (0.0, 0.0)   # [m] world x, y of V1's reference point
    heading: float = 0.0                          # [rad] yaw of V1
    speed: float = 0.0                            # [m/s] forward speed, wheels rolling
    settle: bool = True                           # find the static equilibrium on the tyres
    pressure: float | None = None                 # [Pa] all hydraulic pressures (default: tank)
    states: dict[str, float] = field(default_factory=dict)


@dataclass
class Scenario:
    path: Path | None
    name: str
    description: str
    model: str
    params: Path | None
    duration: float
    output_rate: float
    initial: Initial
    inputs: dict[str, Profile]
    solver: SolverOptions

    def output_times(self):
        import numpy as np
        n = int(round(self.duration * self.output_rate))
        return np.linspace(0.0, n / self.output_rate, n + 1)

    def files(self) -> list[Path]:
        """The files the scenario was read from: the scenario file and its input CSVs."""
        found = [self.path] if self.path is not None else []
        return found + [p.source for p in self.inputs.values() if p.source is not None]

    def breakpoints(self) -> list[float]:
        times = sorted({b for p in self.inputs.values() for b in p.breakpoints()
                        if 0.0 < b < self.duration})
        return times


def _size(n_bytes: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"):
        if n_bytes < 1024 or unit == "EiB":
            return f"{n_bytes:.3g} {unit}"
        n_bytes /= 1024


def check_output_grid(where: str, duration: float, rate: float, model: Model) -> int:
    """The number of output intervals of ``duration`` at ``rate``; refuses a grid
    with none, or one whose results would not fit :data:`MAX_RESULT_BYTES`
    (checked before anything is allocated)."""
    intervals = duration * rate                 # finite and > 0 (both are), may be huge
    if intervals < 0.5:
        raise ScenarioError(f"{where}: keys 'duration' and 'output_rate': {duration:g} s at "
                            f"{rate:g} Hz give no output interval (duration x output_rate must "
                            f"be >= 1)")
    # t, y and y' (twice while the trajectory is collected) and the outputs, float64
    per_point = 8 * (1 + 4 * model.n + len(model.output_names)) + 2 * 112
    limit = MAX_RESULT_BYTES // per_point
    if intervals + 1 > limit:
        raise ScenarioError(f"{where}: keys 'duration' and 'output_rate': {duration:g} s at {rate:g} Hz "
                            f"make {intervals + 1:.3g} output points (about "
                            f"{_size((intervals + 1) * per_point)} of results for model {model.name}); "
                            f"allowed: at most {limit:,} points ({_size(MAX_RESULT_BYTES)}); lower "
                            f"output_rate or duration")
    return int(round(intervals))


# -- the schema of a scenario file --------------------------------------------------------------

class InitialTable(Table):
    """``[initial]``: where and how the vehicle starts."""
    position: Annotated[tuple[float, float], msgspec.Meta(
        description="world x, y of V1's reference point", extra={"allowed": "must be [x, y] in m"})] = Initial.position
    heading: Annotated[float, number(unit="rad", doc="yaw of V1")] = Initial.heading
    speed: Annotated[float, number(unit="m/s", doc="forward speed, wheels rolling")] = Initial.speed
    settle: Annotated[bool, msgspec.Meta(description="find the static equilibrium on the tyres first",
                                         extra={"allowed": "must be true or false"})] = Initial.settle
    pressure: Annotated[float, number(unit="Pa", doc="all hydraulic pressures (default: tank)")] \
        | msgspec.UnsetType = UNSET
    states: Annotated[dict[str, Annotated[float, number()]], msgspec.Meta(
        description="independent states by name (state unit)",
        extra={"allowed": "must be a table of state = value"})] = {}

    def check(self, model: Model):
        free = [model.state_names[i] for i in model.states_in("q", "u", "x")]
        for state in self.states:
            if state not in free:
                raise Fault(f"states.{state}", f"not an independent state of model {model.name} "
                                               f"(allowed: {', '.join(free)})")

    def initial(self) -> Initial:
        return Initial(tuple(float(v) for v in self.position), self.heading, self.speed, self.settle,
                       None if self.pressure is UNSET else self.pressure, dict(self.states))


class SolverTable(Table):
    """``[solver]``: tolerances and the solver-effort budget (docs/errors.md)."""
    rtol: Annotated[float, number(gt=0, lt=1, doc="relative tolerance")] = SolverOptions.rtol
    atol: Annotated[float, number(gt=0, doc="factor on each state's absolute tolerance")] = SolverOptions.atol
    max_step: Annotated[float, number(gt=0, unit="s", doc="largest step")] = SolverOptions.max_step
    max_steps: Annotated[int, integer(ge=1, le=MAX_STEPS_LIMIT, doc="steps allowed in one output "
                                                                     "interval")] = SolverOptions.max_steps
    min_step_ratio: Annotated[float, number(gt=0, lt=1, doc="the run fails when its mean step is below "
                                                            "this x min(max_step, output interval)")] \
        = SolverOptions.min_step_ratio
    max_wall_time: Annotated[float, number(gt=0, unit="s", doc="the run fails after this much wall-clock "
                                                               "time")] = SolverOptions.max_wall_time

    def options(self) -> SolverOptions:
        return SolverOptions(**msgspec.structs.asdict(self))


def _models() -> str:
    return f"allowed {', '.join(Model.available())}"


_PLAIN_NAME = ("must be a plain name of up to 100 printable characters without / or \\ (it names the "
               "results folder)")


class ScenarioTable(Table):
    """A scenario file."""
    what = "must be a table of scenario keys"
    duration: Annotated[float, number(gt=0, unit="s", doc="simulated time")]
    name: Annotated[str, msgspec.Meta(description="the name of the run (default: the file's name)",
                                      extra={"allowed": _PLAIN_NAME})] | msgspec.UnsetType = UNSET
    description: str = ""
    model: Annotated[str, msgspec.Meta(description="the generated model (default: the first of generated/)",
                                       extra={"allowed": _models})] \
        | msgspec.UnsetType = UNSET
    params: Annotated[str, text("must be a file name (string)", "the parameter file or the name of a "
                                "bundled set (default: the model's)")] | msgspec.UnsetType = UNSET
    output_rate: Annotated[float, number(gt=0, unit="Hz", doc="output points per second")] = 20.0
    initial: InitialTable = InitialTable()
    inputs: Annotated[dict[str, PROFILE], msgspec.Meta(
        description="a profile per model input (default 0): a number, or a table with kind = constant, step, "
                    "ramp, sine, table or csv and the keys of that kind", extra={"allowed": "must be a table"})] = {}
    solver: SolverTable = SolverTable()

    def check(self, context):
        """The name, the model, the output grid and the inputs; gives the model
        to the tables inside."""
        if self.name is not UNSET:
            if not plain_name(self.name):
                raise Fault("name", f"{_PLAIN_NAME}, got {shown(self.name)}")
        model_name = Model.default() if self.model is UNSET else self.model
        if model_name not in Model.available():
            raise Fault("model", f"allowed {', '.join(Model.available())}, got {shown(self.model)}")
        model = Model.load(model_name)
        try:
            check_output_grid("", self.duration, self.output_rate, model)
        except ScenarioError as exc:
            raise Fault(None, str(exc)[2:]) from None
        for input_name, spec in self.inputs.items():
            if input_name not in model.input_names:
                raise Fault(f"inputs.{input_name}", f"not an input of model {model.name} "
                                                    f"(allowed: {', '.join(model.input_names)})")
            for _k, (omega, start, phase) in enumerate(_oscillations(spec)):
                if not math.isfinite(abs(omega) * max(abs(start), abs(self.duration - start)) + abs(phase)):
                    raise Fault(f"inputs.{input_name}.omega", f"omega (t - start) + phase must stay finite "
                                f"for t in 0..{self.duration:g} s, got omega = {omega:g} rad/s, start = "
                                f"{start:g} s")
        return model


def _oscillations(spec) -> list[tuple[float, float, float]]:
    return [(spec.angular, spec.start, spec.phase)] if isinstance(spec, Sine) else []


def load_scenario(path: str | Path | dict) -> Scenario:
    """Load and validate a scenario: a file, a bundled scenario by name
    (``"figure8"``), or a table with the keys of a scenario file (relative file
    names in it are relative to the current folder)."""
    if isinstance(path, dict):
        return scenario_from_table(path)
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise ScenarioError(f"scenario: a scenario file, the name of a bundled scenario or a table of its "
                            f"keys, got {shown(path)}")
    path = resolve(path, "scenarios")
    return scenario_from_table(read_toml(path, ScenarioError), path)


def scenario_from_table(table: dict, path: Path | None = None) -> Scenario:
    """A scenario from a table of its keys (``path``: the file it was read from)."""
    where = str(path) if path else "<scenario>"
    base = path.parent if path else Path.cwd()
    s = validate(table, ScenarioTable, where, ScenarioError)
    model = Model.load(Model.default() if s.model is UNSET else s.model)
    inputs = {}
    for input_name in model.input_names:
        try:
            inputs[input_name] = build_profile(s.inputs.get(input_name, 0.0), where, base, f"inputs.{input_name}")
        except ProfileError as exc:
            raise ScenarioError(str(exc)) from None
    name = s.name if s.name is not UNSET else (path.stem if path else "scenario")
    params = resolve_near(base, s.params, "params") if s.params is not UNSET else None
    return Scenario(path, name, s.description, model.name, params, s.duration, s.output_rate,
                    s.initial.initial(), inputs, s.solver.options())
