"""What a stability or tip-over study starts from: a scenario (its model and
parameter set) or a parameter set, given as an object, a file or a bundled
name; and the steering systems of a model.  Shared by :mod:`.tipover` (and the
steady-motion studies of issue 12)."""
from __future__ import annotations

from pathlib import Path

from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.files import ParameterSet, Scenario, load_parameters, load_scenario, path_kind
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import default_parameters

DEFAULT_PRELOAD = 5.0e6       # [Pa] mean pressure of a closed steering system's lines


def _as_parameters(params, model_name: str | None) -> tuple[ParameterSet, Scenario | None]:
    """A ParameterSet (and the scenario, if one was given) from a ParameterSet,
    a parameter file or bundled set, or a scenario file or bundled scenario."""
    if isinstance(params, ParameterSet):
        return (params if model_name is None else params.for_model(Model.load(model_name))), None
    if params is not None and not isinstance(params, (Scenario, str, Path)):
        raise InputError(f"a scenario or parameter set (a file, a bundled name or the object) is needed, "
                         f"got {shown(params)}")
    if isinstance(params, Scenario):
        scenario = params
    elif params is None:
        model = Model.load(model_name or Model.default())
        return load_parameters(default_parameters(model), model), None
    else:
        scenario = _scenario_or_none(params)
    if scenario is not None:
        model = Model.load(model_name or scenario.model)
        return load_parameters(scenario.params or default_parameters(model), model), scenario
    return load_parameters(params, model_name), None


def _scenario_or_none(path) -> Scenario | None:
    """The scenario if ``path`` is a scenario file (it has a ``duration``), else None."""
    import tomllib

    from dualsteer.runtime.files import resolve
    for kind in ("scenarios", "params"):
        candidate = resolve(path, kind)
        if path_kind(candidate) == "file":
            try:
                table = tomllib.loads(candidate.read_text())
            except (tomllib.TOMLDecodeError, UnicodeDecodeError, OSError, RecursionError):
                return None                # the parameter loader says what is wrong with it
            return load_scenario(candidate) if "duration" in table else None
    return None


def resolve_parameters(source, model: str | None = None) -> tuple[ParameterSet, Scenario | None]:
    """What SCENARIO_OR_PARAMS means: a scenario (its model and parameters) or a
    parameter set; returns the parameter set and the scenario (or None)."""
    return _as_parameters(source, model)


def steering_systems(model: Model) -> list[str]:
    """Names of the steering (valve) systems: ``central``, ``front`` (``boom`` for the toy)."""
    return [name[len("valve_"):] for name in model.input_names if name.startswith("valve_")]


