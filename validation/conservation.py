"""Conservation laws: energy of the lifted tractor with every loss switched
off, also through an elastic impact on the end stops; linear and angular
momentum in free flight without gravity (momentum computed by Pinocchio from
the states, independently of our outputs)."""
from __future__ import annotations

import numpy as np

from .check import Check, check

LIFTED_STATES = {"V1_z": 1.0, "V1_vx": 0.5, "V1_wz": 0.3, "V1_wx": 0.1, "gamma_dot": 0.2,
                 "delta_FL_dot": -0.1, "spin_FL_dot": 5.0, "spin_BR_dot": -3.0}
TIGHT = {"rtol": 1e-11, "atol": 1e-9, "max_step": 0.01}      # atol: factor on each state's own
# Articulated to just short of P2's end stop (fully retracted at 34.15 deg) and moving into
# it at 0.5 rad/s: the tractor bounces between the stop and the oil springs of its lines
STOP_IMPACT_STATES = {**LIFTED_STATES, "gamma": 0.595, "gamma_dot": 0.5}


def lossless(params):
    """Gravity, pumps, anti-cavitation valves, seal friction, viscous,
    internal leakage and end-stop damping off (valves stay closed; the end stops are elastic springs)."""
    changes = {"gravity": 0.0, "circuit.central.pump_flow": 0.0, "circuit.front.pump_flow": 0.0,
               "circuit.central.makeup_gain": 0.0, "circuit.front.makeup_gain": 0.0,
               "cylinders.stop_damping": 0.0}
    for c in ("P1", "P2", "P3", "P4"):
        changes[f"cylinders.{c}.friction"] = 0.0
        changes[f"cylinders.{c}.viscous"] = 0.0
        changes[f"cylinders.{c}.leakage"] = 0.0
    return params.replace(changes)


def lifted_run(ctx, states, duration=5.0, params=None):
    from dualsteer.runtime.files import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    table = {"model": "tractor", "duration": duration, "output_rate": 20.0, "solver": dict(TIGHT),
             "initial": {"settle": False, "pressure": 5.0e6, "states": dict(states)}}
    return simulate(scenario_from_table(table), params=params or lossless(ctx.params))


@check("Conservation", slow=True)
def energy(ctx) -> list[Check]:
    run = ctx.run("lifted", lambda: lifted_run(ctx, LIFTED_STATES))
    E = run.channel("E")
    drift = float(np.max(np.abs(E - E[0])) / E[0])
    moved = float(np.ptp(run.channel("gamma")))
    lifted = max(np.max(np.abs(run.channel(f"{w}.Fz"))) for w in ("FL", "FR", "BL", "BR")) == 0.0
    return [Check("Conservation", "energy of the lifted tractor, losses off, 5 s",
                  "kinetic + oil compression energy is constant without dissipation or work",
                  "< 1e-6 relative", f"{drift:.1e} (E = {E[0]:.1f} J; gamma moved {np.degrees(moved):.2f} deg)",
                  drift < 1e-6 and moved > 1e-3 and lifted and run.complete)]


@check("Conservation", slow=True)
def energy_through_stop_impact(ctx) -> list[Check]:
    """After issue 15: with contact laws that were only C0 at first contact, IDA
    failed at rtol 1e-11 ("corrector convergence failed", step 1e-22 s) the
    instant a central cylinder reached its stop.  With the C2 laws it passes
    every impact, the elastic stop returns the energy, and the run with the
    (heavy) stop damping completes too."""
    run = ctx.run("stop-impact", lambda: lifted_run(ctx, STOP_IMPACT_STATES, duration=3.0))
    E = run.channel("E")
    drift = float(np.max(np.abs(E - E[0])) / E[0])
    stop = np.max(np.abs(np.concatenate([run.channel(f"stop_{c}") for c in ("P1", "P2")])))
    damped = ctx.run("stop-impact-damped", lambda: lifted_run(
        ctx, STOP_IMPACT_STATES, duration=3.0,
        params=lossless(ctx.params).replace({"cylinders.stop_damping": ctx.params.get("cylinders.stop_damping")})))
    return [Check("Conservation", "energy through elastic end-stop impacts (lifted, losses off, "
                  "gamma 34.1 deg, gamma_dot 0.5 rad/s, 3 s), rtol 1e-11",
                  "kinetic + oil compression + stop spring energy is constant without dissipation or work",
                  "< 1e-6 relative; the run with the stop damping on completes too",
                  f"{drift:.1e} (E = {E[0]:.1f} J, largest stop force {stop / 1e3:.1f} kN); with damping: "
                  f"{'complete' if damped.complete else 'failed: ' + str(damped.failure)}, "
                  f"{damped.stats['steps']} steps",
                  drift < 1e-6 and stop > 1e3 and run.complete and damped.complete)]


@check("Conservation", slow=True)
def momentum(ctx) -> list[Check]:
    """Free flight without gravity (with the oil springs, pumps and friction on:
    they are internal forces)."""
    import pinocchio as pin

    from . import pinocchio_model as pm
    params = ctx.params.replace({"gravity": 0.0})
    states = dict(LIFTED_STATES, V1_z=3.0, V1_vy=-0.3, V1_wy=0.2)
    run = ctx.run("free-flight", lambda: lifted_run(ctx, states, params=params))
    pmodel = pm.build_pinocchio(params)
    pdata = pmodel.createData()
    perm = pm.speed_permutation(pmodel, ctx.model.manifest["speed_order"])
    lin, ang = [], []
    for y in run.y:
        q, v = pm.pinocchio_state(pmodel, ctx.model, y, perm)
        h = pin.computeCentroidalMomentum(pmodel, pdata, q, v)
        lin.append(h.linear.copy())
        ang.append(h.angular.copy())
    lin, ang = np.array(lin), np.array(ang)
    d_lin = float(np.max(np.linalg.norm(lin - lin[0], axis=1)) / np.linalg.norm(lin[0]))
    d_ang = float(np.max(np.linalg.norm(ang - ang[0], axis=1)) / np.linalg.norm(ang[0]))
    ref = "no external force or moment: p and H about the centre of mass constant " \
          "(Pinocchio computeCentroidalMomentum from the states)"
    return [Check("Conservation", "linear momentum in free flight, no gravity, 5 s", ref, "< 1e-6 relative",
                  f"{d_lin:.1e} (|p| = {np.linalg.norm(lin[0]):.0f} kg m/s)", d_lin < 1e-6 and run.complete),
            Check("Conservation", "angular momentum about the centre of mass, same run", ref, "< 1e-6 relative",
                  f"{d_ang:.1e} (|H| = {np.linalg.norm(ang[0]):.0f} kg m^2/s)", d_ang < 1e-6 and run.complete)]
