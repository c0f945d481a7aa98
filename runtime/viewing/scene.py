"""What the 3D animation and the vehicle outlines draw: simple shapes fixed in
the bodies (boxes for the frames, wheels, tubes for hubs, tie bar and
cylinders), sized from the run's parameter set, plus every body's pose per
frame.  The drawing is not physics: its only free choices (frame width and
height, tyre width, tube radii) are the constants below."""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model import Model, ModelError
from ..vehicle import Drawing, Vehicle
from .pose import body_pose, contact_point, quaternion

# Drawing constants [m] and colours.
FRAME_HALF_HEIGHT = 0.22
FRAME_WIDTH_OF_TRACK = 0.55     # frame box width as a fraction of the kingpin track
TYRE_WIDTH = 0.28
LINK_RADIUS = 0.018
PIN_RADIUS = 0.03
BARREL_WALL = 0.008
EYE = 0.04                      # rod eye / barrel bottom beyond the pins
FRAME_COLOURS = ("#d62728", "#1f5fbf")     # the frames in the drawing's order (then OTHER_FRAME)
OTHER_FRAME = "#9467bd"
COLOURS = {"wheel": "#262626", "hub": "#7f7f7f", "link": "#e3b505", "barrel": "#404040", "rod": "#c8c8c8",
           "pin": "#111111"}
DEFAULT_TRACK = 0.4             # [m] without hubs or wheels to measure it


class SceneError(InputError):
    pass


def run_vehicle(run) -> Vehicle:
    """The vehicle of a run's model (runtime/vehicle.py): a Result's model, or the
    model a run folder names."""
    model = getattr(run, "model", None)
    if model is None:
        try:
            model = Model.load(run.model_name)
        except ModelError as exc:
            raise SceneError(f"run {run.label!r}: its model is not available ({exc})") from None
    return model.vehicle


def drawing_for(run) -> Drawing:
    drawing = run_vehicle(run).drawing
    if not drawing.frames:
        raise SceneError(f"model {run.model_name!r} has no 3D drawing (its vehicle has no frames; "
                         "derive/vehicle.py)")
    return drawing


def frame_colour(drawing: Drawing, body: str) -> str:
    k = list(drawing.frames).index(body)
    return FRAME_COLOURS[k] if k < len(FRAME_COLOURS) else OTHER_FRAME


def _local(run, body, point):
    return (np.asarray(point, dtype=float) - run.param(f"bodies.{body}.cm")).tolist()


def frame_box(run, drawing: Drawing, body: str) -> dict:
    """A box centred on the frame's mass centre, long enough to reach all its
    joints, as wide as a fraction of the kingpin track (or the joints' spread)."""
    cm = run.param(f"bodies.{body}.cm")
    pts = np.array([run.param(f"points.{k}") for k in drawing.frames[body]] + [cm])
    half = np.max(np.abs(pts - cm), axis=0)
    track = _track(run, drawing)
    width = max(FRAME_WIDTH_OF_TRACK * track, 2 * half[1], 0.2)
    return {"body": body, "kind": "box", "center": [0.0, 0.0, 0.0],
            "size": [max(2 * half[0], 0.3), width, 2 * FRAME_HALF_HEIGHT],
            "color": frame_colour(drawing, body), "opacity": 0.35}


def _track(run, drawing: Drawing) -> float:
    """Lateral spread [m] of the hubs' kingpins (or else of the wheel centres)."""
    try:
        if drawing.hubs:
            ys = [run.param(f"points.{kingpin}")[1] for kingpin, *_ in drawing.hubs.values()]
        else:
            ys = [run.param(f"bodies.{body}.cm")[1] for body in drawing.wheels]
    except KeyError:
        return DEFAULT_TRACK
    return float(max(ys) - min(ys)) if len(ys) > 1 else DEFAULT_TRACK


def _tube(body, a, b, radius, colour, opacity=1.0):
    return {"body": body, "kind": "tube", "from": a, "to": b, "radius": radius, "color": colour,
            "opacity": opacity}


def _cylinder_names(run) -> list[str]:
    return [name[4:] for name in run.channels if name.startswith("cyl_")]


def shapes(run) -> list[dict]:
    """Every shape of the drawing, in body coordinates relative to the mass centre."""
    drawing = drawing_for(run)
    out = []
    for body, points in drawing.frames.items():
        out.append(frame_box(run, drawing, body))
        for key in points:
            out.append({"body": body, "kind": "sphere", "center": _local(run, body, run.param(f"points.{key}")),
                        "radius": PIN_RADIUS, "color": COLOURS["pin"]})
    for wheel in run_vehicle(run).wheels:
        out.append({"body": wheel.body, "kind": "wheel", "center": [0.0, 0.0, 0.0],
                    "radius": run.param(wheel.tyre["radius"]), "width": TYRE_WIDTH, "color": COLOURS["wheel"]})
    for body, (kingpin, *arms) in drawing.hubs.items():
        k = np.asarray(run.param(f"points.{kingpin}"), dtype=float)
        top, bottom = _local(run, body, k + [0, 0, 0.12]), _local(run, body, k - [0, 0, 0.12])
        out.append(_tube(body, bottom, top, 1.5 * LINK_RADIUS, COLOURS["hub"]))
        out.append(_tube(body, _local(run, body, k), [0.0, 0.0, 0.0], LINK_RADIUS, COLOURS["hub"]))
        for arm in arms:
            out.append(_tube(body, _local(run, body, k), _local(run, body, run.param(f"points.{arm}")),
                             LINK_RADIUS, COLOURS["hub"]))
    for body, (a, b) in drawing.links.items():
        out.append(_tube(body, _local(run, body, run.param(f"points.{a}")),
                         _local(run, body, run.param(f"points.{b}")), LINK_RADIUS, COLOURS["link"]))
    for c in _cylinder_names(run):
        out.extend(cylinder_shapes(run, c))
    return out


def cylinder_shapes(run, c: str) -> list[dict]:
    """Barrel (body ``<c>A``) from its pin towards the rod pin, rod (body
    ``<c>B``) from its pin into the barrel: they telescope with the stroke."""
    pa = np.asarray(run.param(f"points.{c}_barrel"), dtype=float)
    pb = np.asarray(run.param(f"points.{c}_rod"), dtype=float)
    axis = (pb - pa) / np.linalg.norm(pb - pa)
    closed, stroke = run.param(f"cylinders.{c}.closed_length"), run.param(f"cylinders.{c}.stroke")
    barrel_len = max(closed - EYE, 0.5 * closed)
    rod_len = stroke + EYE
    bore, rod = run.param(f"cylinders.{c}.bore"), run.param(f"cylinders.{c}.rod_diameter")
    return [_tube(f"{c}A", _local(run, f"{c}A", pa), _local(run, f"{c}A", pa + barrel_len * axis),
                  bore / 2 + BARREL_WALL, COLOURS["barrel"]),
            _tube(f"{c}B", _local(run, f"{c}B", pb), _local(run, f"{c}B", pb - rod_len * axis),
                  rod / 2, COLOURS["rod"])]


def bodies_drawn(shape_list) -> list[str]:
    return sorted({s["body"] for s in shape_list})


def wheel_tracks(run) -> dict[str, np.ndarray]:
    """Contact-point traces (N, 3) of the wheels, by wheel name."""
    return {w.name: contact_point(run, w.body, run.param(w.tyre["radius"])) for w in run_vehicle(run).wheels}


def driving_summary(run) -> dict:
    """The "driving" section of a run by path (docs/driving.md), or {}."""
    driving = getattr(run, "driving", None)
    if driving is None:
        summary = getattr(run, "summary", None)
        driving = summary.get("driving") if isinstance(summary, dict) else None
    return driving if isinstance(driving, dict) else {}


def is_driven_run(run) -> bool:
    """A run by path (its summary has a "driving" section)."""
    return bool(driving_summary(run))


def rectangles(cx, cy, heading, length: float, width: float) -> np.ndarray:
    """(n, 4, 2) corners of rectangles centred on (cx, cy), ``length`` along
    ``heading`` [rad] and ``width`` across: ahead left, ahead right, behind
    right, behind left (around the rectangle)."""
    cx, cy, heading = (np.asarray(a, dtype=float) for a in (cx, cy, heading))
    c, s = np.cos(heading), np.sin(heading)
    out = np.empty((len(cx), 4, 2))
    for k, (u, v) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1))):
        du, dv = u * length / 2, v * width / 2
        out[:, k, 0] = cx + du * c - dv * s
        out[:, k, 1] = cy + du * s + dv * c
    return out


def plan_outline(run, tyre_width: float = TYRE_WIDTH, implement: dict | None = None) -> dict[str, np.ndarray]:
    """The plan outline of a run at every output time, by part: ``wheel <name>``
    -> (n, 4, 2) corners [m] of each tyre's plan rectangle (its diameter along
    its carrier's heading, ``tyre_width`` across, about the wheel's centre), for
    the wheels of the vehicle description whose pose channels the run has; with
    ``implement`` (``hitch_m``, ``length_m``, ``width_m``: a rectangle mounted on
    the rearmost wheels' carrier, its front edge ``hitch_m`` behind the rear
    axle's centre ``rear_x``, ``rear_y``) also ``implement``.  The corners are in
    :func:`rectangles`' order."""
    wheels = run_vehicle(run).wheels
    parts = {}
    for w in wheels:
        if not all(run.has(n) for n in (f"{w.body}.x", f"{w.body}.y", f"{w.carrier}.yaw")):
            continue
        parts[f"wheel {w.name}"] = rectangles(run.channel(f"{w.body}.x"), run.channel(f"{w.body}.y"),
                                              run.channel(f"{w.carrier}.yaw"),
                                              2 * float(run.param(w.tyre["radius"])), tyre_width)
    rear_frame = f"{wheels[-1].carrier}.yaw" if wheels else ""     # the wheels are listed front to rear
    if implement and rear_frame and all(run.has(n) for n in ("rear_x", "rear_y", rear_frame)):
        yaw = np.asarray(run.channel(rear_frame), dtype=float)
        back = implement["hitch_m"] + implement["length_m"] / 2     # its centre behind the rear axle's centre
        parts["implement"] = rectangles(np.asarray(run.channel("rear_x")) - back * np.cos(yaw),
                                        np.asarray(run.channel("rear_y")) - back * np.sin(yaw), yaw,
                                        implement["length_m"], implement["width_m"])
    return parts


def swept_tracks(run) -> dict[str, np.ndarray]:
    """The swept outline of a run by path (:func:`plan_outline`, with the
    implement the run's summary names): the traces (N, 2) of each tyre's two
    outboard corners, by name ``swept <wheel> ahead`` / ``behind``, and the four
    corners of the implement (``swept implement left ahead`` ...); empty for
    other runs."""
    if not is_driven_run(run):
        return {}
    implement = (driving_summary(run).get("swept_outline") or {}).get("implement")
    parts = plan_outline(run, implement=implement)
    out = {}
    sides = {w.name: w.side for w in run_vehicle(run).wheels}
    for name, corners in parts.items():
        if name == "implement":
            for k, label in enumerate(("left ahead", "right ahead", "right behind", "left behind")):
                out[f"swept implement {label}"] = corners[:, k]
            continue
        wheel = name.removeprefix("wheel ")
        ahead, behind = (0, 3) if sides[wheel] > 0 else (1, 2)
        out[f"swept {wheel} ahead"] = corners[:, ahead]
        out[f"swept {wheel} behind"] = corners[:, behind]
    return out


def sample(run, fps: float | None, start: float = 0.0, end: float | None = None) -> np.ndarray:
    """Indices of the run's output points used as animation frames."""
    t = run.t
    end = t[-1] if end is None else min(end, t[-1])
    idx = np.flatnonzero((t >= start - 1e-12) & (t <= end + 1e-12))
    if fps is None or len(idx) < 2:
        return idx
    times = np.arange(t[idx[0]], t[idx[-1]] + 1e-9, 1.0 / fps)
    return np.unique(np.clip(np.searchsorted(t, times - 1e-9), idx[0], idx[-1]))


def scene(run, fps: float | None = 20.0, start: float = 0.0, end: float | None = None,
          title: str | None = None) -> dict:
    """The animation's data (the JSON the HTML player and the video writer read)."""
    drawing = drawing_for(run)
    shape_list = shapes(run)
    idx = sample(run, fps, start, end)
    bodies = {}
    for body in bodies_drawn(shape_list):
        pos, _ = body_pose(run, body)
        q = quaternion(run.channel(f"{body}.yaw"), run.channel(f"{body}.pitch"), run.channel(f"{body}.roll"))
        bodies[body] = {"p": np.round(pos[idx], 5).ravel().tolist(),
                        "q": np.round(q[idx], 6).ravel().tolist()}
    tracks = {name: np.round(c[idx, :2], 4).ravel().tolist()
              for name, c in {**wheel_tracks(run), **swept_tracks(run)}.items()}
    hud = {}
    vehicle = run_vehicle(run)
    angles = [sub.angle for sub in (vehicle.articulation, vehicle.steering) if sub]
    for name, label, scale in ([(a, f"{a} [deg]", 180 / np.pi) for a in angles]
                               + [("speed", "speed [m/s]", 1.0)]):
        if run.has(name):
            hud[label] = np.round(run.channel(name)[idx] * scale, 4).tolist()
    status = "" if getattr(run, "complete", True) else " - INCOMPLETE (solver failed)"
    return {"title": (title or f"{run.label} - model {run.model_name}") + status, "t": np.round(run.t[idx], 6).tolist(),
            "bodies": bodies, "shapes": shape_list, "tracks": tracks, "follow": drawing.follow,
            "ground_z": 0.0, "hud": hud}
