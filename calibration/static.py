"""Static tests (wheel-scale weighings), stage 1 of the thesis' calibration
order: the frame masses and mass-centre positions from four scales under the
wheels, at several articulation angles and with one axle raised by a known
height.

A weighings file (TOML)::

    [[weighings]]
    articulation = 0.0        # [rad] held articulation angle
    raised = "none"           # "none", or the axle lifted: "front" / "rear" (model.vehicle axles)
    height = 0.0              # [m] how far that axle's contact points are lifted
    FL = 5640.0               # [N] scale readings, one per wheel (model.vehicle wheel names)
    FR = 5640.0
    BL = 5700.0
    BR = 5700.0

The model side (:func:`model_loads`): the static equilibrium of the vehicle at
the held articulation on level ground, through the solver layer's consistent
initialisation with settling (:func:`dualsteer.runtime.solvers.prepare`,
``Initial(settle=True)``: height, pitch and roll on the tyres), wheel loads
from the output channels ``<wheel>.Fz``.  The raised axle is **the settled
level configuration tilted rigidly** about the grounded axle's contact line
by asin(height / axle distance), with vertical scale reactions at the contact
points (a rigid vehicle on equal springs, as :func:`rigid_loads`): not a
terrain slope, because on a slope the settling balances height, pitch and roll
only, with no brake to hold the along-slope weight, so the normal loads would
not see the mass-centre height; and not a wheel support offset, which the
model does not have.  Tyre deflection under the tilted load change is
neglected (below a millimetre of mass-centre height).

Parameter sensitivities: central finite differences of :func:`model_loads`
(each a Newton settling of milliseconds once compiled).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import msgspec
import numpy as np
from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.files import Fault, Table, number, read_toml, validate
from dualsteer.runtime.tipping import massive_bodies, plane_loads

from .identifiability import Z95, Identifiability, scales
from .parameters import directions, with_values


class WeighingError(InputError):
    """A bad weighings file (one line: file, key, what is allowed)."""


@dataclass(frozen=True)
class Weighing:
    articulation: float            # [rad]
    raised: str                    # "none" or an axle name
    height: float                  # [m]
    loads: dict                    # wheel -> [N] scale reading


_READING = "a scale reading from 0 to 1e6"


class WeighingTable(Table):
    """``[[weighings]]``: one set-up and its readings (the wheels' fields are the model's:
    :func:`weighings_schema`)."""
    what = "must be a table (articulation, raised, height, one scale reading per wheel)"
    required = f"required: {_READING}"
    articulation: Annotated[float, number(ge=-0.7, le=0.7, unit="rad", doc="held articulation angle",
                                          allowed="an angle from -0.7 to 0.7")] = 0.0
    raised: str = "none"             # the model's axle names: :func:`weighings_schema`
    height: Annotated[float, number(ge=0.0, le=0.5, unit="m", doc="how far the raised axle's contact points "
                                                                  "are lifted (0 when none is)",
                                    allowed="a height from 0 to 0.5")] = 0.0

    def check(self, context):
        if (self.raised == "none") != (self.height == 0.0):
            raise Fault("height", f"a height above 0 exactly when an axle is raised (raised = {shown(self.raised)}), "
                                  f"got {self.height:g}")


@functools.lru_cache(maxsize=8)
def weighings_schema(wheels: tuple[str, ...], axles: tuple[str, ...]) -> type[Table]:
    """The schema of a weighings file for a vehicle with these ``wheels`` and ``axles`` (names):
    ``[[weighings]]`` tables with ``raised`` one of "none" or an axle, one reading [N] per wheel."""
    raised = ("none", *axles)
    row = msgspec.defstruct(
        "WeighingTable", [
            ("raised", Annotated[Literal[raised], msgspec.Meta(
                description='"none", or the axle lifted', extra={"allowed": f"one of {', '.join(raised)}"})],
             "none"),
            *[(w, Annotated[float, number(ge=0.0, le=1e6, unit="N", doc=f"scale reading under wheel {w}",
                                          allowed=_READING)]) for w in wheels]],
        bases=(WeighingTable,), kw_only=True, forbid_unknown_fields=True, frozen=True)
    listed = f"a non-empty array of tables [[weighings]] (articulation, raised, height, {', '.join(wheels)})"
    return msgspec.defstruct(
        "WeighingsFile", [("weighings", Annotated[list[row], msgspec.Meta(
            min_length=1, description="the set-ups, one table each", extra={"allowed": listed})])],
        bases=(_WeighingsFileTable,), kw_only=True, forbid_unknown_fields=True, frozen=True)


class _WeighingsFileTable(Table):
    """A weighings file (TOML)."""
    required = "required: a non-empty array of tables [[weighings]]"


def load_weighings(path: str | Path, model) -> list[Weighing]:
    """The weighings of a TOML file (see the module's docstring) for ``model``."""
    path = Path(path)
    wheels = tuple(w.name for w in model.vehicle.wheels)
    schema = weighings_schema(wheels, tuple(sorted(model.vehicle.axles)))
    table = validate(read_toml(path, WeighingError), schema, str(path), WeighingError)
    return [Weighing(float(row.articulation), row.raised, float(row.height),
                     {w: float(getattr(row, w)) for w in wheels}) for row in table.weighings]


def tilted(points, pivot_x: float, angle: float) -> np.ndarray:
    """Points (k x 3) turned about the line y-parallel through (pivot_x, *, 0) by
    ``angle`` [rad]: positive lifts the points ahead (+x) of the pivot."""
    p = np.asarray(points, dtype=float).copy()
    dx, dz = p[:, 0] - pivot_x, p[:, 2]
    c, s = np.cos(angle), np.sin(angle)
    p[:, 0], p[:, 2] = pivot_x + dx * c - dz * s, dx * s + dz * c
    return p


def tilt_angle(contacts, raised_mask, height: float) -> tuple[float, float]:
    """(pivot x, angle) that lifts the ``raised_mask`` contacts by ``height`` about the others' axle."""
    contacts = np.asarray(contacts, dtype=float)
    x_up, x_pivot = contacts[raised_mask, 0].mean(), contacts[~raised_mask, 0].mean()
    return x_pivot, float(np.arcsin(height / (x_up - x_pivot)))


def rigid_loads(masses, centres, contacts, gravity: float, raised_mask=None, height: float = 0.0) -> np.ndarray:
    """Scale readings [N] of a rigid vehicle (bodies' ``masses`` [kg], mass
    ``centres`` [m] k x 3) on equal springs at ``contacts`` [m] (wheels x 3,
    z of the ground), the ``raised_mask`` wheels lifted by ``height`` [m]."""
    m = np.asarray(masses, dtype=float)
    centres, contacts = np.asarray(centres, dtype=float), np.asarray(contacts, dtype=float)
    if raised_mask is not None and height > 0:
        pivot, angle = tilt_angle(contacts, np.asarray(raised_mask), height)
        centres, contacts = tilted(centres, pivot, angle), tilted(contacts, pivot, angle)
    centre = (m[:, None] * centres).sum(axis=0) / m.sum()
    return plane_loads(gravity * m.sum(), centre[:2], contacts[:, :2])


def settled(params, articulation: float, backend: str = "numba"):
    """(outputs, output names) of the static equilibrium at ``articulation`` [rad] on level ground."""
    from dualsteer.runtime.files import Initial
    from dualsteer.runtime.solvers import prepare

    model = params.model
    angle = model.vehicle.articulation.angle
    problem = prepare(model, params, {}, backend=backend,
                      initial=Initial(speed=0.0, settle=True, states={angle: float(articulation)}))
    u0 = problem.inputs(problem.t0)
    return problem.backend.outputs(problem.t0, problem.y0, problem.yp0, problem.p, u0), model.output_names


def model_loads(params, weighing: Weighing, backend: str = "numba") -> np.ndarray:
    """The model's scale readings [N] (in model.vehicle's wheel order) for a
    weighing's set-up (see the module's docstring)."""
    model = params.model
    out, names = settled(params, weighing.articulation, backend)
    wheels = model.vehicle.wheels
    level = np.array([out[names.index(w.channel("Fz"))] for w in wheels])
    if weighing.raised == "none":
        return level
    bodies = massive_bodies(model)
    masses = np.array([params.get(f"bodies.{b}.mass") for b in bodies])
    centres = np.array([[out[names.index(f"{b}.{a}")] for a in "xyz"] for b in bodies])
    contacts = np.array([[out[names.index(f"{w.body}.{a}")] for a in "xyz"] for w in wheels])
    contacts[:, 2] -= params.get(wheels[0].tyre["radius"])          # ground level under the wheel centres
    ground = contacts[:, 2].mean()
    centres[:, 2] -= ground
    contacts[:, 2] -= ground
    raised = np.array([w.axle == weighing.raised for w in wheels])
    g = params.get("gravity")
    # the tilt's change of the rigid loads, added to the model's level loads
    return level + rigid_loads(masses, centres, contacts, g, raised, weighing.height) \
        - rigid_loads(masses, centres, contacts, g)


def noise_of(loads, relative: float = 0.005, floor: float = 20.0) -> np.ndarray:
    """[N] a scale's standard deviation: ``relative`` of the reading, at least ``floor``."""
    return np.maximum(relative * np.abs(np.asarray(loads, dtype=float)), floor)


@dataclass
class StaticFit:
    keys: list[str]
    estimate: np.ndarray            # [SI]
    sd: np.ndarray                  # [SI] standard deviation (nan: not identifiable)
    identifiable: np.ndarray        # bool
    cost: float
    iterations: int
    notes: list[str]

    def intervals(self) -> list[tuple[float, float] | None]:
        return [(v - Z95 * s, v + Z95 * s) if ok else None
                for v, s, ok in zip(self.estimate, self.sd, self.identifiable)]


def _stacked(params, dirs, values, weighings, backend="numba"):
    p = with_values(params, dirs, values)
    return np.concatenate([model_loads(p, w, backend) for w in weighings])


def _jacobian(params, dirs, values, weighings, backend, steps, active=None):
    cols = []
    for k, h in enumerate(steps):
        if active is not None and not active[k]:
            continue
        up, down = values.copy(), values.copy()
        up[k] += h
        down[k] -= h
        cols.append((_stacked(params, dirs, up, weighings, backend)
                     - _stacked(params, dirs, down, weighings, backend)) / (2 * h))
    return np.column_stack(cols)


def readings(weighings: list[Weighing], model) -> np.ndarray:
    """The scale readings [N] stacked: per weighing, model.vehicle's wheel order."""
    return np.concatenate([[w.loads[wh.name] for wh in model.vehicle.wheels] for w in weighings])


def static_rows(params, dirs, values, test, active=None) -> tuple[np.ndarray, np.ndarray]:
    """A static test's (``[[tests]]`` of kind static: name, weighings, noise, noise_floor) residuals
    (model - reading) / noise and their derivatives by the ``dirs``' values (central finite
    differences, steps 1e-4 of max(|value|, 1e-3); columns of the directions not ``active`` 0)."""
    measured = readings(test.weighings, params.model)
    sigma = noise_of(measured, test.noise, test.noise_floor)
    values = np.asarray(values, dtype=float)
    active = np.ones(len(dirs), dtype=bool) if active is None else np.asarray(active, dtype=bool)
    r = (_stacked(params, dirs, values, test.weighings) - measured) / sigma
    J = np.zeros((len(r), len(dirs)))
    steps = 1e-4 * np.maximum(np.abs(values), 1e-3)
    if active.any():
        J[:, active] = _jacobian(params, dirs, values, test.weighings, "numba", steps, active) / sigma[:, None]
    return r, J


def synthetic_weighings(params, weighings: list[Weighing], relative: float = 0.005, floor: float = 20.0,
                        rng=None) -> list[Weighing]:
    """The weighings' set-ups with the readings of ``params``' model plus white noise of
    :func:`noise_of` (``rng``: a numpy Generator)."""
    rng = np.random.default_rng() if rng is None else rng
    wheels = [w.name for w in params.model.vehicle.wheels]
    out = []
    for w in weighings:
        loads = model_loads(params, w)
        noisy = loads + noise_of(loads, relative, floor) * rng.standard_normal(len(loads))
        out.append(Weighing(w.articulation, w.raised, w.height, dict(zip(wheels, noisy.tolist()))))
    return out


def _seen(dirs, J_scaled, max_relative):
    """(mask of the directions the weighings identify, the analysis of every direction): the
    least identifiable one left out until the others' expected 95 % half-widths are within
    ``max_relative`` (a direction the readings do not see at all would otherwise widen the
    ones it is correlated with by round-off)."""
    info = Identifiability(list(dirs), J_scaled.T @ J_scaled, len(J_scaled), max_relative)
    mask = np.ones(len(dirs), dtype=bool)
    while mask.any():
        idx = np.flatnonzero(mask)
        sub = Identifiability([dirs[i] for i in idx], J_scaled[:, idx].T @ J_scaled[:, idx], len(J_scaled),
                              max_relative)
        hw = sub.half_width_scaled()
        if np.all(sub.identifiable()):
            break
        mask[idx[np.argmax(np.where(np.isfinite(hw), hw, np.inf))]] = False
    return mask, info


def fit_weighings(params, weighings: list[Weighing], free: list[str], noise=None, max_iterations: int = 20,
                  max_relative: float = 0.5, backend: str = "numba") -> StaticFit:
    """Gauss-Newton fit of the ``free`` parameter keys to the weighings' scale
    readings (``noise``: [N] per reading, default :func:`noise_of` the readings);
    sensitivities by central finite differences; identifiability judged at the
    estimate (:class:`~.identifiability.Identifiability`): a direction the
    weighings cannot see is kept at its start value and reported."""
    dirs = directions(params, free, where="static fit")
    measured = readings(weighings, params.model)
    sigma = noise_of(measured) if noise is None else np.broadcast_to(np.asarray(noise, dtype=float),
                                                                    measured.shape)
    values = np.array([d.value for d in dirs])
    scale = scales(dirs)
    steps = 1e-4 * scale
    mask = np.ones(len(dirs), dtype=bool)
    notes = []
    iterations = 0
    while iterations < max_iterations:
        iterations += 1
        r = (_stacked(params, dirs, values, weighings, backend) - measured) / sigma
        J = _jacobian(params, dirs, values, weighings, backend, steps) / sigma[:, None]
        mask, info = _seen(dirs, J * scale, max_relative)
        step = np.zeros(len(dirs))
        step[mask] = np.linalg.lstsq(J[:, mask], -r, rcond=None)[0]
        values = values + step
        if np.all(np.abs(step) <= 1e-8 * scale):
            break
    r = (_stacked(params, dirs, values, weighings, backend) - measured) / sigma
    J = _jacobian(params, dirs, values, weighings, backend, steps) / sigma[:, None]
    mask, info = _seen(dirs, J * scale, max_relative)
    sd = np.full(len(dirs), np.nan)
    sd[mask] = np.sqrt(np.diag(np.linalg.inv(J[:, mask].T @ J[:, mask])))
    notes += [g["text"] for g in info.groups()]
    return StaticFit([d.name for d in dirs], np.where(mask, values, [d.value for d in dirs]), sd, mask,
                     0.5 * float(r @ r), iterations, notes)
