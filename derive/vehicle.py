"""The vehicle as the runtime, the studies and the calibration need to know it:
the manifest's ``vehicle`` section.

The builders record it while they build (:class:`VehicleSketch`, ``asm.vehicle``):

* the *base*: the body free in space whose pose and speed start a run
  (:meth:`Assembly.add_free_body`), with the names of its six coordinates and
  six speeds by meaning (``x`` ... ``roll``, ``vx`` ... ``wz``);
* the wheels (:func:`derive.tyres.wheel`): wheel name (the prefix of its output
  channels ``<wheel>.Fz`` ...), body, carrier, side (+1 left, -1 right), axle
  (a name; axles in the order of their first wheel, front to rear), whether
  it is driven, its spin coordinate and speed, drive-torque input, the tyre
  patch deflection states and the parameter keys of its tyre;
* the articulation and the steering: their angles (coordinates), the valve
  input that drives them (kept only where the circuit has it) and every joint
  coordinate that moves with them (their joints' and their cylinders');
* the drawing: which design points each frame, hub and link body carries.

:func:`section` turns a sketch (:func:`record`, plain data kept with the
mechanics part) into the manifest section, adding what the model spec says
(default parameter set and sensor set) and the key channels of the vehicle
(what a plot of sensitivities shows first).  Nothing here knows a particular
vehicle.
"""
from __future__ import annotations

from dataclasses import dataclass, field

BASE_COORDINATES = ("x", "y", "z", "yaw", "pitch", "roll")
BASE_SPEEDS = ("vx", "vy", "vz", "wx", "wy", "wz")
SIDES = (1, -1)                       # +1 left (+y), -1 right


@dataclass
class Subsystem:
    """An articulation or a steering: its angles, the valve input that drives it,
    and the joints and cylinders that move with it (their coordinates are found
    when the sketch is recorded)."""

    angles: tuple[str, ...]
    valve: str | None
    joints: tuple[str, ...] = ()
    cylinders: tuple[str, ...] = ()


@dataclass
class VehicleSketch:
    """What a builder says about its vehicle beyond the equations (see the module
    docstring); point names are parameter keys without ``points.``."""

    base: str | None = None
    base_states: dict[str, str] = field(default_factory=dict)    # meaning -> coordinate or speed
    frames: dict[str, tuple[str, ...]] = field(default_factory=dict)
    hubs: dict[str, tuple[str, ...]] = field(default_factory=dict)
    links: dict[str, tuple[str, str]] = field(default_factory=dict)
    articulation: Subsystem | None = None
    steering: Subsystem | None = None

    def set_base(self, body: str, coordinates, speeds) -> None:
        if self.base is not None:
            raise ValueError(f"vehicle: a second body free in space ({body}; the base is {self.base})")
        self.base = body
        self.base_states = {**{m: s.name for m, s in zip(BASE_COORDINATES, coordinates)},
                            **{m: s.name for m, s in zip(BASE_SPEEDS, speeds)}}

    def draw_frame(self, body: str, *points: str) -> None:
        """A frame, drawn as a box spanning these design points (and its mass centre)."""
        self.frames[body] = tuple(points)

    def draw_hub(self, body: str, kingpin: str, *arms: str) -> None:
        """A steering hub, drawn as a tube along its kingpin with arms to these points."""
        self.hubs[body] = (kingpin, *arms)

    def draw_link(self, body: str, a: str, b: str) -> None:
        """A link (tie bar), drawn as a tube between its two pins."""
        self.links[body] = (a, b)

    def set_articulation(self, angle: str, valve: str | None, joints=(), cylinders=()) -> None:
        self.articulation = Subsystem((angle,), valve, (angle, *joints), tuple(cylinders))

    def set_steering(self, angles, valve: str | None, joints=(), cylinders=()) -> None:
        self.steering = Subsystem(tuple(angles), valve, (*angles, *joints), tuple(cylinders))


def _group(asm, sub: Subsystem) -> tuple[list[str], list[str]]:
    """Coordinates and speeds of the joints of ``sub`` and of its cylinders' joints."""
    bodies = {b for c in sub.cylinders for b in asm.cylinders[c].bodies}
    coordinates, speeds = [], []
    for joint in asm.system.joints:
        if joint.name in sub.joints or joint.child.name in bodies:
            coordinates += [q.name for q in joint.coordinates]
            speeds += [u.name for u in joint.speeds]
    missing = [j for j in sub.joints if j not in coordinates]
    if missing:
        raise ValueError(f"{asm.name}: vehicle: no joint {missing[0]!r}")
    return coordinates, speeds


def _subsystem(asm, sub: Subsystem | None) -> dict | None:
    if sub is None:
        return None
    coordinates, speeds = _group(asm, sub)
    rate = dict(zip(coordinates, speeds))
    return {"angles": list(sub.angles), "rates": [rate[a] for a in sub.angles], "valve": sub.valve,
            "cylinders": list(sub.cylinders), "coordinates": coordinates, "speeds": speeds}


def _key(asm, symbol) -> str:
    return asm.params.info(symbol.name).key


def _wheel(asm, name: str, w: dict) -> dict:
    return {"name": name, "body": w["body"].name, "carrier": w["carrier"].name, "side": w["side"],
            "axle": w["axle"], "driven": w["driven"], "spin": w["joint"].coordinates[0].name,
            "spin_rate": w["joint"].speeds[0].name, "torque": w["torque"].name,
            "deflections": [s.name for s in w["deflections"]],
            "tyre": {k: _key(asm, s) for k, s in w["tyre"].items()}}


def record(asm) -> dict:
    """The sketch of ``asm`` (a mechanics stage) as plain data: what the mechanics
    part keeps (derive/mechanics_part.py) and :func:`section` completes."""
    sketch: VehicleSketch = asm.vehicle
    for body in [*sketch.frames, *sketch.hubs, *sketch.links]:
        if body not in asm.bodies:
            raise ValueError(f"{asm.name}: vehicle drawing: no body {body!r}")
    keys = {i.key for i in asm.params.infos()}
    points = [p for group in (sketch.frames, sketch.hubs, sketch.links) for ps in group.values() for p in ps]
    unknown = [p for p in points if f"points.{p}" not in keys]
    if unknown:
        raise ValueError(f"{asm.name}: vehicle drawing: no design point {unknown[0]!r}")
    base = {"body": sketch.base, **sketch.base_states} if sketch.base else None
    follow = sketch.base or next(iter(sketch.frames), None)
    return {
        "base": base,
        "wheels": [_wheel(asm, name, w) for name, w in asm.wheels.items()],
        "articulation": _subsystem(asm, sketch.articulation),
        "steering": _subsystem(asm, sketch.steering),
        "drawing": {"frames": {b: list(p) for b, p in sketch.frames.items()},
                    "hubs": {b: list(p) for b, p in sketch.hubs.items()},
                    "links": {b: list(p) for b, p in sketch.links.items()},
                    "follow": follow},
    }


def key_channels(vehicle: dict, channels: set[str]) -> list[str]:
    """What a summary of the vehicle shows first (the default channels of a plot of
    sensitivities): articulation and steer angle, the base's heading and position,
    the cap-side pressure of the first cylinder that drives them; those the
    model has."""
    wanted = []
    cylinders = []
    for sub in (vehicle["articulation"], vehicle["steering"]):
        if sub:
            wanted.append(sub["angles"][0])
            cylinders += sub["cylinders"]
    base = vehicle["base"]
    if base:
        wanted += [f"{base['body']}.{a}" for a in ("yaw", "x", "y")]
    if cylinders:
        wanted.append(f"p_{cylinders[0]}_A")
    return [c for c in wanted if c in channels]


def section(vehicle: dict, inputs: list[str], channels: set[str], parameters: str, sensors: str) -> dict:
    """The manifest's ``vehicle`` section: the mechanics' record with the valves the
    circuit does not have dropped, the key channels and the model's defaults."""
    out = dict(vehicle)
    for name in ("articulation", "steering"):
        sub = out[name]
        if sub is not None and sub["valve"] not in inputs:
            out[name] = {**sub, "valve": None}
    out["channels"] = key_channels(vehicle, channels)
    out["parameters"] = parameters
    out["sensors"] = sensors
    return out
