"""Tip-over margin of a run, and the watch that stops a run when the tractor
tips.

* Normalised wheel load: each wheel's vertical load ``Fz`` divided by its
  static load on level ground with the articulation straight (a rigid vehicle
  on four equal springs at the wheel centres' x, y, from the parameter set):
  1 is the static share, 0 a lifted wheel.
* A wheel has lifted when its penetration is at or below zero (no load).
* Tipped: the wheels of one side (or of one axle; model.vehicle) have lifted
  and the mass centre of the whole tractor has passed, seen from above, beyond
  the line through the first and last of the other wheels' contact points
  (below their centres): the tractor is past the point where gravity still
  rights it.  A run stops there
  (incomplete, cause "tipped over ...") instead of integrating a falling
  tractor until the solver gives up.
"""
from __future__ import annotations

import numpy as np


def _wheels(model) -> dict[str, str]:
    """Wheel name -> its body (model.vehicle)."""
    return {w.name: w.body for w in model.vehicle.wheels}


def _pairs(model) -> list[tuple[str, ...]]:
    """The groups of wheels that lift together when the vehicle tips: each side, each axle."""
    v = model.vehicle
    groups = [tuple(w.name for w in ws) for ws in (*v.sides.values(), *v.axles.values())]
    return [g for g in groups if 1 < len(g) < len(v.wheels)]


def has_wheels(model) -> bool:
    wheels = model.vehicle.wheels
    return len(wheels) >= 3 and all(w.channel("Fz") in model.output_names
                                    and w.channel("penetration") in model.output_names for w in wheels)


def massive_bodies(model) -> list[str]:
    """The bodies of ``model`` that carry mass (a ``bodies.<name>.mass`` parameter), sorted by name."""
    return sorted({k.split(".")[1] for k in model.parameter_keys
                   if k.startswith("bodies.") and k.endswith(".mass")})


def level_loads(params) -> dict[str, float]:
    """Static load [N] of each wheel on level ground, articulation straight: a
    rigid vehicle on equal springs at the wheel centres (x, y)."""
    model = params.model
    bodies = massive_bodies(model)
    wheels = _wheels(model)
    mass = np.array([params.get(f"bodies.{b}.mass") for b in bodies])
    cm = np.array([params.get(f"bodies.{b}.cm") for b in bodies])
    centre = (mass[:, None] * cm).sum(axis=0) / mass.sum()
    xy = np.array([params.get(f"bodies.{body}.cm")[:2] for body in wheels.values()])
    return dict(zip(wheels, plane_loads(params.get("gravity") * mass.sum(), centre[:2], xy).tolist()))


def plane_loads(weight: float, centre_xy, contacts_xy) -> np.ndarray:
    """Vertical loads [N] of a rigid body of ``weight`` [N] with its mass centre
    above ``centre_xy`` on equal springs at ``contacts_xy`` (k x 2): loads
    F_i = a + b x_i + c y_i with sum F = W and the moments of F about x and y
    equal to those of the weight."""
    xy = np.asarray(contacts_xy, dtype=float)
    A = np.column_stack([np.ones(len(xy)), xy])
    coef = np.linalg.solve(A.T @ A, weight * np.array([1.0, *np.asarray(centre_xy, dtype=float)]))
    return A @ coef


class TipWatch:
    """Called at each output time with the output channels; returns a message
    when the tractor has tipped over."""

    def __init__(self, model, params):
        names = model.output_names
        self.wheels = _wheels(model)
        self.pairs = _pairs(model)
        self.fz = [names.index(f"{w}.Fz") for w in self.wheels]
        self.pen = [names.index(f"{w}.penetration") for w in self.wheels]
        self.bodies = massive_bodies(model)
        self.mass = np.array([params.get(f"bodies.{b}.mass") for b in self.bodies])
        self.pos = [[names.index(f"{b}.{a}") for a in "xyz"] for b in self.bodies]
        self.wheel_pos = {w: [names.index(f"{body}.{a}") for a in "xy"] for w, body in self.wheels.items()}

    def lifted(self, out) -> list[str]:
        return [w for w, k in zip(self.wheels, self.pen) if out[k] <= 0.0]

    def tipped(self, t: float, out) -> str | None:
        up = set(self.lifted(out))
        if len(up) < 2:
            return None
        centre = sum(m * out[k] for m, k in zip(self.mass, self.pos)) / self.mass.sum()
        for pair in self.pairs:
            if not set(pair) <= up:
                continue
            rest = [w for w in self.wheels if w not in pair]
            a, b = (np.array([out[k] for k in self.wheel_pos[w]]) for w in (rest[0], rest[-1]))
            lifted_side = np.mean([[out[k] for k in self.wheel_pos[w]] for w in pair], axis=0)
            edge = b - a
            normal = np.array([-edge[1], edge[0]])
            side_lifted = np.sign(normal @ (lifted_side - a))
            side_centre = np.sign(normal @ (centre[:2] - a))
            if side_centre != 0 and side_centre != side_lifted:
                return (f"tipped over at t = {t:.3f} s: wheels {' and '.join(pair)} lifted and the mass "
                        f"centre beyond the line through wheels {' and '.join(rest)}")
        return None


def margin(model, params, t, outputs) -> dict | None:
    """The tip-over margin of a run (``summary.json``): smallest normalised
    wheel load (when, which wheel), the first wheel lift (when, which wheel),
    and the tip-over if it happened; None for a model without wheels, and where
    the wheels carry no static load to compare with (no gravity)."""
    if not has_wheels(model) or len(t) == 0:
        return None
    ref = level_loads(params)
    if not all(v > 0 for v in ref.values()):
        return None
    watch = TipWatch(model, params)
    wheels = list(watch.wheels)
    fz, pen = outputs[:, watch.fz], outputs[:, watch.pen]
    norm = fz / np.array([ref[w] for w in wheels])
    k, j = np.unravel_index(np.argmin(norm), norm.shape)
    lift = None
    lifted = np.argwhere(pen <= 0.0)
    if len(lifted):
        k0 = lifted[:, 0].min()
        lift = {"time": float(t[k0]), "wheels": [wheels[jj] for kk, jj in lifted if kk == k0]}
    tipped = None
    for kk in range(len(t)):
        msg = watch.tipped(float(t[kk]), outputs[kk])
        if msg:
            tipped = {"time": float(t[kk]), "message": msg}
            break
    return {"smallest_normalised_wheel_load": float(norm[k, j]), "at_time": float(t[k]),
            "wheel": wheels[j], "wheel_lift": lift, "tipped": tipped,
            "reference_loads_N": {w: round(v, 1) for w, v in ref.items()},
            "reference": "static load of each wheel on level ground, articulation straight "
                         "(rigid vehicle on equal springs at the wheels)"}
