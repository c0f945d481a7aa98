"""Which trajectory channels an FMU outputs by default, and the model names it
relies on: kept here in one place (issue 21 will put the vehicle's wheels and
articulation channel into the manifest)."""
from __future__ import annotations

WHEELS = ("FL", "FR", "BL", "BR")        # wheel loads: f"{wheel}.Fz"
FRAMES = ("V1", "V2")                    # front and rear frame: positions and yaw
ARTICULATION = "gamma"                   # [rad] articulation angle channel
STEER_PREFIX = "delta_"                  # steer angle channels: delta_FL, delta_FR


def trajectory_channels(model) -> list[str]:
    """Every channel of a run's trajectory.csv (outputs, then the states that are not outputs)."""
    return model.output_names + [s for s in model.state_names if s not in model.output_names]


def default_outputs(model) -> list[str]:
    """Positions and yaw of the frames, articulation, steer angles, pressures and
    wheel loads, where the model has them; every output of a model without any."""
    names = model.output_names
    units = model.output_units
    chosen = [f"{f}.{a}" for f in FRAMES for a in ("x", "y", "z", "yaw")]
    chosen.append(ARTICULATION)
    chosen += [n for n in names if n.startswith(STEER_PREFIX)]
    chosen += [n for n in names if units[n] == "Pa"]
    chosen += [f"{w}.Fz" for w in WHEELS]
    present = [n for n in dict.fromkeys(chosen) if n in names]
    return present if len(present) > 4 else list(names)


# States of a vehicle model that the initial guess sets from the scenario-like start values
# (dualsteer.runtime.solvers.initial.initial_guess reads the same names).
VEHICLE_STATES = {"x": "V1_x", "y": "V1_y", "heading": "V1_yaw", "speed": "V1_vx", "z": "V1_z",
                  "roll": "V1_roll", "pitch": "V1_pitch"}
SPIN_RATES = tuple(f"spin_{w}_dot" for w in WHEELS)
