"""Turning and clearance diameters by the procedure of ISO 789-3: the tractor
driven on a steady circle at low speed (0.5 m/s) at full lock, to the left
and to the right, for each steering mode (front wheels only, articulation
only, both), beside the kinematic closed form from the geometry.

* The run: from rest on level ground, the speed held by the speed controller
  (:mod:`.speed`, sampled at 20 Hz), the steering systems of the mode driven
  to their stops (valve signal +-1 on the simple circuit; the other system's
  valve closed, so it stays straight), until the tractor has turned
  ``turns`` full circles; the last full circle is measured.
* Turning diameter: twice the largest radius of the wheels' centre-of-contact
  circles about their common centre (least-squares circle fits of each
  wheel's track over the last circle; the centre is their mean): the circle
  of the outer wheel, the tractor's widest track.
* Clearance diameter: twice the largest distance from that centre of a
  wheel's plan outline (its diameter, front and back edge along its heading):
  the parameter set describes no body outline or tyre width, so the wheels
  are what sweeps outermost (the front wheels' front edges).
* Closed form: the instantaneous centre of the kinematic tractor at full lock
  (:mod:`.geometry`: on the rear axle's line at 1 / kappa_B), the wheel
  centres from the geometry (kingpin offsets, hub angles from the tie bar)."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path as FilePath

import numpy as np
from dualsteer.runtime.errors import InputError, finite_number, shown
from dualsteer.runtime.files import RUN_MARKER, ParameterSet, load_scenario, output_folder
from dualsteer.runtime.solvers import prepare as prepare_problem

from .driver import Sample
from .geometry import MODES, Geometry
from .loop import drive
from .speed import SpeedController

__all__ = ["TurningCircle", "TurningStudy", "turning", "closed_form", "fit_circle"]

WHEELS = ("FL", "FR", "BL", "BR")


def fit_circle(x, y) -> tuple[float, float, float]:
    """(xc, yc, radius) of the least-squares circle through the points (Kasa's fit)."""
    A = np.column_stack([x, y, np.ones_like(x)])
    b = x**2 + y**2
    c, *_ = np.linalg.lstsq(A, b, rcond=None)
    xc, yc = c[0] / 2, c[1] / 2
    return float(xc), float(yc), float(math.sqrt(c[2] + xc**2 + yc**2))


@dataclass
class LockDriver:
    """Holds the mode's steering valves at +-1 and the speed at ``speed`` (the
    :class:`~.driver.Driver` interface of :func:`~.loop.drive`)."""

    mode: str
    side: int
    speed: float
    geometry: Geometry
    state_index: dict
    input_names: tuple
    rate: float = 20.0
    samples: list = field(default_factory=list)
    last: dict = field(default_factory=dict)

    def __post_init__(self):
        driven = sum(1 for n in WHEELS if f"T_{n}" in self.input_names)
        self.loop = SpeedController(self.geometry.mass, self.geometry.wheel_radius, wheels=driven)

    def command(self, t, y) -> Sample:
        g, d = self.geometry.split(self.mode)
        v = float(y[self.state_index["V1_vx"]])
        torque = self.loop.torque(self.speed, v, 1.0 / self.rate)
        inputs = {f"T_{n}": torque for n in WHEELS}
        inputs["valve_central"] = float(self.side) if g else 0.0
        inputs["valve_front"] = float(self.side) if d else 0.0
        sample = Sample(float(t), inputs, {"path_s": 0.0})
        self.samples.append(sample)
        return sample


def closed_form(geometry: Geometry, params: ParameterSet, mode: str) -> dict:
    """Kinematic turning and clearance diameters [m] at full left lock (symmetric to the right)."""
    gamma, delta = geometry.lock(mode)
    a, b = geometry.a, geometry.b
    g = params.get
    k = float(np.sin(gamma + delta) / (b * np.cos(gamma + delta) + a * np.cos(delta)))
    centre = np.array([0.0, 1.0 / k])                        # V2 frame, rear axle centre at the origin
    joint = np.array([b, 0.0])
    rot = lambda v, q: np.array([math.cos(q) * v[0] - math.sin(q) * v[1],      # noqa: E731
                                 math.sin(q) * v[0] + math.cos(q) * v[1]])
    hub_inner = delta / geometry.delta_max * geometry.delta_inner_max if delta else 0.0
    hub_outer = delta / geometry.delta_max * geometry.delta_outer_max if delta else 0.0
    j = np.asarray(g("points.articulation"))[:2]
    wheels = {}
    for name, hub in (("FL", hub_inner), ("FR", hub_outer)):
        king = np.asarray(g(f"points.kingpin_{name}"))[:2]
        wheel = np.asarray(g(f"bodies.V{name}.cm"))[:2]
        in_v1 = king + rot(wheel - king, hub) - j             # relative to the articulation, V1 axes
        wheels[name] = (joint + rot(in_v1, gamma), gamma + hub)
    for name in ("BL", "BR"):
        wheel = np.asarray(g(f"bodies.V{name}.cm"))[:2] - np.asarray(g("bodies.VBL.cm"))[:2] * [1, 0]
        wheels[name] = (np.array([0.0, wheel[1]]), 0.0)
    r = geometry.wheel_radius
    turning = max(float(np.linalg.norm(c - centre)) for c, _ in wheels.values())
    clearance = max(float(np.linalg.norm(c + e * r * np.array([math.cos(h), math.sin(h)]) - centre))
                    for c, h in wheels.values() for e in (1, -1))
    return {"turning_diameter": 2 * turning, "clearance_diameter": 2 * clearance, "rear_axle_radius": 1 / k}


@dataclass
class TurningCircle:
    mode: str
    side: str
    speed: float
    turning_diameter: float
    clearance_diameter: float
    closed_form_turning: float
    closed_form_clearance: float
    wall_time: float
    simulated: float
    complete: bool

    @property
    def difference(self) -> float:
        """(measured - closed form) / closed form of the turning diameter."""
        return self.turning_diameter / self.closed_form_turning - 1.0


def _circle(model, params, geometry, mode, side, speed, turns, backend) -> TurningCircle:
    r_rear = geometry.min_radius(mode)
    seconds = (turns * 2 * math.pi * (r_rear + geometry.wheelbase) + 4.0) / speed + 3.0
    scenario = load_scenario({"model": model.name, "duration": round(seconds, 2), "output_rate": 20.0,
                              "initial": {"speed": speed}, "solver": {"max_step": 0.02}})
    problem = prepare_problem(model, params, scenario, backend=backend)
    driver = LockDriver(mode, 1 if side == "left" else -1, speed, geometry, model.state_index,
                        tuple(model.input_names))
    loop = drive(problem, driver, scenario.duration)
    sol = loop.solution
    out = sol.outputs()
    names = model.output_names
    yaw = sol.y[:, model.state_index["V2_yaw"]] if "V2_yaw" in model.state_index else out[:, names.index("V2.yaw")]
    turned = np.abs(np.unwrap(yaw) - yaw[0])
    last = turned >= turned[-1] - 2 * math.pi                    # the last full circle
    tracks = {w: (out[last, names.index(f"V{w}.x")], out[last, names.index(f"V{w}.y")]) for w in WHEELS}
    fits = {w: fit_circle(*xy) for w, xy in tracks.items()}
    xc = float(np.mean([f[0] for f in fits.values()]))
    yc = float(np.mean([f[1] for f in fits.values()]))
    turning_d = 2 * max(f[2] for f in fits.values())
    r = geometry.wheel_radius
    reach = 0.0
    for w in WHEELS:
        x, y = tracks[w]
        carrier = {"FL": "VAL", "FR": "VAR"}.get(w, "V2")     # the wheel's own yaw flips as it spins
        h = out[last, names.index(f"{carrier}.yaw")]
        for e in (1, -1):
            reach = max(reach, float(np.max(np.hypot(x + e * r * np.cos(h) - xc, y + e * r * np.sin(h) - yc))))
    cf = closed_form(geometry, params, mode)
    return TurningCircle(mode, side, speed, turning_d, 2 * reach, cf["turning_diameter"], cf["clearance_diameter"],
                         loop.wall_time, float(sol.t[-1]), sol.complete and bool(turned[-1] >= 2 * math.pi))


@dataclass
class TurningStudy:
    params: ParameterSet
    circles: list
    backend: str

    def text(self) -> str:
        lines = ["mode          side   turning [m]  closed form [m]  diff    clearance [m]  closed form [m]  "
                 "wall [s]"]
        for c in self.circles:
            lines.append(f"{c.mode:<13} {c.side:<6} {c.turning_diameter:>11.3f}  {c.closed_form_turning:>15.3f}  "
                         f"{100 * c.difference:+5.2f} %  {c.clearance_diameter:>12.3f}  "
                         f"{c.closed_form_clearance:>15.3f}  {c.wall_time:>8.2f}{'' if c.complete else '  *'}")
        return "\n".join(lines)

    def as_dict(self) -> dict:
        return {"study": "turning", "procedure": "ISO 789-3: steady circle at full lock, low speed, both directions",
                "backend": self.backend, "parameters": str(self.params.path) if self.params.path else None,
                "complete": all(c.complete for c in self.circles),
                "circles": [{"mode": c.mode, "side": c.side, "speed_m_s": c.speed,
                             "turning_diameter_m": c.turning_diameter, "clearance_diameter_m": c.clearance_diameter,
                             "closed_form_turning_diameter_m": c.closed_form_turning,
                             "closed_form_clearance_diameter_m": c.closed_form_clearance,
                             "turning_difference": c.difference, "wall_time_s": c.wall_time,
                             "simulated_s": c.simulated, "complete": c.complete} for c in self.circles]}

    def write(self, out_dir, force: bool = False) -> FilePath:
        out_dir = FilePath(out_dir)
        with output_folder(out_dir, force, kind="turning", inputs=self.params.files()) as (tmp, marker):
            (tmp / "summary.json").write_text(json.dumps({**self.as_dict(), RUN_MARKER: marker}, indent=2) + "\n")
            (tmp / "turning.txt").write_text(self.text() + "\n")
        return out_dir


def turning(params: ParameterSet, modes=MODES, speed: float = 0.5, backend: str = "numba",
            turns: float = 1.5) -> TurningStudy:
    """The study on ``params`` (a tractor parameter set of the simple circuit)."""
    model = params.model
    geometry = Geometry.of(params)
    circles = [_circle(model, params, geometry, mode, side, speed, turns, backend)
               for mode in modes for side in ("left", "right")]
    return TurningStudy(params, circles, backend)


# -- the command: dualsteer turning ------------------------------------------------------------------

class TurningError(InputError):
    pass


def add_arguments(command: str, parser) -> None:
    from dualsteer.runtime.cli import FORCE_HELP
    parser.add_argument("params", nargs="?", default="vega85",
                        help="parameter file or bundled set of model tractor (simple circuit; default vega85)")
    parser.add_argument("--modes", default=",".join(MODES),
                        help=f"comma-separated steering modes (default {','.join(MODES)})")
    parser.add_argument("--speed", type=float, default=0.5, help="speed on the circle [m/s], in (0, 2] "
                                                                  "(default 0.5, ISO 789-3's low speed)")
    parser.add_argument("--backend", choices=("numba", "casadi"), default="numba", help="solver backend")
    parser.add_argument("--out", help="output folder (default results/turning): new, empty or an earlier "
                                      "output folder of turning (replaced as a whole)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)


def prepare(command: str, args):
    """Everything ``turning`` checks before it runs: the parameter set, the
    modes, the speed, the output folder; returns (parameters, modes, out)."""
    from dualsteer.runtime.files import check_output_folder, load_parameters
    from dualsteer.runtime.model import Model

    modes = [m.strip() for m in str(args.modes).split(",")]
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        raise TurningError(f"--modes: allowed a comma-separated list of {', '.join(MODES)}, got {shown(args.modes)}")
    if not finite_number(args.speed) or not 0 < args.speed <= 2.0:
        raise TurningError(f"--speed: must be a number in (0, 2] [m/s], got {shown(args.speed)}")
    params = load_parameters(args.params, Model.load("tractor"))
    out = FilePath(args.out) if args.out else FilePath("results") / "turning"
    check_output_folder(out, args.force, kind="turning", inputs=params.files())
    return params, list(dict.fromkeys(modes)), out


def run(command: str, args) -> int:
    import sys
    try:
        params, modes, out = prepare(command, args)
        study = turning(params, modes, speed=args.speed, backend=args.backend)
        print(study.text())
        study.write(out, force=args.force)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return 2
    print(f"results in {out.resolve()}")
    if not all(c.complete for c in study.circles):
        print("dualsteer: error: turning: a run stopped before its full circle (marked * above; summary.json "
              "complete = false)", file=sys.stderr)
        return 1
    return 0
