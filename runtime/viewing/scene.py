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


def swept_tracks(run) -> dict[str, np.ndarray]:
    """The swept outline of a run by path: the traces (N, 2) of each tyre's two
    outboard corners (ahead and behind; the tyre's plan rectangle: its diameter
    along the carrier's heading, TYRE_WIDTH across), by name ``swept <wheel> ahead``
    / ``behind``, and the four corners of a mounted implement the summary names
    (``swept implement left ahead`` ...: ``hitch_m`` behind the rear axle's centre
    ``rear_x``, ``rear_y``, ``length_m`` long, ``width_m`` wide); empty for other
    runs.  The same outline as driving/outline.py."""
    if not is_driven_run(run):
        return {}
    out = {}
    for w in run_vehicle(run).wheels:
        if not all(run.has(n) for n in (f"{w.body}.x", f"{w.body}.y", f"{w.carrier}.yaw")):
            continue
        x, y, yaw = run.channel(f"{w.body}.x"), run.channel(f"{w.body}.y"), run.channel(f"{w.carrier}.yaw")
        r, half = run.param(w.tyre["radius"]), w.side * TYRE_WIDTH / 2
        c, s = np.cos(yaw), np.sin(yaw)
        for name, along in (("ahead", r), ("behind", -r)):
            out[f"swept {w.name} {name}"] = np.column_stack([x + along * c - half * s, y + along * s + half * c])
    implement = (driving_summary(run).get("swept_outline") or {}).get("implement")
    wheels = run_vehicle(run).wheels
    rear_frame = f"{wheels[-1].carrier}.yaw" if wheels else ""     # the wheels are listed front to rear
    if implement and rear_frame and all(run.has(n) for n in ("rear_x", "rear_y", rear_frame)):
        bx, by, yaw = run.channel("rear_x"), run.channel("rear_y"), run.channel(rear_frame)
        c, s = np.cos(yaw), np.sin(yaw)
        for end, back in (("ahead", implement["hitch_m"]), ("behind", implement["hitch_m"] + implement["length_m"])):
            for side, half in (("left", implement["width_m"] / 2), ("right", -implement["width_m"] / 2)):
                out[f"swept implement {side} {end}"] = np.column_stack([bx - back * c - half * s,
                                                                        by - back * s + half * c])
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
