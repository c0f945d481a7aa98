"""A run of a scenario by path: the closed loop (:mod:`.loop`) from a
:class:`~.scenario.DrivenScenario`, as a run like any other
(:class:`DrivenResult`: a ``runtime.simulation.Result`` with the path error
channels, the path's figures and a ``driving`` section in summary.json)."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path as FilePath

import numpy as np
from dualsteer.runtime import tipping
from dualsteer.runtime.files import ParameterSet, ScenarioError, load_parameters
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import Result, default_parameters, tip_over_event
from dualsteer.runtime.solvers import prepare

from .drive import check_drivable, check_drive
from .driver import Driver, set_speed
from .follower import Pose, rear_axle
from .geometry import Geometry
from .loop import drive
from .outline import TYRE_WIDTH, beyond_rows, run_outline
from .path import Path, wrap
from .scenario import DrivenScenario, check_feasible, is_driven, load_driven_scenario, start_pose
from .speed import ThrottleController

__all__ = ["DrivenResult", "PATH_CHANNELS", "simulate_driven", "simulate", "path_errors"]

PATH_CHANNELS = {"path_s": "m", "path_lateral_error": "m", "path_heading_error": "rad", "speed_set": "m/s",
                 "speed_error": "m/s", "rear_x": "m", "rear_y": "m"}


@dataclass
class DrivenResult(Result):
    """A run with a driver: ``path`` (and ``vineyard``), the path channels
    (:data:`PATH_CHANNELS`) at the output times, ``driving`` (summary figures)."""

    path: Path | None = None
    vineyard: object = None
    path_channels: dict = field(default_factory=dict)
    driving: dict = field(default_factory=dict)
    driven: DrivenScenario | None = None

    def channel(self, name: str) -> np.ndarray:
        if name in self.path_channels:
            return self.path_channels[name]
        return super().channel(name)

    def has(self, name: str) -> bool:
        return name in self.path_channels or super().has(name)

    @property
    def columns(self) -> list[str]:
        return super().columns + list(self.path_channels)

    def units(self) -> dict[str, str]:
        return {**super().units(), **{k: PATH_CHANNELS[k] for k in self.path_channels}}

    def summary(self) -> dict:
        return {**super().summary(), "driving": self.driving}

    def input_files(self) -> list:
        return self.driven.files() if self.driven is not None else super().input_files()

    def write_into(self, tmp, marker, plots=True, renderer=None) -> None:
        super().write_into(tmp, marker, plots, renderer)
        if plots:
            from .plots import path_figures
            path_figures(self, FilePath(tmp))


def path_errors(path: Path, geometry: Geometry, joint_x: float, t, y, state_index, samples, speed) -> dict:
    """The path channels at the points (t, y): the rear axle's centre
    projected on the path near the driver's station at that time."""
    sample_t = np.array([s.t for s in samples]) if samples else np.array([0.0])
    sample_s = np.array([s.log["path_s"] for s in samples]) if samples else np.array([0.0])
    out = {k: np.zeros(len(t)) for k in PATH_CHANNELS}
    i = state_index
    for k, (tk, yk) in enumerate(zip(t, y)):
        pose = Pose(yk[i["V1_x"]], yk[i["V1_y"]], yk[i["V1_yaw"]], yk[i["gamma"]], 0.0, yk[i["V1_vx"]])
        bx, by, yaw2 = rear_axle(pose, geometry, joint_x)
        near = float(np.interp(tk, sample_t, sample_s))
        pr = path.track(bx, by, yaw2, near, behind=1.5, ahead=1.5)
        v_set = set_speed(path, speed, pr.s, pr.direction)
        for name, value in (("path_s", pr.s), ("path_lateral_error", pr.lateral),
                            ("path_heading_error", float(wrap(pr.heading_error))), ("speed_set", v_set),
                            ("speed_error", pose.v - v_set), ("rear_x", bx), ("rear_y", by)):
            out[name][k] = value
    return out


def simulate_driven(driven: DrivenScenario | str, params: ParameterSet | str | None = None,
                    backend: str = "numba", label: str = "") -> DrivenResult:
    """Run a scenario by path (a :class:`DrivenScenario`, a file or a bundled name)."""
    if not isinstance(driven, DrivenScenario):
        driven = load_driven_scenario(driven)
    scenario = driven.scenario
    model = Model.load(scenario.model)
    if not isinstance(params, ParameterSet):
        params = load_parameters(params or scenario.params or default_parameters(model), model)
    drivetrain = check_drivable(driven, model)
    geometry = Geometry.of(params)
    joint_x = float(params.get("points.articulation")[0])
    path = check_feasible(driven, geometry, model)
    check_drive(driven, path, drivetrain, params, geometry)
    if driven.placed:
        position, heading = start_pose(path, geometry, joint_x)
        scenario = replace(scenario, initial=replace(scenario.initial, position=position, heading=heading))
        driven.scenario, driven.placed = scenario, False
    v0 = scenario.initial.speed
    if v0 < 0 and path.pieces[0].direction > 0 or v0 > 0 and path.pieces[0].direction < 0:
        raise ScenarioError(f"{driven.where}: key 'initial.speed': {v0:g} m/s drives against the path's first "
                            f"segment ({'reverse' if path.pieces[0].direction < 0 else 'forward'})")
    throttle = ThrottleController.of(params) if "engine_speed_set" in model.input_names else None
    if throttle is not None and "engine_speed" not in scenario.initial.states:   # the shafts start untwisted
        states = {**scenario.initial.states, "engine_speed": throttle.ratio * v0}
        scenario = replace(scenario, initial=replace(scenario.initial, states=states))
    problem = prepare(model, params, scenario, backend=backend)
    circuit = "orbitrol" if "steering_wheel" in model.input_names else "simple"
    driver = Driver(path, geometry, driven.speed, joint_x, model.state_index, tuple(model.input_names),
                    circuit=circuit, mode=driven.mode, rate=driven.rate, throttle=throttle)
    if throttle is not None:
        driver.last["engine_speed_set"] = throttle.ratio * v0      # the hand throttle where the engine runs
    events = [e for e in (tip_over_event(model, problem.params), driver.stall.event()) if e is not None]
    loop = drive(problem, driver, scenario.duration, method=driven.method, events=events)
    solution = loop.solution
    outputs = solution.outputs()
    stats = solution.statistics.as_dict()
    stats["wall_time"] = loop.wall_time
    stats["real_time_factor"] = float((solution.t[-1] - solution.t[0]) / loop.wall_time) if loop.wall_time else None
    stats["initial_conditions_time"] = problem.initial_time
    channels = path_errors(path, geometry, joint_x, solution.t, solution.y, model.state_index, driver.samples,
                           driven.speed)
    lat, head, verr = (channels[k] for k in ("path_lateral_error", "path_heading_error", "speed_error"))
    driving = {
        "mode": driven.mode, "controller_rate_hz": driven.rate, "method": loop.method, "restarts": loop.restarts,
        "path_length_m": path.length, "followed_point": "rear axle centre",
        "final": {"station_m": float(channels["path_s"][-1]), "lateral_error_m": float(lat[-1]),
                  "heading_error_rad": float(head[-1]), "speed_error_m_s": float(verr[-1])},
        "max_abs_lateral_error_m": float(np.max(np.abs(lat))),
        "rms_lateral_error_m": float(np.sqrt(np.mean(lat**2))),
        "max_abs_heading_error_rad": float(np.max(np.abs(head))),
        "min_radius_of_mode_m": geometry.min_radius(driven.mode),
    }
    state = problem.initial
    result = DrivenResult(model, scenario, problem.params, backend, solution.t, solution.y, solution.yp, outputs,
                          solution.complete, stats, solution.failure.as_dict() if solution.failure else None,
                          initial={"settle_iterations": state.settle_iterations,
                                   "consistency_iterations": state.consistency_iterations,
                                   "residual_by_row_kind": state.max_residual},
                          constraint_residual=solution.constraint_residuals(), label=label,
                          tip_over=tipping.margin(model, problem.params, solution.t, outputs),
                          path=path, vineyard=driven.vineyard, path_channels=channels, driving=driving,
                          driven=driven)
    result.driving["swept_outline"] = swept_summary(result)
    return result


def swept_summary(run) -> dict:
    """summary.json "driving" "swept_outline": the bounding box of the tyres' swept
    outline (driving/outline.py) and, in a vineyard, how far it reaches beyond the rows' ends."""
    implement = run.driven.implement if run.driven is not None else None
    outline = run_outline(run, implement)
    out = {"parts": "the four tyres (diameter x tyre width)" + (" and the implement" if implement else ""),
           "tyre_width_m": TYRE_WIDTH, "extent_m": outline.extent(),
           "implement": None if implement is None else {"length_m": implement.length, "width_m": implement.width,
                                                        "hitch_m": implement.hitch}}
    if run.vineyard is not None:
        out.update(beyond_rows(outline, run.vineyard))
        out["headland_m"] = run.vineyard.headland
    return out


def simulate(scenario, params=None, backend: str = "numba", progress: bool = False, label: str = ""):
    """``dualsteer.simulate`` for any scenario: by path (:func:`simulate_driven`) or
    the runtime's (``runtime.simulation.simulate``)."""
    if not hasattr(scenario, "inputs") and (isinstance(scenario, DrivenScenario) or is_driven(scenario)):
        return simulate_driven(scenario, params, backend, label)
    from dualsteer.runtime.simulation import simulate as run

    return run(scenario, params, backend, progress, label)


