"""Steady turning at about 0.5 m/s with the articulation held at several
angles, and with front steer only, against the kinematic turning radii of an
articulated vehicle; the remaining difference explained by the tyres' slip
angles."""
from __future__ import annotations

import numpy as np

from .check import Check, check

CASES = ((10.0, 0.0), (20.0, 0.0), (30.0, 0.0), (0.0, 15.0), (0.0, 30.0))   # (gamma, delta_FL) [deg]
DRIVE_TORQUE = 2.0        # [N m] per front wheel: holds about 0.55 m/s
DURATION, STEADY_FROM = 30.0, 15.0   # [s]
LOCK_PRESSURE = 5.0e6     # [Pa] closed valves with pre-loaded oil hold the angles


def turning_run(ctx, gamma_deg, delta_deg, params=None, label=""):
    from dualsteer.runtime.files import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    table = {"name": f"turn g{gamma_deg:g} d{delta_deg:g}", "model": "tractor", "duration": DURATION,
             "output_rate": 10.0,
             "initial": {"speed": 0.5, "pressure": LOCK_PRESSURE,
                         "states": {"gamma": np.radians(gamma_deg), "delta_FL": np.radians(delta_deg)}},
             "inputs": {"T_FL": DRIVE_TORQUE, "T_FR": DRIVE_TORQUE}}
    return simulate(scenario_from_table(table), params=params or ctx.params, label=label)


def fitted_radius(x, y) -> float:
    """Least-squares circle (Kasa fit) through the points."""
    A = np.column_stack([x, y, np.ones_like(x)])
    c = np.linalg.lstsq(A, x**2 + y**2, rcond=None)[0]
    return float(np.sqrt(c[2] + (c[0] / 2) ** 2 + (c[1] / 2) ** 2))


def axle_centre(run, left, right):
    return np.column_stack([(run.channel(f"{left}.{a}") + run.channel(f"{right}.{a}")) / 2 for a in "xy"])


def kinematic_radii(params, gamma, delta):
    """R_front = (L1 cos g + L2) / sin(g + d), R_rear = (L1 cos d + L2 cos(g + d)) / sin(g + d);
    L1, L2 the distances from the hitch C to the front and rear axles."""
    C = params.get("points.articulation")[0]
    L1 = abs(C - 0.5 * (params.get("bodies.VFL.cm")[0] + params.get("bodies.VFR.cm")[0]))
    L2 = abs(C - 0.5 * (params.get("bodies.VBL.cm")[0] + params.get("bodies.VBR.cm")[0]))
    s = np.sin(gamma + delta)
    return (L1 * np.cos(gamma) + L2) / s, (L1 * np.cos(delta) + L2 * np.cos(gamma + delta)) / s


def slip_corrected_radii(run, steady):
    """Instantaneous centre from the four wheel centres' velocity directions,
    heading minus slip angle (theta = heading - alpha), least squares; then
    its distance to the front and rear axle centres, averaged."""
    heading = {"FL": run.channel("VAL.yaw"), "FR": run.channel("VAR.yaw"),
               "BL": run.channel("V2.yaw"), "BR": run.channel("V2.yaw")}
    bodies = {"FL": "VFL", "FR": "VFR", "BL": "VBL", "BR": "VBR"}
    F, B = axle_centre(run, "VFL", "VFR"), axle_centre(run, "VBL", "VBR")
    rf, rb = [], []
    for k in np.flatnonzero(steady):
        A, rhs = [], []
        for w, body in bodies.items():
            theta = heading[w][k] - run.channel(f"{w}.alpha")[k]
            t = np.array([np.cos(theta), np.sin(theta)])
            c = np.array([run.channel(f"{body}.x")[k], run.channel(f"{body}.y")[k]])
            A.append(t)
            rhs.append(t @ c)
        O = np.linalg.lstsq(np.array(A), np.array(rhs), rcond=None)[0]
        rf.append(np.linalg.norm(O - F[k]))
        rb.append(np.linalg.norm(O - B[k]))
    return float(np.mean(rf)), float(np.mean(rb))


def measure(run, params):
    steady = run.t >= STEADY_FROM
    F, B = axle_centre(run, "VFL", "VFR"), axle_centre(run, "VBL", "VBR")
    Rf, Rb = fitted_radius(*F[steady].T), fitted_radius(*B[steady].T)
    g = float(run.channel("gamma")[steady].mean())
    dl, dr = run.channel("delta_FL")[steady].mean(), run.channel("delta_FR")[steady].mean()
    d = float(np.arctan(2.0 / (1.0 / np.tan(dl) + 1.0 / np.tan(dr)))) if abs(dl) > 1e-6 else 0.0
    Rfk, Rbk = kinematic_radii(params, g, d)
    Rfs, Rbs = slip_corrected_radii(run, steady)
    alpha = max(abs(run.channel(f"{w}.alpha")[steady].mean()) for w in ("FL", "FR", "BL", "BR"))
    return {"Rf": Rf, "Rb": Rb, "Rf_kin": Rfk, "Rb_kin": Rbk, "Rf_slip": Rfs, "Rb_slip": Rbs,
            "gamma": g, "delta": d, "speed": float(run.channel("speed")[steady].mean()),
            "alpha_max": alpha}


@check("Turning", slow=True)
def steady_turning(ctx) -> list[Check]:
    rows, curves = [], []
    for g_deg, d_deg in CASES:
        run = ctx.run(f"turn-{g_deg}-{d_deg}", lambda g=g_deg, d=d_deg: turning_run(ctx, g, d))
        m = measure(run, ctx.params)
        ef, eb = m["Rf"] / m["Rf_kin"] - 1, m["Rb"] / m["Rb_kin"] - 1
        sf, sb = m["Rf"] / m["Rf_slip"] - 1, m["Rb"] / m["Rb_slip"] - 1
        what = f"articulation held at {g_deg:.0f} deg" if g_deg else f"front steer only, delta_FL {d_deg:.0f} deg"
        rows.append(Check(
            "Turning", f"steady turn, {what}",
            "kinematic radii R_front = (L1 cos g + L2)/sin(g+d), R_rear = (L1 cos d + L2 cos(g+d))/sin(g+d) "
            "at the held angles (d: Ackermann mean of the hub angles)",
            "< 2 %",
            f"front {m['Rf']:.3f} m vs {m['Rf_kin']:.3f} m ({100 * ef:+.2f} %), rear {m['Rb']:.3f} m vs "
            f"{m['Rb_kin']:.3f} m ({100 * eb:+.2f} %) at {m['speed']:.2f} m/s",
            abs(ef) < 0.02 and abs(eb) < 0.02 and run.complete,
            note=f"with the slip angles (largest {np.degrees(m['alpha_max']):.2f} deg) the instantaneous centre "
                 f"gives front {100 * sf:+.3f} %, rear {100 * sb:+.3f} %"))
        curves.append((g_deg, d_deg, m))
    figure = _figure(ctx, curves)
    rows[0].figure = figure
    return rows


def _figure(ctx, curves):
    if ctx.figure_dir is None:
        return None
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    labels = [f"g {g:.0f}, d {d:.0f}" for g, d, _ in curves]
    x = np.arange(len(curves))
    for off, key, where in ((-0.2, "Rf", "front"), (0.2, "Rb", "rear")):
        ax.bar(x + off, [100 * (m[key] / m[f"{key}_kin"] - 1) for _, _, m in curves], 0.36,
               label=f"{where} axle vs kinematic radius")
        ax.plot(x + off, [100 * (m[key] / m[f"{key}_slip"] - 1) for _, _, m in curves], "kD", ms=4,
                label="vs instantaneous centre with slip angles" if key == "Rf" else None)
    ax.axhline(2.0, color="C3", lw=0.8, ls=":")
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylabel("measured / predicted radius - 1 [%]")
    ax.set_title("Steady turning at 0.55 m/s")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return ctx.figure(fig, "turning")
