"""The vehicle of a generated model as the runtime, the studies and the
calibration see it: a small typed view (``model.vehicle``) of the manifest's
``vehicle`` section, which derive writes from what the builders record
(derive/vehicle.py).  Every table that used to name a wheel, a body or a model
family reads this instead: the wheels (name, body, side, axle, spin and tyre
states), the base body whose pose and speed start a run, the articulation and
the steering (angles, valves, the joints that move with them), the drawing and
the model's defaults (parameter set, sensor set, key channels).

A model without a vehicle section (generated before it existed) has no wheels,
no base and nothing to draw."""
from __future__ import annotations

from dataclasses import dataclass, field

LEFT, RIGHT = 1, -1


@dataclass(frozen=True)
class Wheel:
    name: str                   # prefix of its output channels: "<name>.Fz", "<name>.penetration" ...
    body: str                   # its body (pose channels "<body>.x" ...)
    carrier: str                # the body it spins on
    side: int                   # +1 left (+y), -1 right
    axle: str                   # the axle's name
    driven: bool
    spin: str                   # coordinate of its spin angle [rad]
    spin_rate: str              # its spin speed [rad/s]
    torque: str                 # its drive (+) / brake (-) torque input [N m]
    deflections: tuple[str, ...]          # tyre patch deflection states (longitudinal, lateral) [m]
    tyre: dict[str, str] = field(default_factory=dict)   # "radius", "vertical_stiffness", "contact_width" -> key

    def channel(self, what: str) -> str:
        """The name of this wheel's output ``what`` (``Fz``, ``alpha`` ...)."""
        return f"{self.name}.{what}"


@dataclass(frozen=True)
class Base:
    """The body free in space: the names of its coordinates and speeds by meaning
    (position of its reference point in the world, z-y-x angles; velocity and
    angular velocity in body axes)."""
    body: str
    x: str
    y: str
    z: str
    yaw: str
    pitch: str
    roll: str
    vx: str
    vy: str
    vz: str
    wx: str
    wy: str
    wz: str

    def channel(self, what: str) -> str:
        """The body's pose output ``what`` (``x``, ``yaw`` ...)."""
        return f"{self.body}.{what}"


@dataclass(frozen=True)
class Subsystem:
    """An articulation or a steering: its angles (the first one is the one a
    driver or a study holds), their rates, the valve input that drives it (None
    when the circuit has none of its own), its cylinders and every coordinate
    and speed that moves with it."""
    angles: tuple[str, ...]
    rates: tuple[str, ...]
    valve: str | None
    cylinders: tuple[str, ...]
    coordinates: tuple[str, ...]
    speeds: tuple[str, ...]

    @property
    def angle(self) -> str:
        return self.angles[0]

    @property
    def rate(self) -> str:
        return self.rates[0]


@dataclass(frozen=True)
class Drawing:
    """Which design points (parameter keys without ``points.``) each frame, hub
    and link body carries; the wheels to draw (body -> wheel name); the body
    the camera follows."""
    frames: dict[str, tuple[str, ...]] = field(default_factory=dict)
    wheels: dict[str, str] = field(default_factory=dict)
    hubs: dict[str, tuple[str, ...]] = field(default_factory=dict)
    links: dict[str, tuple[str, str]] = field(default_factory=dict)
    follow: str | None = None


@dataclass(frozen=True)
class Vehicle:
    base: Base | None
    wheels: tuple[Wheel, ...]
    articulation: Subsystem | None
    steering: Subsystem | None
    drawing: Drawing
    channels: tuple[str, ...]           # what a summary shows first (sensitivity plots)
    parameters: str | None              # default parameter set (bundled name or path in the model folder)
    sensors: str | None                 # default sensor set (bundled name or path in the model folder)

    @property
    def axles(self) -> dict[str, tuple[Wheel, ...]]:
        """The wheels by axle, axles front to rear (in the order of their first wheel)."""
        out: dict[str, list[Wheel]] = {}
        for w in self.wheels:
            out.setdefault(w.axle, []).append(w)
        return {a: tuple(ws) for a, ws in out.items()}

    @property
    def sides(self) -> dict[int, tuple[Wheel, ...]]:
        """The wheels by side (+1 left, -1 right)."""
        return {s: tuple(w for w in self.wheels if w.side == s) for s in (LEFT, RIGHT)
                if any(w.side == s for w in self.wheels)}

    @property
    def front_axle(self) -> tuple[Wheel, ...]:
        return next(iter(self.axles.values()), ())

    @property
    def rear_axle(self) -> tuple[Wheel, ...]:
        return list(self.axles.values())[-1] if self.wheels else ()

    def wheel(self, name: str) -> Wheel:
        return next(w for w in self.wheels if w.name == name)

    @property
    def angles(self) -> tuple[str, ...]:
        """Articulation angle, then the steer angles (the states a plot of angles shows)."""
        return tuple(a for sub in (self.articulation, self.steering) if sub for a in sub.angles)

    @property
    def bodies(self) -> tuple[str, ...]:
        """The bodies a plot of positions shows: the frames, then the wheels."""
        return (*self.drawing.frames, *(w.body for w in self.wheels))


def _subsystem(data: dict | None) -> Subsystem | None:
    if not data:
        return None
    return Subsystem(tuple(data["angles"]), tuple(data["rates"]), data.get("valve"), tuple(data["cylinders"]),
                     tuple(data["coordinates"]), tuple(data["speeds"]))


def vehicle_of(manifest: dict) -> Vehicle:
    """The typed view of a manifest's ``vehicle`` section."""
    data = manifest.get("vehicle") or {}
    wheels = tuple(Wheel(w["name"], w["body"], w["carrier"], int(w["side"]), w["axle"], bool(w["driven"]),
                         w["spin"], w["spin_rate"], w["torque"], tuple(w["deflections"]), dict(w["tyre"]))
                   for w in data.get("wheels", ()))
    base = Base(**data["base"]) if data.get("base") else None
    drawn = data.get("drawing") or {}
    drawing = Drawing(frames={b: tuple(p) for b, p in drawn.get("frames", {}).items()},
                      wheels={w.body: w.name for w in wheels},
                      hubs={b: tuple(p) for b, p in drawn.get("hubs", {}).items()},
                      links={b: (p[0], p[1]) for b, p in drawn.get("links", {}).items()},
                      follow=drawn.get("follow"))
    return Vehicle(base, wheels, _subsystem(data.get("articulation")), _subsystem(data.get("steering")),
                   drawing, tuple(data.get("channels", ())), data.get("parameters"), data.get("sensors"))
