"""Scenario files (TOML): duration, output rate, initial conditions, input
profiles and solver settings.  Validated completely before anything runs; every
rejection is one line naming file, key and what is allowed."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, finite_number, quoted, shown
from ..model import Model
from .data import resolve, resolve_near
from .profiles import Profile, ProfileError, parse_profile
from .textfile import read_toml

TOP_KEYS = {"name", "description", "model", "params", "duration", "output_rate", "initial",
            "inputs", "solver"}
INITIAL_KEYS = {"position", "heading", "speed", "settle", "states", "pressure"}
SOLVER_KEYS = {"rtol", "atol", "max_step", "max_steps", "min_step_ratio", "max_wall_time"}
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


def _num(where, key, value, positive=False) -> float:
    if not finite_number(value):
        raise ScenarioError(f"{where}: key {quoted(key)}: must be a finite number, got {shown(value)}")
    if positive and value <= 0:
        raise ScenarioError(f"{where}: key {quoted(key)}: must be > 0, got {shown(value)}")
    return float(value)


def _table(where, key, value) -> dict:
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: key {quoted(key)}: must be a table, got {shown(value)}")
    return value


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


def _plain_name(where, value) -> str:
    """A scenario name: also the default results folder, so no path."""
    text = value if isinstance(value, str) else None
    if (text is None or not text.strip() or len(text) > 100 or text in (".", "..")
            or any(c in text for c in "/\\") or not text.isprintable()):
        raise ScenarioError(f"{where}: key 'name': must be a plain name of up to 100 printable "
                            f"characters without / or \\ (it names the results folder), "
                            f"got {shown(value)}")
    return text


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
    where = str(path) if path else "<scenario>"
    base = path.parent if path else Path.cwd()
    if not isinstance(table, dict):
        raise ScenarioError(f"{where}: must be a table of scenario keys, got {shown(table)}")
    extra = set(table) - TOP_KEYS
    if extra:
        raise ScenarioError(f"{where}: key {quoted(sorted(extra)[0])}: unknown "
                            f"(allowed: {', '.join(sorted(TOP_KEYS))})")
    model_name = table.get("model", Model.default())
    if not isinstance(model_name, str) or model_name not in Model.available():
        raise ScenarioError(f"{where}: key 'model': allowed {', '.join(Model.available())}, "
                            f"got {shown(model_name)}")
    model = Model.load(model_name)
    if "duration" not in table:
        raise ScenarioError(f"{where}: key 'duration': required [s]")
    duration = _num(where, "duration", table["duration"], positive=True)
    rate = _num(where, "output_rate", table.get("output_rate", 20.0), positive=True)
    check_output_grid(where, duration, rate, model)
    params = table.get("params")
    if params is not None and (not isinstance(params, str) or not params.strip() or "\0" in params):
        raise ScenarioError(f"{where}: key 'params': must be a file name (string), got {shown(params)}")
    name = _plain_name(where, table["name"]) if "name" in table else (path.stem if path else "scenario")
    description = table.get("description", "")
    if not isinstance(description, str):
        raise ScenarioError(f"{where}: key 'description': must be a string, got {shown(description)}")

    ini_t = _table(where, "initial", table.get("initial", {}))
    bad = set(ini_t) - INITIAL_KEYS
    if bad:
        raise ScenarioError(f"{where}: key {quoted('initial.' + sorted(bad)[0])}: unknown "
                            f"(allowed: {', '.join(sorted(INITIAL_KEYS))})")
    initial = Initial()
    if "position" in ini_t:
        pos = ini_t["position"]
        if not isinstance(pos, list) or len(pos) != 2:
            raise ScenarioError(f"{where}: key 'initial.position': must be [x, y] in m, got {shown(pos)}")
        initial.position = tuple(_num(where, "initial.position", v) for v in pos)
    initial.heading = _num(where, "initial.heading", ini_t.get("heading", 0.0))
    initial.speed = _num(where, "initial.speed", ini_t.get("speed", 0.0))
    settle = ini_t.get("settle", True)
    if not isinstance(settle, bool):
        raise ScenarioError(f"{where}: key 'initial.settle': must be true or false, got {shown(settle)}")
    initial.settle = settle
    if "pressure" in ini_t:
        initial.pressure = _num(where, "initial.pressure", ini_t["pressure"])
    states = ini_t.get("states", {})
    if not isinstance(states, dict):
        raise ScenarioError(f"{where}: key 'initial.states': must be a table of state = value, "
                            f"got {shown(states)}")
    free = [model.state_names[i] for i in model.states_in("q", "u", "x")]
    for state, value in states.items():
        if state not in free:
            raise ScenarioError(f"{where}: key {quoted('initial.states.' + state)}: not an independent "
                                f"state of model {model_name} (allowed: {', '.join(free)})")
        initial.states[state] = _num(where, f"initial.states.{state}", value)

    inputs_t = _table(where, "inputs", table.get("inputs", {}))
    inputs = {}
    for input_name in inputs_t:
        if input_name not in model.input_names:
            raise ScenarioError(f"{where}: key {quoted('inputs.' + input_name)}: not an input of model "
                                f"{model_name} (allowed: {', '.join(model.input_names)})")
    for input_name in model.input_names:
        spec = inputs_t.get(input_name, 0.0)
        try:
            inputs[input_name] = parse_profile(spec, where, base, key=f"inputs.{input_name}")
        except ProfileError as exc:
            raise ScenarioError(str(exc)) from None
        for omega, start, phase in inputs[input_name].oscillations():   # omega (t - start) + phase
            if not math.isfinite(abs(omega) * max(abs(start), abs(duration - start)) + abs(phase)):
                raise ScenarioError(f"{where}: key {quoted(f'inputs.{input_name}.omega')}: omega (t - start) "
                                    f"+ phase must stay finite for t in 0..{duration:g} s, got omega = "
                                    f"{omega:g} rad/s, start = {start:g} s")

    solver = _solver_options(where, _table(where, "solver", table.get("solver", {})))
    return Scenario(path, name, description, model_name, resolve_near(base, params, "params") if params else None,
                    duration, rate, initial, inputs, solver)


def _solver_options(where: str, solver_t: dict) -> SolverOptions:
    bad = set(solver_t) - SOLVER_KEYS
    if bad:
        raise ScenarioError(f"{where}: key {quoted('solver.' + sorted(bad)[0])}: unknown "
                            f"(allowed: {', '.join(sorted(SOLVER_KEYS))})")
    solver = SolverOptions()
    for key in ("rtol", "atol", "max_step", "min_step_ratio", "max_wall_time"):
        if key in solver_t:
            setattr(solver, key, _num(where, f"solver.{key}", solver_t[key], positive=True))
    for key in ("rtol", "min_step_ratio"):
        if getattr(solver, key) >= 1:
            raise ScenarioError(f"{where}: key 'solver.{key}': must be < 1, got {shown(solver_t[key])}")
    if "max_steps" in solver_t:
        v = solver_t["max_steps"]
        if isinstance(v, bool) or not isinstance(v, int) or not 0 < v <= MAX_STEPS_LIMIT:
            raise ScenarioError(f"{where}: key 'solver.max_steps': must be an integer from 1 to "
                                f"{MAX_STEPS_LIMIT}, got {shown(v)}")
        solver.max_steps = v
    return solver
