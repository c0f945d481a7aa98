"""Which trajectory channels an FMU outputs by default, and the vehicle's names
it relies on, all read from the model's vehicle description (``model.vehicle``,
which derive records in the manifest)."""
from __future__ import annotations


def trajectory_channels(model) -> list[str]:
    """Every channel of a run's trajectory.csv (outputs, then the states that are not outputs)."""
    return model.output_names + [s for s in model.state_names if s not in model.output_names]


def default_outputs(model) -> list[str]:
    """Positions and yaw of the frames, articulation and steer angles, pressures and
    wheel loads, where the model has them; every output of a model without any."""
    names = model.output_names
    units = model.output_units
    vehicle = model.vehicle
    chosen = [f"{f}.{a}" for f in vehicle.drawing.frames for a in ("x", "y", "z", "yaw")]
    chosen += list(vehicle.angles)
    chosen += [n for n in names if units[n] == "Pa"]
    chosen += [w.channel("Fz") for w in vehicle.wheels]
    present = [n for n in dict.fromkeys(chosen) if n in names]
    return present if len(present) > 4 else list(names)


def vehicle_states(model) -> dict[str, str]:
    """The base body's states that the initial guess sets from the start values
    (dualsteer.runtime.solvers.initial_guess reads the same ones); empty without a base."""
    base = model.vehicle.base
    if base is None:
        return {}
    return {"x": base.x, "y": base.y, "heading": base.yaw, "speed": base.vx, "z": base.z,
            "roll": base.roll, "pitch": base.pitch}


def spin_rates(model) -> list[str]:
    """The wheels' spin speeds [rad/s] (set to speed / tyre radius at the start)."""
    return [w.spin_rate for w in model.vehicle.wheels]


def tyre_key(model, what: str) -> str | None:
    """The parameter key of a tyre property every wheel shares (``radius``,
    ``vertical_stiffness``, ``contact_width``); None if the wheels differ or there are none."""
    keys = {w.tyre.get(what) for w in model.vehicle.wheels}
    return keys.pop() if len(keys) == 1 else None


def tip_pairs(model) -> list[tuple[int, int]]:
    """The tip-over check's pairs of wheels that lift together (each side, each axle),
    as indices into ``model.vehicle.wheels``; the FMU's C check handles four wheels
    in two pairs of sides and two of axles (runtime/tipping.py's groups)."""
    wheels = model.vehicle.wheels
    index = {w.name: i for i, w in enumerate(wheels)}
    groups = [tuple(index[w.name] for w in ws) for ws in (*model.vehicle.sides.values(),
                                                           *model.vehicle.axles.values())]
    return [g for g in groups if len(g) == 2]
