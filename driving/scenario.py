"""Scenarios by path: the scenario keys ``[path]`` or ``[vineyard]``,
``[speed]`` and ``[driver]`` beside a scenario's usual keys, declared like
them (``dualsteer.runtime.files`` schema: one-line errors naming file, key
and what is allowed) and checked against the vehicle before anything runs:
a path tighter than the steering mode turns is refused naming where.

The other keys are a scenario (``runtime.files.scenario_from_table``); the
driver sets the inputs it commands (the wheel torques and the valves or the
steering wheel), so a scenario by path may not give them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Annotated, Literal

import msgspec
from dualsteer.runtime.files import (
    Fault,
    Scenario,
    ScenarioError,
    Table,
    integer,
    number,
    read_toml,
    resolve,
    resolve_near,
    scenario_from_table,
    text,
    validate,
)

from .detect import DRIVING_KEYS, is_driven
from .driver import SpeedProfile
from .geometry import MODES, Geometry
from .loop import METHODS
from .outline import Implement
from .path import Path, arc, clothoid, line
from .vineyard import TURNS, Vineyard
from .waypoints import fillet_path, read_waypoints

__all__ = ["DRIVING_KEYS", "ImplementTable", "DrivenScenario", "is_driven", "load_driven_scenario", "driven_from_table",
           "check_feasible", "CONTROLLED"]

CONTROLLED = ("T_FL", "T_FR", "T_BL", "T_BR", "valve_central", "valve_front", "steering_wheel")


class Segment(Table, tag_field="kind"):
    """A piece of ``[path] segments``; ``kind`` names which."""


class LineSegment(Segment, tag="line"):
    unknown = "not a field of a line segment"
    required = "required for a line segment"
    length: Annotated[float, number(gt=0, le=1e5, unit="m", doc="length")]
    reverse: Annotated[bool, msgspec.Meta(description="driven in reverse",
                                          extra={"allowed": "must be true or false"})] = False

    def piece(self):
        return line(self.length, -1 if self.reverse else 1)


class ArcSegment(Segment, tag="arc"):
    unknown = "not a field of an arc segment"
    required = "required for an arc segment"
    radius: Annotated[float, number(gt=0, le=1e5, unit="m", doc="radius")]
    angle: Annotated[float, number(ge=-100, le=100, unit="rad", doc="angle turned, + to the left")]
    reverse: Annotated[bool, msgspec.Meta(description="driven in reverse",
                                          extra={"allowed": "must be true or false"})] = False

    def check(self, context):
        if self.angle == 0.0:
            raise Fault("angle", "must not be 0 [rad] (+ turns left, - right)")

    def piece(self):
        return arc(self.radius, self.angle, -1 if self.reverse else 1)


class ClothoidSegment(Segment, tag="clothoid"):
    unknown = "not a field of a clothoid segment"
    required = "required for a clothoid segment"
    length: Annotated[float, number(gt=0, le=1e5, unit="m", doc="length")]
    curvature_start: Annotated[float, number(ge=-100, le=100, unit="1/m", doc="curvature at its start")]
    curvature_end: Annotated[float, number(ge=-100, le=100, unit="1/m", doc="curvature at its end")]
    reverse: Annotated[bool, msgspec.Meta(description="driven in reverse",
                                          extra={"allowed": "must be true or false"})] = False

    def piece(self):
        return clothoid(self.length, self.curvature_start, self.curvature_end, -1 if self.reverse else 1)


SEGMENT = LineSegment | ArcSegment | ClothoidSegment


class PathTable(Table):
    """``[path]``: segments, or waypoints from a CSV file."""
    start: Annotated[tuple[float, float], msgspec.Meta(
        description="world x, y of the path's start", extra={"allowed": "must be [x, y] in m"})] = (0.0, 0.0)
    heading: Annotated[float, number(ge=-100, le=100, unit="rad", doc="the path's direction at its start")] = 0.0
    segments: Annotated[list[SEGMENT], msgspec.Meta(
        description="the pieces, in order: tables with kind = line, arc or clothoid",
        extra={"allowed": "must be a list of tables with kind = line, arc or clothoid"})] | msgspec.UnsetType \
        = msgspec.UNSET
    csv: Annotated[str, text("must be a file name (string)", "waypoints: a CSV file with columns x, y [m]")] \
        | msgspec.UnsetType = msgspec.UNSET
    corner_radius: Annotated[float, number(gt=0, le=1e4, unit="m", doc="the arcs that round the waypoints' "
                                                                        "corners")] = 3.0

    def check(self, context):
        if (self.segments is msgspec.UNSET) == (self.csv is msgspec.UNSET):
            raise Fault("segments", "give either segments or csv (a waypoint file)")
        if self.segments is not msgspec.UNSET and not self.segments:
            raise Fault("segments", "must hold at least one segment")


class VineyardTable(Table):
    """``[vineyard]``: a block of rows and the turns between them (docs/driving.md)."""
    spacing: Annotated[float, number(gt=0, le=100, unit="m", doc="distance between rows")]
    length: Annotated[float, number(gt=0, le=1e4, unit="m", doc="length of a row")]
    rows: Annotated[int, integer(ge=2, le=1000, doc="rows driven")] = 2
    headland: Annotated[float, number(gt=0, le=1e3, unit="m", doc="width of the headland beyond the rows")] = 6.0
    turn: Annotated[Literal["U", "omega", "three_point"], msgspec.Meta(
        description="the headland turn", extra={"allowed": "must be one of U, omega, three_point"})] = "U"
    radius: Annotated[float, number(gt=0, le=1e3, unit="m", doc="turn radius (default for U: skip x spacing "
                                                                "/ 2; else the mode's smallest x 1.2)")] \
        | msgspec.UnsetType = msgspec.UNSET
    skip: Annotated[int, integer(ge=1, le=100, doc="turn into the row this many over")] = 1


class SpeedTable(Table):
    """``[speed]``: the set speed, or a profile of it along the path."""
    set: Annotated[float, number(gt=0, le=20, unit="m/s", doc="set speed (the path's direction gives the "
                                                              "sign)")] | msgspec.UnsetType = msgspec.UNSET
    stations: Annotated[list[Annotated[float, number(ge=0)]], msgspec.Meta(
        description="stations of a speed profile [m], increasing",
        extra={"allowed": "must be a list of numbers >= 0 [m]"})] | msgspec.UnsetType = msgspec.UNSET
    speeds: Annotated[list[Annotated[float, number(gt=0, le=20)]], msgspec.Meta(
        description="the set speeds at those stations [m/s], linear between",
        extra={"allowed": "must be a list of numbers in (0, 20] [m/s]"})] | msgspec.UnsetType = msgspec.UNSET
    decel: Annotated[float, number(gt=0, le=10, unit="m/s^2", doc="braking for a change of direction")] = 0.5

    def check(self, context):
        if self.set is msgspec.UNSET and self.stations is msgspec.UNSET:
            raise Fault("set", "required: a set speed [m/s] (or stations and speeds)")
        if self.set is not msgspec.UNSET and self.stations is not msgspec.UNSET:
            raise Fault("stations", "give either set or stations and speeds")
        if self.stations is not msgspec.UNSET:
            if self.speeds is msgspec.UNSET or len(self.speeds) != len(self.stations) or not self.stations:
                raise Fault("speeds", "must be a list as long as stations (one speed [m/s] per station)")
            if any(b <= a for a, b in zip(self.stations, self.stations[1:])):
                raise Fault("stations", "must be strictly increasing")
        elif self.speeds is not msgspec.UNSET:
            raise Fault("speeds", "only with stations")

    def profile(self) -> SpeedProfile:
        if self.set is not msgspec.UNSET:
            return SpeedProfile((0.0,), (float(self.set),), self.decel)
        return SpeedProfile(tuple(self.stations), tuple(self.speeds), self.decel)


class DriverTable(Table):
    """``[driver]``: the controller's rate and the steering mode."""
    rate: Annotated[float, number(ge=1, le=1000, unit="Hz", doc="samples per second")] = 20.0
    mode: Annotated[Literal["both", "front", "articulation"], msgspec.Meta(
        description="steering mode", extra={"allowed": "must be one of both, front, articulation"})] = "both"
    method: Annotated[Literal["auto", "restart", "stepping"], msgspec.Meta(
        description="how the solver is sampled (auto: stepping on numba, restart on casadi)",
        extra={"allowed": "must be one of auto, restart, stepping"})] = "auto"


class ImplementTable(Table):
    """``[implement]``: a rigidly mounted implement behind the rear frame."""
    length: Annotated[float, number(gt=0, le=20, unit="m", doc="length along the rear frame")]
    width: Annotated[float, number(gt=0, le=20, unit="m", doc="width, centred on the rear frame's axis")]
    hitch: Annotated[float, number(ge=0, le=10, unit="m", doc="rear axle's centre to the implement's front "
                                                              "edge")] = 0.7

    def implement(self) -> Implement:
        return Implement(self.length, self.width, self.hitch)


class DrivenTable(Table, kw_only=True):
    """The keys a scenario by path adds to a scenario (docs/driving.md)."""
    path: PathTable | msgspec.UnsetType = msgspec.UNSET
    vineyard: VineyardTable | msgspec.UnsetType = msgspec.UNSET
    speed: SpeedTable
    driver: DriverTable = DriverTable()
    implement: ImplementTable | msgspec.UnsetType = msgspec.UNSET

    def check(self, context):
        if (self.path is msgspec.UNSET) == (self.vineyard is msgspec.UNSET):
            raise Fault("path", "give exactly one of [path] and [vineyard] (the path to drive)")


assert DRIVING_KEYS == DrivenTable.__struct_fields__ and MODES and METHODS and TURNS


@dataclass
class DrivenScenario:
    """A scenario with a path to drive: ``scenario`` (the usual keys), the
    ``path`` (and the ``vineyard`` it came from), ``speed``, the driver's
    ``rate`` [Hz], ``mode`` and ``method``; ``where`` the file; ``placed``:
    the start pose is to be taken from the path (no [initial] position);
    ``csv``: the waypoint file, if any."""

    scenario: Scenario
    path: Path
    vineyard: Vineyard | None
    speed: SpeedProfile
    rate: float
    mode: str
    method: str
    where: str
    placed: bool
    csv: FilePath | None = None
    implement: Implement | None = None        # a mounted implement: in the swept outline only

    @property
    def name(self) -> str:
        return self.scenario.name

    def files(self) -> list:
        return self.scenario.files() + ([self.csv] if self.csv is not None else [])


def load_driven_scenario(source) -> DrivenScenario:
    if isinstance(source, dict):
        return driven_from_table(source)
    path = resolve(source, "scenarios")
    return driven_from_table(read_toml(path, ScenarioError), path)


def driven_from_table(table: dict, file: FilePath | None = None) -> DrivenScenario:
    where = str(file) if file else "<scenario>"
    base = file.parent if file else FilePath.cwd()
    rest = {k: v for k, v in table.items() if k not in DRIVING_KEYS}
    inputs = rest.get("inputs", {})
    if isinstance(inputs, dict):
        for name in inputs:
            if name in CONTROLLED:
                raise ScenarioError(f"{where}: key 'inputs.{name}': set by the driver of a scenario by path; "
                                    f"allowed: the other inputs")
    scenario = scenario_from_table(rest, file)
    keys = validate({k: table[k] for k in DRIVING_KEYS if k in table}, DrivenTable, where, ScenarioError)
    driver = keys.driver
    vineyard = None
    csv_file = None
    if keys.path is not msgspec.UNSET:
        p = keys.path
        if p.segments is not msgspec.UNSET:
            path = Path([s.piece() for s in p.segments], p.start, p.heading)
        else:
            csv_file = resolve_near(base, p.csv, "scenarios")
            points = read_waypoints(csv_file, ScenarioError)
            try:
                path, _ = fillet_path(points, p.corner_radius)
            except ValueError as exc:
                n = int(exc.args[0])
                raise ScenarioError(f"{csv_file}: line {n + 2}: the corner there leaves no room for its arc "
                                    f"of corner_radius {p.corner_radius:g} m between its neighbours; allowed: "
                                    f"waypoints further apart or a smaller [path] corner_radius") from None
    else:
        v = keys.vineyard
        vineyard = Vineyard(v.spacing, v.length, v.rows, v.headland, v.turn,
                            None if v.radius is msgspec.UNSET else v.radius, v.skip)
    placed = not (isinstance(rest.get("initial"), dict) and ("position" in rest["initial"]
                                                             or "heading" in rest["initial"]))
    driven = DrivenScenario(scenario, path if vineyard is None else None, vineyard, keys.speed.profile(),
                            driver.rate, driver.mode, driver.method, where, placed, csv_file,
                            None if keys.implement is msgspec.UNSET else keys.implement.implement())
    return driven


def check_feasible(driven: DrivenScenario, geometry: Geometry, model) -> Path:
    """The path, checked against the vehicle before running: every piece no
    tighter than the mode turns the rear axle's centre (one line naming where
    and why); a vineyard's turn built with the mode's turning radius when it
    gives none.  Sets the start pose on the path when the scenario gives none."""
    where, mode = driven.where, driven.mode
    if "steering_wheel" in model.input_names and mode != "both":
        raise ScenarioError(f"{where}: key 'driver.mode': model {model.name} steers the front wheels by the "
                            f"orbitrol and its controller makes the articulation follow them; allowed: both, "
                            f"got {mode}")
    r_min = geometry.min_radius(mode)
    if driven.vineyard is not None:
        v = driven.vineyard
        if v.radius is None and v.pattern != "U":
            v = Vineyard(v.spacing, v.length, v.rows, v.headland, v.pattern, round(1.2 * r_min, 3), v.skip)
        try:
            driven.path = v.path()
        except ValueError as exc:
            raise ScenarioError(f"{where}: key 'vineyard': {exc}") from None
        driven.vineyard = v
    path = driven.path
    k_max = geometry.max_curvature(mode)
    for j, piece in enumerate(path.pieces):
        k = max(abs(piece.k0), abs(piece.k1))
        if k > k_max * (1 + 1e-9):
            key = "vineyard" if driven.vineyard is not None else "path"
            shape = f"has radius {1 / k:.3g} m" if piece.kind == "arc" else f"reaches radius {1 / k:.3g} m"
            raise ScenarioError(f"{where}: key '{key}': {path.describe(j)} {shape}; {mode} steering turns the "
                                f"rear axle's centre no tighter than {r_min:.3g} m (radius)")
    return path


def start_pose(path: Path, geometry: Geometry, joint_x: float) -> tuple[tuple[float, float], float]:
    """The front frame's (x, y) [m] and yaw [rad] with the rear axle's centre at
    the path's start, straight (gamma = 0), facing the way it drives."""
    x, y, t, _k, direction = path.pose_at(0.0)
    yaw = t if direction > 0 else t + math.pi
    reach = geometry.b - joint_x           # rear axle to the front frame's reference point
    return (x + reach * math.cos(yaw), y + reach * math.sin(yaw)), float(math.remainder(yaw, 2 * math.pi))
