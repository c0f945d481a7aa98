"""Sanity of the dynamics: symmetric inputs go straight, mirrored inputs give
mirrored paths, more mass on the rear axle makes it follow the kinematic
path more closely."""
from __future__ import annotations

import numpy as np

from .check import Check, check
from .numerics import BODIES, figure8, figure8_table, simulate_table
from .turning import measure, turning_run


@check("Sanity", slow=True)
def goes_straight(ctx) -> list[Check]:
    from dualsteer.runtime.files import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    table = {"model": "tractor", "duration": 10.0, "output_rate": 20.0,
             "initial": {"pressure": 5.0e6}, "inputs": {"T_FL": 100.0, "T_FR": 100.0}}
    run = simulate(scenario_from_table(table), params=ctx.params)
    lateral = float(np.max(np.abs(run.channel("V1.y"))))
    yaw = float(np.max(np.abs(run.channel("V1.yaw"))))
    dist = float(run.channel("V1.x")[-1] - run.channel("V1.x")[0])
    return [Check("Sanity", "steering locked straight, equal front torques, 10 s",
                  "left-right symmetry: no lateral motion", "< 1e-6 m lateral, < 1e-6 rad yaw",
                  f"lateral {lateral:.1e} m, yaw {yaw:.1e} rad after {dist:.1f} m",
                  lateral < 1e-6 and yaw < 1e-6 and dist > 1.0 and run.complete)]


@check("Sanity", slow=True)
def mirrored_inputs(ctx) -> list[Check]:
    a = figure8(ctx)
    table = figure8_table()
    for valve in ("valve_central", "valve_front"):
        table["inputs"][valve] = dict(table["inputs"][valve], amplitude=-1.0)
    b = simulate_table(table)
    mirror = {"VFL": "VFR", "VFR": "VFL", "VBL": "VBR", "VBR": "VBL"}
    worst = 0.0
    for body in BODIES:
        twin = mirror.get(body, body)
        worst = max(worst, float(np.max(np.abs(a.channel(f"{body}.x") - b.channel(f"{twin}.x")))),
                    float(np.max(np.abs(a.channel(f"{body}.y") + b.channel(f"{twin}.y")))))
    turned = float(np.ptp(a.channel("V1.y")))
    return [Check("Sanity", "mirrored valve signals (-sin 0.5t) on figure8, 25 s",
                  "the vehicle is symmetric about its x-z plane: the path mirrors (x same, y -> -y, left and "
                  "right wheels swapped)",
                  "< 1 mm", f"{worst:.1e} m (path {turned:.1f} m wide)", worst < 1e-3 and b.complete)]


@check("Sanity", slow=True)
def rear_mass_tracks_better(ctx) -> list[Check]:
    base = ctx.run("turn-20.0-0.0", lambda: turning_run(ctx, 20.0, 0.0))
    heavy_params = ctx.params.replace({"bodies.V2.mass": 2 * ctx.params.get("bodies.V2.mass")})
    heavy = turning_run(ctx, 20.0, 0.0, params=heavy_params)
    e0 = measure(base, ctx.params)
    e1 = measure(heavy, heavy_params)
    d0, d1 = e0["Rb"] / e0["Rb_kin"] - 1, e1["Rb"] / e1["Rb_kin"] - 1
    return [Check("Sanity", "rear frame mass doubled, articulation held at 20 deg",
                  "more load on the rear tyres: more cornering stiffness at the rear axle, which then "
                  "slips less and stays closer to its kinematic radius",
                  "rear-axle radius error smaller", f"{100 * d0:+.3f} % -> {100 * d1:+.3f} %",
                  abs(d1) < abs(d0) and heavy.complete)]
