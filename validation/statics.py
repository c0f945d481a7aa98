"""Static wheel and axle loads of the settled tractor against an independent
statics solution (a rigid vehicle on four equal vertical springs at the tyre
contact points, in its deflected pose), at articulation angles 0 and +-30 deg.

With realistic tyres (29 mm static deflection under the front wheels) the
tractor pitches by 13 mrad as it settles, which moves the loads by up to 0.4 %
against the undeflected closed form; the reference therefore solves the three
equilibrium equations (vertical force, moments about x and y) for heave, pitch
and roll, with the contact point of each tilted wheel below its centre in the
wheel plane.  The tyres' camber thrust (a lateral force at zero slip, which the
settled state leaves unbalanced horizontally) is switched off for this check,
so that the tyre forces are vertical."""
from __future__ import annotations

import numpy as np
from dualsteer.runtime.viewing import rotation

from .check import Check, check

WHEELS = {"FL": "VFL", "FR": "VFR", "BL": "VBL", "BR": "VBR"}
REAR_BODIES = ("V2", "VBL", "VBR")          # turn with V2 about the articulation pin
REAR_CYLINDERS = ("P1", "P2")               # rod pins on V2, barrel pins on V1
ALL_BODIES = ("V1", "V2", "VFL", "VFR", "VBL", "VBR", "VAL", "VAR", "BD", "P1A", "P1B", "P2A", "P2B",
              "P3A", "P3B", "P4A", "P4B")


def design_positions(params, gamma: float) -> dict[str, np.ndarray]:
    """Mass-centre positions with V1 at its design pose and V2 turned by -gamma
    about the articulation axis (gamma is V1's yaw relative to V2); a central
    cylinder's barrel turns about its V1 pin and its rod about its V2 pin, both
    with the cylinder axis."""
    C = params.get("points.articulation")
    R = rotation(-gamma, 0.0, 0.0)
    pos = {b: np.asarray(params.get(f"bodies.{b}.cm"), dtype=float) for b in ALL_BODIES}
    for b in REAR_BODIES:
        pos[b] = C + R @ (pos[b] - C)
    for c in REAR_CYLINDERS:
        a0, b0 = params.get(f"points.{c}_barrel"), params.get(f"points.{c}_rod")
        b1 = C + R @ (b0 - C)
        turn = np.arctan2(*(b1 - a0)[1::-1]) - np.arctan2(*(b0 - a0)[1::-1])
        Rc = rotation(turn, 0.0, 0.0)
        pos[f"{c}A"] = a0 + Rc @ (pos[f"{c}A"] - a0)
        pos[f"{c}B"] = b1 + Rc @ (pos[f"{c}B"] - b0)
    return pos


def closed_form_loads(params, gamma: float = 0.0) -> tuple[dict[str, float], float]:
    """Wheel loads of a rigid vehicle on four vertical linear springs (the tyres)
    in static equilibrium, and its weight W.  Unknowns: heave, pitch and roll of
    the whole vehicle from its design pose (V2 side turned by gamma); each
    spring acts at the contact point P = c - (c_z / rho) e_r of its wheel
    (centre c, axle a, rho = |n - (n.a) a|, e_r = (n - (n.a) a) / rho) with the
    force k (r - c_z / rho); equations: sum F = W and the moments of the loads
    about the mass centre, about x and y, vanish."""
    pos = design_positions(params, gamma)
    masses = np.array([params.get(f"bodies.{b}.mass") for b in ALL_BODIES])
    cms = np.array([pos[b] for b in ALL_BODIES])
    W = params.get("gravity") * masses.sum()
    G0 = (masses[:, None] * cms).sum(axis=0) / masses.sum()
    k, r = params.get("tyre.vertical_stiffness"), params.get("tyre.radius")
    centres = np.array([pos[WHEELS[w]] for w in WHEELS])
    rear = rotation(-gamma, 0.0, 0.0) @ np.array([0.0, 1.0, 0.0])
    axles = np.array([[0.0, 1.0, 0.0] if w.startswith("F") else rear for w in WHEELS])
    n = np.array([0.0, 0.0, 1.0])

    def loads(v):
        z, pitch, roll = v
        R = rotation(0.0, pitch, roll)
        c = centres @ R.T + z * n
        a = axles @ R.T
        rho = np.sqrt(1.0 - a[:, 2] ** 2)
        e_r = (n - a[:, [2]] * a) / rho[:, None]
        height = c[:, 2] / rho
        contact = c - height[:, None] * e_r
        return k * (r - height), contact, R @ G0 + z * n

    def equilibrium(v):
        F, P, G = loads(v)
        arm = P - G
        return [F.sum() / W - 1.0, (F * arm[:, 1]).sum() / W, (F * arm[:, 0]).sum() / W]

    solution = np.array([-W / (4 * k), 0.0, 0.0])
    for _ in range(30):                      # Newton, Jacobian by central differences
        res = np.array(equilibrium(solution))
        h = 1e-9
        J = np.column_stack([(np.array(equilibrium(solution + h * e)) - np.array(equilibrium(solution - h * e)))
                             / (2 * h) for e in np.eye(3)])
        step = np.linalg.solve(J, -res)
        solution = solution + step
        if np.max(np.abs(step)) < 1e-15:
            break
    if np.max(np.abs(equilibrium(solution))) > 1e-11:
        raise RuntimeError("rigid-vehicle statics did not converge")
    return dict(zip(WHEELS, loads(solution)[0])), W


def without_camber_thrust(params):
    """The parameter set with the Pacejka lateral force's camber terms (a9, a11) off."""
    return params.replace({"pacejka.Fy.a9": 0.0, "pacejka.Fy.a10": 0.0, "pacejka.Fy.a11": 0.0})


def settled(model, backend, params, gamma: float = 0.0):
    """Outputs (name -> value) of the tractor settled on its tyres at rest."""
    from dualsteer.runtime.files import scenario_from_table
    from dualsteer.runtime.solvers import prepare
    scen = scenario_from_table({"model": model.name, "duration": 1.0,
                                "initial": {"states": {"gamma": gamma}}})
    problem = prepare(model, params, scen, backend=backend)
    outputs = backend.outputs(0.0, problem.y0, problem.yp0, problem.p, problem.inputs(0.0))
    return dict(zip(model.output_names, outputs)), problem.initial


@check("Statics")
def static_loads(ctx) -> list[Check]:
    rows = []
    params = without_camber_thrust(ctx.params)
    for deg in (0.0, 30.0, -30.0):
        expected, W = closed_form_loads(params, np.radians(deg))
        out, st = settled(ctx.model, ctx.numba, params, np.radians(deg))
        dev = {w: out[f"{w}.Fz"] / expected[w] - 1 for w in WHEELS}
        front = (out["FL.Fz"] + out["FR.Fz"]) / (expected["FL"] + expected["FR"]) - 1
        rear = (out["BL.Fz"] + out["BR.Fz"]) / (expected["BL"] + expected["BR"]) - 1
        total = sum(out[f"{w}.Fz"] for w in WHEELS) / W - 1
        worst = max(abs(v) for v in (*dev.values(), front, rear))
        loads = ", ".join(f"{w} {out[f'{w}.Fz']:.0f} N" for w in WHEELS)
        rows.append(Check(
            "Statics", f"wheel and axle loads, gamma = {deg:+.0f} deg",
            "rigid vehicle on 4 equal vertical springs at the contact points of its tilted wheels, "
            "heave, pitch and roll solved from sum F_i = W and the moments about x, y; body positions from "
            "the parameter set (V2 side turned about C); camber thrust off",
            "< 0.1 % per wheel and axle",
            f"{100 * worst:.4f} % ({loads}; sum - W: {total:.1e})",
            worst < 1e-3 and abs(total) < 1e-9 and st.max_residual["position"] < 1e-10))
    return rows
